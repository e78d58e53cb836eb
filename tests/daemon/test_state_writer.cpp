// StateWriter: state files written on a thread of their own, in order, newest snapshot only,
// with every outcome handed back to the io thread.
#include <gtest/gtest.h>

#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "daemon/state_writer.hpp"
#include "support/run_io_until.hpp"

namespace imucal::daemon {
namespace {

using test_support::run_io_until;

StateWriter::Job job_for(const std::string& device, std::uint64_t sequence) {
  StateWriter::Job job;
  job.path = "/nonexistent/" + device + ".json";
  job.device.name = device;
  job.sequence = sequence;
  return job;
}

// A write function that records what it writes and can be held at the first job.
struct RecordingDisk {
  std::mutex mutex;
  std::condition_variable changed;
  std::vector<std::string> written;  // "device@sequence"
  bool hold_first = false;
  bool first_started = false;
  bool released = false;

  StateWriter::WriteFunction function() {
    return [this](const StateWriter::Job& job) {
      std::unique_lock lock(mutex);
      if (hold_first && !first_started) {
        first_started = true;
        changed.notify_all();
        changed.wait(lock, [this] { return released; });
      }
      if (job.device.name == "bad") throw std::runtime_error("No space left on device");
      written.push_back(job.device.name + "@" + std::to_string(job.sequence));
    };
  }
  void wait_until_first_started() {
    std::unique_lock lock(mutex);
    changed.wait(lock, [this] { return first_started; });
  }
  void release() {
    const std::lock_guard lock(mutex);
    released = true;
    changed.notify_all();
  }
};

TEST(state_writer, writes_in_order_and_hands_every_outcome_to_the_io_thread) {
  // GIVEN a writer and three devices' jobs, one of which fails
  asio::io_context io;
  RecordingDisk disk;
  std::vector<StateWriter::Result> results;
  StateWriter writer(io, [&](const StateWriter::Result& r) { results.push_back(r); },
                     disk.function());
  writer.submit(job_for("imu0", 7));
  writer.submit(job_for("bad", 3));
  writer.submit(job_for("imu1", 9));

  // WHEN the io context runs until three outcomes came
  ASSERT_TRUE(run_io_until(io, [&] { return results.size() == 3; }));

  // THEN the files were written in order, and each outcome names its device and snapshot
  EXPECT_EQ(disk.written, (std::vector<std::string>{"imu0@7", "imu1@9"}));
  EXPECT_EQ(results[0].device, "imu0");
  EXPECT_EQ(results[0].sequence, 7u);
  EXPECT_TRUE(results[0].error.empty());
  EXPECT_EQ(results[1].device, "bad");
  EXPECT_EQ(results[1].error, "No space left on device");
  EXPECT_EQ(writer.pending(), 0u);
}

TEST(state_writer, a_newer_snapshot_replaces_the_queued_one_of_its_device) {
  // GIVEN a disk that holds the first write while more jobs come
  asio::io_context io;
  RecordingDisk disk;
  disk.hold_first = true;
  std::vector<StateWriter::Result> results;
  StateWriter writer(io, [&](const StateWriter::Result& r) { results.push_back(r); },
                     disk.function());
  writer.submit(job_for("imu0", 1));
  disk.wait_until_first_started();

  // WHEN three more snapshots of imu0 and one of imu1 are submitted meanwhile
  writer.submit(job_for("imu0", 2));
  writer.submit(job_for("imu1", 5));
  writer.submit(job_for("imu0", 3));
  writer.submit(job_for("imu0", 4));
  EXPECT_EQ(writer.pending(), 3u);  // the one being written and one per device
  disk.release();
  writer.wait_idle();

  // THEN only the newest queued snapshot of imu0 is written after the first, in its place
  EXPECT_EQ(disk.written, (std::vector<std::string>{"imu0@1", "imu0@4", "imu1@5"}));
  ASSERT_TRUE(run_io_until(io, [&] { return results.size() == 3; }));
}

TEST(state_writer, destroying_it_writes_what_is_queued) {
  asio::io_context io;
  RecordingDisk disk;
  {
    StateWriter writer(io, [](const StateWriter::Result&) {}, disk.function());
    for (int i = 0; i < 5; ++i) writer.submit(job_for("imu" + std::to_string(i), 1));
  }
  EXPECT_EQ(disk.written.size(), 5u);
}

}  // namespace
}  // namespace imucal::daemon
