// The API's `save` through the real server, daemon API and device manager, with the state
// writer's disk held by the test: the io thread answers other clients while a write is under
// way, and the reply comes once the files are written, with the same result and errors as a
// save that writes at once.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <future>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "api/raw_client.hpp"
#include "api/rpc_server.hpp"
#include "core/asio.hpp"
#include "daemon/daemon_api.hpp"
#include "daemon/device_manager.hpp"
#include "daemon/state_file.hpp"
#include "daemon/worker.hpp"
#include "support/device_configs.hpp"
#include "support/run_on_io.hpp"
#include "support/temp_dir.hpp"

namespace imucal::daemon {
namespace {

using test_support::RawClient;
using Json = nlohmann::json;

// Bounds a broken test only; nothing here measures how fast anything runs.
constexpr auto kLivenessBound = std::chrono::seconds(20);

// The state writer's disk: writes the real file, can hold every write until released, and
// fails the devices named in `failing`.
struct HeldDisk {
  std::mutex mutex;
  std::condition_variable changed;
  bool holding = false;
  bool held = false;  // a write waits for release()
  std::set<std::string> failing;
  std::vector<std::string> written;  // device names, in the order written

  StateWriter::WriteFunction function() {
    return [this](const StateWriter::Job& job) {
      std::unique_lock lock(mutex);
      if (holding) {
        held = true;
        changed.notify_all();
        changed.wait(lock, [this] { return !holding; });
      }
      if (failing.count(job.device.name) > 0)
        throw std::runtime_error(job.path.string() + ": No space left on device");
      save_state_file(job.path, job.device, job.calibration);
      written.push_back(job.device.name);
    };
  }
  void hold() {
    const std::lock_guard lock(mutex);
    holding = true;
  }
  bool wait_until_held() {
    std::unique_lock lock(mutex);
    return changed.wait_for(lock, kLivenessBound, [this] { return held; });
  }
  void release() {
    const std::lock_guard lock(mutex);
    holding = false;
    changed.notify_all();
  }
  std::vector<std::string> written_so_far() {
    const std::lock_guard lock(mutex);
    return written;
  }
};

DaemonConfig two_devices(const test_support::TempDir& dir) {
  DaemonConfig config;
  config.state_dir = dir.file("state");
  config.state_save_interval_s = 0.0;
  for (const char* name : {"imu0", "imu1"}) {
    DeviceConfig device = test_support::serial_witmotion_device(dir.file(std::string(name) + ".tty"));
    device.name = name;
    config.devices.push_back(device);
  }
  return config;
}

// The daemon's devices and API behind a server on a Unix socket, its io context run by a
// thread of its own; the readers are made but not started (a save needs none).
class SavingDaemon {
 public:
  SavingDaemon()
      : config_(two_devices(dir_)),
        devices_(io_, worker_, config_, disk.function()),
        api_(devices_, worker_, {}),
        server_(io_, api_) {
    devices_.build();
    server_.listen_unix(socket_path(), 0600);
    thread_ = std::thread([this] { io_.run(); });
  }
  ~SavingDaemon() {
    disk.release();
    asio::post(io_, [this] { server_.close(); });
    guard_.reset();
    thread_.join();
  }
  SavingDaemon(const SavingDaemon&) = delete;
  SavingDaemon& operator=(const SavingDaemon&) = delete;

  std::string socket_path() const { return dir_.file("imucald.sock"); }
  // Runs `f` on the io thread and waits for its result.
  template <typename F>
  auto on_io(F f) {
    return test_support::run_on_io(io_, std::move(f));
  }
  DeviceManager& devices() { return devices_; }  // on the io thread only
  std::string state_file(const std::string& device) const {
    return state_file_path(config_.state_dir, device).string();
  }

  HeldDisk disk;

 private:
  test_support::TempDir dir_;
  DaemonConfig config_;
  asio::io_context io_;
  asio::executor_work_guard<asio::io_context::executor_type> guard_{io_.get_executor()};
  Worker worker_{200.0};
  DeviceManager devices_;
  DaemonApi api_;
  api::RpcServer server_;
  std::thread thread_;
};

constexpr const char* kSave = R"({"jsonrpc":"2.0","id":1,"method":"save"})";
constexpr const char* kStatus = R"({"jsonrpc":"2.0","id":2,"method":"status"})";

Json state_file_status(const Json& status_reply, const std::string& device) {
  for (const Json& d : status_reply.at("result").at("devices"))
    if (d.at("name") == device) return d.at("state_file");
  throw std::runtime_error("no device " + device + " in status");
}

}  // namespace

TEST(late_save, another_client_is_served_while_the_disk_writes_and_the_reply_follows_the_write) {
  // GIVEN a daemon whose disk holds every write until released
  SavingDaemon daemon;
  daemon.disk.hold();
  RawClient saving(daemon.socket_path());
  RawClient watching(daemon.socket_path());

  // WHEN one client asks to save, and another asks for status while the first write is held
  ASSERT_TRUE(saving.send(std::string(kSave) + "\n"));
  ASSERT_TRUE(daemon.disk.wait_until_held());
  const Json status = watching.call(kStatus);

  // THEN the status is answered while the disk holds the write, the save is not yet, and once
  // the disk goes on the save reply names both files, written before it came
  EXPECT_EQ(status.at("result").at("devices").size(), 2u);
  EXPECT_TRUE(state_file_status(status, "imu0").at("saved_unix_s").is_null());
  EXPECT_FALSE(saving.read_line(0).has_value());
  daemon.disk.release();
  const Json reply = saving.read_json();
  EXPECT_EQ(reply.at("id"), 1);
  EXPECT_EQ(reply.at("result").at("files"),
            (Json{daemon.state_file("imu0"), daemon.state_file("imu1")}));
  EXPECT_EQ(daemon.disk.written_so_far(), (std::vector<std::string>{"imu0", "imu1"}));
  EXPECT_TRUE(std::filesystem::is_regular_file(daemon.state_file("imu0")));
  EXPECT_TRUE(std::filesystem::is_regular_file(daemon.state_file("imu1")));
  const Json after = watching.call(kStatus);
  EXPECT_EQ(state_file_status(after, "imu0").at("writes"), 1);
  EXPECT_EQ(state_file_status(after, "imu1").at("writes"), 1);
}

TEST(late_save, saves_asked_while_a_write_is_pending_wait_for_it_instead_of_writing_again) {
  // GIVEN a save whose first write the disk holds
  SavingDaemon daemon;
  daemon.disk.hold();
  RawClient first(daemon.socket_path());
  ASSERT_TRUE(first.send(std::string(kSave) + "\n"));
  ASSERT_TRUE(daemon.disk.wait_until_held());

  // WHEN another save of the same devices is asked meanwhile
  std::promise<DeviceManager::SaveOutcome> second;
  daemon.on_io([&] {
    daemon.devices().save_later(std::nullopt, [&](const DeviceManager::SaveOutcome& outcome) {
      second.set_value(outcome);
    });
  });
  daemon.disk.release();

  // THEN both are answered with the files, and each device was written once
  EXPECT_EQ(first.read_json().at("result").at("files").size(), 2u);
  auto outcome = second.get_future();
  ASSERT_EQ(outcome.wait_for(kLivenessBound), std::future_status::ready);
  EXPECT_EQ(outcome.get().files.size(), 2u);
  EXPECT_EQ(daemon.disk.written_so_far(), (std::vector<std::string>{"imu0", "imu1"}));
}

TEST(late_save, a_failing_write_reports_its_device_after_the_others_are_written) {
  // GIVEN a daemon whose disk cannot write imu0's file
  SavingDaemon daemon;
  daemon.disk.failing = {"imu0"};
  RawClient client(daemon.socket_path());

  // WHEN the client asks to save
  const Json reply = client.call(kSave);

  // THEN the reply is the server error naming imu0's file, imu1's is written, and status shows
  // imu0's failure
  ASSERT_TRUE(reply.contains("error")) << reply;
  EXPECT_EQ(reply.at("error").at("code"), -32001);
  const std::string message = reply.at("error").at("message");
  EXPECT_NE(message.find(daemon.state_file("imu0") + ": No space left on device"), std::string::npos)
      << message;
  EXPECT_NE(message.find("1 other file(s) saved"), std::string::npos) << message;
  EXPECT_TRUE(std::filesystem::is_regular_file(daemon.state_file("imu1")));
  const Json status = client.call(kStatus);
  EXPECT_FALSE(state_file_status(status, "imu0").at("error").is_null());
  EXPECT_TRUE(state_file_status(status, "imu1").at("error").is_null());
}

TEST(late_save, a_batch_of_save_and_status_is_answered_as_one_array) {
  // GIVEN a daemon whose disk holds every write until released
  SavingDaemon daemon;
  daemon.disk.hold();
  RawClient client(daemon.socket_path());

  // WHEN a batch of save and status comes, and the disk goes on
  ASSERT_TRUE(client.send("[" + std::string(kSave) + "," + kStatus + "]\n"));
  ASSERT_TRUE(daemon.disk.wait_until_held());
  EXPECT_FALSE(client.read_line(0).has_value());
  daemon.disk.release();

  // THEN one line holds both replies, in request order
  const Json replies = client.read_json();
  ASSERT_TRUE(replies.is_array()) << replies;
  ASSERT_EQ(replies.size(), 2u);
  EXPECT_EQ(replies[0].at("id"), 1);
  EXPECT_EQ(replies[0].at("result").at("files").size(), 2u);
  EXPECT_EQ(replies[1].at("id"), 2);
  EXPECT_EQ(replies[1].at("result").at("devices").size(), 2u);
}

}  // namespace imucal::daemon
