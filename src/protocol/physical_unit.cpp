#include "protocol/physical_unit.hpp"

#include "core/units.hpp"

namespace imucal::protocol {

std::optional<double> si_per_unit(Quantity quantity, std::string_view unit) {
  switch (quantity) {
    case Quantity::kGyro:
      if (unit == "rad/s") return 1.0;
      if (unit == "mrad/s") return 1e-3;
      if (unit == "deg/s" || unit == "dps" || unit == "\u00B0/s") return units::kRadPerDeg;
      break;
    case Quantity::kAccel:
      if (unit == "m/s^2" || unit == "m/s2" || unit == "mps2") return 1.0;
      if (unit == "g") return units::kStandardGravity_mps2;
      if (unit == "mg") return units::kStandardGravity_mps2 * 1e-3;
      break;
    case Quantity::kMag:
      if (unit == "uT") return 1.0;
      if (unit == "nT") return 1e-3;
      if (unit == "T") return units::kMicroteslaPerTesla;
      if (unit == "gauss" || unit == "G") return units::kMicroteslaPerGauss;
      if (unit == "mgauss" || unit == "mG") return units::kMicroteslaPerMilligauss;
      break;
  }
  return std::nullopt;
}

}  // namespace imucal::protocol
