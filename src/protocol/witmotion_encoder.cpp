#include "protocol/witmotion_encoder.hpp"

#include "protocol/byte_order.hpp"
#include "protocol/civil_time.hpp"
#include "protocol/quantize.hpp"
#include "core/units.hpp"

namespace imucal::protocol {

namespace wm = witmotion;

WitmotionEncoder::WitmotionEncoder(const WitmotionOptions& options) : options_(options) {}

std::size_t WitmotionEncoder::encode_frame(std::uint8_t type, const std::int16_t (&values)[4],
                                           std::vector<std::uint8_t>& out) {
  std::uint8_t f[wm::kFrameBytes] = {wm::kSync, type};
  for (int i = 0; i < 4; ++i) {
    bytes::store_u16_le(f + wm::kValueOffset + 2 * i, static_cast<std::uint16_t>(values[i]));
  }
  f[wm::kChecksumOffset] = wm::checksum(f);
  out.insert(out.end(), f, f + wm::kFrameBytes);
  return wm::kFrameBytes;
}

std::size_t WitmotionEncoder::encode(const ImuSample& s, std::vector<std::uint8_t>& out,
                                     double temperature_degC) const {
  const double temperature = s.has_temperature() ? s.temperature_degC : temperature_degC;
  const auto t = quantize<std::int16_t>(temperature / wm::kTemperature_degC_per_count);
  auto counts = [&](const Vec3d& v, double si_per_count) {
    return std::array<std::int16_t, 3>{quantize<std::int16_t>(v[0] / si_per_count),
                                       quantize<std::int16_t>(v[1] / si_per_count),
                                       quantize<std::int16_t>(v[2] / si_per_count)};
  };
  std::size_t n = 0;
  auto emit = [&](std::uint8_t type, const std::array<std::int16_t, 3>& c) {
    const std::int16_t values[4] = {c[0], c[1], c[2], t};
    n += encode_frame(type, values, out);
  };
  if (s.has_accel()) {
    emit(wm::kTypeAccel, counts(s.accel_mps2, options_.accel_range_g *
                                                  units::kStandardGravity_mps2 /
                                                  wm::kCountsPerFullScale));
  }
  if (s.has_gyro()) {
    emit(wm::kTypeGyro, counts(s.gyro_radps, options_.gyro_range_dps * units::kRadPerDeg /
                                                 wm::kCountsPerFullScale));
  }
  if (s.has_mag()) emit(wm::kTypeMag, counts(s.mag_uT, options_.mag_uT_per_count));
  return n;
}

std::size_t WitmotionEncoder::encode_time(std::int64_t unix_time_ns,
                                          std::vector<std::uint8_t>& out) const {
  const std::int64_t ms_total = unix_time_ns / 1'000'000;
  const std::int64_t s_total = ms_total / 1000;
  const std::int64_t days = s_total / 86400;
  const std::int64_t s_of_day = s_total % 86400;
  const CivilDate date = civil_from_days(days);
  std::uint8_t f[wm::kFrameBytes] = {wm::kSync, wm::kTypeTime};
  f[2] = static_cast<std::uint8_t>(date.year - 2000);
  f[3] = static_cast<std::uint8_t>(date.month);
  f[4] = static_cast<std::uint8_t>(date.day);
  f[5] = static_cast<std::uint8_t>(s_of_day / 3600);
  f[6] = static_cast<std::uint8_t>(s_of_day / 60 % 60);
  f[7] = static_cast<std::uint8_t>(s_of_day % 60);
  bytes::store_u16_le(f + 8, static_cast<std::uint16_t>(ms_total % 1000));
  f[wm::kChecksumOffset] = wm::checksum(f);
  out.insert(out.end(), f, f + wm::kFrameBytes);
  return wm::kFrameBytes;
}

}  // namespace imucal::protocol
