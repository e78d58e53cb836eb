#include "protocol/dataflash_decoder.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <string_view>

#include <nlohmann/json.hpp>

#include "protocol/byte_order.hpp"

namespace imucal::protocol {
namespace {

std::string_view fixed_text(const char* p, std::size_t max) {
  std::size_t n = 0;
  while (n < max && p[n] != '\0') ++n;
  return {p, n};
}

// Index of `label` in a comma-separated list, or -1.
int label_index(std::string_view labels, std::string_view label) {
  int index = 0;
  while (true) {
    const std::size_t comma = labels.find(',');
    if (labels.substr(0, comma) == label) return index;
    if (comma == std::string_view::npos) return -1;
    labels.remove_prefix(comma + 1);
    ++index;
  }
}

// "IMU" -> 0, "IMU2" -> 1, "MAG3" -> 2: the instance older logs put in the name.
bool name_instance(std::string_view name, std::string_view base, int& instance) {
  if (name.substr(0, base.size()) != base) return false;
  const std::string_view rest = name.substr(base.size());
  if (rest.empty()) {
    instance = 0;
    return true;
  }
  if (rest.size() == 1 && rest[0] >= '2' && rest[0] <= '9') {
    instance = rest[0] - '1';
    return true;
  }
  return false;
}

double read_field(char type, const std::uint8_t* p) {
  switch (type) {
    case 'b': return static_cast<std::int8_t>(p[0]);
    case 'B': case 'M': return p[0];
    case 'h': case 'c': return bytes::load_i16_le(p);
    case 'H': case 'C': return bytes::load_u16_le(p);
    case 'i': case 'e': case 'L': return static_cast<std::int32_t>(bytes::load_u32_le(p));
    case 'I': case 'E': return bytes::load_u32_le(p);
    case 'f': return bytes::load_f32_le(p);
    case 'd': {
      const std::uint64_t u = bytes::load_u64_le(p);
      double d;
      std::memcpy(&d, &u, sizeof d);
      return d;
    }
    case 'q': return static_cast<double>(static_cast<std::int64_t>(bytes::load_u64_le(p)));
    case 'Q': return static_cast<double>(bytes::load_u64_le(p));
    default: return std::nan("");
  }
}

// Microseconds that fit in int64 nanoseconds; larger ones are corrupt.
constexpr std::uint64_t kMaxTimeUs = static_cast<std::uint64_t>(INT64_MAX) / 1000u;
std::int64_t to_ns(std::uint64_t us) { return static_cast<std::int64_t>(us * 1000u); }

}  // namespace

DataflashDecoder::DataflashDecoder(const DataflashOptions& options)
    : StreamDecoder(dataflash::kMaxMessageBytes + 2),
      options_(options),
      layouts_(std::make_unique<std::array<Layout, 256>>()),
      unit_labels_(std::make_unique<std::array<std::array<char, dataflash::kLabelsBytes + 1>, 256>>()) {
  on_reset();
}

void DataflashDecoder::on_reset() noexcept {
  for (Layout& l : *layouts_) l = Layout{};
  for (auto& label : *unit_labels_) label[0] = '\0';
  multipliers_.fill(0.0);
  multiplier_defined_.fill(false);
  source_count_ = 0;
}

ParseResult DataflashDecoder::parse(const Window& w, SampleSink& sink) noexcept {
  const std::uint8_t* p = w.data();
  const std::size_t n = w.size();
  if (p[0] != dataflash::kHead1) {
    std::size_t i = 1;
    while (i < n && p[i] != dataflash::kHead1) ++i;
    return ParseResult::bad(i);
  }
  if (n < dataflash::kHeaderBytes) return w.at_end() ? ParseResult::bad(n) : ParseResult::need_more();
  if (p[1] != dataflash::kHead2) return ParseResult::bad(1);
  const std::uint8_t type = p[2];
  const Layout& layout = (*layouts_)[type];
  const std::size_t length = type == dataflash::kFormatType ? dataflash::kFormatMessageBytes
                             : layout.defined                 ? layout.length
                                                              : 0;
  if (length < dataflash::kHeaderBytes) {
    // No FMT for this type: its length is unknown, so the message cannot be skipped.
    ++counters_.unknown_messages;
    return ParseResult::bad(2);
  }
  // The message, and the next one's start marker unless the file ends first.
  if (n < length + 2 && !w.at_end()) return ParseResult::need_more();
  if (n < length) return ParseResult::bad(1);  // cut off by the end; a message may start inside
  const bool marker_follows = n == length ||
                              (p[length] == dataflash::kHead1 &&
                               (n == length + 1 || p[length + 1] == dataflash::kHead2));
  if (!marker_follows) return ParseResult::bad(1);

  if (type == dataflash::kFormatType) {
    on_format(p);
  } else {
    switch (layout.role) {
      case Role::kImu: case Role::kMag: on_sensor(type, layout, p, sink); break;
      case Role::kFormatUnits: on_format_units(layout, p); break;
      case Role::kUnit: on_unit(layout, p); break;
      case Role::kMult: on_mult(layout, p); break;
      case Role::kNone: break;
    }
  }
  return ParseResult::frame(length);
}

void DataflashDecoder::on_format(const std::uint8_t* message) noexcept {
  const std::uint8_t* f = message + dataflash::kHeaderBytes;
  const std::uint8_t type = f[dataflash::kFmtTypeOffset];
  const std::uint8_t length = f[dataflash::kFmtLengthOffset];
  const std::string_view name =
      fixed_text(reinterpret_cast<const char*>(f + dataflash::kFmtNameOffset), dataflash::kNameBytes);
  const std::string_view format = fixed_text(
      reinterpret_cast<const char*>(f + dataflash::kFmtFormatOffset), dataflash::kFormatBytes);
  const std::string_view labels = fixed_text(
      reinterpret_cast<const char*>(f + dataflash::kFmtLabelsOffset), dataflash::kLabelsBytes);
  if (type == dataflash::kFormatType) return;  // FMT describing itself: its layout is fixed

  Layout l;
  std::size_t offset = dataflash::kHeaderBytes;
  for (const char c : format) {
    const std::size_t size = dataflash::field_bytes(c);
    if (size == 0 || l.columns == kMaxColumns) {
      ++counters_.malformed;
      return;
    }
    l.offset[l.columns++] = static_cast<std::uint8_t>(std::min<std::size_t>(offset, 255));
    offset += size;
  }
  if (offset != length) {
    ++counters_.malformed;  // the fields do not fill the length the FMT claims
    return;
  }
  l.defined = true;
  l.length = length;
  std::copy(name.begin(), name.end(), l.name.begin());
  std::copy(format.begin(), format.end(), l.format.begin());
  const auto column = [&](std::string_view label) {
    const int i = label_index(labels, label);
    return i >= 0 && static_cast<std::size_t>(i) < l.columns ? i : kNoColumn;
  };
  l.time_us = column("TimeUS");
  if (l.time_us != kNoColumn && l.format[static_cast<std::size_t>(l.time_us)] != 'Q') {
    l.time_us = kNoColumn;  // microseconds as uint64, or not a time this decoder reads
  }
  if (name_instance(name, "IMU", l.instance)) {
    l.gyro = {column("GyrX"), column("GyrY"), column("GyrZ")};
    l.accel = {column("AccX"), column("AccY"), column("AccZ")};
    l.temperature = column("T");
    l.gyro_healthy = column("GH");
    l.accel_healthy = column("AH");
    l.instance_column = column("I");
    if (l.time_us != kNoColumn && l.gyro[0] != kNoColumn && l.gyro[1] != kNoColumn &&
        l.gyro[2] != kNoColumn) {
      l.role = Role::kImu;
    }
  } else if (name_instance(name, "MAG", l.instance)) {
    l.mag = {column("MagX"), column("MagY"), column("MagZ")};
    l.mag_healthy = column("Health");
    l.instance_column = column("I");
    if (l.time_us != kNoColumn && std::find(l.mag.begin(), l.mag.end(), kNoColumn) == l.mag.end()) {
      l.role = Role::kMag;
    }
  } else if (name == "FMTU") {
    l.format_type = column("FmtType");
    l.unit_ids = column("UnitIds");
    l.mult_ids = column("MultIds");
    if (l.format_type != kNoColumn && l.unit_ids != kNoColumn && l.mult_ids != kNoColumn)
      l.role = Role::kFormatUnits;
  } else if (name == "UNIT") {
    l.id = column("Id");
    l.label = column("Label");
    if (l.id != kNoColumn && l.label != kNoColumn) l.role = Role::kUnit;
  } else if (name == "MULT") {
    l.id = column("Id");
    l.mult_value = column("Mult");
    if (l.id != kNoColumn && l.mult_value != kNoColumn) l.role = Role::kMult;
  }
  (*layouts_)[type] = l;
}

void DataflashDecoder::on_format_units(const Layout& layout, const std::uint8_t* message) noexcept {
  if (layout.format[static_cast<std::size_t>(layout.unit_ids)] != 'N' ||
      layout.format[static_cast<std::size_t>(layout.mult_ids)] != 'N') {
    ++counters_.malformed;
    return;
  }
  const double described = value(layout, message, layout.format_type);
  if (!(described >= 0.0 && described <= 255.0)) return;
  Layout& target = (*layouts_)[static_cast<std::size_t>(described)];
  if (!target.defined) return;
  const auto* units = reinterpret_cast<const char*>(message + layout.offset[static_cast<std::size_t>(layout.unit_ids)]);
  const auto* mults = reinterpret_cast<const char*>(message + layout.offset[static_cast<std::size_t>(layout.mult_ids)]);
  const std::string_view unit_text = fixed_text(units, dataflash::kFormatBytes);
  const std::string_view mult_text = fixed_text(mults, dataflash::kFormatBytes);
  if (unit_text.size() != target.columns || mult_text.size() != target.columns) {
    ++counters_.malformed;
    return;
  }
  std::copy(unit_text.begin(), unit_text.end(), target.unit.begin());
  std::copy(mult_text.begin(), mult_text.end(), target.mult.begin());
  target.has_units = true;
}

void DataflashDecoder::on_unit(const Layout& layout, const std::uint8_t* message) noexcept {
  const double id = value(layout, message, layout.id);
  if (!(id >= -128.0 && id <= 255.0) || layout.format[static_cast<std::size_t>(layout.label)] != 'Z') {
    ++counters_.malformed;
    return;
  }
  const auto* text = reinterpret_cast<const char*>(message + layout.offset[static_cast<std::size_t>(layout.label)]);
  const std::string_view label = fixed_text(text, dataflash::kLabelsBytes);
  auto& slot = (*unit_labels_)[static_cast<std::uint8_t>(static_cast<int>(id))];
  std::copy(label.begin(), label.end(), slot.begin());
  slot[label.size()] = '\0';
}

void DataflashDecoder::on_mult(const Layout& layout, const std::uint8_t* message) noexcept {
  const double id = value(layout, message, layout.id);
  const double mult = value(layout, message, layout.mult_value);
  if (!(id >= -128.0 && id <= 255.0) || !std::isfinite(mult)) {
    ++counters_.malformed;
    return;
  }
  const auto slot = static_cast<std::uint8_t>(static_cast<int>(id));
  multipliers_[slot] = mult;
  multiplier_defined_[slot] = true;
}

double DataflashDecoder::value(const Layout& layout, const std::uint8_t* message,
                               int column) const noexcept {
  const auto c = static_cast<std::size_t>(column);
  return read_field(layout.format[c], message + layout.offset[c]);
}

double DataflashDecoder::si_factor(const Layout& layout, int column, Quantity quantity) const noexcept {
  const auto c = static_cast<std::size_t>(column);
  const char type = layout.format[c];
  // The stored number times its multiplier is the value in the column's unit. Format
  // characters c, C, e, E and L carry their scale themselves.
  double multiplier = 1.0;
  if (const double builtin = dataflash::builtin_scale(type); builtin != 0.0) {
    multiplier = builtin;
  } else if (layout.has_units) {
    const char id = layout.mult[c];
    if (id != '-' && id != '?') {
      const auto slot = static_cast<std::uint8_t>(id);
      if (!multiplier_defined_[slot]) return 0.0;  // an id the log never defined
      multiplier = multipliers_[slot];
    }
  }
  std::string_view unit;
  if (layout.has_units) {
    unit = std::string_view((*unit_labels_)[static_cast<std::uint8_t>(layout.unit[c])].data());
  } else {
    // Logs without FMTU: ArduPilot's documented units for these columns.
    switch (quantity) {
      case Quantity::kRate: unit = "rad/s"; break;
      case Quantity::kSpecificForce: unit = "m/s/s"; break;
      case Quantity::kField: unit = "mGauss"; break;
      case Quantity::kTemperature: unit = "degC"; break;
    }
  }
  switch (quantity) {
    case Quantity::kRate:
      if (unit == "rad/s") return multiplier;
      if (unit == "deg/s") return multiplier * std::numbers::pi / 180.0;
      return 0.0;
    case Quantity::kSpecificForce:
      return unit == "m/s/s" || unit == "m/s^2" ? multiplier : 0.0;
    case Quantity::kField:
      if (unit == "Gauss") return multiplier * dataflash::kMicroteslaPerGauss;
      if (unit == "mGauss") return multiplier * dataflash::kMicroteslaPerMilligauss;
      if (unit == "uT") return multiplier;
      return 0.0;
    case Quantity::kTemperature:
      return unit == "degC" ? multiplier : 0.0;
  }
  return 0.0;
}

DataflashDecoder::Source* DataflashDecoder::source(std::uint8_t type, int instance) noexcept {
  for (std::size_t i = 0; i < source_count_; ++i) {
    if (sources_[i].type == type && sources_[i].instance == instance) return &sources_[i];
  }
  if (source_count_ == kMaxSources) return nullptr;
  Source& s = sources_[source_count_++];
  s = Source{};
  s.type = type;
  s.instance = instance;
  return &s;
}

void DataflashDecoder::on_sensor(std::uint8_t type, const Layout& layout,
                                 const std::uint8_t* message, SampleSink& sink) noexcept {
  const double instance_value =
      layout.instance_column != kNoColumn ? value(layout, message, layout.instance_column)
                                          : layout.instance;
  const int instance = instance_value >= 0.0 && instance_value <= 255.0
                           ? static_cast<int>(instance_value)
                           : -1;
  if (instance < 0) {
    ++counters_.malformed;
    return;
  }
  const auto time_us = bytes::load_u64_le(message + layout.offset[static_cast<std::size_t>(layout.time_us)]);
  if (time_us > kMaxTimeUs) {
    ++counters_.malformed;
    return;
  }
  Source* s = source(type, instance);
  const bool is_imu = layout.role == Role::kImu;
  const bool wanted = instance == (is_imu ? options_.instance : options_.mag_instance);
  if (s != nullptr) {
    if (s->records == 0) s->first_us = time_us;
    ++s->records;
    s->last_us = time_us;
    s->used = s->used || wanted;
  }
  if (!wanted) {
    ++counters_.filtered;
    return;
  }
  ImuSample sample;
  sample.time_ns = to_ns(time_us);
  const auto read3 = [&](const std::array<int, 3>& columns, Quantity q, Vec3d& out) {
    for (std::size_t i = 0; i < 3; ++i) {
      const double factor = si_factor(layout, columns[i], q);
      out[i] = value(layout, message, columns[i]) * factor;
      if (factor == 0.0 || !std::isfinite(out[i])) return false;
    }
    return true;
  };
  const auto healthy = [&](int column) {
    return column == kNoColumn || value(layout, message, column) != 0.0;
  };
  bool bad = false;
  if (is_imu) {
    if (healthy(layout.gyro_healthy)) {
      if (read3(layout.gyro, Quantity::kRate, sample.gyro_radps)) sample.present |= ImuSample::kGyro;
      else bad = true;
    }
    if (layout.accel[0] != kNoColumn && layout.accel[1] != kNoColumn &&
        layout.accel[2] != kNoColumn && healthy(layout.accel_healthy)) {
      if (read3(layout.accel, Quantity::kSpecificForce, sample.accel_mps2))
        sample.present |= ImuSample::kAccel;
      else bad = true;
    }
    if (layout.temperature != kNoColumn && sample.present != 0) {
      const double t = value(layout, message, layout.temperature) *
                       si_factor(layout, layout.temperature, Quantity::kTemperature);
      if (std::isfinite(t) && si_factor(layout, layout.temperature, Quantity::kTemperature) != 0.0) {
        sample.temperature_degC = t;
        sample.present |= ImuSample::kTemperature;
      }
    }
  } else if (healthy(layout.mag_healthy)) {
    if (read3(layout.mag, Quantity::kField, sample.mag_uT)) sample.present |= ImuSample::kMag;
    else bad = true;
  }
  if (bad) ++counters_.malformed;
  if (sample.present == 0) return;
  ++counters_.samples;
  sink.on_sample(sample);
}

nlohmann::json DataflashDecoder::describe_sources() const {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t i = 0; i < source_count_; ++i) {
    const Source& s = sources_[i];
    const Layout& l = (*layouts_)[s.type];
    nlohmann::json row = {{"message", std::string(l.name.data())},
                          {"instance", s.instance},
                          {"used", s.used}};
    describe_records(row, s.records, s.first_us, s.last_us);
    out.push_back(row);
  }
  return out;
}

}  // namespace imucal::protocol
