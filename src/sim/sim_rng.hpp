// Private to the simulator: independent, reproducible random streams. Uniform and normal
// variates are derived from the raw 64-bit engine output by fixed formulas (not by the
// implementation-defined std distributions), so a seed gives the same numbers everywhere.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include "core/units.hpp"

namespace imucal::sim::detail {

// One stream per purpose; the value is part of the stream's seed and must never change.
enum class RngStream : std::uint32_t {
  kMisalignment = 1,
  kMotion = 2,
  kDisturbance = 3,
  kJitter = 4,
  kGyroNoise = 5,
  kBiasWalk = 6,
  kAccelNoise = 7,
  kMagNoise = 8,
  kSoftIron = 9,
};

class SimRng {
 public:
  SimRng(std::uint64_t seed, RngStream stream) {
    std::seed_seq seq{static_cast<std::uint32_t>(seed & 0xffffffffu),
                      static_cast<std::uint32_t>(seed >> 32), static_cast<std::uint32_t>(stream)};
    engine_.seed(seq);
  }

  // Uniform on [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  // Standard normal (Box-Muller, one value per call, so the draw order stays trivial).
  double normal() {
    const double u1 = (static_cast<double>(engine_() >> 11) + 1.0) * 0x1.0p-53;  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * units::kPi * u2);
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace imucal::sim::detail
