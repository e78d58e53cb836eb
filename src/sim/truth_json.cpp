#include "sim/truth_json.hpp"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "imucal/core/error.hpp"
#include "io/atomic_file.hpp"

namespace imucal::sim {

namespace {

using nlohmann::json;

// Written in the documented key order; read back through the plain (sorted) json.
using ordered_json = nlohmann::ordered_json;

ordered_json vec_json(const Eigen::Vector3d& v) {
  return ordered_json::array({v[0], v[1], v[2]});
}

// Row by row.
ordered_json matrix_json(const Eigen::Matrix3d& m) {
  ordered_json rows = ordered_json::array();
  for (int row = 0; row < 3; ++row) rows.push_back(vec_json(m.row(row).transpose()));
  return rows;
}

class TruthReader {
 public:
  explicit TruthReader(const std::string& path) : path_(path) {}

  const json& at(const json& object, const std::string& key, const std::string& where) const {
    const auto it = object.find(key);
    if (it == object.end()) fail(where + key, "is missing");
    return *it;
  }

  double number(const json& object, const std::string& key, const std::string& where = "") const {
    const json& v = at(object, key, where);
    if (!v.is_number()) fail(where + key, "must be a number");
    return v.get<double>();
  }

  Eigen::Vector3d vec3(const json& object, const std::string& key,
                       const std::string& where = "") const {
    const json& v = at(object, key, where);
    if (!v.is_array() || v.size() != 3) fail(where + key, "must be an array of 3 numbers");
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i) {
      if (!v[static_cast<std::size_t>(i)].is_number()) {
        fail(where + key, "must be an array of 3 numbers");
      }
      out[i] = v[static_cast<std::size_t>(i)].get<double>();
    }
    return out;
  }

  // Three rows of three numbers.
  Eigen::Matrix3d matrix3(const json& object, const std::string& key) const {
    const json& m = at(object, key, "");
    if (!m.is_array() || m.size() != 3) fail(key, "must be 3 rows of 3 numbers");
    Eigen::Matrix3d out;
    for (std::size_t row = 0; row < 3; ++row) {
      const json holder = {{"row", m[row]}};
      out.row(static_cast<Eigen::Index>(row)) =
          vec3(holder, "row", key + "/" + std::to_string(row) + "/").transpose();
    }
    return out;
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(path_ + ": key \"" + key + "\" " + what);
  }

 private:
  const std::string& path_;
};

}  // namespace

void write_truth_json(const SimTruth& truth, const std::string& path) {
  ordered_json j;
  j["scenario"] = std::string(to_string(truth.scenario));
  j["seed"] = truth.seed;
  j["rate_hz"] = truth.rate_hz;
  j["duration_s"] = truth.duration_s;
  j["samples"] = truth.samples;
  j["scale"] = vec_json(truth.scale);
  j["bias_radps"] = vec_json(truth.bias_radps);
  j["bias_initial_radps"] = vec_json(truth.bias_initial_radps);
  j["bias_rw_radps_per_sqrt_s"] = truth.bias_rw_radps_per_sqrt_s;
  j["matrix"] = matrix_json(truth.matrix);
  j["noise"] = {{"gyro_radps", truth.gyro_noise_radps},
                {"accel_mps2", truth.accel_noise_mps2},
                {"mag_uT", truth.mag_noise_uT}};
  j["lever_arm_m"] = vec_json(truth.lever_arm_m);
  j["field_uT"] = truth.field_uT;
  j["dip_deg"] = truth.dip_deg;
  j["mag_rate_hz"] = truth.mag_rate_hz;
  j["jitter_s"] = truth.jitter_s;
  j["disturbances"] = ordered_json::array();
  for (const DisturbanceEpisode& e : truth.disturbances) {
    j["disturbances"].push_back(
        {{"start_s", e.start_s}, {"end_s", e.end_s}, {"field_uT", vec_json(e.field_nav_uT)}});
  }
  j["accel_bias_mps2"] = vec_json(truth.accel_bias_mps2);
  j["accel_scale"] = vec_json(truth.accel_scale);
  j["hard_iron_uT"] = vec_json(truth.hard_iron_uT);
  j["soft_iron"] = matrix_json(truth.soft_iron);
  if (truth.reports_temperature) {
    j["temperature_initial_degC"] = truth.temperature_initial_degC;
    j["temperature_degC"] = truth.temperature_degC;
    j["bias_per_degC_radps"] = vec_json(truth.bias_per_degC_radps);
  }
  j["nav_frame"] = "NWU";
  const std::string text = j.dump(2) + "\n";

  io::write_file_atomically(path, text);
}

SimTruth read_truth_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the truth file");
  json root;
  try {
    root = json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError(path + ": not valid JSON at byte " + std::to_string(e.byte));
  }
  if (!root.is_object()) throw InputError(path + ": the truth file must hold a JSON object");
  const TruthReader r(path);

  SimTruth t;
  const json& scenario = r.at(root, "scenario", "");
  if (!scenario.is_string()) r.fail("scenario", "must be a string");
  try {
    t.scenario = parse_scenario(scenario.get<std::string>(), "scenario");
  } catch (const ConfigError&) {
    r.fail("scenario", "must be paper, tumble or static");
  }
  const json& seed = r.at(root, "seed", "");
  if (!seed.is_number_unsigned()) r.fail("seed", "must be an unsigned integer");
  t.seed = seed.get<std::uint64_t>();
  t.rate_hz = r.number(root, "rate_hz");
  t.duration_s = r.number(root, "duration_s");
  if (root.contains("samples")) {
    if (!root["samples"].is_number_integer()) r.fail("samples", "must be an integer");
    t.samples = root["samples"].get<std::int64_t>();
  }
  t.scale = r.vec3(root, "scale");
  t.bias_radps = r.vec3(root, "bias_radps");
  t.bias_initial_radps = r.vec3(root, "bias_initial_radps");
  if (root.contains("bias_rw_radps_per_sqrt_s")) {
    t.bias_rw_radps_per_sqrt_s = r.number(root, "bias_rw_radps_per_sqrt_s");
  }
  t.matrix = r.matrix3(root, "matrix");
  const json& noise = r.at(root, "noise", "");
  if (!noise.is_object()) r.fail("noise", "must be an object");
  t.gyro_noise_radps = r.number(noise, "gyro_radps", "noise/");
  t.accel_noise_mps2 = r.number(noise, "accel_mps2", "noise/");
  t.mag_noise_uT = r.number(noise, "mag_uT", "noise/");
  t.lever_arm_m = r.vec3(root, "lever_arm_m");
  t.field_uT = r.number(root, "field_uT");
  t.dip_deg = r.number(root, "dip_deg");
  t.mag_rate_hz = r.number(root, "mag_rate_hz");
  t.jitter_s = r.number(root, "jitter_s");
  const json& episodes = r.at(root, "disturbances", "");
  if (!episodes.is_array()) r.fail("disturbances", "must be an array");
  for (std::size_t i = 0; i < episodes.size(); ++i) {
    const std::string where = "disturbances/" + std::to_string(i) + "/";
    if (!episodes[i].is_object()) r.fail(where, "must be an object");
    DisturbanceEpisode e;
    e.start_s = r.number(episodes[i], "start_s", where);
    e.end_s = r.number(episodes[i], "end_s", where);
    e.field_nav_uT = r.vec3(episodes[i], "field_uT", where);
    t.disturbances.push_back(e);
  }
  // Absent from files written before the accelerometer and magnetometer errors were simulated:
  // those were perfect.
  if (root.contains("accel_bias_mps2")) t.accel_bias_mps2 = r.vec3(root, "accel_bias_mps2");
  if (root.contains("accel_scale")) t.accel_scale = r.vec3(root, "accel_scale");
  if (root.contains("hard_iron_uT")) t.hard_iron_uT = r.vec3(root, "hard_iron_uT");
  if (root.contains("soft_iron")) t.soft_iron = r.matrix3(root, "soft_iron");
  if (root.contains("temperature_degC")) {
    t.reports_temperature = true;
    t.temperature_initial_degC = r.number(root, "temperature_initial_degC");
    t.temperature_degC = r.number(root, "temperature_degC");
    t.bias_per_degC_radps = r.vec3(root, "bias_per_degC_radps");
  }
  return t;
}

}  // namespace imucal::sim
