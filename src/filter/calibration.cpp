#include "imucal/filter/calibration.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string_view>
#include <nlohmann/json.hpp>

#include "imucal/core/error.hpp"

namespace imucal::filter {
namespace {

double finite_or_zero(double value) { return std::isfinite(value) ? value : 0.0; }

// Compact JSON text written straight out (the calibration object goes with every `calibration`
// reply and notification): keys in nlohmann::json's sorted order, doubles in their shortest
// round-trip form, always with a fraction or an exponent so that they read back as doubles.
class CalibrationText {
 public:
  // A whole object is about 400 bytes (600 with matrix_sigma, up to 1000 more with the accel
  // and mag members): one allocation.
  CalibrationText() { out_.reserve(2048); }
  void field(std::string_view name, const Eigen::Vector3d& v) {
    key(name);
    list(3, [&](int i) { number(v[i]); });
  }
  void field(std::string_view name, const Eigen::Matrix3d& m) {
    key(name);
    list(3, [&](int r) { list(3, [&](int c) { number(m(r, c)); }); });
  }
  void field(std::string_view name, const std::array<bool, 3>& flags) {
    key(name);
    list(3, [&](int i) { boolean(flags[static_cast<std::size_t>(i)]); });
  }
  void field(std::string_view name, bool flag) {
    key(name);
    boolean(flag);
  }
  void field(std::string_view name, std::uint64_t count) {
    key(name);
    out_ += std::to_string(count);
  }
  void field(std::string_view name, double value) {
    key(name);
    number(value);
  }
  void field(std::string_view name, std::string_view text) {
    key(name);
    if (plain_ascii(text)) {
      out_ += '"';
      out_ += text;
      out_ += '"';
    } else {  // escapes, control bytes, UTF-8 (invalid sequences replaced): as nlohmann writes
      out_ += nlohmann::json(text).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    }
  }
  void field(std::string_view name, const std::array<double, 3>& v) {
    key(name);
    list(3, [&](int i) { number(v[static_cast<std::size_t>(i)]); });
  }
  void field(std::string_view name, const std::vector<Need>& needs) {
    key(name);
    list(static_cast<int>(needs.size()), [&](int i) {
      const Need& need = needs[static_cast<std::size_t>(i)];
      first_ = true;
      field("code", need.code);
      field("text", need.text);
      out_ += '}';
      first_ = false;
    });
  }
  // A nested object under `name`: `write_members` writes its fields through this writer, in
  // sorted order.
  template <typename WriteMembers>
  void object(std::string_view name, const WriteMembers& write_members) {
    key(name);
    first_ = true;
    write_members();
    out_ += first_ ? "{}" : "}";
    first_ = false;
  }
  std::string finish() && {
    out_ += '}';
    return std::move(out_);
  }

 private:
  void key(std::string_view name) {
    out_ += first_ ? '{' : ',';
    first_ = false;
    out_ += '"';
    out_ += name;
    out_.append("\":", 2);
  }
  template <typename WriteElement>
  void list(int count, const WriteElement& write_element) {
    out_ += '[';
    for (int i = 0; i < count; ++i) {
      if (i > 0) out_ += ',';
      write_element(i);
    }
    out_ += ']';
  }
  void number(double value) {
    char buffer[32];
    const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, finite_or_zero(value));
    const std::string_view text(buffer, ec == std::errc() ? static_cast<std::size_t>(end - buffer) : 0);
    out_ += text;
    const auto fraction_or_exponent = [](char c) { return c == '.' || c == 'e'; };
    if (std::none_of(text.begin(), text.end(), fraction_or_exponent)) out_.append(".0", 2);
  }
  void boolean(bool value) { out_ += value ? "true" : "false"; }
  // Printable ASCII without '"' or '\\': written inside quotes as it is.
  static bool plain_ascii(std::string_view text) {
    return std::all_of(text.begin(), text.end(), [](char c) {
      return c >= 0x20 && c < 0x7f && c != '"' && c != '\\';
    });
  }

  std::string out_;
  bool first_ = true;
};

// The same members as an nlohmann::json object, for documents that embed the calibration (the
// state file) or hand it on as a value (DaemonApi::call): built directly, not parsed back from
// the text.
class CalibrationObject {
 public:
  template <typename Value>
  void field(std::string_view name, const Value& value) {
    (*current_)[std::string(name)] = json_of(value);
  }
  template <typename WriteMembers>
  void object(std::string_view name, const WriteMembers& write_members) {
    nlohmann::json* const outer = current_;
    nlohmann::json& inner = (*outer)[std::string(name)] = nlohmann::json::object();
    current_ = &inner;
    write_members();
    current_ = outer;
  }
  nlohmann::json finish() && { return std::move(root_); }

 private:
  static nlohmann::json json_of(double value) { return finite_or_zero(value); }
  static nlohmann::json json_of(bool flag) { return flag; }
  static nlohmann::json json_of(std::uint64_t count) { return count; }
  static nlohmann::json json_of(std::string_view text) { return std::string(text); }
  static nlohmann::json json_of(const Eigen::Vector3d& v) {
    return {finite_or_zero(v[0]), finite_or_zero(v[1]), finite_or_zero(v[2])};
  }
  static nlohmann::json json_of(const std::array<double, 3>& v) {
    return {finite_or_zero(v[0]), finite_or_zero(v[1]), finite_or_zero(v[2])};
  }
  static nlohmann::json json_of(const std::array<bool, 3>& flags) {
    return {flags[0], flags[1], flags[2]};
  }
  static nlohmann::json json_of(const Eigen::Matrix3d& m) {
    nlohmann::json rows = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) rows.push_back(json_of(Eigen::Vector3d(m.row(r).transpose())));
    return rows;
  }
  static nlohmann::json json_of(const std::vector<Need>& needs) {
    nlohmann::json list = nlohmann::json::array();
    for (const Need& need : needs) list.push_back({{"code", need.code}, {"text", need.text}});
    return list;
  }

  nlohmann::json root_ = nlohmann::json::object();
  nlohmann::json* current_ = &root_;
};

// The readers name a key inside a nested object by its path: "accel.bias_mps2".
[[noreturn]] void malformed(const std::string& where, const char* key, const char* what) {
  throw InputError("calibration: key '" + where + key + "' " + what);
}

Eigen::Vector3d vector_from(const nlohmann::json& object, const char* key,
                            const std::string& where = "") {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_array() || it->size() != 3)
    malformed(where, key, "must be an array of 3 numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!(*it)[i].is_number()) malformed(where, key, "must hold numbers");
    v[i] = (*it)[i].get<double>();
  }
  return v;
}

Eigen::Matrix3d matrix_from(const nlohmann::json& object, const char* key,
                            const std::string& where = "") {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_array() || it->size() != 3)
    malformed(where, key, "must be 3×3");
  const auto& m = *it;
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r) {
    if (!m[r].is_array() || m[r].size() != 3) malformed(where, key, "must be 3×3");
    for (int col = 0; col < 3; ++col) {
      if (!m[r][col].is_number()) malformed(where, key, "must hold numbers");
      out(r, col) = m[r][col].get<double>();
    }
  }
  return out;
}

// "matrix" when present, else the diagonal "scale".
Eigen::Matrix3d matrix_or_scale(const nlohmann::json& object, const std::string& where = "") {
  if (object.contains("matrix")) return matrix_from(object, "matrix", where);
  return vector_from(object, "scale", where).asDiagonal();
}

// Absent: all false.
std::array<bool, 3> flags_from(const nlohmann::json& object, const char* key,
                               const std::string& where = "") {
  std::array<bool, 3> flags{false, false, false};
  const auto it = object.find(key);
  if (it == object.end()) return flags;
  if (!it->is_array() || it->size() != 3) malformed(where, key, "must be an array of 3 booleans");
  for (std::size_t i = 0; i < 3; ++i) {
    if (!(*it)[i].is_boolean()) malformed(where, key, "must be an array of 3 booleans");
    flags[i] = (*it)[i].get<bool>();
  }
  return flags;
}

// The nested object `key` (required once its model is not none).
const nlohmann::json& object_from(const nlohmann::json& object, const char* key) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_object()) malformed("", key, "must be an object");
  return *it;
}

template <typename Model, typename Parse>
Model model_from(const nlohmann::json& object, const char* key, const char* fallback,
                 Parse parse) {
  const auto it = object.find(key);
  std::string text = fallback;
  if (it != object.end()) text = it->is_string() ? it->get<std::string>() : "";
  const auto model = parse(text);
  if (!model) malformed("", key, "has an unknown value");
  return *model;
}

template <typename Writer>
void write_accel(Writer& t, const AccelCalibration& a, AccelModel model) {
  t.field("bias_mps2", a.bias_mps2);
  t.field("bias_sigma_mps2", a.bias_sigma_mps2);
  t.field("matrix", a.matrix);
  if (model == AccelModel::full) t.field("matrix_sigma", a.matrix_sigma);
  t.field("observable", a.observable);
  t.field("scale", a.scale());
  t.field("scale_sigma", a.scale_sigma);
}

template <typename Writer>
void write_mag(Writer& t, const MagCalibration& m, MagModel model) {
  t.field("field_uT", m.field_uT);
  t.field("hard_iron_sigma_uT", m.hard_iron_sigma_uT);
  t.field("hard_iron_uT", m.hard_iron_uT);
  t.field("observable", m.observable);
  t.field("soft_iron", m.soft_iron);
  if (model == MagModel::soft_iron) t.field("soft_iron_sigma", m.soft_iron_sigma);
}

template <typename Writer>
void write_coverage(Writer& t, const Coverage& c) {
  t.field("field_disturbed", c.field_disturbed);
  if (c.field_estimated) t.field("field_sphere", c.field_sphere);
  t.field("rotation_rad", c.rotation_rad);
  t.field("since_rest_s", c.since_rest_s);
  t.field("static_poses", static_cast<std::uint64_t>(c.static_poses));
}

// The kinds in their names' sorted order, as the object's keys are written.
constexpr std::array<ParameterKind, kParameterKinds> kKindsByName{
    ParameterKind::accel_misalignment, ParameterKind::accel_offset, ParameterKind::accel_scale,
    ParameterKind::gyro_misalignment,  ParameterKind::gyro_offset,  ParameterKind::gyro_scale,
    ParameterKind::hard_iron,          ParameterKind::soft_iron};

template <typename Writer>
void write_progress(Writer& t, const Progress& p) {
  for (ParameterKind kind : kKindsByName) {
    const auto k = static_cast<std::size_t>(kind);
    if (p.estimated[k]) t.field(to_string(kind), p.value[k]);
  }
}

template <typename Writer>
void write_thermal(Writer& t, const ThermalCalibration& thermal) {
  t.field("observable", thermal.observable);
  t.field("offset_slope_radps_per_degC", thermal.offset_slope_radps_per_degC);
  t.field("offset_slope_sigma_radps_per_degC", thermal.offset_slope_sigma_radps_per_degC);
  t.field("rest_max_degC", thermal.rest_max_degC);
  t.field("rest_min_degC", thermal.rest_min_degC);
  t.field("temperature_degC", thermal.temperature_degC);
}

double number_from(const nlohmann::json& object, const char* key, const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number()) malformed(where, key, "must be a number");
  return it->get<double>();
}

ThermalCalibration thermal_from(const nlohmann::json& object) {
  const std::string where = "thermal.";
  ThermalCalibration thermal;
  thermal.temperature_degC = number_from(object, "temperature_degC", where);
  thermal.offset_slope_radps_per_degC = vector_from(object, "offset_slope_radps_per_degC", where);
  thermal.offset_slope_sigma_radps_per_degC = vector_from(object, "offset_slope_sigma_radps_per_degC", where);
  thermal.rest_min_degC = number_from(object, "rest_min_degC", where);
  thermal.rest_max_degC = number_from(object, "rest_max_degC", where);
  thermal.observable = flags_from(object, "observable", where);
  return thermal;
}

AccelCalibration accel_from(const nlohmann::json& object, AccelModel model) {
  const std::string where = "accel.";
  AccelCalibration a;
  a.bias_mps2 = vector_from(object, "bias_mps2", where);
  a.bias_sigma_mps2 = vector_from(object, "bias_sigma_mps2", where);
  a.matrix = matrix_or_scale(object, where);
  if (model == AccelModel::full) a.matrix_sigma = matrix_from(object, "matrix_sigma", where);
  a.scale_sigma = vector_from(object, "scale_sigma", where);
  a.observable = flags_from(object, "observable", where);
  return a;
}

MagCalibration mag_from(const nlohmann::json& object, MagModel model) {
  const std::string where = "mag.";
  MagCalibration m;
  const auto field = object.find("field_uT");
  if (field == object.end() || !field->is_number())
    malformed(where, "field_uT", "must be a number");
  m.field_uT = field->get<double>();
  m.hard_iron_uT = vector_from(object, "hard_iron_uT", where);
  m.hard_iron_sigma_uT = vector_from(object, "hard_iron_sigma_uT", where);
  m.soft_iron = matrix_from(object, "soft_iron", where);
  if (model == MagModel::soft_iron) m.soft_iron_sigma = matrix_from(object, "soft_iron_sigma", where);
  m.observable = flags_from(object, "observable", where);
  return m;
}

Coverage coverage_from(const nlohmann::json& object) {
  const std::string where = "coverage.";
  Coverage c;
  c.rotation_rad = vector_from(object, "rotation_rad", where);
  c.since_rest_s = number_from(object, "since_rest_s", where);
  const double poses = number_from(object, "static_poses", where);
  if (poses < 0.0 || poses != std::floor(poses)) malformed(where, "static_poses", "must be a count");
  c.static_poses = static_cast<std::size_t>(poses);
  const auto disturbed = object.find("field_disturbed");
  if (disturbed != object.end()) {
    if (!disturbed->is_boolean()) malformed(where, "field_disturbed", "must be true or false");
    c.field_disturbed = disturbed->get<bool>();
  }
  c.field_estimated = object.contains("field_sphere");
  if (c.field_estimated) c.field_sphere = number_from(object, "field_sphere", where);
  return c;
}

Progress progress_from(const nlohmann::json& object) {
  Progress p;
  for (ParameterKind kind : kKindsByName) {
    const std::string name(to_string(kind));
    if (!object.contains(name)) continue;
    const auto k = static_cast<std::size_t>(kind);
    p.estimated[k] = true;
    const Eigen::Vector3d v = vector_from(object, name.c_str(), "progress.");
    for (std::size_t i = 0; i < 3; ++i) p.value[k][i] = v[static_cast<int>(i)];
  }
  return p;
}

std::vector<Need> needs_from(const nlohmann::json& list) {
  if (!list.is_array()) malformed("", "needs", "must be an array");
  std::vector<Need> needs;
  for (const auto& item : list) {
    if (!item.is_object() || !item.contains("code") || !item["code"].is_string() || !item.contains("text") ||
        !item["text"].is_string())
      malformed("", "needs", "must hold objects with a string code and text");
    needs.push_back(Need{item["code"].get<std::string>(), item["text"].get<std::string>()});
  }
  return needs;
}

}  // namespace

std::string_view to_string(ParameterKind kind) {
  switch (kind) {
    case ParameterKind::gyro_scale: return "gyro_scale";
    case ParameterKind::gyro_misalignment: return "gyro_misalignment";
    case ParameterKind::gyro_offset: return "gyro_offset";
    case ParameterKind::accel_offset: return "accel_offset";
    case ParameterKind::accel_scale: return "accel_scale";
    case ParameterKind::accel_misalignment: return "accel_misalignment";
    case ParameterKind::hard_iron: return "hard_iron";
    case ParameterKind::soft_iron: return "soft_iron";
  }
  return "gyro_scale";
}

Eigen::Vector3d Calibration::bias_at(double temperature_degC) const {
  if (!has_thermal) return bias_radps;
  return bias_radps + thermal.offset_slope_radps_per_degC * (temperature_degC - thermal.temperature_degC);
}

Eigen::Vector3d Calibration::correct(const Eigen::Vector3d& measured_radps) const {
  return matrix.inverse() * (measured_radps - bias_radps);
}

Eigen::Vector3d Calibration::correct(const Eigen::Vector3d& measured_radps, double temperature_degC) const {
  return matrix.inverse() * (measured_radps - bias_at(temperature_degC));
}

Eigen::Vector3d AccelCalibration::correct(const Eigen::Vector3d& measured_mps2) const {
  return matrix.inverse() * (measured_mps2 - bias_mps2);
}

Eigen::Vector3d MagCalibration::correct(const Eigen::Vector3d& measured_uT) const {
  return soft_iron.inverse() * (measured_uT - hard_iron_uT);
}

namespace {

template <typename Writer>
void write_calibration(Writer& t, const Calibration& c) {  // keys in sorted order
  if (c.accel_model != AccelModel::none) t.object("accel", [&] { write_accel(t, c.accel, c.accel_model); });
  t.field("accel_model", to_string(c.accel_model));
  t.field("bias_radps", c.bias_radps);
  t.field("bias_sigma_radps", c.bias_sigma_radps);
  t.field("converged", c.converged);
  t.object("coverage", [&] { write_coverage(t, c.coverage); });
  t.field("device", c.device);
  if (c.eta_s) t.field("eta_s", *c.eta_s);
  if (c.mag_model != MagModel::none) t.object("mag", [&] { write_mag(t, c.mag, c.mag_model); });
  t.field("mag_model", to_string(c.mag_model));
  t.field("matrix", c.matrix);
  if (c.model == GyroModel::full) t.field("matrix_sigma", c.matrix_sigma);
  t.field("method", to_string(c.method));
  t.field("model", to_string(c.model));
  t.field("needs", c.needs);
  t.field("observable", c.observable);
  t.object("progress", [&] { write_progress(t, c.progress); });
  t.field("reference", to_string(c.reference));
  t.field("samples", c.samples);
  t.field("scale", Eigen::Vector3d(c.matrix.diagonal()));
  t.field("scale_sigma", c.scale_sigma);
  if (c.has_thermal) t.object("thermal", [&] { write_thermal(t, c.thermal); });
  t.field("time_s", c.time_s);
  t.field("updates", c.updates);
}

}  // namespace

std::string to_json_text(const Calibration& c) {
  CalibrationText t;
  write_calibration(t, c);
  return std::move(t).finish();
}

nlohmann::json to_json(const Calibration& c) {
  CalibrationObject o;
  write_calibration(o, c);
  return std::move(o).finish();
}

Calibration calibration_from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw InputError("calibration: not a JSON object");
  Calibration c;
  c.device = j.value("device", std::string("imu0"));
  if (auto m = parse_method(j.value("method", std::string("robust")))) c.method = *m;
  else throw InputError("calibration: key 'method' has an unknown value");
  if (auto m = parse_model(j.value("model", std::string("scale_bias")))) c.model = *m;
  else throw InputError("calibration: key 'model' has an unknown value");
  if (auto r = parse_reference(j.value("reference", std::string("attitude")))) c.reference = *r;
  else throw InputError("calibration: key 'reference' has an unknown value");
  c.accel_model = model_from<AccelModel>(j, "accel_model", "none", parse_accel_model);
  c.mag_model = model_from<MagModel>(j, "mag_model", "none", parse_mag_model);
  c.bias_radps = vector_from(j, "bias_radps");
  c.scale_sigma = vector_from(j, "scale_sigma");
  c.bias_sigma_radps = vector_from(j, "bias_sigma_radps");
  c.matrix = matrix_or_scale(j);
  c.observable = flags_from(j, "observable");
  if (c.accel_model != AccelModel::none) c.accel = accel_from(object_from(j, "accel"), c.accel_model);
  if (c.mag_model != MagModel::none) c.mag = mag_from(object_from(j, "mag"), c.mag_model);
  if (j.contains("thermal")) {
    c.has_thermal = true;
    c.thermal = thermal_from(object_from(j, "thermal"));
  }
  c.converged = j.value("converged", false);
  if (j.contains("coverage")) c.coverage = coverage_from(object_from(j, "coverage"));
  if (j.contains("progress")) c.progress = progress_from(object_from(j, "progress"));
  if (j.contains("needs")) c.needs = needs_from(j["needs"]);
  if (j.contains("eta_s")) {
    if (!j["eta_s"].is_number()) malformed("", "eta_s", "must be a number");
    c.eta_s = j["eta_s"].get<double>();
  }
  c.samples = j.value("samples", std::uint64_t{0});
  c.updates = j.value("updates", std::uint64_t{0});
  c.time_s = j.value("time_s", 0.0);
  return c;
}

}  // namespace imucal::filter
