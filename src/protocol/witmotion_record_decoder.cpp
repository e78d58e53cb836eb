#include "protocol/witmotion_record_decoder.hpp"

#include "protocol/byte_order.hpp"
#include "protocol/witmotion_frame.hpp"
#include "core/units.hpp"

namespace imucal::protocol {
namespace {

namespace wr = witmotion_record;

// The longest look: a timed record and the start of the next.
constexpr std::size_t kRecordWindowBytes = wr::kTimedBytes + 2;

bool starts_record(const std::uint8_t* p) { return p[0] == wr::kSync && wr::is_flag(p[1]); }


}  // namespace

WitmotionRecordDecoder::WitmotionRecordDecoder(const WitmotionOptions& options)
    : StreamDecoder(kRecordWindowBytes),
      options_(options),
      accel_mps2_per_count_(options.accel_range_g * units::kStandardGravity_mps2 /
                            wr::kCountsPerFullScale),
      gyro_radps_per_count_(options.gyro_range_dps * units::kRadPerDeg / wr::kCountsPerFullScale) {}

void WitmotionRecordDecoder::on_reset() noexcept {
  data_length_ = 0;
  have_temperature_ = false;
  have_mag_ = false;
}

std::size_t WitmotionRecordDecoder::confirmed_length(const Window& w, bool& need_more) const noexcept {
  const std::uint8_t* p = w.data();
  const std::size_t n = w.size();
  need_more = false;
  if (p[1] == wr::kFlagRegisters) {
    if (n >= wr::kShortBytes + 2) return starts_record(p + wr::kShortBytes) ? wr::kShortBytes : 0;
    if (w.at_end()) return n == wr::kShortBytes ? wr::kShortBytes : 0;
    need_more = true;
    return 0;
  }
  // 0x61: the length seen last first (20 before any), then the other; 28 only with a date and
  // time that can be one, so that a 20-byte record whose wx happens to read 0x55 0x61 at byte
  // 28 is not taken for a timed one.
  const std::size_t first = data_length_ == wr::kTimedBytes ? wr::kTimedBytes : wr::kShortBytes;
  const std::size_t second = first == wr::kShortBytes ? wr::kTimedBytes : wr::kShortBytes;
  for (const std::size_t length : {first, second}) {
    if (length == wr::kTimedBytes && n >= wr::kTimedBytes && !witmotion::time_fields_valid(p + wr::kTimeOffset)) continue;
    if (n >= length + 2) {
      if (starts_record(p + length)) return length;
    } else if (w.at_end()) {
      if (n == length) return length;
    } else {
      need_more = true;
      return 0;
    }
  }
  return 0;
}

ParseResult WitmotionRecordDecoder::parse(const Window& w, SampleSink& sink) noexcept {
  const std::uint8_t* p = w.data();
  const std::size_t n = w.size();
  if (p[0] != wr::kSync) {
    std::size_t i = 1;
    while (i < n && p[i] != wr::kSync) ++i;
    return ParseResult::bad(i);
  }
  if (n < 2) return w.at_end() ? ParseResult::bad(1) : ParseResult::need_more();
  if (!wr::is_flag(p[1])) return ParseResult::bad(1);
  bool need_more = false;
  const std::size_t length = confirmed_length(w, need_more);
  if (need_more) return ParseResult::need_more();
  if (length == 0) return ParseResult::bad(1);
  if (p[1] == wr::kFlagRegisters) {
    on_registers(p);
  } else {
    data_length_ = length;
    on_data(p, length, w.arrival_ns(length), sink);
  }
  return ParseResult::frame(length);
}

void WitmotionRecordDecoder::on_data(const std::uint8_t* r, std::size_t length,
                                     std::int64_t arrival_ns, SampleSink& sink) noexcept {
  ImuSample s;
  for (std::size_t i = 0; i < 3; ++i) {
    s.accel_mps2[i] = wr::value_at(r, wr::kValueOffset + 2 * i) * accel_mps2_per_count_;
    s.gyro_radps[i] = wr::value_at(r, wr::kValueOffset + 6 + 2 * i) * gyro_radps_per_count_;
  }
  s.present = ImuSample::kGyro | ImuSample::kAccel;
  s.time_ns = arrival_ns;
  if (length == wr::kTimedBytes && options_.time_source == WitmotionOptions::TimeSource::kDevice) {
    // (the fields were found valid when the length was chosen)
    s.time_ns = witmotion::time_fields_ns(r + wr::kTimeOffset);
  }
  if (have_temperature_) {
    s.temperature_degC = temperature_degC_;
    s.present |= ImuSample::kTemperature;
  }
  if (have_mag_) {  // the latest register reply, once, with the next record's time
    s.mag_uT = mag_uT_;
    s.present |= ImuSample::kMag;
    have_mag_ = false;
  }
  ++counters_.samples;
  sink.on_sample(s);
}

void WitmotionRecordDecoder::on_registers(const std::uint8_t* r) noexcept {
  const std::uint16_t start = bytes::load_u16_le(r + 2);
  const auto reg = [&](std::uint16_t index) { return wr::value_at(r, 4 + 2 * (index - start)); };
  // Eight registers from `start`: read those this decoder knows when the reply holds them.
  if (start <= wr::kRegisterMag && wr::kRegisterMag + 2 < start + 8) {
    for (std::uint16_t i = 0; i < 3; ++i)
      mag_uT_[i] = reg(static_cast<std::uint16_t>(wr::kRegisterMag + i)) * options_.mag_uT_per_count;
    have_mag_ = true;
  }
  if (start <= wr::kRegisterTemperature && wr::kRegisterTemperature < start + 8) {
    temperature_degC_ = reg(wr::kRegisterTemperature) * wr::kTemperature_degC_per_count;
    have_temperature_ = true;
  }
}

}  // namespace imucal::protocol
