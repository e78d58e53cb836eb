// A ULog written by hand, after the specification's layout (docs.px4.io, "ULog File
// Format"): the file header, then messages of a 16-bit size, a type letter and the payload.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "protocol/byte_order.hpp"

namespace imucal::examples {

class UlogWriter {
 public:
  using Bytes = std::vector<std::uint8_t>;

  // magic, version 1, start time
  UlogWriter() : bytes_{'U', 'L', 'o', 'g', 0x01, 0x12, 0x35, 0x01} { put_u64(bytes_, 1000); }
  void message(char type, const Bytes& payload) {
    Bytes m;
    put_u16(m, static_cast<std::uint16_t>(payload.size()));
    m.push_back(static_cast<std::uint8_t>(type));
    m.insert(m.end(), payload.begin(), payload.end());
    bytes_.insert(bytes_.end(), m.begin(), m.end());
  }
  void flag_bits(std::uint64_t appended_offset) {
    Bytes p(40, 0);
    if (appended_offset != 0) {
      p[8] = 1;  // incompat: data appended
      imucal::protocol::bytes::store_u64_le(p.data() + 16, appended_offset);
    }
    message('B', p);
  }
  void format(const std::string& text) { message('F', Bytes(text.begin(), text.end())); }
  void add_logged(std::uint8_t multi_id, std::uint16_t msg_id, const std::string& name) {
    Bytes p{multi_id};
    put_u16(p, msg_id);
    p.insert(p.end(), name.begin(), name.end());
    message('A', p);
  }
  void data(std::uint16_t msg_id, const Bytes& fields) {
    Bytes p;
    put_u16(p, msg_id);
    p.insert(p.end(), fields.begin(), fields.end());
    message('D', p);
  }
  Bytes& bytes() { return bytes_; }

  static void put_u16(Bytes& b, std::uint16_t v) {
    b.push_back(static_cast<std::uint8_t>(v));
    b.push_back(static_cast<std::uint8_t>(v >> 8));
  }
  static void put_u32(Bytes& b, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  static void put_u64(Bytes& b, std::uint64_t v) {
    for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  static void put_f32(Bytes& b, float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    put_u32(b, u);
  }

 private:
  Bytes bytes_;
};

// sensor_combined as PX4 1.11 defines it; the trailing padding is not written.
inline constexpr const char* kUlogSensorCombinedFormat =
    "sensor_combined:uint64_t timestamp;float[3] gyro_rad;uint32_t gyro_integral_dt;"
    "int32_t accelerometer_timestamp_relative;float[3] accelerometer_m_s2;"
    "uint32_t accelerometer_integral_dt;uint8_t accelerometer_clipping;uint8_t[3] _padding0;";

}  // namespace imucal::examples
