// A pipe (`imucal replay <(imucal sim paper)`) can be read only once, but a capture is opened
// more than once: the format probe looks at its start, then its reader reads it. PipeSpool
// reads a pipe named by `path` to its end into an anonymous in-memory file (memfd_create). While
// it lives, every MappedFile and ReadAheadFile this process opens by that path reads the
// spooled bytes instead, so both see the same bytes and messages still name the path. A path
// that is not a pipe is left alone.
//
// Thread-safe. Errors throw InputError naming the path ("PATH: cannot read: REASON").
#pragma once

#include <string>

namespace imucal::io {

class PipeSpool {
 public:
  explicit PipeSpool(const std::string& path);
  ~PipeSpool();
  PipeSpool(const PipeSpool&) = delete;
  PipeSpool& operator=(const PipeSpool&) = delete;

  bool active() const { return fd_ >= 0; }

 private:
  std::string path_;
  int fd_ = -1;  // the memfd, when the path is a pipe
};

// For file_reading.cpp: a descriptor of the spooled bytes of `path` (a dup, at offset 0), or
// -1 when no PipeSpool holds that path.
int open_spooled(const std::string& path);

}  // namespace imucal::io
