// A whole file's bytes in memory, read once: mapped read-only when the file is a regular file
// (so that replaying a capture costs little more than parsing it), else (pipes, character
// devices, file systems without mmap) read in one go into an owned buffer. With
// FileAccess::copy a regular file is read into the buffer too: a process that must outlive the
// file being truncated or replaced under it (the daemon's replay device) cannot take a
// mapping's SIGBUS then.
//
// Not thread-safe to construct or move; the bytes may be read from any thread. Errors throw
// InputError naming the path: "PATH: cannot open: REASON", "PATH: cannot read: REASON".
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace imucal::io {

enum class FileAccess { map, copy };

class MappedFile {
 public:
  explicit MappedFile(const std::string& path, FileAccess access = FileAccess::map);
  ~MappedFile();

  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  const std::uint8_t* data() const noexcept { return data_; }
  std::size_t size() const noexcept { return size_; }
  std::span<const std::uint8_t> bytes() const noexcept { return {data_, size_}; }
  std::string_view text() const noexcept {
    return {reinterpret_cast<const char*>(data_), size_};
  }
  const std::string& path() const noexcept { return path_; }

 private:
  std::string path_;
  const std::uint8_t* data_ = nullptr;  // mapped_ or owned_
  std::size_t size_ = 0;
  void* mapped_ = nullptr;              // mmap() region, or nullptr when owned_ holds the data
  std::string owned_;
};

}  // namespace imucal::io
