#include "protocol/rosbag_decoder.hpp"

#include <algorithm>
#include <cstring>
#include <optional>
#include <string_view>

#include <nlohmann/json.hpp>

#include "protocol/byte_order.hpp"
#include "protocol/ros_messages.hpp"

namespace imucal::protocol {

namespace {

constexpr std::string_view kRos1ImuType = "sensor_msgs/Imu";
constexpr std::string_view kRos1MagType = "sensor_msgs/MagneticField";

// The value of field `name` in a record header (or a connection's field list), or empty.
std::optional<std::span<const std::uint8_t>> header_field(std::span<const std::uint8_t> fields, std::string_view name) {
  std::size_t pos = 0;
  while (pos + 4 <= fields.size()) {
    const std::uint32_t length = bytes::load_u32_le(fields.data() + pos);
    pos += 4;
    if (length > fields.size() - pos) return std::nullopt;
    const std::span<const std::uint8_t> entry = fields.subspan(pos, length);
    pos += length;
    const auto eq = std::find(entry.begin(), entry.end(), static_cast<std::uint8_t>('='));
    if (eq == entry.end()) continue;
    const std::size_t key_length = static_cast<std::size_t>(eq - entry.begin());
    if (std::string_view(reinterpret_cast<const char*>(entry.data()), key_length) == name)
      return entry.subspan(key_length + 1);
  }
  return std::nullopt;
}

std::optional<std::uint32_t> header_u32(std::span<const std::uint8_t> fields, std::string_view name) {
  const auto v = header_field(fields, name);
  if (!v || v->size() != 4) return std::nullopt;
  return bytes::load_u32_le(v->data());
}

std::string_view as_text(std::span<const std::uint8_t> v) {
  return {reinterpret_cast<const char*>(v.data()), v.size()};
}

}  // namespace

RosbagDecoder::RosbagDecoder(const BagOptions& options)
    : options_(options), topics_(options.imu_topic, options.mag_topic, kRos1ImuType, kRos1MagType) {
  for (Level* l : {&outer_, &inner_}) {
    l->header.reserve(kMaxKeptBytes);
    l->data.reserve(kMaxKeptBytes);
  }
}

void RosbagDecoder::reset() noexcept {
  topics_.clear();
  magic_.reset();
  outer_.clear();
  inner_.clear();
  chunk_buffer_.clear();
}

void RosbagDecoder::feed(std::span<const std::uint8_t> bytes, ArrivalSpan, SampleSink& sink) noexcept {
  counters_.bytes += bytes.size();
  const std::size_t pos = magic_.consume(bytes, counters_);
  if (!magic_.found()) return;
  feed_level(outer_, true, bytes.subspan(pos), sink);
}

void RosbagDecoder::finish(SampleSink&) noexcept {
  if (outer_.part != Level::Part::header_length || outer_.length_have > 0) ++counters_.malformed;  // cut off
  outer_.clear();
  inner_.clear();
  topics_.finish();
}

std::size_t RosbagDecoder::data_bound(const Level& level, bool outer) const noexcept {
  if (!level.header_whole) return 0;
  if (outer && level.op == rosbag::kOpChunk) return kMaxChunkBytes;
  if (level.op == rosbag::kOpConnection || level.op == rosbag::kOpMessage) return kMaxKeptBytes;
  return 0;
}

void RosbagDecoder::feed_level(Level& level, bool outer, std::span<const std::uint8_t> bytes,
                               SampleSink& sink) noexcept {
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    if (level.part == Level::Part::header_length || level.part == Level::Part::data_length) {
      const std::size_t take = std::min<std::size_t>(4 - level.length_have, bytes.size() - pos);
      std::memcpy(level.length_bytes.data() + level.length_have, bytes.data() + pos, take);
      level.length_have += take;
      pos += take;
      if (level.length_have < 4) return;
      level.length_have = 0;
      level.length = bytes::load_u32_le(level.length_bytes.data());
      level.consumed = 0;
      level.part = level.part == Level::Part::header_length ? Level::Part::header : Level::Part::data;
      if (level.part == Level::Part::data && level.length > data_bound(level, outer) &&
          data_bound(level, outer) > 0)
        ++counters_.oversize;  // a chunk or message beyond the bound: skipped as it passes
    }
    const std::size_t take = std::min<std::size_t>(level.length - level.consumed, bytes.size() - pos);
    const std::span<const std::uint8_t> piece = bytes.subspan(pos, take);
    if (level.part == Level::Part::header) {
      const std::size_t room = std::min(kMaxKeptBytes - level.header.size(), piece.size());
      level.header.insert(level.header.end(), piece.begin(), piece.begin() + static_cast<std::ptrdiff_t>(room));
      if (room < piece.size()) level.header_whole = false;
    } else if (level.length <= data_bound(level, outer)) {
      level.data.insert(level.data.end(), piece.begin(), piece.end());
    }
    level.consumed += static_cast<std::uint32_t>(take);
    pos += take;
    if (level.consumed < level.length) continue;
    if (level.part == Level::Part::header) {
      if (level.header_whole) {
        const auto op = header_field(level.header, "op");
        level.op = op && op->size() == 1 ? (*op)[0] : 0;
      }
      level.part = Level::Part::data_length;
      continue;
    }
    ++counters_.frames;
    on_record(level, outer, sink);
    level.clear();
  }
}

void RosbagDecoder::on_record(Level& level, bool outer, SampleSink& sink) noexcept {
  if (!level.header_whole) return (void)++counters_.oversize;
  if (level.length > data_bound(level, outer)) return;  // counted when its length came
  switch (level.op) {
    case rosbag::kOpChunk:
      if (outer) on_chunk(level, sink);
      else ++counters_.malformed;  // chunks do not nest
      return;
    case rosbag::kOpConnection: return on_connection(level);
    case rosbag::kOpMessage: return on_message(level, sink);
    default: return;  // bag header, index data, chunk info
  }
}

void RosbagDecoder::on_chunk(const Level& level, SampleSink& sink) noexcept {
  const auto compression = header_field(level.header, "compression");
  const auto size = header_u32(level.header, "size");
  if (!compression || !size) return (void)++counters_.malformed;
  const std::optional<ChunkDecompressor::Method> method = ChunkDecompressor::method_named(as_text(*compression));
  if (!method) return (void)++counters_.unknown_messages;  // a compression this reader has not
  if (*size > kMaxChunkBytes) return (void)++counters_.oversize;
  if (chunk_buffer_.capacity() < *size) chunk_buffer_.reserve(*size);  // the largest chunk, then stays
  if (!decompressor_.decompress(*method, level.data, *size, chunk_buffer_)) {
    chunk_buffer_.clear();
    return (void)++counters_.checksum_errors;  // does not decode to what the chunk says
  }
  inner_.clear();
  feed_level(inner_, false, chunk_buffer_, sink);
  if (inner_.part != Level::Part::header_length || inner_.length_have > 0) ++counters_.malformed;
  inner_.clear();
  chunk_buffer_.clear();
}

void RosbagDecoder::on_connection(const Level& level) noexcept {
  const auto conn = header_u32(level.header, "conn");
  const auto topic = header_field(level.header, "topic");
  const auto type = header_field(level.data, "type");
  if (!conn || !topic || !type) return (void)++counters_.malformed;
  RosTopics::Kind kind = RosTopics::Kind::other;
  if (as_text(*type) == kRos1ImuType) kind = RosTopics::Kind::imu;
  if (as_text(*type) == kRos1MagType) kind = RosTopics::Kind::mag;
  if (!topics_.add(*conn, kind, as_text(*topic))) ++counters_.oversize;
}

void RosbagDecoder::on_message(const Level& level, SampleSink& sink) noexcept {
  const auto conn = header_u32(level.header, "conn");
  const auto time = header_field(level.header, "time");
  if (!conn || !time || time->size() != 8) return (void)++counters_.malformed;
  RosTopics::Topic* topic = topics_.find(*conn);
  if (topic == nullptr || topic->kind == RosTopics::Kind::other) return (void)++counters_.unknown_messages;
  const std::uint64_t record_ns =
      static_cast<std::uint64_t>(bytes::load_u32_le(time->data())) * 1'000'000'000u + bytes::load_u32_le(time->data() + 4);
  topics_.deliver(*topic, record_ns, level.data, ros::Serialization::ros1, options_.time_source, counters_, sink);
}

nlohmann::json RosbagDecoder::describe_sources() const { return topics_.describe(); }

}  // namespace imucal::protocol
