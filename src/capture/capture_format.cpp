#include "capture/capture_format.hpp"

#include <string_view>

#include "capture/capture_header.hpp"
#include "io/csv_column_map.hpp"
#include "protocol/protocol_descriptor.hpp"

namespace imucal::capture {

std::string_view to_string(CaptureKind kind) {
  switch (kind) {
    case CaptureKind::kRecords: return "imucal capture";
    case CaptureKind::kCandumpLog: return "candump log";
    case CaptureKind::kTlog: return "MAVLink tlog";
    case CaptureKind::kSampleCsv: return "sample CSV";
    case CaptureKind::kRawStream: return "raw byte stream";
    case CaptureKind::kFlightLog: return "flight log";
    case CaptureKind::kSqliteBag: return "ROS 2 bag (sqlite3 storage)";
    case CaptureKind::kUnknown: break;
  }
  return "unknown";
}

bool is_flight_log_protocol(std::string_view protocol) {
  return protocol == "ulog" || protocol == "dataflash" || protocol == "dataflash_text";
}

bool is_sqlite_database(std::span<const std::uint8_t> head) {
  // The SQLite file format: the first 16 bytes of every database file.
  constexpr std::string_view kSqliteMagic{"SQLite format 3\0", 16};
  const std::string_view text(reinterpret_cast<const char*>(head.data()), head.size());
  return text.substr(0, kSqliteMagic.size()) == kSqliteMagic;
}

CaptureFormat detect_capture_format(std::span<const std::uint8_t> head) {
  const std::string_view text(reinterpret_cast<const char*>(head.data()), head.size());
  const std::string magic = std::string(CaptureHeader::kMagic) + " ";
  if (text.substr(0, magic.size()) == magic) return {CaptureKind::kRecords, {}};
  if (is_sqlite_database(head)) return {CaptureKind::kSqliteBag, "mcap"};
  if (io::CsvColumnMap::looks_like_header(text)) return {CaptureKind::kSampleCsv, "csv"};
  const protocol::ProtocolDescriptor* p = protocol::probe_protocol(head);
  if (p == nullptr) return {};
  const std::string_view name = p->name;
  if (name == "tlog") return {CaptureKind::kTlog, "tlog"};
  if (name == "candump") return {CaptureKind::kCandumpLog, "candump"};
  if (name == "csv") return {CaptureKind::kSampleCsv, "csv"};
  if (is_flight_log_protocol(name)) return {CaptureKind::kFlightLog, std::string(name)};
  return {CaptureKind::kRawStream, std::string(name)};
}

}  // namespace imucal::capture
