#include "protocol/hid_layout.hpp"

#include <charconv>
#include <cmath>

#include <nlohmann/json.hpp>

#include "imucal/core/error.hpp"
#include "protocol/layout_lookup.hpp"
#include "core/option_reader.hpp"
#include "protocol/physical_unit.hpp"

namespace imucal::protocol {

namespace {

using FieldType = HidLayout::FieldType;

FieldType parse_type(OptionReader& r, std::string_view key, FieldType fallback) {
  static const std::vector<std::string> kNames = {"u8", "s8", "u16", "s16", "u32", "s32"};
  const std::string fallback_name = kNames[static_cast<std::size_t>(fallback)];
  const std::string name = r.get_choice(std::string(key), fallback_name, kNames);
  for (std::size_t i = 0; i < kNames.size(); ++i) {
    if (kNames[i] == name) return static_cast<FieldType>(i);
  }
  return fallback;
}

ByteOrder parse_order(OptionReader& r, ByteOrder fallback) {
  const std::string name = r.get_choice(
      "byte_order", fallback == ByteOrder::kBigEndian ? "big_endian" : "little_endian",
      {"little_endian", "big_endian"});
  return name == "big_endian" ? ByteOrder::kBigEndian : ByteOrder::kLittleEndian;
}

// "1000/3" or a number -> num / den with integer num, den (a number keeps 1e-6 resolution).
std::pair<std::int64_t, std::int64_t> parse_ratio(OptionReader& r, std::string_view key) {
  const nlohmann::json* v = r.raw(key);
  if (v == nullptr) r.fail(key, "required");
  if (v->is_number()) {
    const double x = v->get<double>();
    if (!(x > 0) || x > 1e12) r.fail(key, "expected a positive number");
    if (std::floor(x) == x) return {static_cast<std::int64_t>(x), 1};
    return {static_cast<std::int64_t>(std::llround(x * 1e6)), 1'000'000};
  }
  if (v->is_string()) {
    const std::string& s = v->get_ref<const std::string&>();
    const auto slash = s.find('/');
    std::int64_t num = 0, den = 0;
    if (slash != std::string::npos) {
      const auto a = std::from_chars(s.data(), s.data() + slash, num);
      const auto b = std::from_chars(s.data() + slash + 1, s.data() + s.size(), den);
      if (a.ec == std::errc() && b.ec == std::errc() && a.ptr == s.data() + slash &&
          b.ptr == s.data() + s.size() && num > 0 && den > 0 && num < (1LL << 40) && den < (1LL << 40)) {
        return {num, den};
      }
    }
  }
  r.fail(key, "expected a positive number or a fraction \"NUM/DEN\"");
}

HidLayout::Field read_field_spec(OptionReader& r, FieldType type, ByteOrder order, std::size_t& min_length) {
  HidLayout::Field f;
  if (!r.has("offset")) r.fail("offset", "required");
  f.offset = static_cast<std::uint16_t>(r.get_integer("offset", 0, 0, HidLayout::kMaxReportBytes - 4));
  f.type = parse_type(r, "type", type);
  f.byte_order = parse_order(r, order);
  min_length = std::max(min_length, f.offset + field_bytes(f.type));
  return f;
}

}  // namespace

std::int64_t read_field(const std::uint8_t* report, const HidLayout::Field& f) {
  const std::uint8_t* p = report + f.offset;
  const std::size_t n = field_bytes(f.type);
  std::uint32_t u = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = f.byte_order == ByteOrder::kLittleEndian ? i : n - 1 - i;
    u |= static_cast<std::uint32_t>(p[k]) << (8 * i);
  }
  switch (f.type) {
    case FieldType::kS8: return static_cast<std::int8_t>(u);
    case FieldType::kS16: return static_cast<std::int16_t>(u);
    case FieldType::kS32: return static_cast<std::int32_t>(u);
    default: return static_cast<std::int64_t>(u);
  }
}

void write_field(std::uint8_t* report, const HidLayout::Field& f, std::int64_t value) {
  const std::size_t n = field_bytes(f.type);
  const auto u = static_cast<std::uint64_t>(value);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = f.byte_order == ByteOrder::kLittleEndian ? i : n - 1 - i;
    report[f.offset + k] = static_cast<std::uint8_t>(u >> (8 * i));
  }
}

std::uint8_t HidLayout::present_bits() const {
  std::uint8_t bits = 0;
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    if (sensors[i].present) bits = static_cast<std::uint8_t>(bits | (1u << i));
  }
  return bits;
}

HidLayout HidLayout::from_json(const nlohmann::json& j, std::string_view source) {
  OptionReader r(j, std::string(source));
  HidLayout layout;
  read_layout_identity(r, layout.name, layout.description);
  if (const nlohmann::json* m = r.raw("match")) {
    OptionReader mr(*m, r.key_path("match"));
    auto usb_id = [&mr](const nlohmann::json& v, std::string_view key) {
      std::uint16_t id = 0;
      const std::string* s = v.is_string() ? &v.get_ref<const std::string&>() : nullptr;
      const auto parsed = s ? std::from_chars(s->data(), s->data() + s->size(), id, 16)
                       : std::from_chars_result{nullptr, std::errc::invalid_argument};
      if (s == nullptr || s->empty() || parsed.ec != std::errc() || parsed.ptr != s->data() + s->size()) {
        mr.fail(key, "expected a 4-digit hex USB id such as \"054c\"");
      }
      return id;
    };
    if (const nlohmann::json* vid = mr.raw("vid")) layout.vid = usb_id(*vid, "vid");
    if (const nlohmann::json* pid = mr.raw("pid")) {
      const nlohmann::json list = pid->is_array() ? *pid : nlohmann::json::array({*pid});
      for (const auto& p : list) layout.pids.push_back(usb_id(p, "pid"));
    }
    mr.finish();
  }
  if (auto id = r.get_optional_integer("report_id", 0, 255)) layout.report_id = static_cast<std::uint8_t>(*id);
  layout.min_length = static_cast<std::size_t>(r.get_integer("report_length", 0, 0, kMaxReportBytes));

  static constexpr const char* kSensorKeys[] = {"gyro", "accel", "mag"};
  for (int s = 0; s < 3; ++s) {
    const nlohmann::json* js = r.raw(kSensorKeys[s]);
    if (js == nullptr) continue;
    OptionReader sr(*js, r.key_path(kSensorKeys[s]));
    Sensor& sensor = layout.sensors[static_cast<std::size_t>(s)];
    sensor.present = true;
    const FieldType type = parse_type(sr, "type", FieldType::kS16);
    const ByteOrder order = parse_order(sr, ByteOrder::kLittleEndian);
    const std::string unit = sr.get_string("unit", "");
    const auto si = si_per_unit(static_cast<Quantity>(s), unit);
    if (!si) sr.fail("unit", "unknown unit \"" + unit + "\"");
    const auto [num, den] = parse_ratio(sr, "scale");
    sensor.si_per_count = static_cast<double>(num) / static_cast<double>(den) * *si;
    for (int a = 0; a < 3; ++a) {
      const char key[2] = {"xyz"[a], '\0'};
      const nlohmann::json* ja = sr.raw(key);
      if (ja == nullptr) sr.fail(key, "required (x, y and z)");
      OptionReader ar(*ja, sr.key_path(key));
      Axis& axis = sensor.axes[static_cast<std::size_t>(a)];
      axis.field = read_field_spec(ar, type, order, layout.min_length);
      axis.sign = ar.get_number("sign", 1.0, -1.0, 1.0);
      if (axis.sign != 1.0 && axis.sign != -1.0) ar.fail("sign", "expected 1 or -1");
      ar.finish();
    }
    sr.finish();
  }
  if (layout.present_bits() == 0) r.fail("gyro", "no sensor (gyro, accel, mag) in the layout");

  if (const nlohmann::json* jt = r.raw("timestamp")) {
    OptionReader tr(*jt, r.key_path("timestamp"));
    layout.timestamp.present = true;
    layout.timestamp.field = read_field_spec(tr, FieldType::kU32, ByteOrder::kLittleEndian, layout.min_length);
    if (field_signed(layout.timestamp.field.type)) tr.fail("type", "expected an unsigned type");
    std::tie(layout.timestamp.tick_ns_num, layout.timestamp.tick_ns_den) = parse_ratio(tr, "tick_ns");
    tr.finish();
  }

  if (const nlohmann::json* jc = r.raw("calibration")) {
    OptionReader cr(*jc, r.key_path("calibration"));
    Calibration& c = layout.calibration;
    cr.get_choice("format", "", {"sony"});
    c.format = Calibration::Format::kSony;
    c.feature_report_id = static_cast<std::uint8_t>(cr.get_integer("feature_report", 0, 0, 255));
    c.length = static_cast<std::size_t>(cr.get_integer("length", 35, 35, kMaxReportBytes));
    c.grouped_gyro = cr.get_choice("gyro_order", "interleaved", {"interleaved", "grouped"}) == "grouped";
    auto offsets = [&](const char* key, int sensor, std::array<std::uint16_t, 3>& out) {
      const nlohmann::json* jo = cr.raw(key);
      if (jo != nullptr) {
        if (!jo->is_array() || jo->size() != 3) cr.fail(key, "expected three byte offsets");
        for (std::size_t i = 0; i < 3; ++i) {
          const auto v = parse_json_integer((*jo)[i]);
          if (!v || *v < 0 || *v >= static_cast<std::int64_t>(kMaxReportBytes)) cr.fail(key, "bad offset");
          out[i] = static_cast<std::uint16_t>(*v);
        }
      } else {
        // Default: the sensor's x, y, z fields are the raw fields in calibration order.
        for (std::size_t i = 0; i < 3; ++i) out[i] = layout.sensors[static_cast<std::size_t>(sensor)].axes[i].field.offset;
      }
    };
    offsets("gyro_offsets", 0, c.gyro_offsets);
    offsets("accel_offsets", 1, c.accel_offsets);
    cr.finish();
  }
  r.finish();
  return layout;
}

HidLayout HidLayout::load(std::string_view name_or_path) {
  const auto path = find_layout_file("hid", name_or_path);
  return from_json(read_json_file(path), path.string());
}

}  // namespace imucal::protocol
