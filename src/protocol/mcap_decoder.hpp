// Decoder for MCAP files (ROS 2 bags; layout in mcap_format.hpp and protocols/mcap/README.md):
// sensor_msgs/msg/Imu and sensor_msgs/msg/MagneticField messages in CDR (ros_messages.hpp),
// in uncompressed, zstd and lz4 chunks or outside chunks.
//
// Topics: `imu_topic` and `mag_topic` (BagOptions) name them. Without them the file's one Imu
// topic (and its one MagneticField topic, if any) is taken. A file with several gives no samples
// from that kind: choice_needed() says which topics there are, and the caller refuses the file
// naming them, rather than guess. Samples carry the header stamps (BagOptions::time_source),
// in the axes the messages come in: FLU by REP-103.
//
// Streaming: the file is read in one pass, in any split. A chunk is gathered as it arrives,
// decompressed once it is complete (chunk_decompressor.hpp), and its records are read only when
// it decodes to its stated size and CRC-32 (where the writer gave one): damage in a chunk loses
// that chunk, and never turns into records. Bytes before the magic are skipped. Records are kept up to kBodyCapacity bytes of their content, which
// holds every Imu and MagneticField message; longer ones (images, point clouds) are skipped as
// they pass. Channel and schema tables are sized at construction; the chunk buffers grow to
// the file's largest chunk (at most kMaxChunkBytes) and then stay.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "protocol/chunk_decompressor.hpp"
#include "protocol/decoder.hpp"
#include "protocol/magic_search.hpp"
#include "protocol/mcap_format.hpp"
#include "protocol/bag_options.hpp"
#include "protocol/ros_topics.hpp"

namespace imucal::protocol {

class McapDecoder final : public Decoder {
 public:
  static constexpr std::size_t kMaxSchemas = 256;
  static constexpr std::size_t kBodyCapacity = 64 * 1024;
  static constexpr std::uint64_t kMaxChunkBytes = 64ull << 20;  // larger chunks: oversize

  explicit McapDecoder(const BagOptions& options = {});

  void feed(std::span<const std::uint8_t> bytes, ArrivalSpan arrival, SampleSink& sink) noexcept override;
  void finish(SampleSink& sink) noexcept override;
  void reset() noexcept override;
  Framing framing() const noexcept override { return Framing::kStream; }

  // [{"topic", "type" ("sensor_msgs/msg/Imu", ...), "messages", "first_time_s", "last_time_s",
  // "rate_hz", "used" (true for the topics samples come from)}] for the Imu and MagneticField
  // topics.
  nlohmann::json describe_sources() const override;

  // Set when the file has several topics of a kind and no option chose one: "several
  // sensor_msgs/msg/Imu topics (/imu/a, /imu/b): choose one with options imu_topic".
  std::string_view choice_needed() const noexcept override { return topics_.choice_needed(); }

 private:
  using Kind = RosTopics::Kind;

  struct Schema {
    std::uint16_t id = 0;
    Kind kind = Kind::other;
  };

  // One level of records: the file's (after the magic), or one chunk's.
  struct Level {
    std::array<std::uint8_t, mcap::kRecordHeaderBytes> header{};
    std::size_t header_have = 0;
    std::uint8_t opcode = 0;
    std::uint64_t length = 0;     // of the record's content
    std::uint64_t consumed = 0;   // of it so far
    std::vector<std::uint8_t> body;  // its first kBodyCapacity bytes
    void clear_record() {
      header_have = 0;
      consumed = 0;
      body.clear();
    }
  };

  void feed_level(Level& level, bool outer, std::span<const std::uint8_t> bytes, SampleSink& sink) noexcept;
  void feed_chunk(std::span<const std::uint8_t> bytes) noexcept;
  void end_chunk(SampleSink& sink) noexcept;
  void on_record(std::uint8_t opcode, std::span<const std::uint8_t> body, bool whole, SampleSink& sink) noexcept;
  void on_schema(std::span<const std::uint8_t> body) noexcept;
  void on_channel(std::span<const std::uint8_t> body) noexcept;
  void on_message(std::span<const std::uint8_t> body, SampleSink& sink) noexcept;

  BagOptions options_;
  std::vector<Schema> schemas_;  // kMaxSchemas reserved
  RosTopics topics_;            // the channels

  MagicSearch<mcap::kMagic.size()> magic_{mcap::kMagic};
  Level outer_;
  Level inner_;
  // the chunk record being read: its content before the records, then the records
  std::vector<std::uint8_t> chunk_prefix_;
  std::uint64_t chunk_records_left_ = 0;
  bool in_chunk_records_ = false;
  bool chunk_failed_ = false;
  std::uint32_t chunk_crc_expected_ = 0;  // 0: the writer computed none
  std::uint64_t chunk_size_ = 0;          // uncompressed
  ChunkDecompressor::Method chunk_method_ = ChunkDecompressor::Method::none;
  std::vector<std::uint8_t> chunk_compressed_;  // the chunk's records as they arrive
  std::vector<std::uint8_t> chunk_buffer_;      // and decompressed, once all are there
  ChunkDecompressor decompressor_;
};

}  // namespace imucal::protocol
