#include "protocol/witmotion_decoder.hpp"

#include <cstring>

#include "protocol/byte_order.hpp"
#include "protocol/civil_time.hpp"
#include "protocol/witmotion_commands.hpp"
#include "core/units.hpp"

namespace imucal::protocol {

namespace wm = witmotion;

namespace {

// Look-ahead for the overlap rule: a second frame may start at offset 10 of the first.
constexpr std::size_t kWindowBytes = 2 * wm::kFrameBytes;

bool frame_valid(const std::uint8_t* f) {
  return f[0] == wm::kSync && wm::is_known_type(f[1]) && wm::checksum(f) == f[wm::kChecksumOffset];
}

}  // namespace

WitmotionDecoder::WitmotionDecoder(const WitmotionOptions& options)
    : StreamDecoder(kWindowBytes),
      options_(options),
      accel_mps2_per_count_(options.accel_range_g * units::kStandardGravity_mps2 /
                            wm::kCountsPerFullScale),
      gyro_radps_per_count_(options.gyro_range_dps * units::kRadPerDeg / wm::kCountsPerFullScale) {}

void WitmotionDecoder::on_reset() noexcept { have_device_time_ = false; }

ParseResult WitmotionDecoder::parse(const Window& w, SampleSink& sink) noexcept {
  const std::uint8_t* p = w.data();
  const std::size_t n = w.size();
  if (p[0] != wm::kSync) {
    const void* next = std::memchr(p + 1, wm::kSync, n - 1);
    return ParseResult::bad(next ? static_cast<std::size_t>(static_cast<const std::uint8_t*>(next) - p)
                                 : n);
  }
  if (n < 2) return ParseResult::need_more();
  if (!wm::is_known_type(p[1])) return ParseResult::bad(1);
  if (n < wm::kFrameBytes) return ParseResult::need_more();
  if (wm::checksum(p) != p[wm::kChecksumOffset]) {
    ++counters_.checksum_errors;
    return ParseResult::bad(1);
  }

  // Frames back to back: the normal case, no doubt about this one.
  const bool chained = n > wm::kFrameBytes && p[wm::kFrameBytes] == wm::kSync;
  if (!chained) {
    for (std::size_t q = 1; q < wm::kFrameBytes; ++q) {
      if (p[q] != wm::kSync) continue;
      if (n < q + wm::kFrameBytes) {
        if (w.at_end()) break;  // nothing can complete there any more
        if (q + 1 < n && !wm::is_known_type(p[q + 1])) continue;
        return ParseResult::need_more();
      }
      // Two overlapping valid frames and this one leads nowhere: it is the false one.
      if (frame_valid(p + q)) return ParseResult::bad(q);
    }
  }
  decode(p, w.arrival_ns(wm::kFrameBytes), sink);
  return ParseResult::frame(wm::kFrameBytes);
}

void WitmotionDecoder::decode(const std::uint8_t* f, std::int64_t arrival_ns,
                              SampleSink& sink) noexcept {
  std::int16_t v[4];
  for (int i = 0; i < 4; ++i) v[i] = bytes::load_i16_le(f + wm::kValueOffset + 2 * i);

  ImuSample s;
  switch (f[1]) {
    case wm::kTypeAccel:
      for (int i = 0; i < 3; ++i) s.accel_mps2[i] = v[i] * accel_mps2_per_count_;
      // the gyro frame's fourth value is the temperature on some models, the supply voltage on
      // others; the accelerometer frame's is the temperature on all
      s.temperature_degC = v[3] * wm::kTemperature_degC_per_count;
      s.present = ImuSample::kAccel | ImuSample::kTemperature;
      break;
    case wm::kTypeGyro:
      for (int i = 0; i < 3; ++i) s.gyro_radps[i] = v[i] * gyro_radps_per_count_;
      s.present = ImuSample::kGyro;
      break;
    case wm::kTypeMag:
      for (int i = 0; i < 3; ++i) s.mag_uT[i] = v[i] * options_.mag_uT_per_count;
      s.present = ImuSample::kMag;
      break;
    case wm::kTypeTime: {
      if (!wm::time_fields_valid(f + wm::kValueOffset)) {
        ++counters_.malformed;
        return;
      }
      device_time_ns_ = wm::time_fields_ns(f + wm::kValueOffset);
      have_device_time_ = true;
      return;
    }
    case wm::kTypeRegisterReply:  // the answer to a register read (witmotion_commands.hpp)
      ++counters_.unknown_messages;
      report_link_message({f[1], 0, 0, 0, std::span<const std::uint8_t>(f + wm::kValueOffset, 8)});
      return;
    default:
      ++counters_.unknown_messages;
      return;
  }
  s.time_ns = options_.time_source == WitmotionOptions::TimeSource::kDevice && have_device_time_
                  ? device_time_ns_
                  : arrival_ns;
  ++counters_.samples;
  sink.on_sample(s);
}

}  // namespace imucal::protocol
