#include "views.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <optional>

#include "core/units.hpp"
#include "guidance_view.hpp"
#include "json_fields.hpp"
#include "text_table.hpp"

namespace imucal::ctl {
namespace {

using Json = nlohmann::json;

constexpr const char* kAxes[3] = {"x", "y", "z"};

// "value ± sigma" with `decimals` places; a sign on the value only when `signed_value`.
std::string with_sigma(const std::optional<double>& value, const std::optional<double>& sigma,
                       int decimals, bool signed_value = false) {
  if (!value) return kMissing;
  std::string out = signed_value ? fmt::format("{:+.{}f}", *value, decimals)
                                 : fmt::format("{:.{}f}", *value, decimals);
  if (sigma) out += fmt::format(" ± {:.{}f}", std::abs(*sigma), decimals);
  return out;
}

std::string flag(const Json& object, const char* key, std::size_t i) {
  const auto it = object.is_object() ? object.find(key) : object.end();
  if (it == object.end() || !it->is_array() || it->size() <= i || !(*it)[i].is_boolean())
    return kMissing;
  return (*it)[i].get<bool>() ? "yes" : "no";
}

std::string yes_no(const Json& object, const char* key) {
  const auto it = object.is_object() ? object.find(key) : object.end();
  if (it == object.end() || !it->is_boolean()) return kMissing;
  return it->get<bool>() ? "yes" : "no";
}

std::string vector_text(const Json& object, const char* key, double scale, int decimals) {
  if (!object.is_object() || !object.contains(key)) return kMissing;
  std::string out = "[";
  for (std::size_t i = 0; i < 3; ++i) {
    const auto v = element(object, key, i, scale);
    if (i > 0) out += ",";
    out += v ? fmt::format("{:.{}f}", *v, decimals) : kMissing;
  }
  return out + "]";
}

std::string duration_text(double seconds) {
  if (seconds < 60.0) return fmt::format("{:.1f} s", seconds);
  const auto total = static_cast<long long>(seconds);
  if (total < 3600) return fmt::format("{} min {:02} s", total / 60, total % 60);
  if (total < 86400) return fmt::format("{} h {:02} min", total / 3600, total % 3600 / 60);
  return fmt::format("{} d {:02} h", total / 86400, total % 86400 / 3600);
}

std::string source_of(const Json& device) {
  if (device.contains("path")) return text(device, "path");
  if (device.contains("interface")) return text(device, "interface");
  const Json& match = member(device, "match");
  if (!match.is_object()) return kMissing;
  // The USB identity first, in the order people read it, then anything else.
  static const std::string kOrder[] = {"vid", "pid", "serial", "description"};
  std::string out;
  const auto add = [&out](const std::string& key, const Json& value) {
    if (!out.empty()) out += " ";
    out += key + "=" + (value.is_string() ? value.get<std::string>() : value.dump());
  };
  for (const std::string& key : kOrder) {
    if (match.contains(key)) add(key, match[key]);
  }
  for (const auto& [key, value] : match.items()) {
    if (std::find(std::begin(kOrder), std::end(kOrder), key) == std::end(kOrder)) add(key, value);
  }
  return out.empty() ? kMissing : out;
}

// A 3×3 matrix row by row, each element "value ± sigma" when `sigma` holds one.
std::string matrix_rows(const Json& matrix, const Json& sigma, const std::string& indent) {
  std::string out;
  for (std::size_t r = 0; r < 3; ++r) {
    std::string row = indent + " ";
    for (std::size_t k = 0; k < 3; ++k) {
      const Json& m = matrix.is_array() && matrix.size() > r ? matrix[r] : Json();
      const Json& s = sigma.is_array() && sigma.size() > r ? sigma[r] : Json();
      const std::optional<double> v =
          m.is_array() && m.size() > k && m[k].is_number() ? std::optional(m[k].get<double>())
                                                           : std::nullopt;
      const std::optional<double> e =
          s.is_array() && s.size() > k && s[k].is_number() ? std::optional(s[k].get<double>())
                                                           : std::nullopt;
      row += " " + with_sigma(v, e, 6, true);
    }
    out += row + "\n";
  }
  return out;
}

// The accelerometer's offsets and scale factors, when the calibration estimates them.
std::string accel_axes(const Json& c, const std::string& indent) {
  const Json& accel = member(c, "accel");
  if (!accel.is_object()) return "";
  TextTable table({"axis", "offset (m/s²)", "scale", "observable"});
  for (std::size_t i = 0; i < 3; ++i) {
    table.add_row({kAxes[i],
                   with_sigma(element(accel, "bias_mps2", i), element(accel, "bias_sigma_mps2", i),
                              4, true),
                   with_sigma(element(accel, "scale", i), element(accel, "scale_sigma", i), 6),
                   flag(accel, "observable", i)});
  }
  std::string out = indent + "accel (" + text(c, "accel_model") + "):\n" + table.render(indent);
  if (text(c, "accel_model") == "full")
    out += indent + "matrix Sa:\n" + matrix_rows(member(accel, "matrix"), Json(), indent);
  return out;
}

// The magnetometer's hard iron and the field it measures, when the calibration estimates them.
std::string mag_axes(const Json& c, const std::string& indent) {
  const Json& mag = member(c, "mag");
  if (!mag.is_object()) return "";
  TextTable table({"axis", "hard iron (µT)", "observable"});
  for (std::size_t i = 0; i < 3; ++i) {
    table.add_row({kAxes[i],
                   with_sigma(element(mag, "hard_iron_uT", i),
                              element(mag, "hard_iron_sigma_uT", i), 2, true),
                   flag(mag, "observable", i)});
  }
  std::string out = indent + "mag (" + text(c, "mag_model") + "), field " +
                    fixed(mag, "field_uT", 2) + " µT:\n" + table.render(indent);
  if (text(c, "mag_model") == "soft_iron")
    out += indent + "soft iron:\n" + matrix_rows(member(mag, "soft_iron"), Json(), indent);
  return out;
}

// The gyro offset's change per degree, when the device reports its temperature.
std::string thermal_axes(const Json& c, const std::string& indent) {
  const Json& thermal = member(c, "thermal");
  if (!thermal.is_object()) return "";
  TextTable table({"axis", "offset slope (deg/s/°C)", "observable"});
  for (std::size_t i = 0; i < 3; ++i) {
    table.add_row({kAxes[i],
                   with_sigma(element(thermal, "offset_slope_radps_per_degC", i, units::kDegPerRad),
                              element(thermal, "offset_slope_sigma_radps_per_degC", i, units::kDegPerRad), 5,
                              true),
                   flag(thermal, "observable", i)});
  }
  return indent + "temperature " + fixed(thermal, "temperature_degC", 2) + " °C, rests " +
         fixed(thermal, "rest_min_degC", 2) + " to " + fixed(thermal, "rest_max_degC", 2) + " °C:\n" +
         table.render(indent);
}

}  // namespace

std::string render_status(const Json& status) {
  std::string out;
  const auto uptime = number(status, "uptime_s");
  out += fmt::format("imucald: up {}, {} client(s)\n", uptime ? duration_text(*uptime) : kMissing,
                     integer(status, "clients"));
  const Json& worker = member(status, "worker");
  out += fmt::format(
      "worker: {} Hz (target {} Hz), {} ticks, {} overruns, jitter p50 {} us, p99 {} us\n",
      fixed(worker, "rate_hz", 2), fixed(worker, "target_rate_hz", 0), integer(worker, "ticks"),
      integer(worker, "overruns"), fixed(worker, "jitter_p50_us", 0),
      fixed(worker, "jitter_p99_us", 0));
  const Json& devices = member(status, "devices");
  if (!devices.is_array() || devices.empty()) return out + "no devices\n";
  TextTable table({"DEVICE", "TRANSPORT", "PROTOCOL", "STATE", "GYRO Hz", "ACCEL Hz", "MAG Hz",
                   "FRAMES", "BYTES", "DECODE ERRORS", "DROPPED", "RECONNECTS"});
  std::string errors;
  for (const Json& d : devices) {
    const Json& rates = member(d, "rates_hz");
    const Json& counters = member(d, "counters");
    table.add_row({text(d, "name"), text(d, "transport"), text(d, "protocol"), text(d, "state"),
                   fixed(rates, "gyro", 1), fixed(rates, "accel", 1), fixed(rates, "mag", 1),
                   integer(counters, "frames"), integer(counters, "bytes"),
                   integer(counters, "decode_errors"), integer(counters, "dropped"),
                   integer(d, "reconnects")});
    if (d.is_object() && d.contains("last_error"))
      errors += fmt::format("{}: last error: {}\n", text(d, "name"), text(d, "last_error"));
  }
  return out + "\n" + table.render() + errors;
}

std::string render_devices(const Json& devices) {
  if (!devices.is_array() || devices.empty()) return "no devices configured\n";
  TextTable table({"NAME", "TRANSPORT", "SOURCE", "PROTOCOL", "LAYOUT"});
  for (const Json& d : devices) {
    table.add_row({text(d, "name"), text(d, "transport"), source_of(d), text(d, "protocol"),
                   text(d, "layout")});
  }
  return table.render();
}

std::string calibration_header(const Json& c, bool with_device) {
  const bool converged = member(c, "converged").is_boolean() && c["converged"].get<bool>();
  return fmt::format("{}{} / {} / {}  {}  ({} samples, {} updates, {} s)\n",
                     with_device ? text(c, "device") + "  " : "", text(c, "method"),
                     text(c, "model"), text(c, "reference"),
                     converged ? "converged" : "not converged", integer(c, "samples"),
                     integer(c, "updates"), fixed(c, "time_s", 1));
}

std::string calibration_axes(const Json& c, const std::string& indent) {
  TextTable table({"axis", "scale", "bias (deg/s)", "observable"});
  for (std::size_t i = 0; i < 3; ++i) {
    table.add_row({kAxes[i],
                   with_sigma(element(c, "scale", i), element(c, "scale_sigma", i), 6),
                   with_sigma(element(c, "bias_radps", i, units::kDegPerRad),
                              element(c, "bias_sigma_radps", i, units::kDegPerRad), 4, true),
                   flag(c, "observable", i)});
  }
  std::string out = table.render(indent);
  if (text(c, "model") == "full")
    out += indent + "matrix H:\n" +
           matrix_rows(member(c, "matrix"), member(c, "matrix_sigma"), indent);
  return out + thermal_axes(c, indent) + accel_axes(c, indent) + mag_axes(c, indent);
}

std::string render_calibration(const Json& calibration) {
  if (calibration.is_array()) {
    if (calibration.empty()) return "no devices\n";
    std::string out;
    for (const Json& c : calibration) {
      if (!out.empty()) out += "\n";
      out += render_calibration(c);
    }
    return out;
  }
  return calibration_header(calibration, true) + calibration_axes(calibration, "  ") +
         calibration_guidance(calibration, "  ");
}

std::string render_version(const Json& version) {
  return fmt::format("{} {} (api {})\nimucalctl {}\n", text(version, "name"),
                     text(version, "version"), integer(version, "api"), IMUCAL_VERSION);
}

std::string render_save(const Json& save) {
  const Json& files = member(save, "files");
  if (!files.is_array() || files.empty()) return "nothing saved\n";
  std::string out;
  for (const Json& f : files) out += "saved " + (f.is_string() ? f.get<std::string>() : f.dump()) + "\n";
  return out;
}

std::string render_reset(const Json& reset) { return "reset " + text(reset, "reset") + "\n"; }

std::string device_rates(const Json& d) {
  const Json& rates = member(d, "rates_hz");
  const Json& counters = member(d, "counters");
  std::string out = fmt::format("{}  gyro {} Hz  accel {} Hz  mag {} Hz\n  dropped {}  decode errors {}",
                                text(d, "state"), fixed(rates, "gyro", 1), fixed(rates, "accel", 1),
                                fixed(rates, "mag", 1), integer(counters, "dropped"),
                                integer(counters, "decode_errors"));
  if (d.is_object() && d.contains("last_error")) out += "  last error: " + text(d, "last_error");
  return out;
}

std::string calibration_line(const Json& c) {
  std::string observable;
  for (std::size_t i = 0; i < 3; ++i) observable += flag(c, "observable", i) == "yes" ? "y" : "n";
  std::string out = fmt::format(
      "{} calibration time_s={} scale={} scale_sigma={} bias_dps={} bias_sigma_dps={} "
      "observable={} converged={} samples={}",
      text(c, "device"), fixed(c, "time_s", 2), vector_text(c, "scale", 1.0, 6),
      vector_text(c, "scale_sigma", 1.0, 6), vector_text(c, "bias_radps", units::kDegPerRad, 4),
      vector_text(c, "bias_sigma_radps", units::kDegPerRad, 4), observable,
      yes_no(c, "converged"), integer(c, "samples"));
  out += guidance_fields(c);
  const Json& accel = member(c, "accel");
  if (accel.is_object())
    out += fmt::format(
        " accel_bias_mps2={} accel_bias_sigma_mps2={} accel_scale={} accel_scale_sigma={}",
        vector_text(accel, "bias_mps2", 1.0, 4), vector_text(accel, "bias_sigma_mps2", 1.0, 4),
        vector_text(accel, "scale", 1.0, 6), vector_text(accel, "scale_sigma", 1.0, 6));
  const Json& mag = member(c, "mag");
  if (mag.is_object())
    out += fmt::format(" hard_iron_uT={} hard_iron_sigma_uT={} field_uT={}",
                       vector_text(mag, "hard_iron_uT", 1.0, 2),
                       vector_text(mag, "hard_iron_sigma_uT", 1.0, 2), fixed(mag, "field_uT", 2));
  const Json& thermal = member(c, "thermal");
  if (thermal.is_object())
    out += fmt::format(" temperature_degC={} offset_slope_dps_per_degC={} offset_slope_sigma_dps_per_degC={}",
                       fixed(thermal, "temperature_degC", 2),
                       vector_text(thermal, "offset_slope_radps_per_degC", units::kDegPerRad, 5),
                       vector_text(thermal, "offset_slope_sigma_radps_per_degC", units::kDegPerRad, 5));
  return out;
}

std::string sample_line(const Json& s) {
  std::string out = fmt::format("{} sample t_s={}", text(s, "device"), fixed(s, "t_s", 3));
  if (s.is_object() && s.contains("gyr_radps"))
    out += " gyr_dps=" + vector_text(s, "gyr_radps", units::kDegPerRad, 3);
  if (s.is_object() && s.contains("gyr_calibrated_radps"))
    out += " gyr_calibrated_dps=" + vector_text(s, "gyr_calibrated_radps", units::kDegPerRad, 3);
  if (s.is_object() && s.contains("acc_mps2")) out += " acc_mps2=" + vector_text(s, "acc_mps2", 1.0, 3);
  if (s.is_object() && s.contains("acc_calibrated_mps2"))
    out += " acc_calibrated_mps2=" + vector_text(s, "acc_calibrated_mps2", 1.0, 3);
  if (s.is_object() && s.contains("mag_uT")) out += " mag_uT=" + vector_text(s, "mag_uT", 1.0, 2);
  if (s.is_object() && s.contains("mag_calibrated_uT"))
    out += " mag_calibrated_uT=" + vector_text(s, "mag_calibrated_uT", 1.0, 2);
  return out;
}

std::string status_line(const Json& d) {
  const Json& rates = member(d, "rates_hz");
  const Json& counters = member(d, "counters");
  return fmt::format("{} status state={} gyro_hz={} accel_hz={} mag_hz={} dropped={} decode_errors={}",
                     text(d, "name"), text(d, "state"), fixed(rates, "gyro", 1),
                     fixed(rates, "accel", 1), fixed(rates, "mag", 1), integer(counters, "dropped"),
                     integer(counters, "decode_errors"));
}

}  // namespace imucal::ctl
