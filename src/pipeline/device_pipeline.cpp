#include "pipeline/device_pipeline.hpp"

namespace imucal {

DevicePipeline::DevicePipeline(const filter::FilterOptions& options, double rate_hz)
    : resampler_(rate_hz), calibrator_(filter::make_calibrator(options)) {}

bool DevicePipeline::push(const ImuSample& sample) {
  input_.observe(sample);
  bool stepped = false;
  for (const ImuSample& on_timeline : timeline_.feed(sample)) {
    if (auto tick = resampler_.push(on_timeline)) {
      calibrator_->step(*tick);
      last_tick_ = *tick;
      stepped = true;
    }
  }
  return stepped;
}

void DevicePipeline::finish() {
  timeline_.finish();
  if (auto tick = resampler_.flush()) {
    calibrator_->step(*tick);
    last_tick_ = *tick;
  }
}

}  // namespace imucal
