// Conversion constants between SI (used everywhere inside the process) and the human units
// that appear only at the edges: configuration keys, protocol decoders and CLI output.
#pragma once

namespace imucal::units {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kStandardGravity_mps2 = 9.80665;  // 1 g
inline constexpr double kRadPerDeg = kPi / 180.0;
inline constexpr double kDegPerRad = 180.0 / kPi;
inline constexpr double kMicroteslaPerTesla = 1e6;
inline constexpr double kMicroteslaPerGauss = 100.0;
inline constexpr double kMicroteslaPerMilligauss = 0.1;
inline constexpr long long kNanosecondsPerSecond = 1'000'000'000LL;

constexpr double deg_to_rad(double deg) { return deg * kRadPerDeg; }
constexpr double rad_to_deg(double rad) { return rad * kDegPerRad; }
constexpr double g_to_mps2(double g) { return g * kStandardGravity_mps2; }
constexpr double ns_to_s(long long ns) { return static_cast<double>(ns) * 1e-9; }
constexpr long long s_to_ns(double s) { return static_cast<long long>(s * 1e9 + (s >= 0 ? 0.5 : -0.5)); }

}  // namespace imucal::units
