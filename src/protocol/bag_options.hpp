// Settings of the ROS bag decoders (MCAP, ROS 1 bags): which topics carry the IMU and the
// magnetometer, and which time the samples take.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json_fwd.hpp>

namespace imucal::protocol {

struct BagOptions {
  enum class TimeSource : std::uint8_t {
    kHeader,  // the message's header.stamp (the record's time where the stamp is 0)
    kLog,     // the record's time: MCAP log_time, a ROS 1 bag's message time
  };
  std::string imu_topic;  // empty: the file's one sensor_msgs/msg/Imu topic
  std::string mag_topic;  // empty: the file's one sensor_msgs/msg/MagneticField topic, if any
  TimeSource time_source = TimeSource::kHeader;

  // Keys: imu_topic, mag_topic, time_source ("header"|"log"). Throws ConfigError naming the key.
  // `context` names the protocol in messages ("mcap", "rosbag").
  static BagOptions from_json(const nlohmann::json& options, const char* context);
};

}  // namespace imucal::protocol
