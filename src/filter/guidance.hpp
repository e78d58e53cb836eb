// Where a calibration stands and what motion it still needs (docs/guidance.md): per parameter
// the progress from its prior σ to its target σ, the one rule for `converged`, the `needs` that
// name the next motion, and the time to settle where the σ's recent fall lets it be estimated.
// Both methods fill their calibration objects through assess().
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

#include "imucal/filter/calibration.hpp"
#include "imucal/filter/filter_options.hpp"

namespace imucal::filter {

// One σ per kind and axis, for the kinds the calibration's models estimate. Misalignments are
// listed by the axis whose rotation (gyro) or pose (accelerometer) shows them: column j of H
// or Sa, its largest off-diagonal σ; the soft iron by row.
struct ParameterSigmas {
  std::array<bool, kParameterKinds> estimated{};
  std::array<std::array<double, 3>, kParameterKinds> sigma{};
  std::array<std::array<bool, 3>, kParameterKinds> observable{};  // as the calibration says
};

// What a method knows beyond its calibration object.
struct SettleInputs {
  std::array<double, kParameterKinds> prior_sigma{};  // per kind: where progress starts
  double observable_fraction = 0.25;  // observable below this share of the prior σ (kinds
                                      // the calibration has no flag for)
  std::size_t accel_poses_needed = 0;  // before the accelerometer's own fit can hand over
};

double target_sigma(const SettleTargets& targets, ParameterKind kind);

// The σ and observability of every parameter the calibration's models estimate.
ParameterSigmas parameter_sigmas(const Calibration& c, const SettleInputs& inputs);

// log(prior/σ) / log(prior/target), within [0, 1] (docs/guidance.md eq. G.1).
double settle_progress(double sigma, double prior_sigma, double target_sigma);

// The time until every parameter reaches its target, from the rate at which each one's
// information 1/σ² grew over the last tens of seconds (eq. G.2). Samples at most every
// kSample_s; fixed storage.
class SettleClock {
 public:
  static constexpr double kSample_s = 2.0;
  static constexpr double kMinSpan_s = 10.0;  // the shortest history an estimate is made from
  static constexpr std::size_t kSamples = 16;

  bool wants_sample(double time_s) const { return count_ == 0 || time_s - latest_time_s() >= kSample_s; }
  void record(double time_s, const ParameterSigmas& sigmas);
  // Empty while the history is too short, or while some unsettled parameter did not gain.
  std::optional<double> eta_s(double now_s, const ParameterSigmas& now, const SettleTargets& targets) const;
  void clear() { count_ = 0; next_ = 0; }

 private:
  struct Sample {
    double time_s = 0.0;
    ParameterSigmas sigmas;
  };
  double latest_time_s() const { return samples_[(next_ + kSamples - 1) % kSamples].time_s; }
  std::array<Sample, kSamples> samples_{};
  std::size_t count_ = 0;
  std::size_t next_ = 0;
};

// Fills c.progress, c.converged (every estimated parameter observable and at or below its
// target), c.needs (empty exactly when converged) and c.eta_s, from c's σ and c.coverage.
void assess(Calibration& c, const SettleTargets& targets, const SettleInputs& inputs,
            const SettleClock* clock);

}  // namespace imucal::filter
