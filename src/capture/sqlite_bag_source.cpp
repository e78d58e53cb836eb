#include "capture/sqlite_bag_source.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <string_view>

#include "imucal/core/error.hpp"
#include "protocol/mcap_format.hpp"

namespace imucal::capture {
namespace {

constexpr std::string_view kImuType = "sensor_msgs/msg/Imu";
constexpr std::string_view kMagType = "sensor_msgs/msg/MagneticField";
constexpr std::uint8_t kOpSchema = protocol::mcap::kOpSchema;
constexpr std::uint8_t kOpChannel = protocol::mcap::kOpChannel;
constexpr std::uint8_t kOpMessage = protocol::mcap::kOpMessage;

void put_le(std::vector<std::uint8_t>& out, std::uint64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
}

void put_string(std::vector<std::uint8_t>& out, std::string_view text) {
  put_le(out, text.size(), 4);
  out.insert(out.end(), text.begin(), text.end());
}

// Starts a record of `opcode`; finish_record() fills in its length.
void begin_record(std::vector<std::uint8_t>& out, std::uint8_t opcode) {
  out.clear();
  out.push_back(opcode);
  put_le(out, 0, 8);
}

void finish_record(std::vector<std::uint8_t>& out) {
  const std::uint64_t length = out.size() - protocol::mcap::kRecordHeaderBytes;
  for (int i = 0; i < 8; ++i) out[1 + i] = static_cast<std::uint8_t>(length >> (8 * i));
}

std::string column_text(sqlite3_stmt* statement, int column) {
  const unsigned char* text = sqlite3_column_text(statement, column);
  return text == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(text));
}

// "file:" URI of a path, with the characters a URI reserves escaped.
std::string file_uri(const std::string& path, bool immutable) {
  std::string uri = "file:";
  for (const char c : path) {
    const auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u) != 0 || std::strchr("/-._~", c) != nullptr) {
      uri += c;
    } else {
      static constexpr char kHex[] = "0123456789ABCDEF";
      uri += '%';
      uri += kHex[u >> 4];
      uri += kHex[u & 0x0F];
    }
  }
  return uri + (immutable ? "?mode=ro&immutable=1" : "?mode=ro");
}

}  // namespace

SqliteBagSource::SqliteBagSource(std::vector<std::string> files) : files_(std::move(files)) {
  if (files_.empty()) throw InputError("a ROS 2 bag without storage files");
  open_file(0);
}

SqliteBagSource::~SqliteBagSource() { close_file(); }

void SqliteBagSource::close_file() noexcept {
  if (rows_ != nullptr) sqlite3_finalize(rows_);
  if (db_ != nullptr) sqlite3_close(db_);
  rows_ = nullptr;
  db_ = nullptr;
}

void SqliteBagSource::open_file(std::size_t index) {
  close_file();
  file_index_ = index;
  const std::string& path = files_[index];
  const auto fail = [&](const std::string& what) {
    const std::string reason = db_ != nullptr ? sqlite3_errmsg(db_) : "out of memory";
    close_file();
    throw InputError(path + ": " + what + ": " + reason);
  };
  // A bag in write-ahead-log mode on read-only media cannot be opened for reading as it may
  // change; it is read as it stands then (immutable).
  for (const bool immutable : {false, true}) {
    close_file();
    const int flags = SQLITE_OPEN_READONLY | SQLITE_OPEN_URI | SQLITE_OPEN_NOMUTEX;
    if (sqlite3_open_v2(file_uri(path, immutable).c_str(), &db_, flags, nullptr) == SQLITE_OK &&
        sqlite3_exec(db_, "SELECT count(*) FROM sqlite_master", nullptr, nullptr, nullptr) == SQLITE_OK) {
      break;
    }
    if (immutable) fail("cannot open as an SQLite database");
  }
  sqlite3_stmt* check = nullptr;
  const char* kTables =
      "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name IN ('topics', 'messages')";
  if (sqlite3_prepare_v2(db_, kTables, -1, &check, nullptr) != SQLITE_OK) fail("cannot read its schema");
  const bool is_bag = sqlite3_step(check) == SQLITE_ROW && sqlite3_column_int(check, 0) == 2;
  sqlite3_finalize(check);
  if (!is_bag) {
    close_file();
    throw InputError(path + ": an SQLite database without the tables of a ROS 2 bag (topics, messages)");
  }
  read_topics();

  sqlite3_stmt* count = nullptr;
  if (sqlite3_prepare_v2(db_, "SELECT max(id) FROM messages", -1, &count, nullptr) != SQLITE_OK) {
    fail("cannot read its messages");
  }
  rows_in_file_ = sqlite3_step(count) == SQLITE_ROW ? static_cast<std::uint64_t>(std::max<sqlite3_int64>(sqlite3_column_int64(count, 0), 0)) : 0;
  sqlite3_finalize(count);
  rows_read_in_file_ = 0;

  // rosbag2 indexes the timestamps (timestamp_idx) from Galactic on; without the index the rows
  // come as recorded, and sorting them would need the whole table.
  sqlite3_stmt* index_query = nullptr;
  const char* kIndex =
      "SELECT count(*) FROM pragma_index_info('timestamp_idx') WHERE name = 'timestamp'";
  bool indexed = false;
  if (sqlite3_prepare_v2(db_, kIndex, -1, &index_query, nullptr) == SQLITE_OK) {
    indexed = sqlite3_step(index_query) == SQLITE_ROW && sqlite3_column_int(index_query, 0) == 1;
  }
  sqlite3_finalize(index_query);
  const char* query = indexed ? "SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id"
                              : "SELECT topic_id, timestamp, data FROM messages ORDER BY id";
  if (sqlite3_prepare_v2(db_, query, -1, &rows_, nullptr) != SQLITE_OK) fail("cannot read its messages");
}

void SqliteBagSource::read_topics() {
  sqlite3_stmt* statement = nullptr;
  const char* kTopics = "SELECT id, name, type, serialization_format FROM topics ORDER BY id";
  if (sqlite3_prepare_v2(db_, kTopics, -1, &statement, nullptr) != SQLITE_OK) {
    const std::string reason = sqlite3_errmsg(db_);
    throw InputError(files_[file_index_] + ": cannot read its topics: " + reason);
  }
  topics_.clear();
  while (sqlite3_step(statement) == SQLITE_ROW) {
    const std::int64_t id = sqlite3_column_int64(statement, 0);
    Pending p{column_text(statement, 1), column_text(statement, 2), column_text(statement, 3), 0, 0, false};
    const bool samples = p.type == kImuType || p.type == kMagType;
    if (const auto known = channels_.find(p.name); known != channels_.end()) {
      topics_[id] = {known->second, samples};
      continue;
    }
    if (channels_.size() >= 0xFFFF) {
      sqlite3_finalize(statement);
      throw InputError(files_[file_index_] + ": more than 65535 topics");
    }
    p.channel = static_cast<std::uint16_t>(channels_.size() + 1);
    channels_.emplace(p.name, p.channel);
    const auto [schema, inserted] =
        schemas_.emplace(p.type, static_cast<std::uint16_t>(schemas_.size() + 1));
    p.schema = schema->second;
    p.new_schema = inserted;
    topics_[id] = {p.channel, samples};
    pending_.push_back(std::move(p));
  }
  sqlite3_finalize(statement);
}

bool SqliteBagSource::next(std::span<const std::uint8_t>& bytes, std::int64_t& time_ns, bool& timed) noexcept {
  time_ns = 0;
  timed = false;
  if (ended_) return false;
  try {
    if (!magic_sent_) {
      magic_sent_ = true;
      record_.assign(protocol::mcap::kMagic.begin(), protocol::mcap::kMagic.end());
      bytes = record_;
      return true;
    }
    if (pending_next_ < pending_.size() * 2) {
      // each topic: its Schema (where the type is new), then its Channel
      const Pending& p = pending_[pending_next_ / 2];
      const bool schema_step = pending_next_ % 2 == 0;
      ++pending_next_;
      if (schema_step && !p.new_schema) return next(bytes, time_ns, timed);
      if (schema_step) {
        begin_record(record_, kOpSchema);
        put_le(record_, p.schema, 2);
        put_string(record_, p.type);
        put_string(record_, "ros2msg");
        put_le(record_, 0, 4);  // no message definition text: the decoder knows the two types
      } else {
        begin_record(record_, kOpChannel);
        put_le(record_, p.channel, 2);
        put_le(record_, p.schema, 2);
        put_string(record_, p.name);
        put_string(record_, p.encoding);
        put_le(record_, 0, 4);  // no metadata
      }
      finish_record(record_);
      bytes = record_;
      return true;
    }
    if (next_message(bytes, time_ns)) {
      timed = true;
      return true;
    }
    if (!failed_ && file_index_ + 1 < files_.size()) {
      open_file(file_index_ + 1);
      return next(bytes, time_ns, timed);
    }
  } catch (const std::exception& e) {
    failed_ = true;
    error_ = e.what();
  }
  ended_ = true;
  close_file();
  return false;
}

bool SqliteBagSource::next_message(std::span<const std::uint8_t>& bytes, std::int64_t& time_ns) noexcept {
  if (rows_ == nullptr) return false;
  const int step = sqlite3_step(rows_);
  if (step != SQLITE_ROW) {
    if (step != SQLITE_DONE) {
      failed_ = true;
      error_ = files_[file_index_] + ": " + sqlite3_errmsg(db_);
    }
    return false;
  }
  ++rows_read_in_file_;
  const auto topic = topics_.find(sqlite3_column_int64(rows_, 0));
  time_ns = sqlite3_column_int64(rows_, 1);
  begin_record(record_, kOpMessage);
  // a row of a topic the topics table lacks: channel 0, which no Channel record names
  put_le(record_, topic == topics_.end() ? 0 : topic->second.channel, 2);
  put_le(record_, sequence_++, 4);
  put_le(record_, static_cast<std::uint64_t>(time_ns), 8);
  put_le(record_, static_cast<std::uint64_t>(time_ns), 8);
  if (topic != topics_.end() && topic->second.carries_samples) {
    const auto* data = static_cast<const std::uint8_t*>(sqlite3_column_blob(rows_, 2));
    const int size = sqlite3_column_bytes(rows_, 2);
    if (data != nullptr && size > 0) record_.insert(record_.end(), data, data + size);
  }
  finish_record(record_);
  bytes = record_;
  return true;
}

void SqliteBagSource::rewind() noexcept {
  ended_ = false;
  failed_ = false;
  error_.clear();
  magic_sent_ = false;
  pending_next_ = 0;
  pending_.clear();
  channels_.clear();
  schemas_.clear();
  sequence_ = 0;
  try {
    open_file(0);
  } catch (const std::exception& e) {
    // the file changed under the reader since it was opened
    failed_ = true;
    ended_ = true;
    error_ = e.what();
  }
}

double SqliteBagSource::progress() const noexcept {
  if (ended_) return 1.0;
  const double in_file =
      rows_in_file_ == 0 ? 0.0 : std::min(1.0, static_cast<double>(rows_read_in_file_) / static_cast<double>(rows_in_file_));
  return (static_cast<double>(file_index_) + in_file) / static_cast<double>(files_.size());
}

}  // namespace imucal::capture
