#include "protocol/ulog_decoder.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string_view>

#include <nlohmann/json.hpp>

#include "protocol/byte_order.hpp"

namespace imucal::protocol {
namespace {

constexpr std::uint8_t kNotTracked = 0xFF;
constexpr std::size_t kMsgIds = 1u << 16;
constexpr std::string_view kTopicNames[] = {"sensor_combined", "sensor_gyro", "sensor_accel",
                                            "sensor_mag", "vehicle_magnetometer"};

std::uint64_t load_u64(const std::uint8_t* p) { return bytes::load_u64_le(p); }
std::int32_t load_i32(const std::uint8_t* p) {
  return static_cast<std::int32_t>(bytes::load_u32_le(p));
}
double load_f32(const std::uint8_t* p) { return static_cast<double>(bytes::load_f32_le(p)); }

// Microseconds that fit in int64 nanoseconds (292,000 years); larger ones are corrupt.
constexpr std::uint64_t kMaxTimeUs = static_cast<std::uint64_t>(INT64_MAX) / 1000u;
std::int64_t to_ns(std::uint64_t us) { return static_cast<std::int64_t>(us * 1000u); }

}  // namespace

UlogDecoder::UlogDecoder(const UlogOptions& options)
    : StreamDecoder(ulog::kMessageHeaderBytes + ulog::kMaxPayloadBytes),
      options_(options),
      tracked_of_msg_id_(std::make_unique<std::uint8_t[]>(kMsgIds)) {
  on_reset();
}

void UlogDecoder::on_reset() noexcept {
  formats_.clear();
  std::memset(tracked_of_msg_id_.get(), kNotTracked, kMsgIds);
  tracked_count_ = 0;
  selected_ = false;
  combined_chosen_ = false;
  mode_fixed_ = false;
  header_seen_ = false;
  position_ = 0;
  skip_to_ = 0;
  appended_count_ = 0;
  incompatible_ = false;
}

ParseResult UlogDecoder::advance(ParseResult result) noexcept {
  position_ += result.size;
  return result;
}

ParseResult UlogDecoder::parse(const Window& w, SampleSink& sink) noexcept {
  const std::uint8_t* p = w.data();
  const std::size_t n = w.size();
  if (!header_seen_) {
    if (n < ulog::kFileHeaderBytes) {
      return w.at_end() ? advance(ParseResult::bad(n)) : ParseResult::need_more();
    }
    if (std::memcmp(p, ulog::kMagic.data(), ulog::kMagic.size()) != 0) {
      std::size_t i = 1;
      while (i < n && p[i] != ulog::kMagic[0]) ++i;
      return advance(ParseResult::bad(i));
    }
    header_seen_ = true;
    return advance(ParseResult::frame(ulog::kFileHeaderBytes));
  }

  // Data after an appended offset continues there; a message that runs over the offset was
  // cut off when the log was written, and everything up to the offset is dropped.
  if (position_ < skip_to_) {
    return advance(ParseResult::bad(
        static_cast<std::size_t>(std::min<std::uint64_t>(skip_to_ - position_, n))));
  }
  std::uint64_t next_appended = 0;
  for (std::size_t i = 0; i < appended_count_; ++i) {
    if (appended_[i] > position_) {
      next_appended = appended_[i];
      break;
    }
  }
  const auto up_to_appended = [&](std::size_t claimed) -> std::size_t {
    if (next_appended == 0 || position_ + claimed <= next_appended) return 0;
    skip_to_ = next_appended;
    return static_cast<std::size_t>(std::min<std::uint64_t>(next_appended - position_, n));
  };

  if (n < ulog::kMessageHeaderBytes) {
    if (const std::size_t cut = up_to_appended(ulog::kMessageHeaderBytes)) {
      return advance(ParseResult::bad(cut));
    }
    return w.at_end() ? advance(ParseResult::bad(n)) : ParseResult::need_more();
  }
  const std::size_t payload_size = bytes::load_u16_le(p);
  const std::uint8_t type = p[2];
  const std::size_t total = ulog::kMessageHeaderBytes + payload_size;
  if (const std::size_t cut = up_to_appended(total)) return advance(ParseResult::bad(cut));
  if (n < total) {
    // At the end of the file a message that never completes is the cut-off last write.
    return w.at_end() ? advance(ParseResult::bad(n)) : ParseResult::need_more();
  }

  const std::uint8_t* payload = p + ulog::kMessageHeaderBytes;
  if (incompatible_) {
    ++counters_.unknown_messages;
    return advance(ParseResult::frame(total));
  }
  switch (type) {
    case ulog::kFlagBits: on_flag_bits(payload, payload_size); break;
    case ulog::kFormat: on_format(payload, payload_size); break;
    case ulog::kAddLogged: on_add_logged(payload, payload_size); break;
    case ulog::kRemoveLogged: on_remove_logged(payload, payload_size); break;
    case ulog::kData: on_data(payload, payload_size, sink); break;
    default:
      // Info, parameters, log text, sync and dropouts carry nothing the IMU needs; a type
      // the specification does not know is skipped by its size, as it asks readers to.
      if (!ulog::is_message_type(type)) ++counters_.unknown_messages;
      break;
  }
  return advance(ParseResult::frame(total));
}

void UlogDecoder::on_flag_bits(const std::uint8_t* payload, std::size_t size) noexcept {
  // The flag bits are the first message after the header, or not flag bits at all.
  if (size < ulog::kFlagBitsBytes || position_ != ulog::kFileHeaderBytes) {
    ++counters_.malformed;
    return;
  }
  // "A parser must refuse a log with unknown incompatibility bits set": its layout may differ.
  for (std::size_t i = 0; i < 8; ++i) {
    const std::uint8_t known = i == 0 ? ulog::kIncompatDataAppended : 0;
    if ((payload[ulog::kIncompatFlagsOffset + i] & ~known) != 0) incompatible_ = true;
  }
  if ((payload[ulog::kIncompatFlagsOffset] & ulog::kIncompatDataAppended) == 0) return;
  appended_count_ = 0;
  for (std::size_t i = 0; i < ulog::kAppendedOffsetCount; ++i) {
    const std::uint64_t offset = load_u64(payload + ulog::kAppendedOffsetsOffset + 8 * i);
    if (offset == 0) break;
    if (appended_count_ > 0 && offset <= appended_[appended_count_ - 1]) break;
    appended_[appended_count_++] = offset;
  }
}

void UlogDecoder::on_format(const std::uint8_t* payload, std::size_t size) noexcept {
  std::string_view text(reinterpret_cast<const char*>(payload), size);
  while (!text.empty() && text.back() == '\0') text.remove_suffix(1);
  if (!formats_.add(text)) {
    if (text.find(':') == std::string_view::npos) ++counters_.malformed;
    else ++counters_.oversize;
  }
}

bool UlogDecoder::make_plan(Topic topic, std::string_view format, Plan& plan) const noexcept {
  const auto slot = [&](std::string_view field, std::string_view type) -> std::size_t {
    const std::optional<ulog::FieldSlot> f = formats_.field(format, field);
    if (!f || f->type != type) return kAbsent;
    plan.min_bytes = std::max(plan.min_bytes, f->end());
    return f->offset;
  };
  // A float[3] field (sensor_combined, vehicle_magnetometer).
  const auto vector = [&](std::string_view array, std::array<std::size_t, 3>& out) {
    const std::optional<ulog::FieldSlot> f = formats_.field(format, array);
    if (!f || f->type != "float" || f->count < 3) return;
    for (std::size_t i = 0; i < 3; ++i) out[i] = f->offset + 4 * i;
    plan.min_bytes = std::max(plan.min_bytes, f->offset + 12);
  };
  // Three float fields x, y, z (sensor_gyro, sensor_accel, sensor_mag).
  const auto xyz = [&](std::array<std::size_t, 3>& out) {
    const std::array<std::size_t, 3> at{slot("x", "float"), slot("y", "float"),
                                        slot("z", "float")};
    if (std::find(at.begin(), at.end(), kAbsent) == at.end()) out = at;
  };
  plan.timestamp = slot("timestamp", "uint64_t");
  if (plan.timestamp == kAbsent) return false;
  switch (topic) {
    case Topic::kCombined:
      vector("gyro_rad", plan.gyro);
      vector("accelerometer_m_s2", plan.accel);
      plan.accel_relative = slot("accelerometer_timestamp_relative", "int32_t");
      vector("magnetometer_ga", plan.mag);
      plan.mag_relative = slot("magnetometer_timestamp_relative", "int32_t");
      return plan.gyro[0] != kAbsent;
    case Topic::kGyro:
    case Topic::kAccel:
    case Topic::kMag:
      plan.timestamp_sample = slot("timestamp_sample", "uint64_t");
      plan.device_id = slot("device_id", "uint32_t");
      plan.temperature = slot("temperature", "float");
    {
      std::array<std::size_t, 3>& axes =
          topic == Topic::kGyro ? plan.gyro : topic == Topic::kAccel ? plan.accel : plan.mag;
      xyz(axes);
      return axes[0] != kAbsent;
    }
    case Topic::kVehicleMag:
      plan.timestamp_sample = slot("timestamp_sample", "uint64_t");
      plan.device_id = slot("device_id", "uint32_t");
      vector("magnetometer_ga", plan.mag);
      return plan.mag[0] != kAbsent;
  }
  return false;
}

void UlogDecoder::on_add_logged(const std::uint8_t* payload, std::size_t size) noexcept {
  if (size < 4) {
    ++counters_.malformed;
    return;
  }
  const std::uint8_t multi_id = payload[0];
  const std::uint16_t msg_id = bytes::load_u16_le(payload + 1);
  std::string_view name(reinterpret_cast<const char*>(payload + 3), size - 3);
  while (!name.empty() && name.back() == '\0') name.remove_suffix(1);
  const auto it = std::find(std::begin(kTopicNames), std::end(kTopicNames), name);
  if (it == std::end(kTopicNames)) {
    tracked_of_msg_id_[msg_id] = kNotTracked;
    return;
  }
  const auto topic = static_cast<Topic>(it - std::begin(kTopicNames));
  // A msg_id used again (the specification forbids it) no longer means the old subscription.
  if (const std::uint8_t old = tracked_of_msg_id_[msg_id]; old != kNotTracked) {
    tracked_[old].active = false;
    tracked_of_msg_id_[msg_id] = kNotTracked;
    selected_ = false;
  }
  if (tracked_count_ == kMaxTracked) {
    ++counters_.oversize;
    return;
  }
  Plan plan;
  if (!make_plan(topic, name, plan)) {
    ++counters_.malformed;  // an IMU topic whose definition lacks the fields it must have
    return;
  }
  Tracked& t = tracked_[tracked_count_];
  t = Tracked{};
  t.topic = topic;
  t.multi_id = multi_id;
  t.msg_id = msg_id;
  t.active = true;
  t.plan = plan;
  tracked_of_msg_id_[msg_id] = static_cast<std::uint8_t>(tracked_count_);
  ++tracked_count_;
  selected_ = false;
}

void UlogDecoder::on_remove_logged(const std::uint8_t* payload, std::size_t size) noexcept {
  if (size < 2) {
    ++counters_.malformed;
    return;
  }
  const std::uint16_t msg_id = bytes::load_u16_le(payload);
  const std::uint8_t index = tracked_of_msg_id_[msg_id];
  if (index != kNotTracked) tracked_[index].active = false;
  tracked_of_msg_id_[msg_id] = kNotTracked;
  selected_ = false;
}

// Which tracked topic gives which sensor (UlogOptions).
void UlogDecoder::select_sources() noexcept {
  selected_ = true;
  if (!mode_fixed_) {
    combined_chosen_ = options_.source == UlogOptions::Source::kCombined;
    if (options_.source == UlogOptions::Source::kAuto) {
      for (std::size_t i = 0; i < tracked_count_; ++i) {
        if (tracked_[i].active && tracked_[i].topic == Topic::kCombined) combined_chosen_ = true;
      }
    }
    mode_fixed_ = true;
  }
  const bool by_device = !options_.device_ids.empty();
  bool mag_taken = false;
  for (std::size_t i = 0; i < tracked_count_; ++i) {
    Tracked& t = tracked_[i];
    t.use = 0;
    if (!t.active) continue;
    if (combined_chosen_ && t.topic == Topic::kCombined && t.multi_id == 0) {
      t.use = kUseGyro;
      if (t.plan.accel[0] != kAbsent) t.use |= kUseAccel;
      if (t.plan.mag[0] != kAbsent) {
        t.use |= kUseMag;
        mag_taken = true;
      }
    }
    if (!combined_chosen_ && (by_device || t.multi_id == options_.instance)) {
      if (t.topic == Topic::kGyro) t.use = kUseGyro;
      if (t.topic == Topic::kAccel) t.use = kUseAccel;
    }
  }
  // The magnetometer: the combined topic's own field, else in the order the mode prefers.
  const Topic order[2] = {combined_chosen_ ? Topic::kVehicleMag : Topic::kMag,
                          combined_chosen_ ? Topic::kMag : Topic::kVehicleMag};
  for (const Topic want : order) {
    if (mag_taken) break;
    for (std::size_t i = 0; i < tracked_count_; ++i) {
      Tracked& t = tracked_[i];
      if (!t.active || t.topic != want) continue;
      if (by_device ? want == Topic::kMag : t.multi_id == options_.mag_instance) {
        t.use = kUseMag;
        mag_taken = true;
      }
    }
  }
}

bool UlogDecoder::wants_device(const Tracked& t, std::uint32_t device_id) const noexcept {
  if (options_.device_ids.empty() || t.topic == Topic::kCombined ||
      t.topic == Topic::kVehicleMag) {
    return true;
  }
  return std::find(options_.device_ids.begin(), options_.device_ids.end(), device_id) !=
         options_.device_ids.end();
}

void UlogDecoder::on_data(const std::uint8_t* payload, std::size_t size, SampleSink& sink) noexcept {
  if (size < 2) {
    ++counters_.malformed;
    return;
  }
  const std::uint8_t index = tracked_of_msg_id_[bytes::load_u16_le(payload)];
  if (index == kNotTracked) return;  // a topic the IMU does not need
  Tracked& t = tracked_[index];
  const std::uint8_t* data = payload + 2;
  if (size - 2 < t.plan.min_bytes) {
    ++counters_.malformed;
    return;
  }
  const std::uint64_t stamp = load_u64(data + t.plan.timestamp);
  if (t.records == 0) {
    t.first_us = stamp;
    if (t.plan.device_id != kAbsent) {
      t.has_device_id = true;
      t.device_id = bytes::load_u32_le(data + t.plan.device_id);
    }
  }
  ++t.records;
  t.last_us = stamp;
  if (!selected_) select_sources();
  if (t.use == 0) {
    ++counters_.filtered;
    return;
  }
  if (t.plan.device_id != kAbsent &&
      !wants_device(t, bytes::load_u32_le(data + t.plan.device_id))) {
    ++counters_.filtered;
    return;
  }
  emit(t, data, sink);
}

void UlogDecoder::emit(Tracked& t, const std::uint8_t* data, SampleSink& sink) noexcept {
  const Plan& plan = t.plan;
  // A sensor's three values, or false with `out` left as it was: a sample carries no value of
  // a sensor it does not flag present.
  const auto read3 = [&](const std::array<std::size_t, 3>& at, double scale, Vec3d& out) {
    Vec3d v{};
    for (std::size_t i = 0; i < 3; ++i) v[i] = load_f32(data + at[i]) * scale;
    if (!(std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]))) return false;
    out = v;
    return true;
  };
  const auto put = [&](ImuSample& s) {
    if (s.present == 0) return;
    ++counters_.samples;
    sink.on_sample(s);
  };
  std::uint64_t stamp_us = load_u64(data + plan.timestamp);
  if (plan.timestamp_sample != kAbsent) {
    const std::uint64_t sampled = load_u64(data + plan.timestamp_sample);
    if (sampled != 0) stamp_us = sampled;
  }
  // (relative times are int32: 2^31 us more still fits)
  if (stamp_us > kMaxTimeUs - (1ull << 31)) {
    ++counters_.malformed;
    return;
  }
  ImuSample s;
  s.time_ns = to_ns(stamp_us);
  bool bad = false;
  if ((t.use & kUseGyro) != 0) {
    if (read3(plan.gyro, 1.0, s.gyro_radps)) s.present |= ImuSample::kGyro;
    else bad = true;
  }
  // sensor_combined: the accelerometer and the magnetometer at their own times after the gyro.
  const auto relative_us = [&](std::size_t at, std::int64_t& out) {
    if (at == kAbsent) {
      out = 0;
      return true;
    }
    const std::int32_t rel = load_i32(data + at);
    out = rel;
    // (a time before the log's clock started is corrupt)
    return rel != ulog::kRelativeTimestampInvalid &&
           static_cast<std::int64_t>(stamp_us) + rel >= 0;
  };
  ImuSample later;
  std::int64_t rel = 0;
  if ((t.use & kUseAccel) != 0 && relative_us(plan.accel_relative, rel) &&
      to_ns(static_cast<std::uint64_t>(static_cast<std::int64_t>(stamp_us) + rel)) != t.last_accel_ns) {
    ImuSample& into = rel == 0 ? s : later;
    into.time_ns = to_ns(static_cast<std::uint64_t>(static_cast<std::int64_t>(stamp_us) + rel));
    if (read3(plan.accel, 1.0, into.accel_mps2)) into.present |= ImuSample::kAccel;
    else bad = true;
    t.last_accel_ns = into.time_ns;
  }
  ImuSample mag;
  if ((t.use & kUseMag) != 0 && relative_us(plan.mag_relative, rel) &&
      to_ns(static_cast<std::uint64_t>(static_cast<std::int64_t>(stamp_us) + rel)) != t.last_mag_ns) {
    ImuSample& into = rel == 0 ? s : mag;
    into.time_ns = to_ns(static_cast<std::uint64_t>(static_cast<std::int64_t>(stamp_us) + rel));
    if (read3(plan.mag, ulog::kMicroteslaPerGauss, into.mag_uT)) into.present |= ImuSample::kMag;
    else bad = true;
    t.last_mag_ns = into.time_ns;
  }
  if (s.present != 0 && plan.temperature != kAbsent) {
    const double temperature = load_f32(data + plan.temperature);
    if (std::isfinite(temperature)) {
      s.temperature_degC = temperature;
      s.present |= ImuSample::kTemperature;
    }
  }
  if (bad) ++counters_.malformed;
  if ((s.present & (ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag)) == 0) s.present = 0;
  put(s);
  put(later);
  put(mag);
}

nlohmann::json UlogDecoder::describe_sources() const {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t i = 0; i < tracked_count_; ++i) {
    const Tracked& t = tracked_[i];
    nlohmann::json row = {{"topic", kTopicNames[static_cast<std::size_t>(t.topic)]},
                          {"instance", t.multi_id}};
    describe_records(row, t.records, t.first_us, t.last_us);
    if (t.has_device_id) row["device_id"] = t.device_id;
    nlohmann::json used = nlohmann::json::array();
    if ((t.use & kUseGyro) != 0) used.push_back("gyro");
    if ((t.use & kUseAccel) != 0) used.push_back("accel");
    if ((t.use & kUseMag) != 0) used.push_back("mag");
    row["used"] = used;
    out.push_back(row);
  }
  return out;
}

}  // namespace imucal::protocol
