// The kinds of capture file imucal reads, and recognising them by content (`--protocol auto`).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "imucal/core/error.hpp"

namespace imucal::capture {

// A file whose content matches no capture kind: the user has to name the protocol.
class UnrecognisedCaptureError : public AmbiguousInputError {
 public:
  using AmbiguousInputError::AmbiguousInputError;
};

enum class CaptureKind : std::uint8_t {
  kUnknown,
  kRecords,     // imucal capture: header line + timestamped records (serial chunks, HID reports)
  kCandumpLog,  // `candump -l` log: one CAN frame per line, timed by the line
  kTlog,        // MAVLink .tlog: 8-byte big-endian microsecond timestamp before each packet
  kSampleCsv,   // docs/contracts.md §2 sample CSV: header, then one row per sample, timed by a column
  kRawStream,   // bytes without timing (a dump of what a serial port sent): witmotion, mavlink
  kFlightLog,   // a flight controller's own log (PX4 ULog, ArduPilot DataFlash .bin/.log): timed inside
  kSqliteBag,   // a ROS 2 bag in sqlite3 storage (.db3, or its directory): rows timed when recorded
};

std::string_view to_string(CaptureKind kind);

struct CaptureFormat {
  CaptureKind kind = CaptureKind::kUnknown;
  // The protocol_table() name of the bytes' decoder ("mavlink", "witmotion", "csv", "candump",
  // "tlog", "ulog", "dataflash", "dataflash_text"; "mcap" for kSqliteBag); empty for kRecords (the
  // header names it) and kUnknown.
  std::string protocol;
};

// True when `head` starts like an SQLite 3 database ("SQLite format 3" and a NUL).
bool is_sqlite_database(std::span<const std::uint8_t> head);

// Looks at the first bytes of a file (CaptureReader::kDetectBytes suffice): the imucal capture
// magic, a sample CSV header, an SQLite database (taken for a ROS 2 bag, read by the "mcap"
// decoder), then the stream protocols' probes (protocol_probe()). Never throws
// (but std::bad_alloc).
CaptureFormat detect_capture_format(std::span<const std::uint8_t> head);

// True for the protocols whose input is a whole log file of kind kFlightLog.
bool is_flight_log_protocol(std::string_view protocol);

}  // namespace imucal::capture
