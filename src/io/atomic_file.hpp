// Replacing a file so that a crash or kill at any moment leaves either the old or the new
// content under its name, never a mix: write a temporary file in the same directory, fsync it,
// rename it over the target, fsync the directory. Used for state files, truth files and
// anything else a reader must always find whole. A device or a pipe named as the target
// (/dev/null, /dev/stdout) is written to directly instead, never replaced (special_file.hpp).
#pragma once

#include <filesystem>
#include <string_view>

namespace imucal::io {

// Throws InputError("PATH: cannot write: REASON"). `mode` is the new file's permission bits.
void write_file_atomically(const std::filesystem::path& path, std::string_view content,
                           unsigned mode = 0644);

}  // namespace imucal::io
