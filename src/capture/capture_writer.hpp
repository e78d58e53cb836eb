// Writes an imucal capture file (protocols/capture/README.md): the header line, then one record
// per delivery of the transport:
//   offset 0   int64 LE  time_ns   when the bytes arrived (the header's clock)
//          8   uint32 LE length    bytes that follow, <= kMaxRecordBytes
//          12  length bytes        exactly what one read delivered (one HID report per record)
//
// Crash safety: the file is written in place (it is meant to be watched while it grows). With
// `live` each record goes to the kernel in one write(2), so a process killed at any moment
// leaves every complete record readable and at most one truncated record at the end, which
// CaptureReader counts and ignores. Without `live`, records are buffered (64 KiB) and reach the
// file on flush(), finish() or when the buffer is full.
//
// Not thread-safe: one writer belongs to one thread. Failures throw InputError naming the file:
// "PATH: cannot create: REASON", "PATH: cannot write: REASON".
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "capture/capture_header.hpp"

namespace imucal::capture {

class CaptureWriter {
 public:
  static constexpr std::size_t kRecordHeaderBytes = 12;
  static constexpr std::size_t kMaxRecordBytes = std::size_t{1} << 20;

  // Creates (or truncates) path and writes the header line.
  CaptureWriter(const std::string& path, const CaptureHeader& header, bool live = false);
  // Closes the file; buffered records are written but errors ignored: call finish() to see them.
  ~CaptureWriter();

  CaptureWriter(const CaptureWriter&) = delete;
  CaptureWriter& operator=(const CaptureWriter&) = delete;

  // Appends one record. Throws InputError if the bytes exceed kMaxRecordBytes or cannot be
  // written.
  void write(std::int64_t time_ns, std::span<const std::uint8_t> bytes);
  // Hands buffered records to the kernel.
  void flush();
  // flush(), fsync and close. No record may be written after.
  void finish();

  std::uint64_t records() const { return records_; }
  std::uint64_t bytes_written() const { return bytes_written_; }
  const std::string& path() const { return path_; }

 private:
  static constexpr std::size_t kBufferBytes = 64 * 1024;

  void write_out(const std::uint8_t* data, std::size_t size);
  [[noreturn]] void fail(const char* what, int error_number) const;

  std::string path_;
  int fd_ = -1;
  bool live_;
  std::unique_ptr<std::uint8_t[]> buffer_;
  std::size_t used_ = 0;
  std::uint64_t records_ = 0;
  std::uint64_t bytes_written_ = 0;
};

}  // namespace imucal::capture
