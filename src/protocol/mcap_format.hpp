// MCAP, the container of ROS 2 bags (and others): the records this decoder reads. Source: the
// MCAP format specification (mcap.dev/spec, version 0). protocols/mcap/README.md has the same
// layout in words.
//
//   file:    magic "\x89MCAP0\r\n" (8 bytes), records, magic again
//   record:  opcode uint8, length uint64 (of the content), content
//   string:  uint32 length, UTF-8 bytes;  bytes: uint32 (or uint64 where noted) length, bytes
//   all integers little-endian
//
//   0x03 Schema:   id uint16, name string, encoding string, data bytes
//   0x04 Channel:  id uint16, schema_id uint16, topic string, message_encoding string,
//                  metadata (uint32 byte length, string pairs)
//   0x05 Message:  channel_id uint16, sequence uint32, log_time uint64 [ns],
//                  publish_time uint64 [ns], data (the rest of the record)
//   0x06 Chunk:    message_start_time uint64, message_end_time uint64, uncompressed_size uint64,
//                  uncompressed_crc uint32, compression string ("", "zstd", "lz4": an LZ4
//                  frame), records (uint64 length; the records inside, compressed)
//   others (Header, Footer, indexes, attachments, metadata, statistics, DataEnd) carry no
//   samples and are skipped.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace imucal::protocol::mcap {

inline constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
inline constexpr std::size_t kRecordHeaderBytes = 9;  // opcode + uint64 length

inline constexpr std::uint8_t kOpSchema = 0x03;
inline constexpr std::uint8_t kOpChannel = 0x04;
inline constexpr std::uint8_t kOpMessage = 0x05;
inline constexpr std::uint8_t kOpChunk = 0x06;

inline constexpr std::size_t kMessageDataOffset = 2 + 4 + 8 + 8;  // channel, sequence, times
// Chunk content before its records: three uint64, a uint32, then the compression string.
inline constexpr std::size_t kChunkFixedBytes = 8 + 8 + 8 + 4;

}  // namespace imucal::protocol::mcap
