// ROS 1 bags, format version 2.0: the records this decoder reads. Source: the ROS wiki's
// "Bags/Format/2.0" page and rosbag's own reader (ros_comm, tools/rosbag_storage).
// protocols/rosbag/README.md has the same layout in words.
//
//   file:    "#ROSBAG V2.0\n", records
//   record:  header_len int32, header (fields), data_len int32, data   (little-endian)
//   field:   field_len int32, "name=value" (value binary: u8, u32, u64 as the field needs)
//
//   op 0x03 bag header: index_pos u64, conn_count u32, chunk_count u32; data: padding
//   op 0x05 chunk:      compression ("none", "bz2", "lz4": an LZ4 frame), size u32
//                       (uncompressed); data: the records inside, compressed
//   op 0x07 connection: conn u32, topic; data: fields topic, type ("sensor_msgs/Imu"), md5sum,
//                       message_definition, ...
//   op 0x02 message:    conn u32, time u64 (secs u32, nsecs u32); data: the serialised message
//   op 0x04 index data, op 0x06 chunk info: skipped
#pragma once

#include <array>
#include <cstdint>

namespace imucal::protocol::rosbag {

inline constexpr std::array<std::uint8_t, 13> kMagic = {'#', 'R', 'O', 'S', 'B', 'A', 'G', ' ',
                                                        'V', '2', '.', '0', '\n'};
inline constexpr std::uint8_t kOpMessage = 0x02;
inline constexpr std::uint8_t kOpBagHeader = 0x03;
inline constexpr std::uint8_t kOpChunk = 0x05;
inline constexpr std::uint8_t kOpConnection = 0x07;

}  // namespace imucal::protocol::rosbag
