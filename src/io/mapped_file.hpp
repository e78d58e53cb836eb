// A whole file's bytes in memory, read once. A regular file is mapped read-only, so that
// replaying a capture costs little more than parsing it. Pipes and character devices are read
// into an ordinary buffer.
//
// With FileAccess::copy a regular file is read, never mapped: a process that must outlive the
// file being truncated or replaced under it (the daemon's replay device) cannot take a
// mapping's SIGBUS then. The copy goes to huge-page memory (docs/reading_captures.md). A head
// limit reads only the file's first bytes, for a look at what kind of file it is.
//
// Not thread-safe to construct or move; the bytes may be read from any thread. Errors throw
// InputError naming the path: "PATH: cannot open: REASON", "PATH: cannot read: REASON".
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <string_view>

namespace imucal::io {

class HugePageBuffer;

enum class FileAccess { map, copy };

class MappedFile {
 public:
  static constexpr std::size_t kWholeFile = std::numeric_limits<std::size_t>::max();

  explicit MappedFile(const std::string& path, FileAccess access = FileAccess::map,
                      std::size_t head_limit_bytes = kWholeFile);
  // The same from a descriptor already open on `path` (which stays open, the caller's): a
  // pipe is then read by the one reader that opened it, never closed and opened again.
  MappedFile(const std::string& path, int open_fd, bool regular, std::size_t file_size_bytes,
             FileAccess access);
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

  // A mapped file read from start to end: gives back the memory of the pages before `offset`,
  // so that a replay's resident memory stays flat however long the file. The bytes stay valid:
  // a later read of them maps the file's pages again. Copies are kept as they are.
  void release_before(std::size_t offset) noexcept;

 private:
  void load(int fd, bool regular, std::size_t file_size, FileAccess access,
            std::size_t head_limit_bytes);
  void read_stream(int fd, std::size_t limit_bytes);

  std::string path_;
  const std::uint8_t* data_ = nullptr;  // mapped_, copy_ or owned_
  std::size_t size_ = 0;
  void* mapped_ = nullptr;              // the file's mapping, or nullptr
  std::unique_ptr<HugePageBuffer> copy_;  // a regular file read into memory
  std::string owned_;                   // what a pipe or character device gave
};

}  // namespace imucal::io
