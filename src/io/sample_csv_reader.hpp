// Reads a sample CSV file (docs/contracts.md §2) row by row into ImuSample.
//
// The file is read into memory by a background thread while the rows already read are parsed
// (ReadAheadFile), so that replaying a capture costs little more than parsing it: no iostreams,
// no allocation per row. Blank lines, a UTF-8 BOM and a trailing '\r' on every line are skipped.
//
// Not thread-safe: one reader belongs to one thread. Errors are InputError with the path and,
// for rows, the 1-based line number: "PATH:LINE: what is wrong".
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "core/imu_sample.hpp"
#include "io/csv_column_map.hpp"
#include "io/read_ahead_file.hpp"

namespace imucal::io {

class SampleCsvReader {
 public:
  // Opens path and parses its header line. Throws InputError("PATH: cannot open: REASON"),
  // InputError("PATH: empty file, expected a header line") or the header's InputError
  // ("PATH:LINE: header: ...").
  explicit SampleCsvReader(const std::string& path, FileAccess access = FileAccess::map);

  SampleCsvReader(const SampleCsvReader&) = delete;
  SampleCsvReader& operator=(const SampleCsvReader&) = delete;

  // Reads the next data row into out. Returns false at end of file (out untouched).
  // Throws InputError("PATH:LINE: ...") on a malformed row; that row is consumed, so a caller
  // that wants to skip bad rows may catch, count and call next() again.
  bool next(ImuSample& out);

  enum class Row : std::uint8_t { kSample, kMalformed, kEnd };
  // As next(), without throwing: kMalformed consumes the bad row and leaves its message in
  // last_error() ("PATH:LINE: what is wrong"). For readers that count bad rows and go on.
  Row try_next(ImuSample& out);
  const std::string& last_error() const { return last_error_; }

  // Back to the first data row (the header is kept); line numbers restart.
  void rewind();

  // 1-based line number of the row last returned by next() (of the header before the first).
  std::size_t line_number() const { return line_number_; }
  // Fraction of the file's bytes consumed so far, 0..1 (1 for an exhausted or empty file).
  double progress() const;
  // Size of the file in bytes.
  std::size_t size_bytes() const { return file_.expected_size(); }
  // Bytes consumed so far (header and rows).
  std::size_t offset_bytes() const { return offset_; }

  const CsvColumnMap& columns() const { return columns_; }
  const std::string& path() const { return path_; }

  // Protocol auto-detection: true if first_bytes (the start of a file or stream, ideally its
  // whole first line) looks like a sample CSV header. See CsvColumnMap::looks_like_header.
  static bool looks_like_sample_csv(std::string_view first_bytes) {
    return CsvColumnMap::looks_like_header(first_bytes);
  }

 private:
  // Next non-blank line without its line terminator; false at end of data.
  bool next_line(std::string_view& line);
  // Waits for the loader to have read beyond `offset`; false at the end of the file.
  bool wait_beyond(std::size_t offset);

  std::string path_;
  ReadAheadFile file_;
  const char* data_ = nullptr;  // file contents
  std::size_t ready_ = 0;       // bytes of data_ read so far
  std::size_t offset_ = 0;      // start of the first unread line
  std::size_t first_row_offset_ = 0;
  std::size_t first_row_line_ = 0;
  std::size_t line_number_ = 0;
  std::string error_;           // reused for row errors
  std::string last_error_;
  CsvColumnMap columns_;
};

}  // namespace imucal::io
