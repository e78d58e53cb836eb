// The truth file written by `imucal sim --truth` and read by tests and tools. Keys:
//   "scenario", "seed", "rate_hz", "duration_s", "samples", "scale":[3],
//   "bias_radps":[3] (at the end of the run), "bias_initial_radps":[3],
//   "bias_rw_radps_per_sqrt_s", "matrix":[[3],[3],[3]] (H, row by row),
//   "noise":{"gyro_radps","accel_mps2","mag_uT"}, "lever_arm_m":[3], "field_uT", "dip_deg",
//   "mag_rate_hz", "jitter_s", "disturbances":[{"start_s","end_s","field_uT":[3] (nav)}],
//   "accel_bias_mps2":[3], "accel_scale":[3], "hard_iron_uT":[3],
//   "soft_iron":[[3],[3],[3]] (Sm, row by row), "nav_frame":"NWU".
// The four accelerometer and magnetometer keys may be absent (read as no error).
#pragma once

#include <string>

#include "sim/sim_truth.hpp"

namespace imucal::sim {

// Writes atomically: a temporary file beside `path`, fsync, rename over `path`.
// Throws imucal::InputError("PATH: cannot write: REASON") when the file cannot be written.
void write_truth_json(const SimTruth& truth, const std::string& path);

// Throws imucal::InputError naming the file (and key) when it cannot be opened or a key is
// missing or of the wrong type. Unknown keys are ignored.
SimTruth read_truth_json(const std::string& path);

}  // namespace imucal::sim
