#include "file_reading.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "imucal/core/error.hpp"
#include "io/pipe_spool.hpp"

namespace imucal::io {
namespace {

constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;
constexpr std::size_t kSmallPageBytes = 4096;

}  // namespace

FileDescriptor::~FileDescriptor() {
  if (fd_ >= 0) ::close(fd_);
}

void throw_errno(const std::string& path, const char* what, int error_number) {
  throw InputError(path + ": " + what + ": " + std::strerror(error_number));
}

FileDescriptor open_for_reading(const std::string& path, std::size_t& file_size_bytes,
                                bool& regular) {
  const int spooled = open_spooled(path);  // a pipe read once already (pipe_spool.hpp)
  FileDescriptor fd(spooled >= 0 ? spooled : ::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) throw_errno(path, "cannot open", errno);
  struct stat info {};
  if (::fstat(fd.get(), &info) != 0) throw_errno(path, "cannot open", errno);
  if (S_ISDIR(info.st_mode)) throw_errno(path, "cannot open", EISDIR);
  regular = S_ISREG(info.st_mode);
  file_size_bytes = regular ? static_cast<std::size_t>(info.st_size) : 0;
  return fd;
}

std::size_t read_fully(int fd, char* out, std::size_t want, const std::string& path) {
  std::size_t used = 0;
  while (used < want) {
    const ssize_t n = ::read(fd, out + used, want - used);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw_errno(path, "cannot read", errno);
    }
    if (n == 0) break;
    used += static_cast<std::size_t>(n);
  }
  return used;
}

HugePageBuffer::HugePageBuffer(std::size_t bytes, const std::string& path_for_errors) {
  const std::size_t unit = bytes >= kHugePageBytes ? kHugePageBytes : kSmallPageBytes;
  region_bytes_ = std::max<std::size_t>(1, (bytes + unit - 1) / unit) * unit;
  region_ = ::mmap(nullptr, region_bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS,
                   -1, 0);
  if (region_ == MAP_FAILED) {
    region_ = nullptr;
    throw_errno(path_for_errors, "cannot read", errno);
  }
  if (unit == kHugePageBytes) ::madvise(region_, region_bytes_, MADV_HUGEPAGE);  // a request
}

HugePageBuffer::~HugePageBuffer() {
  if (region_ != nullptr) ::munmap(region_, region_bytes_);
}

}  // namespace imucal::io
