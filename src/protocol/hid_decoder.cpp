#include "protocol/hid_decoder.hpp"

#include <cmath>

#include "protocol/sony_calibration.hpp"
#include "core/units.hpp"

namespace imucal::protocol {

HidDecoder::HidDecoder(HidLayout layout) : layout_(std::move(layout)), present_(layout_.present_bits()) {
  for (std::size_t s = 0; s < 3; ++s) {
    for (std::size_t a = 0; a < 3; ++a) {
      scale_[s][a] = {0.0, layout_.sensors[s].si_per_count * layout_.sensors[s].axes[a].sign};
    }
  }
  if (layout_.timestamp.present) {
    tick_modulus_ = 1ull << (8 * field_bytes(layout_.timestamp.field.type));
  }
}

bool HidDecoder::apply_feature_report(std::span<const std::uint8_t> report) noexcept {
  const HidLayout::Calibration& c = layout_.calibration;
  if (c.format != HidLayout::Calibration::Format::kSony || report.size() < c.length ||
      report.empty() || report[0] != c.feature_report_id) {
    return false;
  }
  SonyCalibration cal;
  if (!SonyCalibration::parse(report, c.grouped_gyro, cal)) return false;
  const double si_per_unit[2] = {units::kRadPerDeg, units::kStandardGravity_mps2};
  const std::array<std::uint16_t, 3>* offsets[2] = {&c.gyro_offsets, &c.accel_offsets};
  const std::array<SonyCalibration::Axis, 3>* axes[2] = {&cal.gyro, &cal.accel};
  for (std::size_t s = 0; s < 2; ++s) {
    if (!layout_.sensors[s].present) continue;
    for (std::size_t a = 0; a < 3; ++a) {
      // Calibration entries follow the raw fields; find the one this body axis reads.
      for (std::size_t k = 0; k < 3; ++k) {
        if ((*offsets[s])[k] != layout_.sensors[s].axes[a].field.offset) continue;
        const SonyCalibration::Axis& ax = (*axes[s])[k];
        if (ax.unit_per_count == 0.0) continue;  // invalid entry: keep the nominal scale
        scale_[s][a] = {ax.bias_counts,
                        ax.unit_per_count * si_per_unit[s] * layout_.sensors[s].axes[a].sign};
      }
    }
  }
  calibrated_ = true;
  return true;
}

std::int64_t HidDecoder::device_time_ns(std::uint64_t raw, std::int64_t arrival_ns) noexcept {
  const std::uint64_t m = tick_modulus_;
  const auto num = static_cast<std::uint64_t>(layout_.timestamp.tick_ns_num);
  const auto den = static_cast<std::uint64_t>(layout_.timestamp.tick_ns_den);
  if (!have_time_) {
    have_time_ = true;
    ticks_ = raw;
  } else {
    std::uint64_t delta = (raw - last_raw_ticks_) & (m - 1);
    // Reports lost for longer than the counter's period: count the whole periods that the
    // arrival clock says went by.
    const double elapsed_ns = static_cast<double>(arrival_ns) - static_cast<double>(last_arrival_ns_);
    const double period_ns = static_cast<double>(m) * static_cast<double>(num) / static_cast<double>(den);
    if (elapsed_ns > period_ns / 2) {
      const double delta_ns = static_cast<double>(delta) * static_cast<double>(num) / static_cast<double>(den);
      const double wraps = std::nearbyint((elapsed_ns - delta_ns) / period_ns);
      if (wraps > 0 && wraps < 1e6) delta += static_cast<std::uint64_t>(wraps) * m;
    }
    ticks_ += delta;
  }
  last_raw_ticks_ = raw;
  last_arrival_ns_ = arrival_ns;
  // ticks * num / den without overflowing the product; modular beyond int64 (never reached
  // by a real device: 2^63 ns is 292 years).
  return static_cast<std::int64_t>(ticks_ / den * num + ticks_ % den * num / den);
}

void HidDecoder::feed(std::span<const std::uint8_t> report, ArrivalSpan arrival,
                      SampleSink& sink) noexcept {
  const std::int64_t arrival_ns = arrival.until_ns;  // one report per read
  counters_.bytes += report.size();
  if (report.size() > HidLayout::kMaxReportBytes) {
    ++counters_.oversize;
    return;
  }
  if (layout_.report_id && (report.empty() || report[0] != *layout_.report_id)) {
    ++counters_.unknown_messages;
    return;
  }
  if (report.size() < layout_.min_length || report.empty()) {
    ++counters_.malformed;
    return;
  }
  ++counters_.frames;
  ImuSample s;
  Vec3d* out[3] = {&s.gyro_radps, &s.accel_mps2, &s.mag_uT};
  for (std::size_t k = 0; k < 3; ++k) {
    if (!layout_.sensors[k].present) continue;
    for (std::size_t a = 0; a < 3; ++a) {
      const double raw = static_cast<double>(read_field(report.data(), layout_.sensors[k].axes[a].field));
      (*out[k])[a] = (raw - scale_[k][a].bias_counts) * scale_[k][a].si_per_count;
    }
  }
  s.present = present_;
  s.time_ns = layout_.timestamp.present
                  ? device_time_ns(static_cast<std::uint64_t>(read_field(report.data(), layout_.timestamp.field)),
                                   arrival_ns)
                  : arrival_ns;
  ++counters_.samples;
  sink.on_sample(s);
}

}  // namespace imucal::protocol
