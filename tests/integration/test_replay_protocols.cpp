// `imucal sim paper --protocol X` -> `imucal replay --protocol auto --json`: every wire format
// that carries the accelerometer and magnetometer gives the calibration quality of the sample
// CSV path (the core issue's robust bar), and the others replay end to end.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "cli_support.hpp"
#include "support/temp_dir.hpp"

namespace {

using imucal::test_support::imucal;
using imucal::test_support::last_json_line;
using imucal::test_support::TempDir;

// The robust bar on the paper experiment (noise per 200 Hz sample: gyro 0.005 rad/s, accel
// 0.02 m/s^2, mag 0.2 uT). Quantisation adds little: the coarsest gyro step of these formats is
// WitMotion's 2000 deg/s / 32768 = 1.07e-3 rad/s, a uniform error of sigma 3.1e-4 rad/s, which
// raises the gyro noise by 0.2 % (sqrt(0.005^2 + 0.00031^2)); float32 (MAVLink HIGHRES_IMU) and
// 1e-4 deg/s text (CSV lines) are finer still. So the bar stays as it is.
constexpr double kScaleBar = 5e-4;
constexpr double kBiasBar_radps = 2e-4;

struct Case {
  const char* protocol;
  const char* expected_protocol;
};

class replay_protocols : public ::testing::TestWithParam<Case> {};

TEST_P(replay_protocols, meets_the_robust_bar) {
  TempDir dir;
  const Case c = GetParam();
  const std::string capture = dir.file("paper.cap");
  const std::string truth_path = dir.file("truth.json");
  // GIVEN the paper experiment with scale and bias errors, in the device's wire format
  ASSERT_EQ(imucal("sim paper --seed 7 --scale 1.05,0.93,1.08 --bias-radps 0.03,-0.02,0.04 "
                   "--protocol " + std::string(c.protocol) + " -o " + capture + " --truth " +
                   truth_path),
            0);
  // WHEN replayed with the format recognised by content
  const std::string out = dir.file("out.json");
  const std::string err = dir.file("err.txt");
  ASSERT_EQ(imucal("replay " + capture + " --protocol auto --speed max --json > " + out + " 2> " +
                   err),
            0)
      << imucal::test_support::slurp(err);
  const nlohmann::json result = last_json_line(out);
  const nlohmann::json truth = nlohmann::json::parse(imucal::test_support::slurp(truth_path));
  ASSERT_TRUE(result.is_object());
  // THEN the decoder was the protocol's, and the estimate meets the bar on every axis
  EXPECT_NE(imucal::test_support::slurp(err).find(std::string("\"protocol\":\"") + c.expected_protocol),
            std::string::npos);
  EXPECT_GT(result["samples"].get<int>(), 79000);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(result["scale"][i].get<double>() - truth["scale"][i].get<double>()), kScaleBar)
        << c.protocol << " axis " << i;
    EXPECT_LE(std::abs(result["bias_radps"][i].get<double>() - truth["bias_radps"][i].get<double>()),
              kBiasBar_radps)
        << c.protocol << " axis " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(wire, replay_protocols,
                         ::testing::Values(Case{"csv", "csv"}, Case{"mavlink", "mavlink"},
                                           Case{"tlog", "tlog"}, Case{"witmotion", "witmotion"}),
                         [](const auto& p) { return std::string(p.param.protocol); });

// HID and CAN devices carry no magnetometer: they replay with the accelerometer reference. The
// paper's yaw-axis rotations leave parts of the model unobservable that way, so only the bias,
// which the pauses observe on every axis, is held to the bar.
class replay_without_mag : public ::testing::TestWithParam<const char*> {};

TEST_P(replay_without_mag, replays_with_the_accelerometer_reference) {
  TempDir dir;
  const std::string which = GetParam();
  const std::string capture = dir.file("paper.cap");
  const std::string truth_path = dir.file("truth.json");
  const std::string wire = which == "hid" ? "--protocol hid --layout dualsense"
                                          : "--protocol candump --layout bosch-mm7";
  ASSERT_EQ(imucal("sim paper --seed 3 --bias-radps 0.03,-0.02,0.04 " + wire + " -o " + capture +
                   " --truth " + truth_path),
            0);
  const std::string out = dir.file("out.json");
  const std::string layout = which == "hid" ? "" : " --layout bosch-mm7";
  ASSERT_EQ(imucal("replay " + capture + layout + " --reference accel --speed max --json --quiet > " +
                   out),
            0);
  const nlohmann::json result = last_json_line(out);
  const nlohmann::json truth = nlohmann::json::parse(imucal::test_support::slurp(truth_path));
  ASSERT_TRUE(result.is_object());
  EXPECT_GT(result["samples"].get<int>(), 79000);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(result["bias_radps"][i].get<double>() - truth["bias_radps"][i].get<double>()),
              kBiasBar_radps)
        << which << " axis " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(wire, replay_without_mag, ::testing::Values("hid", "candump"));

TEST(replay_cli, a_malformed_csv_row_is_an_error_naming_file_and_line) {
  TempDir dir;
  const std::string csv = dir.write("bad.csv",
                                    "time_s,gyr_x_radps,gyr_y_radps,gyr_z_radps\n"
                                    "0.000,0,0,0\n0.005,0,zero,0\n");
  const std::string err = dir.file("err.txt");
  EXPECT_EQ(imucal("replay " + csv + " --speed max 2> " + err), 1);
  EXPECT_NE(imucal::test_support::slurp(err).find(csv + ":3:"), std::string::npos)
      << imucal::test_support::slurp(err);
}

TEST(replay_cli, unknown_formats_and_protocols_are_usage_errors) {
  TempDir dir;
  const std::string junk = dir.write("junk.bin", std::string(300, '\x02'));
  EXPECT_EQ(imucal("replay " + junk + " --speed max 2>/dev/null"), 2);
  EXPECT_EQ(imucal("replay " + junk + " --protocol morse --speed max 2>/dev/null"), 2);
}

TEST(replay_cli, accel_and_mag_models_are_checked_like_the_gyro_model) {
  // GIVEN a short capture
  TempDir dir;
  const std::string csv = dir.file("still.csv");
  ASSERT_EQ(imucal("sim static --duration-s 1 -o " + csv), 0);
  const std::string err = dir.file("err.txt");

  // WHEN replayed with an unknown accelerometer or magnetometer model, or with one the paper
  // method does not estimate THEN it is a usage error naming the option or key
  EXPECT_EQ(imucal("replay " + csv + " --accel-model affine --speed max 2> " + err), 2);
  EXPECT_NE(imucal::test_support::slurp(err).find("--accel-model"), std::string::npos);
  EXPECT_EQ(imucal("replay " + csv + " --mag-model iron --speed max 2> " + err), 2);
  EXPECT_NE(imucal::test_support::slurp(err).find("--mag-model"), std::string::npos);
  EXPECT_EQ(imucal("replay " + csv + " --method paper --accel-model bias --speed max 2> " + err),
            2);
  EXPECT_NE(imucal::test_support::slurp(err).find("accel_model"), std::string::npos)
      << imucal::test_support::slurp(err);
  EXPECT_EQ(imucal("replay " + csv + " --method paper --mag-model hard_iron --speed max 2> " + err),
            2);
  EXPECT_NE(imucal::test_support::slurp(err).find("mag_model"), std::string::npos)
      << imucal::test_support::slurp(err);
}

}  // namespace
