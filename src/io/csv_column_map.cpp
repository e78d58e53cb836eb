#include "io/csv_column_map.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <fast_float/fast_float.h>
#include <optional>
#include <utility>

#include "imucal/core/error.hpp"
#include "io/decimal_seconds.hpp"
#include "core/units.hpp"

namespace imucal::io {
namespace {

struct Unit {
  std::string_view name;  // lower case
  double to_si;
};

// One row per sensor: how its columns are named in each header style and which units exist.
struct SensorNames {
  std::string_view spec_prefix;   // "gyr" in gyr_x_radps
  std::string_view fusion_word;   // "gyroscope" in "Gyroscope X (deg/s)"
  std::string_view human;         // for messages
  std::uint8_t present_bit;
  int first_slot;                 // slot of the x axis; y and z follow
  const Unit* spec_units;
  std::size_t spec_unit_count;
  const Unit* fusion_units;
  std::size_t fusion_unit_count;
  std::string_view example_unit;  // contract suffix used in messages
};

constexpr Unit kGyroSpecUnits[] = {{"radps", 1.0}, {"dps", units::kRadPerDeg}};
constexpr Unit kGyroFusionUnits[] = {{"rad/s", 1.0}, {"deg/s", units::kRadPerDeg}};
constexpr Unit kAccelSpecUnits[] = {{"mps2", 1.0}, {"g", units::kStandardGravity_mps2}};
constexpr Unit kAccelFusionUnits[] = {
    {"m/s^2", 1.0}, {"m/s2", 1.0}, {"g", units::kStandardGravity_mps2}};
constexpr Unit kMagSpecUnits[] = {
    {"ut", 1.0}, {"t", units::kMicroteslaPerTesla}, {"gauss", units::kMicroteslaPerGauss}};
constexpr Unit kMagFusionUnits[] = {
    {"ut", 1.0}, {"t", units::kMicroteslaPerTesla}, {"gauss", units::kMicroteslaPerGauss}};

constexpr SensorNames kSensors[] = {
    {"gyr", "gyroscope", "gyroscope", ImuSample::kGyro, 1, kGyroSpecUnits, 2, kGyroFusionUnits, 2,
     "radps"},
    {"acc", "accelerometer", "accelerometer", ImuSample::kAccel, 4, kAccelSpecUnits, 2,
     kAccelFusionUnits, 3, "mps2"},
    {"mag", "magnetometer", "magnetometer", ImuSample::kMag, 7, kMagSpecUnits, 3, kMagFusionUnits,
     3, "uT"},
};

struct Role {
  int slot;
  double to_si;
  bool time_ns;
};

constexpr int kTemperatureSlot = 10;  // CsvColumnMap's slot after the three sensors

constexpr bool is_blank(char c) { return c == ' ' || c == '\t'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

std::string_view strip_line_end(std::string_view s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// The column name as the user wrote it, without padding or quotes.
std::string_view clean_name(std::string_view field) {
  field = trim(field);
  if (field.size() >= 2 && field.front() == '"' && field.back() == '"') {
    field = trim(field.substr(1, field.size() - 2));
  }
  return field;
}

std::string ascii_lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

std::optional<double> find_unit(std::string_view name, const Unit* table, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) {
    if (table[i].name == name) return table[i].to_si;
  }
  return std::nullopt;
}

int axis_index(char c) {
  switch (c) {
    case 'x': return 0;
    case 'y': return 1;
    case 'z': return 2;
    default: return -1;
  }
}

// Maps a lower-cased column name to the ImuSample field it holds, or nullopt for "ignore".
std::optional<Role> recognise(std::string_view name) {
  if (name == "time_s" || name == "time (s)") return Role{0, 1.0, false};
  if (name == "time_ns" || name == "time (ns)") return Role{0, 1.0, true};
  if (name == "temperature_degc") return Role{kTemperatureSlot, 1.0, false};

  for (const SensorNames& sensor : kSensors) {
    // Contract style: gyr_x_radps
    const std::string_view p = sensor.spec_prefix;
    if (name.size() > p.size() + 3 && name.substr(0, p.size()) == p && name[p.size()] == '_' &&
        name[p.size() + 2] == '_') {
      const int axis = axis_index(name[p.size() + 1]);
      const auto to_si =
          find_unit(name.substr(p.size() + 3), sensor.spec_units, sensor.spec_unit_count);
      if (axis >= 0 && to_si) return Role{sensor.first_slot + axis, *to_si, false};
      return std::nullopt;
    }
    // x-io Fusion style: gyroscope x (deg/s)
    const std::string_view w = sensor.fusion_word;
    if (name.size() > w.size() && name.substr(0, w.size()) == w && is_blank(name[w.size()])) {
      std::string_view rest = trim(name.substr(w.size()));
      if (rest.empty()) return std::nullopt;
      const int axis = axis_index(rest.front());
      rest = trim(rest.substr(1));
      if (axis < 0 || rest.size() < 2 || rest.front() != '(' || rest.back() != ')') {
        return std::nullopt;
      }
      const auto to_si = find_unit(trim(rest.substr(1, rest.size() - 2)), sensor.fusion_units,
                                   sensor.fusion_unit_count);
      if (to_si) return Role{sensor.first_slot + axis, *to_si, false};
      return std::nullopt;
    }
  }
  return std::nullopt;
}

std::from_chars_result parse_double(const char* first, const char* last, double& value) {
  // from_chars takes no leading '+', which some exporters write.
  if (first != last && *first == '+') {
    if (last - first < 2 || first[1] == '-') return {first, std::errc::invalid_argument};
    ++first;
  }
  // fast_float: the same grammar as std::from_chars, in three quarters of the time; it rounds
  // a value beyond a double to ±inf (refused by the caller) and one below it to 0.
  const fast_float::from_chars_result r = fast_float::from_chars(first, last, value);
  return {r.ptr, r.ec};
}

std::from_chars_result parse_int_ns(const char* first, const char* last, std::int64_t& value) {
  if (first != last && *first == '+') {
    if (last - first < 2 || first[1] == '-') return {first, std::errc::invalid_argument};
    ++first;
  }
  return std::from_chars(first, last, value);
}

constexpr char kAxisNames[] = {'x', 'y', 'z'};

}  // namespace

bool CsvColumnMap::build(std::string_view header_line, bool last_field_may_be_cut,
                         CsvColumnMap& out, std::string& error) {
  std::string_view header = header_line;
  if (header.substr(0, kUtf8Bom.size()) == kUtf8Bom) header.remove_prefix(kUtf8Bom.size());
  header = strip_line_end(header);
  if (trim(header).empty()) {
    error = "empty header line";
    return false;
  }

  CsvColumnMap map;
  map.column_of_slot_.fill(0);
  std::uint32_t mapped_slots = 0;
  std::size_t start = 0;
  while (start <= header.size()) {
    std::size_t comma = header.find(',', start);
    const bool last_field = comma == std::string_view::npos;
    if (last_field) comma = header.size();
    // A probe may see only the start of the header; its last field may be a fragment.
    if (last_field && last_field_may_be_cut) break;

    const std::string_view name = clean_name(header.substr(start, comma - start));
    const std::size_t column = map.column_names_.size();
    map.column_names_.emplace_back(name);
    map.slot_of_column_.push_back(kUnmapped);
    if (const auto role = recognise(ascii_lower(name))) {
      const std::uint32_t bit = 1u << role->slot;
      if ((mapped_slots & bit) != 0) {
        const std::size_t first = map.column_of_slot_[static_cast<std::size_t>(role->slot)];
        error = "column " + std::to_string(column + 1) + " '" + std::string(name) +
                "' duplicates column " + std::to_string(first + 1) + " '" +
                map.column_names_[first] + "'";
        return false;
      }
      mapped_slots |= bit;
      const auto slot = static_cast<std::size_t>(role->slot);
      map.slot_of_column_[column] = static_cast<std::int8_t>(role->slot);
      map.column_of_slot_[slot] = column;
      map.to_si_[slot] = role->to_si;
      map.last_mapped_column_ = column;
      if (role->slot == kTimeSlot) map.time_is_ns_ = role->time_ns;
    }
    if (last_field) break;
    start = comma + 1;
  }

  if ((mapped_slots & 1u) == 0) {
    error = "no time column (expected time_s, time_ns or \"Time (s)\")";
    return false;
  }
  for (const SensorNames& sensor : kSensors) {
    const std::uint32_t triple = (mapped_slots >> sensor.first_slot) & 7u;
    if (triple == 7u) {
      map.sensors_ |= sensor.present_bit;
    } else if (triple != 0 && !last_field_may_be_cut) {
      // Name one column that is there and the first axis that is not.
      int have = 0;
      while ((triple & (1u << have)) == 0) ++have;
      int missing = 0;
      while ((triple & (1u << missing)) != 0) ++missing;
      const std::size_t column =
          map.column_of_slot_[static_cast<std::size_t>(sensor.first_slot + have)];
      error = "column " + std::to_string(column + 1) + " '" + map.column_names_[column] +
              "' has no " + std::string(sensor.human) + " " + kAxisNames[missing] +
              " column to go with it (e.g. " + std::string(sensor.spec_prefix) + "_" +
              kAxisNames[missing] + "_" + std::string(sensor.example_unit) + ")";
      return false;
    } else if (triple != 0) {
      map.sensors_ |= sensor.present_bit;
    }
  }
  if (map.sensors_ == 0) {
    error = "no sensor columns (expected e.g. gyr_x_radps, acc_x_mps2, mag_x_uT)";
    return false;
  }
  out = std::move(map);
  return true;
}

CsvColumnMap CsvColumnMap::from_header(std::string_view header_line,
                                       std::string_view source_name) {
  CsvColumnMap map;
  std::string error;
  if (!build(header_line, false, map, error)) {
    throw InputError(std::string(source_name) + ": header: " + error);
  }
  return map;
}

bool CsvColumnMap::try_from_header(std::string_view header_line, CsvColumnMap& out,
                                   std::string& error) {
  return build(header_line, false, out, error);
}

bool CsvColumnMap::looks_like_header(std::string_view first_bytes) {
  std::string_view s = first_bytes;
  if (s.substr(0, kUtf8Bom.size()) == kUtf8Bom) s.remove_prefix(kUtf8Bom.size());
  while (!s.empty() && (s.front() == '\n' || s.front() == '\r')) s.remove_prefix(1);
  const std::size_t newline = s.find('\n');
  CsvColumnMap map;
  std::string error;
  if (newline != std::string_view::npos) return build(s.substr(0, newline), false, map, error);
  return build(s, true, map, error);
}

std::vector<std::string> CsvColumnMap::ignored_columns() const {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < column_names_.size(); ++i) {
    if (slot_of_column_[i] == kUnmapped) names.push_back(column_names_[i]);
  }
  return names;
}

bool CsvColumnMap::fail(std::size_t column, std::string_view cell, const char* what,
                        std::string& error) const {
  // Show the cell up to its comma, shortened so that a garbage line stays a one-line message.
  constexpr std::size_t kMaxShown = 40;
  const std::size_t comma = cell.find(',');
  if (comma != std::string_view::npos) cell = cell.substr(0, comma);
  error = "column " + std::to_string(column + 1) + " (" + column_names_[column] + "): " + what +
          ": '" + std::string(cell.substr(0, kMaxShown)) + (cell.size() > kMaxShown ? "...'" : "'");
  return false;
}

bool CsvColumnMap::parse_row(std::string_view line, ImuSample& out, std::string& error) const {
  if (slot_of_column_.empty()) {
    error = "no header seen yet";
    return false;
  }
  line = strip_line_end(line);
  const char* p = line.data();
  const char* const end = p + line.size();
  const std::int8_t* const slots = slot_of_column_.data();

  std::array<double, kSlotCount> value;
  std::uint32_t filled = 0;  // bit per slot with a non-empty cell
  std::int64_t time_ns = 0;

  for (std::size_t column = 0;; ++column) {
    const int slot = slots[column];
    if (slot == kUnmapped) {
      const void* comma = std::memchr(p, ',', static_cast<std::size_t>(end - p));
      p = comma != nullptr ? static_cast<const char*>(comma) : end;
    } else {
      const char* const cell = p;
      while (p != end && is_blank(*p)) ++p;
      if (p != end && *p != ',') {
        std::from_chars_result r;
        if (slot == kTimeSlot) {
          r = time_is_ns_ ? parse_int_ns(p, end, time_ns) : seconds_from_chars(p, end, time_ns);
          if (r.ec == std::errc::result_out_of_range) {
            return fail(column, {cell, static_cast<std::size_t>(end - cell)}, "time out of range",
                        error);
          }
        } else {
          double v = 0.0;
          r = parse_double(p, end, v);
          if (r.ec == std::errc{} && !std::isfinite(v)) r.ec = std::errc::result_out_of_range;
          if (r.ec == std::errc::result_out_of_range) {
            return fail(column, {cell, static_cast<std::size_t>(end - cell)},
                        "not a finite number", error);
          }
          value[static_cast<std::size_t>(slot)] = v * to_si_[static_cast<std::size_t>(slot)];
        }
        p = r.ptr;
        while (p != end && is_blank(*p)) ++p;
        if (r.ec != std::errc{} || (p != end && *p != ',')) {
          return fail(column, {cell, static_cast<std::size_t>(end - cell)},
                      time_is_ns_ && slot == kTimeSlot ? "not an integer" : "not a number",
                      error);
        }
        filled |= 1u << slot;
      }
    }
    if (column == last_mapped_column_) break;
    if (p == end) {
      error = "row has " + std::to_string(column + 1) + " columns, expected at least " +
              std::to_string(last_mapped_column_ + 1) + " (" +
              column_names_[last_mapped_column_] + ")";
      return false;
    }
    ++p;  // the comma
  }

  if ((filled & 1u) == 0) {
    error = "column " + std::to_string(column_of_slot_[kTimeSlot] + 1) + " (" +
            column_names_[column_of_slot_[kTimeSlot]] + "): empty time";
    return false;
  }

  std::uint8_t present = 0;
  for (const SensorNames& sensor : kSensors) {
    const std::uint32_t triple = (filled >> sensor.first_slot) & 7u;
    if (triple == 7u) {
      present |= sensor.present_bit;
    } else if (triple != 0) {
      int missing = 0;
      while ((triple & (1u << missing)) != 0) ++missing;
      const std::size_t column =
          column_of_slot_[static_cast<std::size_t>(sensor.first_slot + missing)];
      error = "column " + std::to_string(column + 1) + " (" + column_names_[column] +
              "): empty, but other " + std::string(sensor.human) + " axes in this row are not";
      return false;
    }
  }

  out.time_ns = time_ns;
  out.present = present;
  const auto copy = [&](Vec3d& v, std::uint8_t bit, std::size_t first_slot) {
    if ((present & bit) != 0) {
      v = {value[first_slot], value[first_slot + 1], value[first_slot + 2]};
    } else {
      v = {0.0, 0.0, 0.0};
    }
  };
  copy(out.gyro_radps, ImuSample::kGyro, 1);
  copy(out.accel_mps2, ImuSample::kAccel, 4);
  copy(out.mag_uT, ImuSample::kMag, 7);
  // a temperature alone is no sample: it rides with the sensors of its row
  out.temperature_degC = 0.0;
  if ((filled & (1u << kTemperatureSlot)) != 0 && present != 0) {
    out.temperature_degC = value[kTemperatureSlot];
    out.present |= ImuSample::kTemperature;
  }
  return true;
}

}  // namespace imucal::io
