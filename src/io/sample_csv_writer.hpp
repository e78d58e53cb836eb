// Writes ImuSample rows as a sample CSV (docs/contracts.md §2) in SI units, so that SampleCsvReader
// reads back exactly the same bits: doubles in the shortest form that round-trips
// (std::to_chars), time as integer seconds plus a nine-digit fraction taken from time_ns.
// Cells of an absent sensor are left empty. Non-finite values are written as "nan"/"inf",
// which the reader rejects, so callers should not pass them.
//
// Output is buffered (one write per 64 KiB). Not thread-safe: one writer belongs to one thread.
// Failures throw InputError naming the file: "PATH: cannot write: REASON".
#pragma once

#include <cstddef>
#include <cstdio>
#include <memory>
#include <string>
#include <string_view>

#include "core/imu_sample.hpp"

namespace imucal::io {

class SampleCsvWriter {
 public:
  static constexpr std::string_view kHeader =
      "time_s,gyr_x_radps,gyr_y_radps,gyr_z_radps,acc_x_mps2,acc_y_mps2,acc_z_mps2,"
      "mag_x_uT,mag_y_uT,mag_z_uT";
  // appended to kHeader by a writer made with_temperature; empty in rows without one
  static constexpr std::string_view kTemperatureColumn = ",temperature_degC";

  // Writes to an open stream the caller keeps owning (e.g. stdout); name is used in messages.
  // The destructor flushes what is still buffered but ignores errors; call finish() to see them.
  explicit SampleCsvWriter(std::FILE* out, std::string name = "<stream>",
                           bool with_temperature = false);

  // Writes to path atomically: rows go to a temporary file in the same directory, which
  // finish() fsyncs and renames over path. Until finish() returns, path is untouched; a writer
  // destroyed without finish() (e.g. by an exception) deletes its temporary file.
  // Throws InputError("PATH: cannot create: REASON").
  explicit SampleCsvWriter(const std::string& path, bool with_temperature = false);

  ~SampleCsvWriter();
  SampleCsvWriter(const SampleCsvWriter&) = delete;
  SampleCsvWriter& operator=(const SampleCsvWriter&) = delete;

  // Appends one row. The header was written by the constructor. Throws InputError when a full
  // buffer cannot be written out.
  void write(const ImuSample& sample);

  // Writes out the buffer (stream: and fflush; path: and fsync, rename, fsync of the
  // directory). No rows may be written after. Throws InputError on failure.
  void finish();

  std::size_t rows_written() const { return rows_; }

 private:
  void append(std::string_view text);
  void drain();
  [[noreturn]] void fail(const char* what, int error_number) const;

  static constexpr std::size_t kBufferBytes = 64 * 1024;
  static constexpr std::size_t kMaxRowBytes = 512;  // far above the longest possible row

  std::FILE* stream_ = nullptr;  // stream mode
  int fd_ = -1;                  // path mode: the temporary file
  std::string name_;             // stream name or final path
  std::string temp_path_;
  std::unique_ptr<char[]> buffer_;
  std::size_t used_ = 0;
  std::size_t rows_ = 0;
  bool finished_ = false;
  bool with_temperature_ = false;
};

}  // namespace imucal::io
