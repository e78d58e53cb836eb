#include "protocol/dataflash_catalog.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include <nlohmann/json.hpp>

#include "protocol/decoder.hpp"

namespace imucal::protocol {
namespace {

std::string_view trim_blanks(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// Index of `label` in a comma-separated list, or -1.
int label_index(std::string_view labels, std::string_view label) {
  int index = 0;
  while (true) {
    const std::size_t comma = labels.find(',');
    if (trim_blanks(labels.substr(0, comma)) == label) return index;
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

// Microseconds that fit in int64 nanoseconds; larger ones are corrupt.
constexpr std::uint64_t kMaxDataflashTimeUs = static_cast<std::uint64_t>(INT64_MAX) / 1000u;
std::int64_t dataflash_time_ns(std::uint64_t us) { return static_cast<std::int64_t>(us * 1000u); }

// A UNIT or MULT id: a character, logged as int8 (or uint8).
bool unit_id(double id, std::uint8_t& slot) {
  if (!(id >= -128.0 && id <= 255.0)) return false;
  slot = static_cast<std::uint8_t>(static_cast<int>(id));
  return true;
}

}  // namespace

DataflashCatalog::DataflashCatalog(const DataflashOptions& options)
    : options_(options),
      layouts_(std::make_unique<std::array<Layout, 256>>()),
      unit_labels_(std::make_unique<std::array<std::array<char, dataflash::kLabelsBytes + 1>, 256>>()),
      batches_(options) {
  reset();
}

void DataflashCatalog::reset() noexcept {
  for (Layout& l : *layouts_) l = Layout{};
  for (auto& label : *unit_labels_) label[0] = '\0';
  multipliers_.fill(0.0);
  multiplier_defined_.fill(false);
  source_count_ = 0;
  batches_.reset();
}

int DataflashCatalog::find(std::string_view name) const noexcept {
  if (name.empty() || name.size() > dataflash::kNameBytes) return -1;
  for (std::size_t type = 0; type < layouts_->size(); ++type) {
    const Layout& l = (*layouts_)[type];
    if (l.defined && l.name[0] == name[0] && std::string_view(l.name.data()) == name)
      return static_cast<int>(type);
  }
  return -1;
}

void DataflashCatalog::define(std::uint8_t type, std::size_t length, std::string_view name,
                              std::string_view format, std::string_view labels,
                              DecoderCounters& counters) noexcept {
  if (type == dataflash::kFormatType) return;
  Layout l;
  std::size_t offset = dataflash::kHeaderBytes;
  if (name.size() > dataflash::kNameBytes || format.size() > dataflash::kFormatBytes) {
    ++counters.malformed;
    return;
  }
  for (const char c : format) {
    const std::size_t size = dataflash::field_bytes(c);
    if (size == 0 || l.columns == kMaxColumns) {
      ++counters.malformed;
      return;
    }
    l.offset[l.columns++] = static_cast<std::uint8_t>(std::min<std::size_t>(offset, 255));
    offset += size;
  }
  if (length != kAnyLength && offset != length) {
    ++counters.malformed;  // the fields do not fill the length the FMT claims
    return;
  }
  l.defined = true;
  l.length = static_cast<std::uint8_t>(std::min<std::size_t>(offset, 255));
  std::copy(name.begin(), name.end(), l.name.begin());
  std::copy(format.begin(), format.end(), l.format.begin());
  const auto column = [&](std::string_view label) {
    const int i = label_index(labels, label);
    return i >= 0 && static_cast<std::size_t>(i) < l.columns ? i : kNoColumn;
  };
  l.time_us = column("TimeUS");
  if (l.time_us != kNoColumn && l.format[static_cast<std::size_t>(l.time_us)] != 'Q') {
    l.time_us = kNoColumn;  // microseconds as uint64, or not a time the catalog reads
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
  } else if (name == "ISBH" || name == "ISBD") {
    const DataflashBatchSampler::ColumnOf of = column;
    const bool header = name == "ISBH";
    if (header ? batches_.define_header(of, format) : batches_.define_data(of, format))
      l.role = header ? Role::kBatchHeader : Role::kBatchData;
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

void DataflashCatalog::on_record(std::uint8_t type, const DataflashRecord& record, SampleSink& sink,
                                 DecoderCounters& counters) noexcept {
  const Layout& l = (*layouts_)[type];
  switch (l.role) {
    case Role::kImu: case Role::kMag: on_sensor(type, l, record, sink, counters); break;
    case Role::kFormatUnits: on_format_units(l, record, counters); break;
    case Role::kUnit: on_unit(l, record, counters); break;
    case Role::kMult: on_mult(l, record, counters); break;
    case Role::kBatchHeader: batches_.on_header(record, counters); break;
    case Role::kBatchData: batches_.on_data(record, sink, counters); break;
    case Role::kNone: break;
  }
}

void DataflashCatalog::on_format_units(const Layout& layout, const DataflashRecord& record,
                                       DecoderCounters& counters) noexcept {
  const auto unit_column = static_cast<std::size_t>(layout.unit_ids);
  const auto mult_column = static_cast<std::size_t>(layout.mult_ids);
  if (layout.format[unit_column] != 'N' || layout.format[mult_column] != 'N') {
    ++counters.malformed;
    return;
  }
  const double described = record.number(static_cast<std::size_t>(layout.format_type));
  if (!(described >= 0.0 && described <= 255.0)) return;
  Layout& target = (*layouts_)[static_cast<std::size_t>(described)];
  if (!target.defined) return;
  const std::string_view unit_text = record.text(unit_column);
  const std::string_view mult_text = record.text(mult_column);
  if (unit_text.size() != target.columns || mult_text.size() != target.columns) {
    ++counters.malformed;
    return;
  }
  std::copy(unit_text.begin(), unit_text.end(), target.unit.begin());
  std::copy(mult_text.begin(), mult_text.end(), target.mult.begin());
  target.has_units = true;
}

void DataflashCatalog::on_unit(const Layout& layout, const DataflashRecord& record,
                               DecoderCounters& counters) noexcept {
  std::uint8_t slot = 0;
  const auto label_column = static_cast<std::size_t>(layout.label);
  if (!unit_id(record.number(static_cast<std::size_t>(layout.id)), slot) ||
      layout.format[label_column] != 'Z') {
    ++counters.malformed;
    return;
  }
  const std::string_view label = record.text(label_column).substr(0, dataflash::kLabelsBytes);
  auto& text = (*unit_labels_)[slot];
  std::copy(label.begin(), label.end(), text.begin());
  text[label.size()] = '\0';
}

void DataflashCatalog::on_mult(const Layout& layout, const DataflashRecord& record,
                               DecoderCounters& counters) noexcept {
  std::uint8_t slot = 0;
  const double mult = record.number(static_cast<std::size_t>(layout.mult_value));
  if (!unit_id(record.number(static_cast<std::size_t>(layout.id)), slot) || !std::isfinite(mult)) {
    ++counters.malformed;
    return;
  }
  multipliers_[slot] = mult;
  multiplier_defined_[slot] = true;
}

double DataflashCatalog::si_factor(const Layout& layout, int column, Quantity quantity) const noexcept {
  const auto c = static_cast<std::size_t>(column);
  // A column's number times its multiplier is the value in the column's unit. Format
  // characters c, C, e, E and L carry their scale themselves: their numbers come scaled, and
  // no FMTU multiplier applies to them.
  double multiplier = 1.0;
  if (dataflash::builtin_scale(layout.format[c]) == 0.0 && layout.has_units) {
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

DataflashCatalog::Source* DataflashCatalog::source(std::uint8_t type, int instance) noexcept {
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

void DataflashCatalog::on_sensor(std::uint8_t type, const Layout& layout,
                                 const DataflashRecord& record, SampleSink& sink,
                                 DecoderCounters& counters) noexcept {
  const auto value = [&](int column) { return record.number(static_cast<std::size_t>(column)); };
  const double instance_value =
      layout.instance_column != kNoColumn ? value(layout.instance_column) : layout.instance;
  const int instance = instance_value >= 0.0 && instance_value <= 255.0
                           ? static_cast<int>(instance_value)
                           : -1;
  if (instance < 0) {
    ++counters.malformed;
    return;
  }
  const std::uint64_t time_us = record.unsigned_integer(static_cast<std::size_t>(layout.time_us));
  if (time_us > kMaxDataflashTimeUs) {
    ++counters.malformed;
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
    ++counters.filtered;
    return;
  }
  ImuSample sample;
  sample.time_ns = dataflash_time_ns(time_us);
  // A sensor's three values, or false with `out` left as it was (a sample carries no value
  // of a sensor it does not flag present).
  const auto read3 = [&](const std::array<int, 3>& columns, Quantity q, Vec3d& out) {
    Vec3d v{};
    for (std::size_t i = 0; i < 3; ++i) {
      const double factor = si_factor(layout, columns[i], q);
      v[i] = value(columns[i]) * factor;
      if (factor == 0.0 || !std::isfinite(v[i])) return false;
    }
    out = v;
    return true;
  };
  const auto healthy = [&](int column) { return column == kNoColumn || value(column) != 0.0; };
  bool bad = false;
  if (is_imu) {
    // with the batch sampler chosen, the gyro comes from its batches at the sensor's rate
    if (healthy(layout.gyro_healthy) && !options_.batch_sampler) {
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
      const double factor = si_factor(layout, layout.temperature, Quantity::kTemperature);
      const double t = value(layout.temperature) * factor;
      if (std::isfinite(t) && factor != 0.0) {
        sample.temperature_degC = t;
        sample.present |= ImuSample::kTemperature;
      }
    }
  } else if (healthy(layout.mag_healthy)) {
    if (read3(layout.mag, Quantity::kField, sample.mag_uT)) sample.present |= ImuSample::kMag;
    else bad = true;
  }
  if (bad) ++counters.malformed;
  if (sample.present == 0) return;
  ++counters.samples;
  sink.on_sample(sample);
}

nlohmann::json DataflashCatalog::describe_sources() const {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t i = 0; i < source_count_; ++i) {
    const Source& s = sources_[i];
    const Layout& l = (*layouts_)[s.type];
    nlohmann::json row = {{"message", std::string(l.name.data())},
                          {"instance", s.instance},
                          {"used", s.used}};
    Decoder::describe_records(row, s.records, s.first_us, s.last_us);
    out.push_back(row);
  }
  batches_.describe(out);
  return out;
}

}  // namespace imucal::protocol
