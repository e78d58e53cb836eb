// Settings of the WitMotion decoder and encoder: the ranges the device was configured with.
#pragma once

#include "protocol/witmotion_frame.hpp"

#include <nlohmann/json_fwd.hpp>

namespace imucal::protocol {

struct WitmotionOptions {
  enum class TimeSource { kArrival, kDevice };

  double accel_range_g = witmotion::kDefaultAccelRange_g;    // g at +-32768 counts
  double gyro_range_dps = witmotion::kDefaultGyroRange_dps;  // deg/s at +-32768 counts
  double mag_uT_per_count = witmotion::kDefaultMag_uT_per_count;  // uT per count
  // kArrival: samples carry the read's arrival time. kDevice: the last 0x50 time frame's
  // clock (ms resolution), arrival time until one has been seen.
  TimeSource time_source = TimeSource::kArrival;
  // For the daemon's configuration of the device (docs/device_configuration.md): also send
  // SAVE, so that the settings outlive a power cycle. The decoder does not use it.
  bool persist = false;

  // Keys: accel_range_g, gyro_range_dps, mag_uT_per_count, time_source ("arrival"|"device"),
  // persist.
  // Throws ConfigError naming the key.
  static WitmotionOptions from_json(const nlohmann::json& options);
};

}  // namespace imucal::protocol
