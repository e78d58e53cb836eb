// `imucalctl export` and `imucalctl apply`: a device's calibration as its autopilot's own
// parameters (docs/autopilot_parameters.md).
//
//   export DEVICE --format px4|ardupilot|json [--params FILE] [--instance N] [-o FILE]
//       px4: a QGroundControl .params file; ardupilot: a Mission Planner .param file; json: the
//       calibration object itself. The current parameters come from FILE (as the ground station
//       saved them), else from the autopilot, as the daemon read them. What the autopilot cannot
//       hold is said on stderr and in the file's comment. Written atomically (stdout without -o).
//   apply DEVICE
//       asks the daemon to set them on the autopilot (devices[].allow_apply), then follows the
//       confirmations in `status` until every parameter is confirmed, refused or unanswered.
#pragma once

#include <optional>
#include <string>

#include "imucal/client.hpp"

namespace imucal::ctl {

struct ExportOptions {
  std::string device;
  std::string format;                  // px4, ardupilot, json
  std::optional<std::string> params;   // the current parameters' file
  std::optional<int> instance;         // the autopilot's IMU; default: the daemon's
  std::optional<std::string> output;   // the file to write; stdout when empty
};

// Exit code 0; throws InputError (exit 1) for what cannot be exported, ConfigError for options.
int run_export(client::Client& client, const ExportOptions& options);

// 0 when every parameter was confirmed; 1 (InputError) otherwise.
int run_apply(client::Client& client, const std::string& device, bool json);

}  // namespace imucal::ctl
