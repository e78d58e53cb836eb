// Unit names that layouts and options may use, and their factor to the SI unit the sample
// carries (rad/s, m/s^2, uT). Human units exist only at this edge.
#pragma once

#include <optional>
#include <string_view>

namespace imucal::protocol {

enum class Quantity { kGyro, kAccel, kMag };

// Multiply a value in `unit` by this to get SI; nullopt for a unit unknown for that quantity.
//   gyro:  rad/s, mrad/s, deg/s (also dps, °/s)
//   accel: m/s^2 (also m/s2, mps2), g, mg
//   mag:   uT, nT, T, gauss (also G), mgauss (also mG)
std::optional<double> si_per_unit(Quantity quantity, std::string_view unit);

}  // namespace imucal::protocol
