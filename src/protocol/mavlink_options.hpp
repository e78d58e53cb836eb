// Settings of the MAVLink decoders (stream and .tlog): which system, which IMU, which
// messages, the RAW_IMU scale, and the clock.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "protocol/mavlink_messages.hpp"

namespace imucal::protocol {

struct MavlinkOptions {
  enum class TimeSource { kDevice, kArrival };

  std::optional<std::uint8_t> sysid;   // accept only this system (all when empty)
  std::optional<std::uint8_t> compid;  // accept only this component (all when empty)
  // Which IMU of the vehicle: HIGHRES_IMU/RAW_IMU `id` field, and SCALED_IMU (0),
  // SCALED_IMU2 (1), SCALED_IMU3 (2).
  int imu = 0;
  bool use_highres_imu = true;
  bool use_scaled_imu = true;
  bool use_raw_imu = true;
  // RAW_IMU carries sensor counts; defaults are ArduPilot's (mG, mrad/s, mgauss).
  double raw_accel_mps2_per_count = mavlink::kMps2PerMilliG;
  double raw_gyro_radps_per_count = mavlink::kRadpsPerMilliRadps;
  double raw_mag_uT_per_count = mavlink::kMicroteslaPerMilligauss;
  // kDevice: time_usec / time_boot_ms of the message; kArrival: the read's (or .tlog's) time.
  TimeSource time_source = TimeSource::kDevice;
  std::vector<mavlink::MessageInfo> extra_messages;  // dialect messages to verify

  // Keys: sysid, compid, imu, messages (["highres_imu","scaled_imu","raw_imu"]),
  // raw_imu {accel_mps2_per_count, gyro_radps_per_count, mag_uT_per_count},
  // time_source ("device"|"arrival"), extra_messages [{id, crc_extra, min_length, max_length}].
  static MavlinkOptions from_json(const nlohmann::json& options,
                                  std::string_view context = "mavlink");
};

}  // namespace imucal::protocol
