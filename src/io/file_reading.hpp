// What MappedFile and ReadAheadFile share: an owned descriptor, reads that finish, and a buffer
// in anonymous memory that asks for transparent huge pages. Private to the io concern.
#pragma once

#include <cstddef>
#include <string>
#include <utility>

namespace imucal::io {

class FileDescriptor {
 public:
  explicit FileDescriptor(int fd) : fd_(fd) {}
  ~FileDescriptor();
  FileDescriptor(FileDescriptor&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  FileDescriptor& operator=(FileDescriptor&&) = delete;
  int get() const { return fd_; }
  // Hands the descriptor over to the caller, who closes it.
  int release() { return std::exchange(fd_, -1); }

 private:
  int fd_;
};

// Throws InputError("PATH: WHAT: strerror(error_number)").
[[noreturn]] void throw_errno(const std::string& path, const char* what, int error_number);

// Opens path read-only; throws InputError("PATH: cannot open: REASON"), also for a directory.
// Fills file_size_bytes and whether it is a regular file.
FileDescriptor open_for_reading(const std::string& path, std::size_t& file_size_bytes,
                                bool& regular);

// read() until `want` bytes or the end of the file; returns how many arrived. Throws
// InputError("PATH: cannot read: REASON").
std::size_t read_fully(int fd, char* out, std::size_t want, const std::string& path);

// Writable anonymous memory of at least `bytes`, in whole huge pages when it fills one, with
// madvise(MADV_HUGEPAGE): on a virtual machine the first touch of each 4 KiB page costs about a
// microsecond (the hypervisor fills its shadow page table), so 16 MB took 37 ms to read into
// ordinary pages and 2 ms into huge ones. Without transparent huge pages it is ordinary memory.
class HugePageBuffer {
 public:
  HugePageBuffer(std::size_t bytes, const std::string& path_for_errors);
  ~HugePageBuffer();
  HugePageBuffer(const HugePageBuffer&) = delete;
  HugePageBuffer& operator=(const HugePageBuffer&) = delete;
  char* data() const { return static_cast<char*>(region_); }

 private:
  void* region_ = nullptr;
  std::size_t region_bytes_ = 0;
};

}  // namespace imucal::io
