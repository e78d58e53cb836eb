// imucalctl end to end against the server with the fake handler: output, --json, exit codes,
// and the messages when there is no daemon.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "imucalctl_process.hpp"
#include "server_harness.hpp"

namespace {

using imucal::test_support::Process;
using imucal::test_support::ServerHarness;
using Json = nlohmann::json;

}  // namespace

TEST(imucalctl, json_output_is_the_raw_result) {
  ServerHarness server;
  for (const std::string command : {"status", "devices", "calibration", "version"}) {
    Process p({"--socket", server.socket_path(), "--json", command});
    ASSERT_EQ(p.finish(), 0) << command << ": " << p.err;
    const Json result = Json::parse(p.out);
    imucal::test_support::FakeRpcHandler handler;
    EXPECT_EQ(result, handler.call(command, nullptr)) << command;
  }
  Process one({"--socket", server.socket_path(), "--json", "calibration", "imu1"});
  ASSERT_EQ(one.finish(), 0);
  EXPECT_EQ(Json::parse(one.out).at("device"), "imu1");
}

TEST(imucalctl, tables_show_every_device) {
  ServerHarness server;
  Process status({"--socket", server.socket_path(), "status"});
  ASSERT_EQ(status.finish(), 0) << status.err;
  EXPECT_NE(status.out.find("imu0"), std::string::npos) << status.out;
  EXPECT_NE(status.out.find("imu1"), std::string::npos) << status.out;
  EXPECT_NE(status.out.find("199.98 Hz"), std::string::npos) << status.out;
  Process devices({"--socket", server.socket_path(), "devices"});
  ASSERT_EQ(devices.finish(), 0);
  EXPECT_NE(devices.out.find("/dev/ttyUSB0"), std::string::npos) << devices.out;
  EXPECT_NE(devices.out.find("vid=054c pid=0ce6"), std::string::npos) << devices.out;
  Process calibration({"--socket", server.socket_path(), "calibration", "imu0"});
  ASSERT_EQ(calibration.finish(), 0);
  // scale and its sigma; bias 0.000215 rad/s = 0.0123 deg/s
  EXPECT_NE(calibration.out.find("1.002310 ± 0.000120"), std::string::npos) << calibration.out;
  EXPECT_NE(calibration.out.find("+0.0123"), std::string::npos) << calibration.out;
  Process save({"--socket", server.socket_path(), "save"});
  ASSERT_EQ(save.finish(), 0);
  EXPECT_EQ(save.out, "saved /var/lib/imucald/imu0.json\n");
  Process reset({"--socket", server.socket_path(), "reset", "imu1"});
  ASSERT_EQ(reset.finish(), 0);
  EXPECT_EQ(reset.out, "reset imu1\n");
}

TEST(imucalctl, tables_show_accel_and_mag_when_they_are_estimated) {
  // GIVEN a daemon whose imu1 estimates its accelerometer and magnetometer errors, imu0 not
  ServerHarness server;

  // WHEN both calibrations are shown as tables
  Process p({"--socket", server.socket_path(), "calibration"});
  ASSERT_EQ(p.finish(), 0) << p.err;

  // THEN imu1 has its accel offsets and scales and its hard iron with their sigmas, and the
  // field; imu0 has neither section
  const std::string imu1 = p.out.substr(p.out.find("imu1"));
  const std::string imu0 = p.out.substr(0, p.out.find("imu1"));
  EXPECT_NE(imu1.find("accel (scale_bias):"), std::string::npos) << p.out;
  EXPECT_NE(imu1.find("+0.0812 ± 0.0021"), std::string::npos) << p.out;
  EXPECT_NE(imu1.find("0.997310 ± 0.000290"), std::string::npos) << p.out;
  EXPECT_NE(imu1.find("mag (hard_iron), field 48.37 µT:"), std::string::npos) << p.out;
  EXPECT_NE(imu1.find("-30.50 ± 0.38"), std::string::npos) << p.out;
  EXPECT_EQ(imu0.find("accel ("), std::string::npos) << p.out;
  EXPECT_EQ(imu0.find("mag ("), std::string::npos) << p.out;
}

TEST(imucalctl, the_calibration_shows_progress_coverage_and_what_to_do_next) {
  ServerHarness server;
  Process p({"--socket", server.socket_path(), "calibration", "imu0"});
  ASSERT_EQ(p.finish(), 0) << p.err;
  // a bar per parameter kind and axis: z's scale a tenth of the way
  EXPECT_NE(p.out.find("gyro scale"), std::string::npos) << p.out;
  EXPECT_NE(p.out.find("z █░░░░░░░░░  10 %"), std::string::npos) << p.out;
  // the rotation per axis in degrees, the poses, the needs and the time to settle
  EXPECT_NE(p.out.find("turned x 180°, y 360°, z 0°; 4 static pose(s)"), std::string::npos) << p.out;
  EXPECT_NE(p.out.find("next: rotate about z by at least 90° and stop"), std::string::npos) << p.out;
  EXPECT_NE(p.out.find("settles in about 42 s"), std::string::npos) << p.out;
  EXPECT_NE(p.out.find("not converged"), std::string::npos) << p.out;
}

TEST(imucalctl, the_socket_can_come_from_the_environment) {
  ServerHarness server;
  Process p({"--json", "version"}, {"IMUCALD_SOCKET=" + server.socket_path()});
  ASSERT_EQ(p.finish(), 0) << p.err;
  EXPECT_EQ(Json::parse(p.out).at("api"), 1);
}

TEST(imucalctl, rpc_errors_exit_1_with_the_message) {
  ServerHarness server;
  Process p({"--socket", server.socket_path(), "calibration", "nope"});
  EXPECT_EQ(p.finish(), 1);
  EXPECT_EQ(p.err, "imucalctl: unknown device 'nope'\n");
  EXPECT_TRUE(p.out.empty());
}

TEST(imucalctl, usage_errors_exit_2) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{}, {"frobnicate"}, {"reset"}, {"status", "extra"},
        {"--bogus", "status"}, {"status", "--rate", "5"}, {"watch", "--rate", "-1"},
        {"watch", "--rate", "x"}}) {
    Process p(args);
    EXPECT_EQ(p.finish(), 2) << (args.empty() ? "" : args[0]) << ": " << p.err;
    EXPECT_NE(p.err.find("imucalctl: "), std::string::npos);
  }
}

TEST(imucalctl, no_daemon_is_one_clear_line_and_exit_1) {
  imucal::test_support::TempDir dir;
  const std::string path = dir.file("missing.sock");
  Process p({"--socket", path, "status"});
  EXPECT_EQ(p.finish(), 1);
  EXPECT_EQ(p.err, "imucalctl: no daemon at " + path + " (is imucald running?)\n");
  // a socket file left behind without a daemon: connection refused, same message
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strncpy(address.sun_path, path.c_str(), sizeof(address.sun_path) - 1);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)), 0);
  ::close(fd);
  Process stale({"--socket", path, "status"});
  EXPECT_EQ(stale.finish(), 1);
  EXPECT_EQ(stale.err, "imucalctl: no daemon at " + path + " (is imucald running?)\n");
}

TEST(imucalctl, watch_prints_lines_when_piped_and_ends_with_0_on_sigint) {
  ServerHarness server;
  Process p({"--socket", server.socket_path(), "watch", "imu0", "--rate", "50", "--samples"});
  // keep publishing until the client has shown both streams (it subscribes asynchronously)
  std::atomic<bool> done{false};
  std::thread publisher([&] {
    for (int k = 0; !done; ++k) {
      server.publish("calibration", "imu0", imucal::test_support::fake_calibration("imu0", k));
      server.publish("sample", "imu0",
                     Json{{"device", "imu0"}, {"t_s", k}, {"gyr_radps", {0.1, 0.2, 0.3}}});
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  p.read_until("imu0 status state=connected");
  p.read_until("imu0 sample t_s=");
  p.read_until("imu0 calibration time_s=");
  done = true;
  publisher.join();
  p.signal(SIGINT);
  EXPECT_EQ(p.finish(), 0) << p.err;
  EXPECT_NE(p.out.find("imu0 calibration time_s="), std::string::npos) << p.out;
  EXPECT_NE(p.out.find(" needs=rotate_z eta_s=42"), std::string::npos) << p.out;
  EXPECT_NE(p.out.find("imu0 sample t_s="), std::string::npos) << p.out;
  EXPECT_NE(p.out.find("imu0 status state=connected"), std::string::npos) << p.out;
  EXPECT_EQ(p.out.find("imu1"), std::string::npos) << p.out;
}

TEST(imucalctl, watch_json_prints_each_notification) {
  ServerHarness server;
  Process p({"--socket", server.socket_path(), "--json", "watch"});
  std::atomic<bool> done{false};
  std::thread publisher([&] {
    while (!done) {
      server.publish("calibration", "imu1", imucal::test_support::fake_calibration("imu1"));
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  p.read_until("\n");
  done = true;
  publisher.join();
  p.signal(SIGINT);
  EXPECT_EQ(p.finish(), 0) << p.err;
  const std::string first = p.out.substr(0, p.out.find('\n'));
  const Json n = Json::parse(first);
  EXPECT_EQ(n.at("method"), "calibration");
  EXPECT_EQ(n.at("params").at("device"), "imu1");
}

TEST(imucalctl, watch_of_an_unknown_device_exits_1) {
  ServerHarness server;
  Process p({"--socket", server.socket_path(), "watch", "nope"});
  EXPECT_EQ(p.finish(), 1);
  EXPECT_EQ(p.err, "imucalctl: watch: unknown device 'nope'\n");
}
