// A file's bytes in memory, read by a background thread while its owner works on the part
// already read: parsing a 16 MB sample CSV then starts after the first chunk instead of after
// the whole file (docs/reading_captures.md). The bytes go to huge-page memory (HugePageBuffer in
// src/io/file_reading.hpp). As with MappedFile's copies, the process keeps its own bytes, so a
// file truncated or replaced under it changes nothing.
//
// FileAccess::map and a regular file above kBackgroundLimitBytes: the file is mapped instead
// (MappedFile), so a huge recording streams in through readahead rather than filling memory.
// Pipes and character devices are read at once.
//
// One owner thread calls ready(); the loader thread only writes bytes beyond what ready() has
// returned. Errors throw InputError naming the path, from the constructor or, for a read that
// fails later, from ready().
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "io/mapped_file.hpp"

namespace imucal::io {

class HugePageBuffer;

class ReadAheadFile {
 public:
  static constexpr std::size_t kBackgroundLimitBytes = std::size_t{256} << 20;
  static constexpr std::size_t kChunkBytes = std::size_t{1} << 20;

  explicit ReadAheadFile(const std::string& path, FileAccess access = FileAccess::map);
  ~ReadAheadFile();  // stops the loader and waits for it
  ReadAheadFile(const ReadAheadFile&) = delete;
  ReadAheadFile& operator=(const ReadAheadFile&) = delete;

  const char* data() const { return data_; }
  // The size fstat gave, or what was read once the file turned out shorter.
  std::size_t expected_size() const { return expected_size_; }
  // Waits until at least `at_least` bytes are read or the whole file is; returns how many are.
  // Rethrows the loader's read error.
  std::size_t ready(std::size_t at_least);
  // True once ready() has returned the whole file.
  bool complete() const { return complete_seen_; }

 private:
  void load(int fd, std::size_t file_size_bytes);  // on the loader thread

  std::string path_;
  std::unique_ptr<MappedFile> whole_;      // mapped or read at once
  std::unique_ptr<HugePageBuffer> buffer_;  // filled by the loader
  const char* data_ = nullptr;
  std::size_t expected_size_ = 0;  // owner's side only
  bool complete_seen_ = false;

  std::mutex mutex_;
  std::condition_variable progressed_;
  std::size_t loaded_ = 0;     // guarded by mutex_
  bool loaded_all_ = false;    // guarded by mutex_
  std::exception_ptr error_;   // guarded by mutex_
  std::atomic<bool> stop_{false};
  std::thread loader_;
};

}  // namespace imucal::io
