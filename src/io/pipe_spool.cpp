#include "io/pipe_spool.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <map>
#include <mutex>

#include "file_reading.hpp"

namespace imucal::io {
namespace {

std::mutex& spools_mutex() {
  static std::mutex m;
  return m;
}
// path -> memfd of the live spools
std::map<std::string, int>& spools() {
  static std::map<std::string, int> m;
  return m;
}

void write_all(int fd, const char* data, std::size_t size, const std::string& path) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw_errno(path, "cannot read", errno);
    data += n;
    size -= static_cast<std::size_t>(n);
  }
}

}  // namespace

PipeSpool::PipeSpool(const std::string& path) : path_(path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0 || !(S_ISFIFO(info.st_mode) || S_ISSOCK(info.st_mode))) return;
  std::size_t ignored_size = 0;
  bool regular = false;
  const FileDescriptor pipe = open_for_reading(path, ignored_size, regular);
  FileDescriptor spool(::memfd_create("imucal-capture", MFD_CLOEXEC));
  if (spool.get() < 0) throw_errno(path, "cannot read", errno);
  char buffer[1 << 16];
  for (;;) {
    const std::size_t n = read_fully(pipe.get(), buffer, sizeof buffer, path);
    write_all(spool.get(), buffer, n, path);
    if (n < sizeof buffer) break;
  }
  fd_ = spool.release();
  const std::lock_guard lock(spools_mutex());
  spools()[path_] = fd_;
}

PipeSpool::~PipeSpool() {
  if (fd_ < 0) return;
  {
    const std::lock_guard lock(spools_mutex());
    spools().erase(path_);
  }
  ::close(fd_);
}

int open_spooled(const std::string& path) {
  const std::lock_guard lock(spools_mutex());
  const auto it = spools().find(path);
  if (it == spools().end()) return -1;
  // A descriptor of its own (not a dup, which would share the offset): through /proc.
  return ::open(("/proc/self/fd/" + std::to_string(it->second)).c_str(), O_RDONLY | O_CLOEXEC);
}

}  // namespace imucal::io
