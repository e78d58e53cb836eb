#include "protocol/mcap_decoder.hpp"

#include <algorithm>
#include <cstring>
#include <string_view>

#include <nlohmann/json.hpp>

#include "protocol/byte_order.hpp"
#include "protocol/crc32.hpp"
#include "protocol/ros_messages.hpp"

namespace imucal::protocol {

namespace {

constexpr std::string_view kRos2ImuType = "sensor_msgs/msg/Imu";
constexpr std::string_view kRos2MagType = "sensor_msgs/msg/MagneticField";

// A string field at `pos` of `body`: uint32 length, bytes. Empty optional past the end.
std::optional<std::string_view> read_string(std::span<const std::uint8_t> body, std::size_t& pos) {
  if (pos + 4 > body.size()) return std::nullopt;
  const std::uint32_t length = bytes::load_u32_le(body.data() + pos);
  pos += 4;
  if (length > body.size() - pos) return std::nullopt;
  const std::string_view s(reinterpret_cast<const char*>(body.data() + pos), length);
  pos += length;
  return s;
}

bool ros2_schema_encoding(std::string_view encoding) { return encoding == "ros2msg" || encoding == "ros2idl"; }

}  // namespace

McapDecoder::McapDecoder(const BagOptions& options)
    : options_(options), topics_(options.imu_topic, options.mag_topic, kRos2ImuType, kRos2MagType) {
  schemas_.reserve(kMaxSchemas);
  outer_.body.reserve(kBodyCapacity);
  inner_.body.reserve(kBodyCapacity);
  chunk_prefix_.reserve(mcap::kChunkFixedBytes + 4 + 64 + 8);
}

void McapDecoder::reset() noexcept {
  schemas_.clear();
  topics_.clear();
  magic_.reset();
  chunk_buffer_.clear();
  outer_.clear_record();
  inner_.clear_record();
  chunk_prefix_.clear();
  in_chunk_records_ = false;
  chunk_failed_ = false;
}

void McapDecoder::feed(std::span<const std::uint8_t> bytes, ArrivalSpan, SampleSink& sink) noexcept {
  counters_.bytes += bytes.size();
  const std::size_t pos = magic_.consume(bytes, counters_);
  if (!magic_.found()) return;
  feed_level(outer_, true, bytes.subspan(pos), sink);
}

void McapDecoder::finish(SampleSink&) noexcept {
  // the closing magic reads as the start of a record header; anything else is a cut-off record
  const bool closing_magic =
      outer_.header_have > 0 && outer_.header_have < mcap::kRecordHeaderBytes &&
      std::equal(outer_.header.begin(), outer_.header.begin() + static_cast<std::ptrdiff_t>(outer_.header_have),
                 mcap::kMagic.begin());
  if ((outer_.header_have > 0 && !closing_magic) || outer_.consumed > 0) ++counters_.malformed;
  outer_.clear_record();
  inner_.clear_record();
  topics_.finish();
}

void McapDecoder::feed_level(Level& level, bool outer, std::span<const std::uint8_t> bytes,
                             SampleSink& sink) noexcept {
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    if (level.header_have < mcap::kRecordHeaderBytes) {
      const std::size_t take = std::min(mcap::kRecordHeaderBytes - level.header_have, bytes.size() - pos);
      std::memcpy(level.header.data() + level.header_have, bytes.data() + pos, take);
      level.header_have += take;
      pos += take;
      if (level.header_have < mcap::kRecordHeaderBytes) return;
      level.opcode = level.header[0];
      level.length = bytes::load_u64_le(level.header.data() + 1);
      level.consumed = 0;
      level.body.clear();
      if (outer && level.opcode == mcap::kOpChunk) {
        chunk_prefix_.clear();
        in_chunk_records_ = false;
        chunk_failed_ = false;
        inner_.clear_record();
      }
    }
    const std::size_t take = static_cast<std::size_t>(
        std::min<std::uint64_t>(level.length - level.consumed, bytes.size() - pos));
    const std::span<const std::uint8_t> piece = bytes.subspan(pos, take);
    const bool kept = level.opcode == mcap::kOpSchema || level.opcode == mcap::kOpChannel ||
                      level.opcode == mcap::kOpMessage;
    if (outer && level.opcode == mcap::kOpChunk) {
      feed_chunk(piece);
    } else if (kept && level.body.size() < kBodyCapacity) {
      const std::size_t room = std::min(kBodyCapacity - level.body.size(), piece.size());
      level.body.insert(level.body.end(), piece.begin(), piece.begin() + static_cast<std::ptrdiff_t>(room));
    }
    level.consumed += take;
    pos += take;
    if (level.consumed < level.length) continue;
    ++counters_.frames;
    if (outer && level.opcode == mcap::kOpChunk) {
      end_chunk(sink);
    } else if (kept) {
      on_record(level.opcode, level.body, level.body.size() == level.length, sink);
    }
    level.clear_record();
  }
}

void McapDecoder::feed_chunk(std::span<const std::uint8_t> bytes) noexcept {
  if (chunk_failed_) return;  // counted once; the rest of the chunk passes unread
  std::size_t pos = 0;
  if (!in_chunk_records_) {
    // the chunk's fields up to its records: fixed, the compression string, the records' length
    while (pos < bytes.size() && !in_chunk_records_) {
      if (chunk_prefix_.size() == chunk_prefix_.capacity()) {  // a compression name this long is none we know
        chunk_failed_ = true;
        return;
      }
      chunk_prefix_.push_back(bytes[pos++]);
      const std::size_t have = chunk_prefix_.size();
      if (have < mcap::kChunkFixedBytes + 4) continue;
      const std::uint32_t name_length = bytes::load_u32_le(chunk_prefix_.data() + mcap::kChunkFixedBytes);
      if (name_length > 64) {
        chunk_failed_ = true;
        ++counters_.malformed;
        return;
      }
      if (have < mcap::kChunkFixedBytes + 4 + name_length + 8) continue;
      const std::string_view name(reinterpret_cast<const char*>(chunk_prefix_.data() + mcap::kChunkFixedBytes + 4),
                                  name_length);
      chunk_records_left_ = bytes::load_u64_le(chunk_prefix_.data() + mcap::kChunkFixedBytes + 4 + name_length);
      in_chunk_records_ = true;
      const std::optional<ChunkDecompressor::Method> method = ChunkDecompressor::method_named(name);
      if (!method) {
        chunk_failed_ = true;
        ++counters_.unknown_messages;  // a compression this reader has not: the chunk is skipped
        return;
      }
      chunk_method_ = *method;
      chunk_crc_expected_ = bytes::load_u32_le(chunk_prefix_.data() + 24);
      chunk_size_ = bytes::load_u64_le(chunk_prefix_.data() + 16);
      chunk_compressed_.clear();
      if (chunk_size_ > kMaxChunkBytes || chunk_records_left_ > kMaxChunkBytes) {
        chunk_failed_ = true;
        ++counters_.oversize;
        return;
      }
      // the buffers grow to the largest chunk of the file, then stay
      if (chunk_compressed_.capacity() < chunk_records_left_)
        chunk_compressed_.reserve(static_cast<std::size_t>(chunk_records_left_));
    }
  }
  if (chunk_failed_ || pos >= bytes.size()) return;
  const std::size_t take = static_cast<std::size_t>(std::min<std::uint64_t>(chunk_records_left_, bytes.size() - pos));
  chunk_records_left_ -= take;
  chunk_compressed_.insert(chunk_compressed_.end(), bytes.begin() + static_cast<std::ptrdiff_t>(pos),
                           bytes.begin() + static_cast<std::ptrdiff_t>(pos + take));
}

void McapDecoder::end_chunk(SampleSink& sink) noexcept {
  // Only a chunk that decoded whole to its stated size and CRC is read: damage loses the chunk,
  // whatever the split of the input, and never turns into records.
  if (chunk_failed_) {
    // counted where it failed
  } else if (!in_chunk_records_ || chunk_records_left_ != 0) {
    ++counters_.malformed;
  } else if (!decompressor_.decompress(chunk_method_, chunk_compressed_, static_cast<std::size_t>(chunk_size_),
                                       chunk_buffer_)) {
    ++counters_.checksum_errors;  // the compressed data does not decode to what the chunk says
  } else if (chunk_crc_expected_ != 0 &&
             crc32(chunk_buffer_) != chunk_crc_expected_) {
    ++counters_.checksum_errors;
  } else {
    inner_.clear_record();
    feed_level(inner_, false, chunk_buffer_, sink);
    if (inner_.header_have > 0) ++counters_.malformed;  // a record cut off at the chunk's end
  }
  chunk_buffer_.clear();
  chunk_compressed_.clear();
  inner_.clear_record();
}

void McapDecoder::on_record(std::uint8_t opcode, std::span<const std::uint8_t> body, bool whole,
                            SampleSink& sink) noexcept {
  if (opcode == mcap::kOpMessage) {
    if (!whole) {
      ++counters_.oversize;
      return;
    }
    return on_message(body, sink);
  }
  if (!whole) {
    ++counters_.oversize;
    return;
  }
  if (opcode == mcap::kOpSchema) on_schema(body);
  if (opcode == mcap::kOpChannel) on_channel(body);
}

void McapDecoder::on_schema(std::span<const std::uint8_t> body) noexcept {
  std::size_t pos = 2;
  if (body.size() < 2) return (void)++counters_.malformed;
  const std::uint16_t id = bytes::load_u16_le(body.data());
  const auto name = read_string(body, pos);
  const auto encoding = read_string(body, pos);
  if (!name || !encoding) return (void)++counters_.malformed;
  Kind kind = Kind::other;
  if (ros2_schema_encoding(*encoding) && *name == kRos2ImuType) kind = Kind::imu;
  if (ros2_schema_encoding(*encoding) && *name == kRos2MagType) kind = Kind::mag;
  for (const Schema& s : schemas_)
    if (s.id == id) return;  // the summary repeats the schemas
  if (schemas_.size() == kMaxSchemas) return (void)++counters_.oversize;
  schemas_.push_back({id, kind});
}

void McapDecoder::on_channel(std::span<const std::uint8_t> body) noexcept {
  if (body.size() < 4) return (void)++counters_.malformed;
  const std::uint16_t id = bytes::load_u16_le(body.data());
  const std::uint16_t schema_id = bytes::load_u16_le(body.data() + 2);
  std::size_t pos = 4;
  const auto topic = read_string(body, pos);
  const auto encoding = read_string(body, pos);
  if (!topic || !encoding) return (void)++counters_.malformed;
  Kind kind = Kind::other;
  for (const Schema& s : schemas_)
    if (s.id == schema_id) kind = s.kind;
  if (*encoding != "cdr") kind = Kind::other;
  if (!topics_.add(id, kind, *topic)) ++counters_.oversize;
}

void McapDecoder::on_message(std::span<const std::uint8_t> body, SampleSink& sink) noexcept {
  if (body.size() < mcap::kMessageDataOffset) return (void)++counters_.malformed;
  RosTopics::Topic* c = topics_.find(bytes::load_u16_le(body.data()));
  if (c == nullptr || c->kind == Kind::other) return (void)++counters_.unknown_messages;
  const std::uint64_t log_time_ns = bytes::load_u64_le(body.data() + 6);
  topics_.deliver(*c, log_time_ns, body.subspan(mcap::kMessageDataOffset), ros::Serialization::cdr,
                  options_.time_source, counters_, sink);
}

nlohmann::json McapDecoder::describe_sources() const { return topics_.describe(); }

}  // namespace imucal::protocol
