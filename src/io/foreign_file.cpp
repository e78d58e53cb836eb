#include "io/foreign_file.hpp"

#include <algorithm>
#include <array>

namespace imucal::io {
namespace {

struct Magic {
  std::string_view bytes;
  std::size_t offset;
  std::string_view name;
};

using namespace std::string_view_literals;

// Sources: each format's own specification (ROS bag 2.0 format page; MCAP specification;
// SQLite file format §1.3; libpcap/pcapng file format; HDF5 format specification; the gzip,
// zip, xz, zstd and bzip2 headers; MAT-file level 5 header).
constexpr std::array<Magic, 14> kMagics = {{
    {"#ROSBAG V1."sv, 0, "a ROS 1 bag of an old version (1.x; imucal reads 2.0)"},
    {"SQLite format 3\0"sv, 0, "an SQLite database (a ROS 2 .db3 bag?)"},
    {"\xd4\xc3\xb2\xa1"sv, 0, "a pcap packet capture"},
    {"\xa1\xb2\xc3\xd4"sv, 0, "a pcap packet capture"},
    {"\x4d\x3c\xb2\xa1"sv, 0, "a pcap packet capture"},
    {"\xa1\xb2\x3c\x4d"sv, 0, "a pcap packet capture"},
    {"\x0a\x0d\x0d\x0a"sv, 0, "a pcapng packet capture"},
    {"\x89HDF\r\n\x1a\n"sv, 0, "an HDF5 file"},
    {"MATLAB 5.0 MAT-file"sv, 0, "a MATLAB MAT-file"},
    {"\x1f\x8b"sv, 0, "a gzip-compressed file (decompress it first)"},
    {"PK\x03\x04"sv, 0, "a zip archive (extract it first)"},
    {"\xfd" "7zXZ\0"sv, 0, "an xz-compressed file (decompress it first)"},
    {"\x28\xb5\x2f\xfd"sv, 0, "a zstd-compressed file (decompress it first)"},
    {"BZh"sv, 0, "a bzip2-compressed file (decompress it first)"},
}};

}  // namespace

std::string_view name_foreign_file(std::span<const std::uint8_t> head) {
  const std::string_view text(reinterpret_cast<const char*>(head.data()), head.size());
  for (const Magic& m : kMagics) {
    if (text.size() >= m.offset + m.bytes.size() && text.substr(m.offset, m.bytes.size()) == m.bytes)
      return m.name;
  }
  return {};
}

std::string unrecognised_capture_message(const std::string& path,
                                         std::span<const std::uint8_t> head) {
  const std::string_view kind = name_foreign_file(head);
  const std::string reads =
      "imucal reads imucal captures, candump -l logs, MAVLink .tlog files, PX4 ULog, ROS 1 and "
      "ROS 2 (MCAP) bags, ArduPilot DataFlash .bin and .log, sample CSV and raw MAVLink or WitMotion byte streams";
  if (!kind.empty()) return path + ": this is " + std::string(kind) + "; " + reads;
  return path + ": capture format not recognised; " + reads + " (or give the protocol)";
}

}  // namespace imucal::io
