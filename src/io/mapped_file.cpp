#include "io/mapped_file.hpp"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>

#include "file_reading.hpp"

namespace imucal::io {
namespace {

constexpr std::size_t kStreamChunkBytes = std::size_t{1} << 20;
constexpr std::size_t kPopulateLimitBytes = std::size_t{16} << 20;

}  // namespace

MappedFile::MappedFile(const std::string& path, FileAccess access, std::size_t head_limit_bytes)
    : path_(path) {
  std::size_t file_size = 0;
  bool regular = false;
  const FileDescriptor fd = open_for_reading(path, file_size, regular);
  load(fd.get(), regular, file_size, access, head_limit_bytes);
}

MappedFile::MappedFile(const std::string& path, int open_fd, bool regular,
                       std::size_t file_size_bytes, FileAccess access)
    : path_(path) {
  load(open_fd, regular, file_size_bytes, access, kWholeFile);
}

void MappedFile::load(int fd, bool regular, std::size_t file_size, FileAccess access,
                      std::size_t head_limit_bytes) {
  if (!regular || file_size == 0) {
    read_stream(fd, head_limit_bytes);
    return;
  }
  const std::size_t wanted = std::min(file_size, head_limit_bytes);
  if (access == FileAccess::map && wanted == file_size) {
    // Read once from start to end: prefault an ordinary capture in one go, but let a huge one
    // stream in through readahead so that its first records come without delay.
    const int flags = MAP_PRIVATE | (file_size <= kPopulateLimitBytes ? MAP_POPULATE : 0);
    void* region = ::mmap(nullptr, file_size, PROT_READ, flags, fd, 0);
    if (region != MAP_FAILED) {
      ::madvise(region, file_size, MADV_SEQUENTIAL);
      mapped_ = region;
      data_ = static_cast<const std::uint8_t*>(region);
      size_ = file_size;
      return;
    }
  }
  copy_ = std::make_unique<HugePageBuffer>(wanted, path_);
  size_ = read_fully(fd, copy_->data(), wanted, path_);
  data_ = reinterpret_cast<const std::uint8_t*>(copy_->data());
}

void MappedFile::read_stream(int fd, std::size_t limit_bytes) {
  std::size_t used = 0;
  while (used < limit_bytes) {
    const std::size_t room = std::min(kStreamChunkBytes, limit_bytes - used);
    owned_.resize(used + room);
    const std::size_t n = read_fully(fd, owned_.data() + used, room, path_);
    used += n;
    if (n < room) break;
  }
  owned_.resize(used);
  data_ = reinterpret_cast<const std::uint8_t*>(owned_.data());
  size_ = used;
}

void MappedFile::release_before(std::size_t offset) noexcept {
  if (mapped_ == nullptr) return;
  const auto page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
  const std::size_t end = std::min(offset, size_) / page * page;
  // A private read-only mapping has no changes of its own to lose: the pages are dropped from
  // this process and come back from the file (or the page cache) if read again.
  if (end > 0) ::madvise(mapped_, end, MADV_DONTNEED);
}

MappedFile::~MappedFile() {
  if (mapped_ != nullptr) ::munmap(mapped_, size_);
}

}  // namespace imucal::io
