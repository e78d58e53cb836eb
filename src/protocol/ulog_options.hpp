// Settings of the ULog decoder: which topics and which sensor instances to read.
#pragma once

#include <cstdint>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace imucal::protocol {

struct UlogOptions {
  enum class Source : std::uint8_t {
    kAuto,      // sensor_combined when the log has it, else the per-sensor topics
    kCombined,  // sensor_combined (PX4's calibrated, rotated gyro and accelerometer)
    kSensors,   // sensor_gyro and sensor_accel (one instance each, as the driver published them)
  };

  Source source = Source::kAuto;
  int instance = 0;      // multi_id of sensor_gyro and sensor_accel
  int mag_instance = 0;  // multi_id of sensor_mag / vehicle_magnetometer
  // When not empty: per-sensor records only from these device_id values (any instance); the
  // instance keys are then not used for gyro and accelerometer.
  std::vector<std::uint32_t> device_ids;

  // Keys: source ("auto"|"sensor_combined"|"sensors"), instance, mag_instance, device_id (an
  // integer or a list; implies "sensors"). Throws ConfigError naming the key.
  static UlogOptions from_json(const nlohmann::json& options);
};

}  // namespace imucal::protocol
