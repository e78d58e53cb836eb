#include "imucal/io/mapped_file.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "imucal/core/error.hpp"

namespace imucal::io {
namespace {

class FileDescriptor {
 public:
  explicit FileDescriptor(int fd) : fd_(fd) {}
  ~FileDescriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

[[noreturn]] void throw_errno(const std::string& path, const char* what, int error_number) {
  throw InputError(path + ": " + what + ": " + std::strerror(error_number));
}

}  // namespace

MappedFile::MappedFile(const std::string& path, FileAccess access) : path_(path) {
  const FileDescriptor fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) throw_errno(path, "cannot open", errno);

  struct stat info {};
  if (::fstat(fd.get(), &info) != 0) throw_errno(path, "cannot open", errno);
  if (S_ISDIR(info.st_mode)) throw_errno(path, "cannot open", EISDIR);

  if (access == FileAccess::map && S_ISREG(info.st_mode) && info.st_size > 0) {
    const auto size = static_cast<std::size_t>(info.st_size);
    // A capture is read once from start to end: prefault ordinary ones in one go, but let a
    // huge file stream in through readahead so that the first records come without delay.
    constexpr std::size_t kPopulateLimitBytes = std::size_t{256} << 20;
    const int flags = MAP_PRIVATE | (size <= kPopulateLimitBytes ? MAP_POPULATE : 0);
    void* region = ::mmap(nullptr, size, PROT_READ, flags, fd.get(), 0);
    if (region != MAP_FAILED) {
      ::madvise(region, size, MADV_SEQUENTIAL);
      mapped_ = region;
      data_ = static_cast<const std::uint8_t*>(region);
      size_ = size;
      return;
    }
  }
  constexpr std::size_t kChunk = 1 << 20;
  std::size_t used = 0;
  for (;;) {
    if (owned_.size() - used < kChunk) owned_.resize(used + kChunk);
    const ssize_t n = ::read(fd.get(), owned_.data() + used, owned_.size() - used);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw_errno(path, "cannot read", errno);
    }
    if (n == 0) break;
    used += static_cast<std::size_t>(n);
  }
  owned_.resize(used);
  data_ = reinterpret_cast<const std::uint8_t*>(owned_.data());
  size_ = used;
}

MappedFile::~MappedFile() {
  if (mapped_ != nullptr) ::munmap(mapped_, size_);
}

}  // namespace imucal::io
