// One worker tick: what the resampler hands to a calibrator at the worker rate (200 Hz).
// Times are on the capture's (or device's) clock.
#pragma once

#include <Eigen/Core>

namespace imucal {

struct Tick {
  double time_s = 0.0;  // timestamp of the last gyro sample in the tick
  double dt_s = 0.0;    // time the gyro mean covers (sum of the samples' own intervals)
  Eigen::Vector3d gyro_radps = Eigen::Vector3d::Zero();  // mean measured rate over dt_s, body
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();  // latest specific force, body
  Eigen::Vector3d mag_uT = Eigen::Vector3d::Zero();      // latest field, body
  double accel_age_s = 0.0;  // time_s minus the accelerometer sample's time
  double mag_age_s = 0.0;    // time_s minus the magnetometer sample's time
  double temperature_degC = 0.0;  // latest temperature the device reported
  bool has_accel = false;    // an accelerometer sample has been seen (accel_mps2 is valid)
  bool has_mag = false;      // a magnetometer sample has been seen (mag_uT is valid)
  bool has_temperature = false;  // a temperature has been seen (temperature_degC is valid)
  bool accel_fresh = false;  // a new accelerometer sample arrived during this tick
  bool mag_fresh = false;    // a new magnetometer sample arrived during this tick
  bool gap_before = false;   // data was missing before this tick (dt_s is then not bridged)
};

}  // namespace imucal
