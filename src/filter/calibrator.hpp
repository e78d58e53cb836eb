// A calibrator consumes worker ticks and maintains a calibration estimate. One per device;
// not thread-safe (the worker thread owns it). step() never throws and never allocates.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "imucal/filter/calibration.hpp"
#include "imucal/filter/filter_options.hpp"
#include "core/tick.hpp"

namespace imucal::filter {

// What a calibrator has done with its input, for `status` and `imucal replay`. The robust
// method fills them all; the paper method has no blocks or fixes and counts only resets.
struct FilterCounters {
  std::uint64_t static_blocks = 0;      // 50 ms blocks found at rest
  std::uint64_t moving_blocks = 0;
  std::uint64_t gravity_fixes = 0;      // static gravity fixes used by the published estimate
  std::uint64_t mag_fixes = 0;          // static field fixes used by it
  std::uint64_t zero_rate_updates = 0;  // offset updates at rest
  std::uint64_t gated_chi2 = 0;         // updates refused by the innovation gate
  std::uint64_t gated_magnetic = 0;     // field fixes refused as disturbed (norm or dip)
  std::uint64_t gaps = 0;               // gaps in the input that restarted the attitude
  std::uint64_t reanchors = 0;          // static fixes that replaced a disagreeing attitude
  std::uint64_t accel_poses = 0;        // distinct poses (30° apart) of the accelerometer fit
  bool accel_handed_over = false;       // the accelerometer's fit hands its estimate over
  bool hard_iron_handed_over = false;   // the sphere fit hands its estimate over
  bool soft_iron_found = false;         // the hard-iron model's field is an ellipsoid (eq. 5.7)
  bool accel_scale_found = false;       // the offsets alone did not fit the poses (eq. 4.10)
  std::uint64_t numerical_resets = 0;   // non-finite covariance: back to the prior; 0 normally
  // the offset's random walk the robust method learnt (docs/robust_filter.md eq. 6.10)
  double offset_walk_radps_per_sqrt_s = 0.0;
};

class Calibrator {
 public:
  virtual ~Calibrator() = default;
  virtual void step(const Tick& tick) = 0;
  virtual Calibration calibration() const = 0;
  // filter 1's smoothed body rate (rad/s) after the last step: calibrated by the robust
  // method; the paper method's filter 1 smooths the measured rate (docs/paper_method.md §2.1)
  virtual Eigen::Vector3d rate_estimate_radps() const = 0;
  // Starts again from a prior (e.g. a loaded state file), its sigmas as given.
  virtual void reset(const Calibration& prior) = 0;
  virtual FilterCounters counters() const = 0;
};

std::unique_ptr<Calibrator> make_calibrator(const FilterOptions& options);

nlohmann::json to_json(const FilterCounters& counters);  // every member, under its own name

}  // namespace imucal::filter
