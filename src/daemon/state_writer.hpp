// Writes state files on a thread of its own, so that the io thread never waits for a disk on
// the periodic saves and the API's `save` (a write ends with fsync, which takes tens to hundreds
// of milliseconds on an SD card). Jobs are written one at a time in the order given; a job for
// a device whose earlier job has not started yet replaces it (only the newest snapshot is worth
// writing).
//
// Threading: submit(), wait_idle() and the destructor on the io thread; each result is posted
// to the io context, so `on_result` runs on the io thread too. The destructor writes what is
// queued and joins; results that arrive after the io context stopped are dropped with it.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "core/asio.hpp"
#include "imucal/filter/calibration.hpp"
#include "transport/device_config.hpp"

namespace imucal::daemon {

class StateWriter {
 public:
  struct Job {
    std::filesystem::path path;
    transport::DeviceConfig device;
    filter::Calibration calibration;
    std::uint64_t sequence = 0;  // of the snapshot written
  };
  struct Result {
    std::string device;
    std::uint64_t sequence = 0;
    std::string error;  // empty on success
  };
  // Writes a job; throws what save_state_file throws. Tests put a stand-in here.
  using WriteFunction = std::function<void(const Job&)>;

  StateWriter(asio::io_context& io, std::function<void(const Result&)> on_result,
              WriteFunction write = {});
  ~StateWriter();
  StateWriter(const StateWriter&) = delete;
  StateWriter& operator=(const StateWriter&) = delete;

  void submit(Job job);
  // Blocks until every submitted job is written (before a synchronous save, and at shutdown,
  // so that no older snapshot lands after a newer one).
  void wait_idle();
  // Jobs submitted and not yet written (the one being written included).
  std::size_t pending() const;

 private:
  void run();

  asio::io_context& io_;
  std::function<void(const Result&)> on_result_;
  WriteFunction write_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Job> queue_;   // guarded by mutex_
  bool busy_ = false;       // a job is being written (guarded by mutex_)
  bool stop_ = false;       // guarded by mutex_
  std::thread thread_;
};

}  // namespace imucal::daemon
