// Settings of the MCAP decoder: which topics carry the IMU and the magnetometer, and which
// time the samples take.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json_fwd.hpp>

namespace imucal::protocol {

struct McapOptions {
  enum class TimeSource : std::uint8_t {
    kHeader,  // the message's header.stamp (the log time where the stamp is 0)
    kLog,     // the MCAP record's log_time
  };
  std::string imu_topic;  // empty: the file's one sensor_msgs/msg/Imu topic
  std::string mag_topic;  // empty: the file's one sensor_msgs/msg/MagneticField topic, if any
  TimeSource time_source = TimeSource::kHeader;

  // Keys: imu_topic, mag_topic, time_source ("header"|"log"). Throws ConfigError naming the key.
  static McapOptions from_json(const nlohmann::json& options);
};

}  // namespace imucal::protocol
