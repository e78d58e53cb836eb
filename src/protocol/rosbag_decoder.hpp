// Decoder for ROS 1 bags (format 2.0; layout in rosbag_format.hpp and
// protocols/rosbag/README.md): sensor_msgs/Imu and sensor_msgs/MagneticField messages in
// uncompressed, bz2 and lz4 chunks, or outside chunks.
//
// Topics and time as for MCAP (ros_topics.hpp, BagOptions): `imu_topic` and `mag_topic` name
// them, or the bag's one topic of each kind is taken; a bag with several of a kind and no option
// is refused (choice_needed()). Samples carry the header stamps, in FLU by REP-103.
//
// Streaming: one pass, in any split. A chunk is gathered, then decompressed whole
// (chunk_decompressor.hpp); only one that decodes to its stated size is read, so damage loses
// that chunk and never turns into records (bz2 and LZ4 frames carry their own checksums). A
// record header or message longer than kMaxKeptBytes is skipped as it passes; the chunk
// buffers grow to the bag's largest chunk (at most kMaxChunkBytes) and then stay.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "protocol/bag_options.hpp"
#include "protocol/chunk_decompressor.hpp"
#include "protocol/decoder.hpp"
#include "protocol/magic_search.hpp"
#include "protocol/ros_topics.hpp"
#include "protocol/rosbag_format.hpp"

namespace imucal::protocol {

class RosbagDecoder final : public Decoder {
 public:
  static constexpr std::size_t kMaxKeptBytes = 64 * 1024;
  static constexpr std::uint32_t kMaxChunkBytes = 64u << 20;

  explicit RosbagDecoder(const BagOptions& options = {});

  void feed(std::span<const std::uint8_t> bytes, ArrivalSpan arrival, SampleSink& sink) noexcept override;
  void finish(SampleSink& sink) noexcept override;
  void reset() noexcept override;
  Framing framing() const noexcept override { return Framing::kStream; }
  // The IMU and magnetometer topics (RosTopics::describe()).
  nlohmann::json describe_sources() const override;
  std::string_view choice_needed() const noexcept override { return topics_.choice_needed(); }

 private:
  // One level of records: the bag's, or one chunk's.
  struct Level {
    enum class Part : std::uint8_t { header_length, header, data_length, data };
    Part part = Part::header_length;
    std::array<std::uint8_t, 4> length_bytes{};
    std::size_t length_have = 0;
    std::uint32_t length = 0;    // of the part being read
    std::uint32_t consumed = 0;  // of it so far
    std::vector<std::uint8_t> header;  // up to kMaxKeptBytes
    bool header_whole = true;
    std::vector<std::uint8_t> data;  // up to the record's own bound
    std::uint8_t op = 0;             // from the header, once it is whole
    void clear() {
      part = Part::header_length;
      length_have = 0;
      consumed = 0;
      header.clear();
      data.clear();
      header_whole = true;
      op = 0;
    }
  };

  void feed_level(Level& level, bool outer, std::span<const std::uint8_t> bytes, SampleSink& sink) noexcept;
  std::size_t data_bound(const Level& level, bool outer) const noexcept;
  void on_record(Level& level, bool outer, SampleSink& sink) noexcept;
  void on_chunk(const Level& level, SampleSink& sink) noexcept;
  void on_connection(const Level& level) noexcept;
  void on_message(const Level& level, SampleSink& sink) noexcept;

  BagOptions options_;
  RosTopics topics_;
  MagicSearch<rosbag::kMagic.size()> magic_{rosbag::kMagic};
  Level outer_;
  Level inner_;
  std::vector<std::uint8_t> chunk_buffer_;
  ChunkDecompressor decompressor_;
};

}  // namespace imucal::protocol
