// One timestamped IMU measurement as it travels from a decoder through a ring to the worker.
// Any subset of the three sensors may be present (each sensor may arrive in its own frame and
// at its own rate), and the sensor's temperature where the device reports it. Trivially copyable so that it can live in a lock-free ring.
#pragma once

#include <array>
#include <cstdint>
#include <type_traits>

namespace imucal {

using Vec3d = std::array<double, 3>;

struct ImuSample {
  enum Present : std::uint8_t {
    kGyro = 1u << 0,
    kAccel = 1u << 1,
    kMag = 1u << 2,
    kTemperature = 1u << 3,
  };

  std::int64_t time_ns = 0;       // device or capture clock, any origin
  Vec3d gyro_radps{};             // angular rate, body frame, rad/s
  Vec3d accel_mps2{};             // specific force (+g on the up axis at rest), body frame, m/s^2
  Vec3d mag_uT{};                 // magnetic flux density, body frame, microtesla
  double temperature_degC = 0.0;  // the IMU's (gyro's) own temperature sensor, degrees Celsius
  std::uint8_t present = 0;       // bitwise OR of Present

  bool has_gyro() const { return (present & kGyro) != 0; }
  bool has_accel() const { return (present & kAccel) != 0; }
  bool has_mag() const { return (present & kMag) != 0; }
  bool has_temperature() const { return (present & kTemperature) != 0; }
};

static_assert(std::is_trivially_copyable_v<ImuSample>);

}  // namespace imucal
