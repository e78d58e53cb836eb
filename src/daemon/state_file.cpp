#include "daemon/state_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <system_error>

#include "daemon/program_version.hpp"
#include "imucal/core/error.hpp"
#include "io/atomic_file.hpp"

namespace imucal::daemon {
namespace {

constexpr const char* kFormat = "imucald-state";
// A state file is a few kilobytes; anything much larger is not one.
constexpr std::size_t kMaxStateFileBytes = 1 << 20;

// The file's text, or why it cannot be one: opened without following a symbolic link and
// without waiting on a FIFO, and read only when it is a regular file within the size limit.
// `absent` when there is no file at all.
struct StateText {
  bool absent = false;
  std::string text;
  std::string problem;
};

StateText read_state_text(const std::filesystem::path& path) {
  StateText out;
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int error = errno;
    if (error == ENOENT) out.absent = true;
    else if (error == ELOOP) out.problem = "it is a symbolic link";
    else out.problem = "it cannot be opened (" + std::generic_category().message(error) + ")";
    return out;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    out.problem = "it is not a regular file";
  } else if (static_cast<std::uintmax_t>(st.st_size) > kMaxStateFileBytes) {
    out.problem = "it is larger than " + std::to_string(kMaxStateFileBytes >> 20) + " MiB";
  } else {
    char buffer[65536];
    for (;;) {
      const ssize_t n = ::read(fd, buffer, sizeof buffer);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        out.problem = "it cannot be read (" + std::generic_category().message(errno) + ")";
        break;
      }
      if (n == 0) break;
      out.text.append(buffer, static_cast<std::size_t>(n));
      if (out.text.size() > kMaxStateFileBytes) {
        out.problem = "it is larger than " + std::to_string(kMaxStateFileBytes >> 20) + " MiB";
        break;
      }
    }
  }
  ::close(fd);
  return out;
}

// PATH.corrupt, or PATH.corrupt.N with the first N not taken: a file set aside is never
// overwritten by the next one. Empty when a thousand are taken.
std::filesystem::path free_aside_path(const std::filesystem::path& path) {
  std::filesystem::path aside = path;
  aside += ".corrupt";
  std::error_code ec;
  for (int n = 1; n <= 1000 && std::filesystem::symlink_status(aside, ec).type() !=
                                   std::filesystem::file_type::not_found;
       ++n) {
    aside = path;
    aside += ".corrupt." + std::to_string(n);
  }
  if (std::filesystem::symlink_status(aside, ec).type() != std::filesystem::file_type::not_found) return {};
  return aside;
}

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
  const StateText text = read_state_text(path);
  if (text.absent) return out;  // no state yet

  std::string problem = text.problem;
  if (problem.empty()) {
    try {
      const nlohmann::json document = nlohmann::json::parse(text.text);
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
  }

  const std::filesystem::path aside = free_aside_path(path);
  std::error_code ec = std::make_error_code(std::errc::file_exists);
  if (!aside.empty()) std::filesystem::rename(path, aside, ec);
  out.outcome = LoadedState::Outcome::set_aside;
  out.message = path.string() + ": ignored, " + problem +
                (ec ? "; could not be moved aside: " + ec.message() : "; kept as " + aside.string());
  return out;
}

}  // namespace imucal::daemon
