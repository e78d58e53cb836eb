#include "io/read_ahead_file.hpp"

#include <algorithm>
#include <utility>

#include "file_reading.hpp"

namespace imucal::io {

ReadAheadFile::ReadAheadFile(const std::string& path, FileAccess access) : path_(path) {
  std::size_t file_size = 0;
  bool regular = false;
  auto fd = std::make_unique<FileDescriptor>(open_for_reading(path, file_size, regular));
  if (!regular || file_size == 0 ||
      (access == FileAccess::map && file_size > kBackgroundLimitBytes)) {
    whole_ = std::make_unique<MappedFile>(path, fd->get(), regular, file_size, access);
    data_ = whole_->text().data();
    expected_size_ = whole_->size();
    loaded_ = expected_size_;
    loaded_all_ = true;
    return;
  }
  buffer_ = std::make_unique<HugePageBuffer>(file_size, path_);
  data_ = buffer_->data();
  expected_size_ = file_size;
  loader_ = std::thread([this, fd = std::move(fd), file_size] { load(fd->get(), file_size); });
}

ReadAheadFile::~ReadAheadFile() {
  stop_.store(true, std::memory_order_relaxed);
  if (loader_.joinable()) loader_.join();
}

void ReadAheadFile::load(int fd, std::size_t file_size_bytes) {
  std::size_t done = 0;
  try {
    while (done < file_size_bytes && !stop_.load(std::memory_order_relaxed)) {
      const std::size_t want = std::min(kChunkBytes, file_size_bytes - done);
      const std::size_t n = read_fully(fd, buffer_->data() + done, want, path_);
      done += n;
      const bool shorter = n < want;  // truncated since fstat: what was read is the file
      {
        const std::lock_guard lock(mutex_);
        loaded_ = done;
        loaded_all_ = shorter || done == file_size_bytes;
      }
      progressed_.notify_all();
      if (shorter) break;
    }
  } catch (...) {
    {
      const std::lock_guard lock(mutex_);
      error_ = std::current_exception();
      loaded_all_ = true;
    }
    progressed_.notify_all();
  }
}

std::size_t ReadAheadFile::ready(std::size_t at_least) {
  std::unique_lock lock(mutex_);
  progressed_.wait(lock, [&] { return loaded_ >= at_least || loaded_all_; });
  if (error_) std::rethrow_exception(error_);
  if (loaded_all_) {
    complete_seen_ = true;
    expected_size_ = loaded_;
  }
  return loaded_;
}

}  // namespace imucal::io
