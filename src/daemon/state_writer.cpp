#include "daemon/state_writer.hpp"

#include <algorithm>
#include <exception>
#include <utility>

#include "daemon/state_file.hpp"

namespace imucal::daemon {

StateWriter::StateWriter(asio::io_context& io, std::function<void(const Result&)> on_result,
                         WriteFunction write)
    : io_(io), on_result_(std::move(on_result)), write_(std::move(write)) {
  if (!write_) {
    write_ = [](const Job& job) { save_state_file(job.path, job.device, job.calibration); };
  }
  thread_ = std::thread([this] { run(); });
}

StateWriter::~StateWriter() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void StateWriter::submit(Job job) {
  {
    const std::lock_guard lock(mutex_);
    const auto same_device = [&](const Job& queued) { return queued.device.name == job.device.name; };
    if (const auto it = std::find_if(queue_.begin(), queue_.end(), same_device); it != queue_.end())
      *it = std::move(job);
    else
      queue_.push_back(std::move(job));
  }
  changed_.notify_all();
}

void StateWriter::wait_idle() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [this] { return queue_.empty() && !busy_; });
}

std::size_t StateWriter::pending() const {
  const std::lock_guard lock(mutex_);
  return queue_.size() + (busy_ ? 1 : 0);
}

void StateWriter::run() {
  std::unique_lock lock(mutex_);
  for (;;) {
    changed_.wait(lock, [this] { return stop_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping, and everything is written
    Job job = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    lock.unlock();
    Result result{job.device.name, job.sequence, {}};
    try {
      write_(job);
    } catch (const std::exception& e) {
      result.error = e.what();
    }
    asio::post(io_, [on_result = on_result_, result] { on_result(result); });
    lock.lock();
    busy_ = false;
    changed_.notify_all();
  }
}

}  // namespace imucal::daemon
