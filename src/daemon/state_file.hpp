// Per-device state files in state_dir: what the daemon learned, kept across restarts.
//
//   {"format":"imucald-state","format_version":1,"program_version":"0.1.0",
//    "saved_at_unix_s":1765886400.5,"device":{name, transport, path|match|..., protocol, layout},
//    "calibration":{docs/contracts.md §3 object}}
//
// The covariance kept is the calibration's per-parameter sigmas (its diagonal). Files are
// replaced atomically (io/atomic_file.hpp), so a crash or kill leaves the last complete one.
// Not thread-safe; the daemon calls these on its io thread.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "daemon/daemon_config.hpp"
#include "imucal/filter/calibration.hpp"

namespace imucal::daemon {

std::filesystem::path state_file_path(const std::filesystem::path& state_dir,
                                      const std::string& device_name);

// Throws InputError naming the file when it cannot be written.
void save_state_file(const std::filesystem::path& path, const DeviceConfig& device,
                     const filter::Calibration& calibration);

struct LoadedState {
  enum class Outcome { absent, loaded, set_aside };
  Outcome outcome = Outcome::absent;
  std::optional<filter::Calibration> prior;  // when loaded: sigmas already inflated
  std::string message;  // why it was set aside (names the file), or what was loaded
};

// Removes temporary files that saves interrupted by a crash left in `state_dir`
// (".NAME.json.tmp-XXXXXX"); returns how many. Never throws.
std::size_t remove_interrupted_saves(const std::filesystem::path& state_dir);

// Reads the file as a prior for `device`. A file that does not parse, or that belongs to a
// different device identity, protocol, method or model (gyro, accelerometer or magnetometer),
// is renamed to PATH.corrupt (PATH.corrupt.1, .2, … when that is taken: nothing set aside is
// overwritten) and reported in the outcome; this never throws. So is a symbolic link, a FIFO
// or any other non-regular file, and one over 1 MiB: none of them is read. Sigmas are
// multiplied by sqrt(inflation), so the covariance grows by `inflation`.
LoadedState load_state_file(const std::filesystem::path& path, const DeviceConfig& device,
                            double inflation);

}  // namespace imucal::daemon
