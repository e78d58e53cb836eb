#include "capture/capture_reader.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <limits>
#include <system_error>

#include "imucal/core/error.hpp"
#include "protocol/byte_order.hpp"
#include "protocol/candump_record.hpp"
#include "capture/bag_directory.hpp"
#include "capture/capture_writer.hpp"
#include "io/foreign_file.hpp"

namespace imucal::capture {
namespace {

constexpr std::uint8_t kMavlinkV1 = 0xFE;
constexpr std::uint8_t kMavlinkV2 = 0xFD;
constexpr std::size_t kTlogTimeBytes = 8;
// Pages read are given back in steps of this much, keeping the last kKeepReadBytes mapped.
constexpr std::uint64_t kReleaseStepBytes = 16u << 20;
constexpr std::uint64_t kKeepReadBytes = 1u << 20;

bool is_mavlink_magic(std::uint8_t b) { return b == kMavlinkV1 || b == kMavlinkV2; }

// Whole MAVLink frame size from its first bytes, 0 if not yet known.
std::size_t mavlink_frame_size(const std::uint8_t* p, std::size_t available) {
  if (available < 3) return 0;
  if (p[0] == kMavlinkV1) return std::size_t{p[1]} + 8;
  const std::size_t signature = (p[2] & 0x01) != 0 ? 13 : 0;
  return std::size_t{p[1]} + 12 + signature;
}

// How much of `path` the reader maps or copies: all of it, but only the first bytes of an SQLite
// database, which libsqlite3 reads itself. Only a regular file is looked at first: a pipe's
// bytes would be gone.
std::size_t bytes_to_load(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return io::MappedFile::kWholeFile;
  const io::MappedFile head(path, io::FileAccess::copy, CaptureReader::kDetectBytes);
  return is_sqlite_database(head.bytes()) ? CaptureReader::kDetectBytes : io::MappedFile::kWholeFile;
}

std::uint64_t total_size(const std::vector<std::string>& files) {
  std::uint64_t total = 0;
  for (const std::string& f : files) {
    std::error_code ec;
    const std::uintmax_t size = std::filesystem::file_size(f, ec);
    if (!ec) total += size;
  }
  return total;
}

}  // namespace

CaptureReader::CaptureReader(const std::string& path, CaptureKind kind, std::size_t raw_chunk_bytes,
                             io::FileAccess access)
    : files_(bag_storage_files(path)),
      file_(files_.front(), access, bytes_to_load(files_.front())),
      kind_(kind),
      raw_chunk_bytes_(std::max<std::size_t>(raw_chunk_bytes, 1)) {
  const auto head = file_.bytes().first(std::min(file_.size(), kDetectBytes));
  const CaptureFormat detected = detect_capture_format(head);
  if (kind_ == CaptureKind::kUnknown) {
    if (detected.kind == CaptureKind::kUnknown) {
      throw UnrecognisedCaptureError(io::unrecognised_capture_message(path, head));
    }
    kind_ = detected.kind;
  }
  if (detected.kind == kind_ || kind_ == CaptureKind::kRawStream) protocol_ = detected.protocol;
  if (kind_ == CaptureKind::kRecords) {
    parse_header();
  } else if (kind_ == CaptureKind::kSampleCsv) {
    const std::string_view text = file_.text();
    const std::size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    if (line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);
    csv_columns_ = io::CsvColumnMap::from_header(line, path + ":1");
    protocol_ = "csv";
  }
  size_bytes_ = file_.size();
  if (kind_ == CaptureKind::kSqliteBag) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(files_.front(), ec)) {
      throw InputError(path + ": a ROS 2 bag in sqlite3 storage is read from its file, not from a pipe; give the .db3 "
                              "file or the bag's directory");
    }
    bag_ = std::make_unique<SqliteBagSource>(files_);
    size_bytes_ = total_size(files_);
    protocol_ = "mcap";
  }
  position_ = body_offset_;
}

void CaptureReader::parse_header() {
  const std::string_view text = file_.text().substr(0, kMaxHeaderBytes);
  const std::size_t nl = text.find('\n');
  if (nl == std::string_view::npos) {
    throw InputError(path() + ": header: no end of line within the first " +
                     std::to_string(kMaxHeaderBytes) + " bytes");
  }
  std::string_view line = text.substr(0, nl);
  const std::string magic = std::string(CaptureHeader::kMagic) + " ";
  if (line.substr(0, magic.size()) != magic) {
    throw InputError(path() + ": header: expected \"" + std::string(CaptureHeader::kMagic) + "\"");
  }
  line.remove_prefix(magic.size());
  const std::size_t space = line.find(' ');
  const std::string_view version = line.substr(0, space);
  if (version != std::to_string(CaptureHeader::kVersion)) {
    throw InputError(path() + ": header: unsupported version \"" + std::string(version) +
                     "\" (this program reads version " + std::to_string(CaptureHeader::kVersion) +
                     ")");
  }
  const nlohmann::json json =
      space == std::string_view::npos
          ? nlohmann::json::object()
          : nlohmann::json::parse(line.substr(space + 1), nullptr, false);
  if (json.is_discarded()) throw InputError(path() + ": header: not valid JSON");
  header_ = CaptureHeader::from_json(json, path());
  protocol_ = header_->protocol;
  body_offset_ = nl + 1;
}

bool CaptureReader::next(CaptureRecord& out) noexcept {
  if (bag_ != nullptr) return next_bag_row(out);
  if (position_ >= file_.size()) return false;
  bool got = false;
  switch (kind_) {
    case CaptureKind::kRecords: got = next_record(out); break;
    case CaptureKind::kCandumpLog:
    case CaptureKind::kSampleCsv: got = next_line(out); break;
    case CaptureKind::kTlog: got = next_tlog(out); break;
    case CaptureKind::kRawStream:
    case CaptureKind::kFlightLog:
    case CaptureKind::kSqliteBag:
    case CaptureKind::kUnknown: {
      const std::size_t n = std::min<std::uint64_t>(raw_chunk_bytes_, file_.size() - position_);
      out.bytes = file_.bytes().subspan(position_, n);
      out.timed = false;
      out.time_ns = 0;
      out.offset = position_;
      position_ += n;
      got = true;
      break;
    }
  }
  if (got) ++records_;
  if (position_ >= released_ + kReleaseStepBytes + kKeepReadBytes) {
    released_ = position_ - kKeepReadBytes;
    file_.release_before(static_cast<std::size_t>(released_));
  }
  return got;
}

bool CaptureReader::next_record(CaptureRecord& out) noexcept {
  const std::uint8_t* p = file_.data() + position_;
  const std::uint64_t left = file_.size() - position_;
  if (left < CaptureWriter::kRecordHeaderBytes) {
    truncated_ = 1;
    position_ = file_.size();
    return false;
  }
  const std::uint32_t length = protocol::bytes::load_u32_le(p + 8);
  if (length > CaptureWriter::kMaxRecordBytes || left - CaptureWriter::kRecordHeaderBytes < length) {
    truncated_ = 1;
    position_ = file_.size();
    return false;
  }
  out.time_ns = static_cast<std::int64_t>(protocol::bytes::load_u64_le(p));
  out.timed = true;
  out.offset = position_;
  out.bytes = {p + CaptureWriter::kRecordHeaderBytes, length};
  position_ += CaptureWriter::kRecordHeaderBytes + length;
  return true;
}

bool CaptureReader::next_line(CaptureRecord& out) noexcept {
  const std::string_view text = file_.text().substr(position_);
  const std::size_t nl = text.find('\n');
  const std::size_t length = nl == std::string_view::npos ? text.size() : nl + 1;
  out.offset = position_;
  out.bytes = file_.bytes().subspan(position_, length);
  out.timed = false;
  out.time_ns = 0;
  position_ += length;
  std::string_view line = text.substr(0, nl);
  if (kind_ == CaptureKind::kCandumpLog) {
    protocol::CandumpRecord record;
    if (protocol::parse_candump_line(line, record) == protocol::CandumpLine::kFrame) {
      out.time_ns = record.time_ns;
      out.timed = true;
    }
    return true;
  }
  // Sample CSV: the first non-blank line is the header, which carries no time.
  if (!csv_header_seen_) {
    if (line.find_first_not_of(" \t\r") != std::string_view::npos) csv_header_seen_ = true;
    return true;
  }
  ImuSample sample;
  if (line.find_first_not_of(" \t\r") != std::string_view::npos &&
      csv_columns_.parse_row(line, sample, error_)) {
    out.time_ns = sample.time_ns;
    out.timed = true;
  }
  return true;
}

bool CaptureReader::next_tlog(CaptureRecord& out) noexcept {
  const std::uint8_t* p = file_.data() + position_;
  const std::uint64_t left = file_.size() - position_;
  out.offset = position_;
  if (left > kTlogTimeBytes && is_mavlink_magic(p[kTlogTimeBytes])) {
    const std::size_t frame = mavlink_frame_size(p + kTlogTimeBytes, left - kTlogTimeBytes);
    const std::uint64_t available = left - kTlogTimeBytes;
    // Modular, as the tlog decoder: a corrupt timestamp wraps instead of overflowing.
    out.time_ns = static_cast<std::int64_t>(protocol::bytes::load_u64_be(p) * 1000u);
    out.timed = true;
    if (frame == 0 || frame > available) {
      truncated_ = 1;
      out.bytes = {p + kTlogTimeBytes, static_cast<std::size_t>(available)};
      position_ = file_.size();
      return true;
    }
    out.bytes = {p + kTlogTimeBytes, frame};
    position_ += kTlogTimeBytes + frame;
    return true;
  }
  // Not an entry: everything up to the next place that looks like one, untimed.
  std::uint64_t skip = 1;
  while (skip + kTlogTimeBytes < left && !is_mavlink_magic(p[skip + kTlogTimeBytes])) ++skip;
  if (skip + kTlogTimeBytes >= left) skip = left;
  out.bytes = {p, static_cast<std::size_t>(skip)};
  out.timed = false;
  out.time_ns = 0;
  position_ += skip;
  return true;
}

bool CaptureReader::next_bag_row(CaptureRecord& out) noexcept {
  if (!bag_->next(out.bytes, out.time_ns, out.timed)) return false;
  out.offset = position();
  ++records_;
  return true;
}

std::uint64_t CaptureReader::position() const noexcept {
  if (bag_ != nullptr) return static_cast<std::uint64_t>(bag_->progress() * static_cast<double>(size_bytes_));
  return position_;
}

std::uint64_t CaptureReader::truncated_records() const noexcept {
  if (bag_ != nullptr) return bag_->failed() ? 1 : 0;
  return truncated_;
}

void CaptureReader::rewind() noexcept {
  if (bag_ != nullptr) bag_->rewind();
  position_ = body_offset_;
  released_ = 0;
  csv_header_seen_ = false;
}

double CaptureReader::progress() const noexcept {
  if (bag_ != nullptr) return bag_->progress();
  if (file_.size() == 0) return 1.0;
  return static_cast<double>(position_) / static_cast<double>(file_.size());
}

}  // namespace imucal::capture
