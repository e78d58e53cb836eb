#include "daemon/device_channel.hpp"

namespace imucal::daemon {
namespace {
constexpr std::chrono::seconds kRateWindow{1};
}

DeviceChannel::DeviceChannel(const DeviceConfig& device, double worker_rate_hz,
                             const std::optional<filter::Calibration>& prior)
    : device_(device),
      ring_(device.ring_samples),
      pipeline_(device.filter, worker_rate_hz) {
  if (prior) pipeline_.calibrator().reset(*prior);
  initial_prior_ = pipeline_.calibration();
  initial_prior_.device = device.name;
  DeviceSnapshot first;
  first.calibration = initial_prior_;
  snapshots_.fill(first);
}

void DeviceChannel::request_reset(const filter::Calibration& prior) {
  {
    std::lock_guard lock(reset_mutex_);
    reset_prior_ = prior;
  }
  reset_pending_.store(true, std::memory_order_release);
}

void DeviceChannel::process(std::chrono::steady_clock::time_point now, bool force_publish) {
  if (reset_pending_.load(std::memory_order_acquire)) {
    // try_lock: the io thread holds the lock only while copying a prior in; retry next tick
    std::unique_lock lock(reset_mutex_, std::try_to_lock);
    if (lock.owns_lock()) {
      pipeline_.calibrator().reset(reset_prior_);
      reset_pending_.store(false, std::memory_order_relaxed);
      changed_since_publish_ = true;
    }
  }
  // read before draining: everything pushed before the flag was set is then in the ring
  const bool ended = input_ended_.load(std::memory_order_acquire);
  const std::size_t taken = ring_.drain([this](const ImuSample& sample) {
    pipeline_.push(sample);
    last_sample_ = sample;
    if (sample.has_gyro())
      last_gyro_radps_ = Eigen::Vector3d(sample.gyro_radps[0], sample.gyro_radps[1],
                                         sample.gyro_radps[2]);
    if (sample.has_temperature()) last_temperature_degC_ = sample.temperature_degC;
    for (int s = 0; s < 3; ++s)
      if ((sample.present & (1u << s)) != 0) ++sensor_counts_[static_cast<std::size_t>(s)];
  });
  samples_ += taken;
  if (taken > 0) changed_since_publish_ = true;
  if (ended && !finished_ && ring_.drain([](const ImuSample&) {}) == 0) {
    pipeline_.finish();
    finished_ = true;
    changed_since_publish_ = true;
  }
  measure_rates(now);
  if (changed_since_publish_ && (force_publish || snapshot_wanted_.load(std::memory_order_relaxed))) {
    snapshot_wanted_.store(false, std::memory_order_relaxed);
    publish();
  }
}

void DeviceChannel::measure_rates(std::chrono::steady_clock::time_point now) {
  if (window_start_ == std::chrono::steady_clock::time_point{}) {
    window_start_ = now;
    return;
  }
  const auto span = now - window_start_;
  if (span < kRateWindow) return;
  const double seconds = std::chrono::duration<double>(span).count();
  for (std::size_t s = 0; s < 3; ++s) {
    rates_hz_[s] = static_cast<double>(sensor_counts_[s] - counts_at_window_start_[s]) / seconds;
    counts_at_window_start_[s] = sensor_counts_[s];
  }
  window_start_ = now;
  changed_since_publish_ = true;
}

void DeviceChannel::publish() {
  DeviceSnapshot& s = snapshots_.write_slot();
  s.calibration = pipeline_.calibration();
  s.calibration.device = device_.name;
  s.last_sample = last_sample_;
  s.gyro_calibrated_radps = last_temperature_degC_
                                ? s.calibration.correct(last_gyro_radps_, *last_temperature_degC_)
                                : s.calibration.correct(last_gyro_radps_);
  s.accel_calibrated_mps2.reset();
  if (last_sample_.has_accel() && s.calibration.accel_model != filter::AccelModel::none)
    s.accel_calibrated_mps2 = s.calibration.accel.correct(Eigen::Vector3d(
        last_sample_.accel_mps2[0], last_sample_.accel_mps2[1], last_sample_.accel_mps2[2]));
  s.mag_calibrated_uT.reset();
  if (last_sample_.has_mag() && s.calibration.mag_model != filter::MagModel::none)
    s.mag_calibrated_uT = s.calibration.mag.correct(
        Eigen::Vector3d(last_sample_.mag_uT[0], last_sample_.mag_uT[1], last_sample_.mag_uT[2]));
  s.rates_hz = rates_hz_;
  s.resampler = pipeline_.resampler_counters();
  s.timeline = pipeline_.timeline_counters();
  s.filter = pipeline_.calibrator().counters();
  s.rate_radps = pipeline_.calibrator().rate_estimate_radps();
  s.samples = samples_;
  s.sequence = ++sequence_;
  s.input_ended = finished_;
  s.problem = finished_ ? pipeline_.input().problem(pipeline_.resampler_counters().ticks, true,
                                                    device_.protocol)
                        : pipeline_.input().live_problem(rates_hz_[0], device_.protocol);
  if (!s.problem && device_.filter.method == filter::Method::paper)
    s.problem = pipeline_.input().paper_start_problem();
  snapshots_.publish();
  changed_since_publish_ = false;
}

}  // namespace imucal::daemon
