// One device's processing chain, the same in the daemon's worker and in `imucal replay`:
// samples → TimelineGuard → Resampler (tick grid) → Calibrator, with an InputMonitor watching
// the samples. Driven by whatever clock the caller uses
// (wall clock in the daemon, the capture's own clock in replay). Not thread-safe: the worker
// thread owns it. push() does not allocate.
#pragma once

#include <memory>

#include "filter/calibrator.hpp"
#include "imucal/filter/filter_options.hpp"
#include "core/imu_sample.hpp"
#include "pipeline/input_monitor.hpp"
#include "pipeline/resampler.hpp"
#include "pipeline/timeline_guard.hpp"

namespace imucal {

class DevicePipeline {
 public:
  DevicePipeline(const filter::FilterOptions& options, double rate_hz);

  // Returns true when the sample completed a tick (the calibrator stepped).
  bool push(const ImuSample& sample);
  // End of input: processes the last partial tick.
  void finish();

  filter::Calibration calibration() const { return calibrator_->calibration(); }
  filter::Calibrator& calibrator() { return *calibrator_; }
  const ResamplerCounters& resampler_counters() const { return resampler_.counters(); }
  const TimelineCounters& timeline_counters() const { return timeline_.counters(); }
  const InputMonitor& input() const { return input_; }
  const Tick& last_tick() const { return last_tick_; }

 private:
  InputMonitor input_;
  TimelineGuard timeline_;
  Resampler resampler_;
  std::unique_ptr<filter::Calibrator> calibrator_;
  Tick last_tick_{};
};

}  // namespace imucal
