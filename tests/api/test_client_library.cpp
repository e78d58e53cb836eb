// The C++ client library (imucal/client.hpp) against the real server with the fake handler:
// typed calibrations, calls, errors, and notifications from watch.
#include <gtest/gtest.h>

#include <string>

#include "imucal/client.hpp"
#include "server_harness.hpp"

namespace {

using imucal::client::Client;
using imucal::client::ClientError;
using imucal::test_support::ServerHarness;

TEST(client_library, calibration_is_typed_with_every_member_the_daemon_sent) {
  // GIVEN a daemon whose imu1 also estimates its accelerometer and magnetometer errors
  ServerHarness server;
  Client daemon(server.socket_path());

  // WHEN its calibration is asked for
  const imucal::filter::Calibration c = daemon.calibration("imu1");

  // THEN the typed object holds the values sent
  EXPECT_EQ(c.device, "imu1");
  EXPECT_DOUBLE_EQ(c.matrix(0, 0), 1.00231);
  EXPECT_DOUBLE_EQ(c.scale_sigma[1], 0.0002);
  EXPECT_DOUBLE_EQ(c.bias_radps[1], -0.00102);
  EXPECT_EQ(c.observable[2], false);
  EXPECT_EQ(c.samples, 80000u);
  EXPECT_EQ(c.accel_model, imucal::filter::AccelModel::scale_bias);
  EXPECT_DOUBLE_EQ(c.accel.bias_mps2[2], 0.1503);
  EXPECT_DOUBLE_EQ(c.mag.hard_iron_uT[1], -30.5);
}

TEST(client_library, an_error_reply_is_a_client_error_and_the_connection_stays_usable) {
  ServerHarness server;
  Client daemon(server.socket_path());
  try {
    daemon.calibration("no_such_device");
    FAIL() << "no error for an unknown device";
  } catch (const ClientError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_device"), std::string::npos) << e.what();
  }
  EXPECT_EQ(daemon.call("version").value("name", ""), "imucald");
}

TEST(client_library, watch_hands_out_notifications_and_keeps_replies_for_their_callers) {
  // GIVEN a client watching imu0
  ServerHarness server;
  Client daemon(server.socket_path());
  daemon.watch("imu0", 50.0, {"calibration"});

  // WHEN the server publishes a calibration, and a request is sent before it is read
  server.publish("calibration", "imu0", imucal::test_support::fake_calibration("imu0", 12.5));
  const long id = daemon.send_request("version");

  // THEN the notification comes with its stream and object, and the reply after it
  const auto note = daemon.next_notification(10'000);
  ASSERT_TRUE(note.has_value());
  EXPECT_EQ(note->method, "calibration");
  EXPECT_DOUBLE_EQ(note->params.at("time_s").get<double>(), 12.5);
  std::optional<nlohmann::json> reply = daemon.next_message(10'000);
  while (reply && !reply->contains("id")) reply = daemon.next_message(10'000);
  ASSERT_TRUE(reply.has_value());
  EXPECT_EQ(reply->at("id").get<long>(), id);
  EXPECT_EQ(imucal::client::result_of(*reply).value("name", ""), "imucald");
}

TEST(client_library, no_daemon_is_named_in_the_error) {
  const std::string path = "/nonexistent/imucald.sock";
  try {
    Client daemon(path);
    FAIL() << "connected to nothing";
  } catch (const ClientError& e) {
    EXPECT_NE(std::string(e.what()).find("no daemon at " + path), std::string::npos) << e.what();
  }
}

}  // namespace
