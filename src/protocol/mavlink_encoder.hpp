// Writes MAVLink v1/v2 frames of the IMU messages from samples, quantised as an autopilot
// does (int16 counts rounded and saturated; floats for HIGHRES_IMU). For `imucal sim` and tests.
// v2 payloads are zero-truncated as MAVLink 2 senders do (switchable, to test both forms).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/imu_sample.hpp"
#include "protocol/mavlink_options.hpp"

namespace imucal::protocol {

struct MavlinkEncoderOptions {
  int version = 2;                 // 1 or 2
  std::uint8_t sysid = 1;
  std::uint8_t compid = 1;         // MAV_COMP_ID_AUTOPILOT1
  bool truncate = true;            // v2: drop trailing zero payload bytes
  bool sign = false;               // v2: append a 13-byte signature block (link 0, zero MAC)
  std::uint64_t signature_timestamp = 0;  // 10 us units since 2015-01-01, for the block
  // RAW_IMU counts per SI unit are the inverse of these.
  double raw_accel_mps2_per_count = mavlink::kMps2PerMilliG;
  double raw_gyro_radps_per_count = mavlink::kRadpsPerMilliRadps;
  double raw_mag_uT_per_count = mavlink::kMicroteslaPerMilligauss;
};

class MavlinkEncoder {
 public:
  explicit MavlinkEncoder(const MavlinkEncoderOptions& options = {});

  // Each appends one frame to `out` and returns its size. Times come from sample.time_ns
  // (time_usec = ns / 1000, time_boot_ms = ns / 1e6). Absent sensors are sent as zeros
  // (HIGHRES_IMU: their fields_updated bits cleared).
  std::size_t encode_highres_imu(const ImuSample& sample, std::vector<std::uint8_t>& out,
                                 std::uint8_t imu_id = 0);
  // instance 0, 1, 2 -> SCALED_IMU, SCALED_IMU2, SCALED_IMU3.
  std::size_t encode_scaled_imu(const ImuSample& sample, std::vector<std::uint8_t>& out,
                                int instance = 0);
  std::size_t encode_raw_imu(const ImuSample& sample, std::vector<std::uint8_t>& out,
                             std::uint8_t imu_id = 0);
  std::size_t encode_heartbeat(std::vector<std::uint8_t>& out);
  // Any message whose CRC_EXTRA is given; payload at its full (untruncated) length.
  std::size_t encode_message(std::uint32_t msgid, std::uint8_t crc_extra,
                             std::span<const std::uint8_t> payload, std::vector<std::uint8_t>& out);

  MavlinkEncoderOptions& options() { return options_; }

 private:
  MavlinkEncoderOptions options_;
  std::uint8_t seq_ = 0;
};

}  // namespace imucal::protocol
