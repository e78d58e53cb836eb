// The lock-free single-producer/single-consumer ring between a reader and the worker.
// try_push never blocks: a full ring counts a drop (live readers must never stall).
// Offline replay, which must not lose samples, waits with push_wait instead.
#pragma once

#include <atomic>
#include <chrono>
#include <boost/lockfree/spsc_queue.hpp>
#include <cstdint>
#include <thread>

#include "core/imu_sample.hpp"

namespace imucal {

class SampleRing {
 public:
  explicit SampleRing(std::size_t capacity) : queue_(capacity) {}

  // producer side
  bool try_push(const ImuSample& sample) {
    if (queue_.push(sample)) return true;
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  // producer side: how many samples fit now (a paced source pushes no more than this)
  std::size_t free_space() const { return queue_.write_available(); }
  // A full ring means the consumer is behind: a short sleep lets it drain a batch, where
  // yielding at every sample would keep both threads fighting over the ring's indices.
  void push_wait(const ImuSample& sample) {
    while (!queue_.push(sample)) std::this_thread::sleep_for(kFullRingWait);
  }
  static constexpr std::chrono::microseconds kFullRingWait{100};

  // consumer side: calls f(sample) for every queued sample; returns how many
  template <typename F>
  std::size_t drain(F&& f) {
    return queue_.consume_all(std::forward<F>(f));
  }

  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  boost::lockfree::spsc_queue<ImuSample> queue_;
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace imucal
