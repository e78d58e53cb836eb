// Outputs that are not files: a device (/dev/null, /dev/stdout, a tty) or a pipe named as the
// output path. Writers that replace files atomically (a temporary file renamed over the target)
// must write to these directly instead: renaming over /dev/null would put a regular file in its
// place for every other program on the machine.
#pragma once

#include <sys/stat.h>

#include <string>

namespace imucal::io {

// True when `path` exists and is a character or block device, a FIFO or a socket (symbolic
// links followed).
inline bool is_special_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return false;
  return S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) || S_ISFIFO(st.st_mode) || S_ISSOCK(st.st_mode);
}

}  // namespace imucal::io
