#include "imucal/daemon/state_file.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <system_error>

#include "imucal/daemon/program_version.hpp"
#include "imucal/core/error.hpp"
#include "imucal/io/atomic_file.hpp"

namespace imucal::daemon {
namespace {

constexpr const char* kFormat = "imucald-state";
constexpr int kFormatVersion = 1;

// The parts of a device's configuration that say which physical sensor a state belongs to.
nlohmann::json identity(const DeviceConfig& device) {
  nlohmann::json id = device_summary(device);
  id.erase("fd");  // an inherited descriptor number says nothing about the sensor
  return id;
}

std::string why_mismatched(const nlohmann::json& document, const DeviceConfig& device,
                           const filter::Calibration& stored) {
  if (document.value("device", nlohmann::json()) != identity(device))
    return "it was saved for another device configuration";
  if (stored.method != device.filter.method) return "it was saved by another method";
  if (stored.model != device.filter.model) return "it was saved with another model";
  // a model the filter grew itself (the scale factors, the soft iron found) belongs to the state
  if (stored.accel_model != device.filter.accel_model &&
      !filter::grown_from(device.filter.accel_model, stored.accel_model))
    return "it was saved with another accelerometer model";
  if (stored.mag_model != device.filter.mag_model && !filter::grown_from(device.filter.mag_model, stored.mag_model))
    return "it was saved with another magnetometer model";
  return "";
}

}  // namespace

std::filesystem::path state_file_path(const std::filesystem::path& state_dir,
                                      const std::string& device_name) {
  return state_dir / (device_name + ".json");
}

void save_state_file(const std::filesystem::path& path, const DeviceConfig& device,
                     const filter::Calibration& calibration) {
  const double now_s = std::chrono::duration<double>(
                           std::chrono::system_clock::now().time_since_epoch())
                           .count();
  const nlohmann::json document = {{"format", kFormat},
                                   {"format_version", kFormatVersion},
                                   {"program_version", std::string(program_version())},
                                   {"saved_at_unix_s", now_s},
                                   {"device", identity(device)},
                                   {"calibration", filter::to_json(calibration)}};
  io::write_file_atomically(path, document.dump(2) + "\n", 0640);
}

std::size_t remove_interrupted_saves(const std::filesystem::path& state_dir) {
  std::size_t removed = 0;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(state_dir, ec)) {
    const std::string name = entry.path().filename().string();
    const bool temporary = name.size() > 1 && name.front() == '.' &&
                           name.find(".json.tmp-") != std::string::npos;
    std::error_code ignored;
    if (temporary && std::filesystem::remove(entry.path(), ignored)) ++removed;
  }
  return removed;
}

LoadedState load_state_file(const std::filesystem::path& path, const DeviceConfig& device,
                            double inflation) {
  LoadedState out;
  std::ifstream in(path, std::ios::binary);
  if (!in) return out;  // no state yet
  std::stringstream text;
  text << in.rdbuf();

  std::string problem;
  try {
    const nlohmann::json document = nlohmann::json::parse(text.str());
    if (!document.is_object() || document.value("format", "") != kFormat)
      problem = "it is not an imucald state file";
    else if (document.value("format_version", 0) != kFormatVersion)
      problem = "its format version is not " + std::to_string(kFormatVersion);
    else {
      filter::Calibration prior = filter::calibration_from_json(document.at("calibration"));
      problem = why_mismatched(document, device, prior);
      const bool finite = prior.matrix.allFinite() && prior.bias_radps.allFinite() &&
                          prior.scale_sigma.allFinite() && prior.bias_sigma_radps.allFinite() &&
                          prior.accel.matrix.allFinite() && prior.accel.bias_mps2.allFinite() &&
                          prior.accel.scale_sigma.allFinite() && prior.accel.matrix_sigma.allFinite() &&
                          prior.accel.bias_sigma_mps2.allFinite() &&
                          prior.mag.hard_iron_uT.allFinite() &&
                          prior.mag.hard_iron_sigma_uT.allFinite() &&
                          prior.mag.soft_iron.allFinite() && std::isfinite(prior.mag.field_uT);
      if (problem.empty() && !finite) problem = "it holds non-finite numbers";
      if (problem.empty()) {
        const double factor = std::sqrt(inflation);
        prior.scale_sigma *= factor;
        prior.bias_sigma_radps *= factor;
        prior.matrix_sigma *= factor;
        prior.accel.scale_sigma *= factor;
        prior.accel.matrix_sigma *= factor;
        prior.accel.bias_sigma_mps2 *= factor;
        prior.mag.hard_iron_sigma_uT *= factor;
        prior.device = device.name;
        out.outcome = LoadedState::Outcome::loaded;
        out.prior = prior;
        out.message = path.string() + ": loaded as the prior (sigmas ×" +
                      std::to_string(factor).substr(0, 5) + ")";
        return out;
      }
    }
  } catch (const nlohmann::json::exception& e) {
    problem = std::string("it does not parse (") + e.what() + ")";
  } catch (const InputError& e) {
    problem = std::string("it does not parse (") + e.what() + ")";
  }

  std::filesystem::path aside = path;
  aside += ".corrupt";
  std::error_code ec;
  std::filesystem::rename(path, aside, ec);
  out.outcome = LoadedState::Outcome::set_aside;
  out.message = path.string() + ": ignored, " + problem +
                (ec ? "; could not be moved aside: " + ec.message() : "; kept as " + aside.string());
  return out;
}

}  // namespace imucal::daemon
