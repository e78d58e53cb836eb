#include "daemon/worker.hpp"

#include <pthread.h>
#include <spdlog/spdlog.h>

#include <algorithm>

#include "transport/wake_grid.hpp"

namespace imucal::daemon {

Worker::Worker(double rate_hz)
    : rate_hz_(rate_hz),
      period_(std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate_hz))),
      jitter_us_(std::make_unique<std::array<std::atomic<std::uint32_t>, kJitterBuckets>>()) {
  for (auto& bucket : *jitter_us_) bucket.store(0, std::memory_order_relaxed);
}

Worker::~Worker() { stop(); }

void Worker::set_tick_observer(std::function<void(bool)> observer) {
  tick_observer_ = std::move(observer);
}

void Worker::start() {
  if (thread_.joinable()) return;
  stop_requested_.store(false);
  started_ = std::chrono::steady_clock::now();
  thread_ = std::thread([this] { loop(); });
}

void Worker::stop() {
  stop_requested_.store(true);
  if (thread_.joinable()) thread_.join();
}

void Worker::add(std::shared_ptr<DeviceChannel> channel) {
  std::lock_guard lock(changes_mutex_);
  wanted_.push_back(std::move(channel));
  changes_pending_.store(true, std::memory_order_release);
}

void Worker::remove(const std::string& name) {
  {
    std::lock_guard lock(changes_mutex_);
    std::erase_if(wanted_, [&](const auto& c) { return c->device().name == name; });
    changes_pending_.store(true, std::memory_order_release);
  }
  // Wait until a tick took the new list (or the worker is not running).
  const std::uint64_t seen = generation_.load();
  while (thread_.joinable() && !stop_requested_.load() && generation_.load() == seen &&
         changes_pending_.load())
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

void Worker::take_device_changes() {
  if (!changes_pending_.load(std::memory_order_acquire)) return;
  std::unique_lock lock(changes_mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;  // the io thread is changing it; next tick
  running_ = wanted_;
  changes_pending_.store(false, std::memory_order_release);
  generation_.fetch_add(1);
}

void Worker::run_once(bool force_publish) {
  take_device_changes();
  const auto now = std::chrono::steady_clock::now();
  for (auto& channel : running_) channel->process(now, force_publish);
}

void Worker::record_jitter(std::chrono::nanoseconds late) {
  // the largest lateness itself, beyond the histogram's last bucket (a machine suspended 30 s)
  if (late.count() > jitter_max_ns_.load(std::memory_order_relaxed))
    jitter_max_ns_.store(late.count(), std::memory_order_relaxed);  // one writer: the worker
  const auto us = std::clamp<std::int64_t>(late.count() / 1000, 0, kJitterBuckets - 1);
  (*jitter_us_)[static_cast<std::size_t>(us)].fetch_add(1, std::memory_order_relaxed);
}

std::chrono::steady_clock::time_point Worker::deadline_after(
    std::chrono::steady_clock::time_point previous) const {
  if (!follow_wake_grid_) return previous + period_;
  return transport::wake_point_after(previous - transport::kWorkerPhase) + transport::kWorkerPhase;
}

void Worker::loop() {
  // Named for ps -L, top -H and debuggers (at most 15 characters).
  ::pthread_setname_np(::pthread_self(), kThreadName);
  auto next = deadline_after(started_);
  while (!stop_requested_.load(std::memory_order_relaxed)) {
    std::this_thread::sleep_until(next);
    const auto woke = std::chrono::steady_clock::now();
    record_jitter(std::chrono::duration_cast<std::chrono::nanoseconds>(woke - next));
    run_once();
    // every tick that ended by now has been served
    ticks_.store(static_cast<std::uint64_t>((woke - started_) / period_),
                 std::memory_order_relaxed);
    wakes_.fetch_add(1, std::memory_order_relaxed);
    next = deadline_after(next);
    const auto done = std::chrono::steady_clock::now();
    const bool met = done <= next;
    if (!met) {
      overruns_.fetch_add(1, std::memory_order_relaxed);
      // Far behind (e.g. the machine was suspended): a fresh schedule instead of racing.
      const auto wake_period = follow_wake_grid_ ? transport::wake_grid_period() : period_;
      if (done - next > 10 * wake_period) next = deadline_after(done);
    }
    if (tick_observer_) tick_observer_(met);
  }
  run_once(true);  // what arrived while stopping, published whether asked for or not
}

WorkerStats Worker::stats() const {
  WorkerStats s;
  s.target_rate_hz = rate_hz_;
  s.ticks = ticks_.load(std::memory_order_relaxed);
  s.wakes = wakes_.load(std::memory_order_relaxed);
  s.overruns = overruns_.load(std::memory_order_relaxed);
  if (started_ != std::chrono::steady_clock::time_point{}) {
    const double elapsed_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
    if (elapsed_s > 0.0) {
      s.rate_hz = static_cast<double>(s.ticks) / elapsed_s;
      s.wake_rate_hz = static_cast<double>(s.wakes) / elapsed_s;
    }
  }
  std::uint64_t total = 0;
  for (const auto& bucket : *jitter_us_) total += bucket.load(std::memory_order_relaxed);
  if (total == 0) return s;
  const std::uint64_t p50 = (total + 1) / 2, p99 = (total * 99 + 99) / 100;
  std::uint64_t seen = 0;
  bool have50 = false, have99 = false;
  for (std::size_t us = 0; us < kJitterBuckets; ++us) {
    const std::uint64_t n = (*jitter_us_)[us].load(std::memory_order_relaxed);
    if (n == 0) continue;
    seen += n;
    if (!have50 && seen >= p50) s.jitter_p50_us = static_cast<double>(us), have50 = true;
    if (!have99 && seen >= p99) s.jitter_p99_us = static_cast<double>(us), have99 = true;
  }
  s.jitter_max_us = static_cast<double>(std::max<std::int64_t>(jitter_max_ns_.load(std::memory_order_relaxed), 0) / 1000);
  return s;
}

}  // namespace imucal::daemon
