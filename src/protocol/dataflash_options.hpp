// Settings of the DataFlash decoder: which IMU and which magnetometer of the vehicle.
#pragma once

#include <nlohmann/json_fwd.hpp>

namespace imucal::protocol {

struct DataflashOptions {
  int instance = 0;      // IMU instance: the IMU message's "I" column, or IMU2 = 1, IMU3 = 2
  int mag_instance = 0;  // MAG instance, likewise
  // The gyro from the batch sampler's ISBD records (the sensor's rate, in bursts) instead of
  // the IMU messages (the logging rate); the accelerometer still from the IMU messages.
  bool batch_sampler = false;

  // Keys: instance, mag_instance, batch_sampler. Throws ConfigError naming the key.
  static DataflashOptions from_json(const nlohmann::json& options);
};

}  // namespace imucal::protocol
