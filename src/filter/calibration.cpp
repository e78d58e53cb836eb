#include "imucal/filter/calibration.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string_view>
#include <nlohmann/json.hpp>

#include "imucal/error.hpp"

namespace imucal::filter {
namespace {

double finite_or_zero(double value) { return std::isfinite(value) ? value : 0.0; }

// Compact JSON text written straight out (the calibration object goes with every `calibration`
// reply and notification): keys in nlohmann::json's sorted order, doubles in their shortest
// round-trip form, always with a fraction or an exponent so that they read back as doubles.
class CalibrationText {
 public:
  // A whole object is about 400 bytes (600 with matrix_sigma): one allocation.
  CalibrationText() { out_.reserve(768); }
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

Eigen::Vector3d vector_from(const nlohmann::json& object, const char* key) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_array() || it->size() != 3)
    throw InputError(std::string("calibration: key '") + key + "' must be an array of 3 numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!(*it)[i].is_number())
      throw InputError(std::string("calibration: key '") + key + "' must hold numbers");
    v[i] = (*it)[i].get<double>();
  }
  return v;
}

}  // namespace

Eigen::Vector3d Calibration::correct(const Eigen::Vector3d& measured_radps) const {
  return matrix.inverse() * (measured_radps - bias_radps);
}

std::string to_json_text(const Calibration& c) {
  CalibrationText t;  // keys in sorted order
  t.field("bias_radps", c.bias_radps);
  t.field("bias_sigma_radps", c.bias_sigma_radps);
  t.field("converged", c.converged);
  t.field("device", c.device);
  t.field("matrix", c.matrix);
  if (c.model == GyroModel::full) t.field("matrix_sigma", c.matrix_sigma);
  t.field("method", to_string(c.method));
  t.field("model", to_string(c.model));
  t.field("observable", c.observable);
  t.field("reference", to_string(c.reference));
  t.field("samples", c.samples);
  t.field("scale", Eigen::Vector3d(c.matrix.diagonal()));
  t.field("scale_sigma", c.scale_sigma);
  t.field("time_s", c.time_s);
  t.field("updates", c.updates);
  return std::move(t).finish();
}

nlohmann::json to_json(const Calibration& c) { return nlohmann::json::parse(to_json_text(c)); }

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
  c.bias_radps = vector_from(j, "bias_radps");
  c.scale_sigma = vector_from(j, "scale_sigma");
  c.bias_sigma_radps = vector_from(j, "bias_sigma_radps");
  if (j.contains("matrix")) {
    const auto& m = j["matrix"];
    if (!m.is_array() || m.size() != 3) throw InputError("calibration: key 'matrix' must be 3×3");
    for (int r = 0; r < 3; ++r) {
      if (!m[r].is_array() || m[r].size() != 3)
        throw InputError("calibration: key 'matrix' must be 3×3");
      for (int col = 0; col < 3; ++col) {
        if (!m[r][col].is_number()) throw InputError("calibration: key 'matrix' must hold numbers");
        c.matrix(r, col) = m[r][col].get<double>();
      }
    }
  } else {
    c.matrix = vector_from(j, "scale").asDiagonal();
  }
  if (j.contains("observable") && j["observable"].is_array() && j["observable"].size() == 3)
    for (int i = 0; i < 3; ++i) c.observable[i] = j["observable"][i].get<bool>();
  c.converged = j.value("converged", false);
  c.samples = j.value("samples", std::uint64_t{0});
  c.updates = j.value("updates", std::uint64_t{0});
  c.time_s = j.value("time_s", 0.0);
  return c;
}

}  // namespace imucal::filter
