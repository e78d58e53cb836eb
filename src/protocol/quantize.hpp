// Rounding a physical value to a device's integer counts, as its firmware does: nearest count,
// saturating at the type's limits (a sensor clips, it does not wrap).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

namespace imucal::protocol {

template <class Int>
Int quantize(double counts) {
  constexpr double lo = static_cast<double>(std::numeric_limits<Int>::min());
  constexpr double hi = static_cast<double>(std::numeric_limits<Int>::max());
  if (std::isnan(counts)) return Int{0};
  const double r = std::nearbyint(counts);
  if (r <= lo) return std::numeric_limits<Int>::min();
  if (r >= hi) return std::numeric_limits<Int>::max();
  return static_cast<Int>(r);
}

}  // namespace imucal::protocol
