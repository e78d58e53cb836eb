// Reads any capture imucal knows (capture_format.hpp) as a sequence of records: the bytes one
// delivery of the transport carried and, where the file says, when they arrived.
//
//   kRecords     one record per stored record, timed (the header's clock). A truncated last
//                record (a capture killed while being written) ends the file and is counted.
//   kCandumpLog  one record per line, newline included; timed by the line's "(seconds)" field
//                (comment, DROPCOUNT and unparsable lines come untimed).
//   kTlog        one record per MAVLink packet (the 8-byte timestamp removed), timed by it; bytes
//                that do not look like a tlog entry come as one untimed record up to the next.
//   kSampleCsv   one record per line, newline included; rows timed by their time column (the
//                header line and malformed rows untimed).
//   kRawStream   untimed chunks of raw_chunk_bytes.
//   kFlightLog   the same: the log's messages carry their own times.
//   kSqliteBag   the MCAP records of a ROS 2 bag in sqlite3 storage (sqlite_bag_source.hpp),
//                a message's timed by its row; `path` may be the bag's directory
//                (bag_directory.hpp).
//
// The file is mapped once (MappedFile); records point into it and stay valid while the reader
// lives (the pages already read are given back to the system as the reader moves on, so a
// long replay holds memory flat; read again, they come back from the file). kSqliteBag is read through libsqlite3 instead: its records are valid until the next
// call. Not thread-safe: one reader belongs to one thread. The constructor throws InputError
// naming the path (cannot open, format not recognised, bad capture header); next() never throws.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "capture/capture_format.hpp"
#include "capture/capture_header.hpp"
#include "capture/sqlite_bag_source.hpp"
#include "io/csv_column_map.hpp"
#include "io/mapped_file.hpp"

namespace imucal::capture {

struct CaptureRecord {
  std::span<const std::uint8_t> bytes;  // what the transport delivered
  std::int64_t time_ns = 0;             // arrival time, valid when `timed`
  bool timed = false;
  std::uint64_t offset = 0;             // file offset where the record (its header) starts
};

class CaptureReader {
 public:
  static constexpr std::size_t kDetectBytes = 4096;
  static constexpr std::size_t kDefaultRawChunkBytes = 4096;
  static constexpr std::size_t kMaxHeaderBytes = 64 * 1024;

  // kind kUnknown: recognised by content (detect_capture_format), InputError("PATH: ...") if
  // nothing matches.
  explicit CaptureReader(const std::string& path, CaptureKind kind = CaptureKind::kUnknown,
                         std::size_t raw_chunk_bytes = kDefaultRawChunkBytes,
                         io::FileAccess access = io::FileAccess::map);

  CaptureReader(const CaptureReader&) = delete;
  CaptureReader& operator=(const CaptureReader&) = delete;

  // The next record; false at the end of the file (or at a damaged record, see kRecords).
  bool next(CaptureRecord& out) noexcept;
  // Back to the first record.
  void rewind() noexcept;

  CaptureKind kind() const noexcept { return kind_; }
  // The protocol of the bytes: the header's for kRecords, the detected one otherwise (empty
  // when the kind was given and the content matched no probe).
  const std::string& protocol() const noexcept { return protocol_; }
  // kRecords only.
  const std::optional<CaptureHeader>& header() const noexcept { return header_; }

  std::uint64_t records() const noexcept { return records_; }
  // kRecords: 1 when the file ends inside a record (or a length claim beyond kMaxRecordBytes
  // makes the rest unreadable); such a record is not returned. kTlog: 1 for a cut-off packet.
  // kSqliteBag: 1 when the database failed while it was read.
  std::uint64_t truncated_records() const noexcept;
  // File offset of the first unread byte, file size, and their ratio (1 for an empty file).
  // (kSqliteBag: the bag's files together, the position in proportion to the rows read.)
  std::uint64_t position() const noexcept;
  std::uint64_t size_bytes() const noexcept { return size_bytes_; }
  double progress() const noexcept;
  const std::string& path() const noexcept { return file_.path(); }
  // Offset of the first record (after the header line of kRecords, 0 otherwise).
  std::uint64_t body_offset() const noexcept { return body_offset_; }

 private:
  void parse_header();
  bool next_record(CaptureRecord& out) noexcept;
  bool next_line(CaptureRecord& out) noexcept;
  bool next_tlog(CaptureRecord& out) noexcept;
  bool next_bag_row(CaptureRecord& out) noexcept;

  std::vector<std::string> files_;  // the path, or a bag directory's storage files
  io::MappedFile file_;             // the first of them (kSqliteBag: its first bytes only)
  std::unique_ptr<SqliteBagSource> bag_;  // kSqliteBag
  std::uint64_t size_bytes_ = 0;
  std::uint64_t released_ = 0;  // the mapping's pages before this offset were given back
  CaptureKind kind_;
  std::string protocol_;
  std::optional<CaptureHeader> header_;
  io::CsvColumnMap csv_columns_;  // kSampleCsv: times the rows
  bool csv_header_seen_ = false;
  std::size_t raw_chunk_bytes_;
  std::uint64_t body_offset_ = 0;
  std::uint64_t position_ = 0;
  std::uint64_t records_ = 0;
  std::uint64_t truncated_ = 0;
  std::string error_;  // scratch for CSV rows
};

}  // namespace imucal::capture
