// The real flight-controller and ground-station logs of ../shared/data/logs (skipped when
// absent): each replays to a calibration or fails with the error that says why it cannot.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <unistd.h>

#include "cli_support.hpp"

namespace {

using imucal::test_support::imucal;
using imucal::test_support::slurp;

const std::string kLogs = IMUCAL_SOURCE_DIR "/../shared/data/logs/";
const std::string kOut = IMUCAL_BINARY_DIR "/real_logs_";

struct Replay {
  int rc;
  std::string out;
  std::string err;
};

// The files are per process: ctest runs the tests of this program side by side, and two of
// them may replay the same log.
std::string output_path(const std::string& log, const char* suffix) {
  return kOut + std::to_string(::getpid()) + "_" + log + suffix;
}

// `log` is a file of kLogs, or a path.
Replay replay(const std::string& log, const std::string& args = "") {
  const std::string name = std::filesystem::path(log).filename().string();
  const std::string path = log.find('/') == std::string::npos ? kLogs + log : log;
  const std::string out = output_path(name, ".out"), err = output_path(name, ".err");
  const int rc = imucal("replay '" + path + "' --json " + args + " > '" + out + "' 2> '" +
                        err + "'");
  Replay r{rc, slurp(out), slurp(err)};
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

#define SKIP_WITHOUT(log)                                                       \
  if (!std::filesystem::exists(kLogs + (log))) GTEST_SKIP() << (log) << " not present"

// Ground-station logs carry the IMU at the station's default stream rate, 2-4 Hz.
TEST(real_logs, a_tlog_at_the_ground_station_rate_is_refused_with_the_rate_and_the_remedy) {
  for (const char* log : {"ardusub_small.tlog", "arduplane_vtol.tlog"}) {
    SKIP_WITHOUT(log);
    const Replay r = replay(log);
    EXPECT_EQ(r.rc, 1) << log << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << log;  // no calibration printed
    EXPECT_NE(r.err.find("rate_too_low"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("needs 12.5 Hz"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("SRn_RAW_SENS"), std::string::npos) << r.err;
  }
}

// PX4's small sample log: 6.5 s standing on the bench.
TEST(real_logs, a_log_without_motion_is_refused) {
  SKIP_WITHOUT("px4_sample_log_small.ulg");
  const Replay r = replay("px4_sample_log_small.ulg");
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_NE(r.err.find("no_motion"), std::string::npos) << r.err;
}

// The mean gyro over the last `span_s` of the log's still stretches: one-second windows where
// every sample turns slower than 0.05 rad/s and the specific force is within 0.3 m/s^2 of g.
// (The offset of this log drifts by up to 7e-4 rad/s over its 69 s, so the mean over all of
// them is not the offset at any moment; the filter reports the latest.)
std::vector<double> still_mean_gyro(const std::string& csv_path, double span_s, int* windows) {
  std::ifstream in(csv_path);
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::array<double, 7>> window;  // t, gyro, accel
  std::vector<std::vector<std::array<double, 7>>> still;
  double start = -1.0;
  const auto close = [&] {
    bool quiet = window.size() > 50;
    for (const auto& s : window) {
      const double w = std::hypot(s[1], s[2], s[3]);
      const double f = std::hypot(s[4], s[5], s[6]);
      if (w > 0.05 || std::abs(f - 9.80665) > 0.3) quiet = false;
    }
    if (quiet) still.push_back(window);
    window.clear();
  };
  while (std::getline(in, line)) {
    std::array<double, 7> s{};
    std::stringstream row(line);
    std::string cell;
    bool complete = true;
    for (int i = 0; i < 7; ++i) {
      if (!std::getline(row, cell, ',') || cell.empty()) {
        complete = false;
        break;
      }
      s[static_cast<std::size_t>(i)] = std::stod(cell);
    }
    if (!complete) continue;  // a magnetometer-only row
    if (start < 0.0 || s[0] - start >= 1.0) {
      if (start >= 0.0) close();
      start = s[0];
    }
    window.push_back(s);
  }
  close();
  *windows = static_cast<int>(still.size());
  std::array<double, 3> sum{};
  double count = 0.0;
  const double end_s = still.empty() ? 0.0 : still.back().back()[0];
  for (const auto& w : still) {
    if (w.front()[0] < end_s - span_s) continue;
    for (const auto& s : w) {
      for (std::size_t i = 0; i < 3; ++i) sum[i] += s[1 + i];
      count += 1.0;
    }
  }
  return {sum[0] / count, sum[1] / count, sum[2] / count};
}

// PX4 calibrates the gyro's offsets, not its scale factors: the offset left is what the still
// stretches show, and the scale is what the sensor's sensitivity is (datasheet tolerance of
// such parts: 3 %). Two references with different information (the magnetometer's heading,
// or gravity alone) must agree on it.
TEST(real_logs, a_px4_log_gives_the_offset_of_its_still_stretches_and_a_consistent_scale) {
  SKIP_WITHOUT("px4_sample.ulg");
  const std::string csv = output_path("px4_sample", ".csv");
  ASSERT_EQ(imucal("decode '" + kLogs + "px4_sample.ulg' -o '" + csv + "' 2>/dev/null"), 0);
  int windows = 0;
  const std::vector<double> still = still_mean_gyro(csv, 10.0, &windows);
  ASSERT_GE(windows, 20);

  const Replay r = replay("px4_sample.ulg");
  ASSERT_EQ(r.rc, 0) << r.err;
  const nlohmann::json c = nlohmann::json::parse(r.out);
  const Replay a = replay("px4_sample.ulg", "--reference accel");
  ASSERT_EQ(a.rc, 0) << a.err;
  const nlohmann::json ca = nlohmann::json::parse(a.out);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(c["bias_radps"][i].get<double>(), still[i], 2e-4) << "axis " << i;
    EXPECT_NEAR(ca["bias_radps"][i].get<double>(), still[i], 2e-4) << "axis " << i;
    const double scale = c["scale"][i], sigma = c["scale_sigma"][i];
    EXPECT_NEAR(scale, 1.0, 0.05) << "axis " << i;
    if (c["observable"][i].get<bool>() && ca["observable"][i].get<bool>()) {
      const double scale_a = ca["scale"][i], sigma_a = ca["scale_sigma"][i];
      EXPECT_LE(std::abs(scale - scale_a), 3.0 * std::hypot(sigma, sigma_a))
          << "axis " << i << ": " << scale << " ± " << sigma << " against " << scale_a << " ± " << sigma_a;
    }
  }
}

// ArduSub's own log: the IMU at 25 Hz, fast enough, but the vehicle stands still throughout
// (the gyro spans 0.023 rad/s at most).
TEST(real_logs, an_ardupilot_dataflash_log_of_a_vehicle_at_rest_is_refused_as_without_motion) {
  SKIP_WITHOUT("ardusub_small.BIN");
  const Replay r = replay("ardusub_small.BIN");
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_NE(r.err.find("no_motion"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("rate_too_low"), std::string::npos) << r.err;
}

// The same log in the text form (.log), as the independent reader writes it: recognised by
// its content, and refused for the same reason.
TEST(real_logs, an_ardupilot_text_log_is_recognised_and_read_like_its_binary_form) {
  SKIP_WITHOUT("ardusub_small.BIN");
  const std::string log = output_path("ardusub_small", ".log");
  ASSERT_EQ(std::system(("/usr/bin/python3 '" IMUCAL_SOURCE_DIR "/tests/reference/dataflash_reference.py' '" +
                         kLogs + "ardusub_small.BIN' --to-text '" + log + "'").c_str()),
            0);
  const Replay r = replay(log);
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("no_motion"), std::string::npos) << r.err;
  const std::string text_list = output_path("text_list", ".jsonl");
  const std::string binary_list = output_path("binary_list", ".jsonl");
  EXPECT_EQ(imucal("decode '" + log + "' --list > '" + text_list + "' 2>/dev/null"), 0);
  EXPECT_EQ(imucal("decode '" + kLogs + "ardusub_small.BIN' --list > '" + binary_list + "' 2>/dev/null"), 0);
  const std::string listed = slurp(text_list);
  EXPECT_NE(listed.find("\"message\":\"IMU\""), std::string::npos) << listed;
  EXPECT_EQ(listed, slurp(binary_list));
  for (const std::string& f : {log, text_list, binary_list}) std::filesystem::remove(f);
}

// `decode --list` names the streams a log holds, for choosing one.
TEST(real_logs, decode_lists_the_sensor_streams_of_a_log) {
  SKIP_WITHOUT("px4_sample_log_small.ulg");
  const std::string out = output_path("list", ".jsonl");
  ASSERT_EQ(imucal("decode '" + kLogs + "px4_sample_log_small.ulg' --list > '" + out + "' 2>/dev/null"), 0);
  std::ifstream in(out);
  int gyros = 0, used = 0;
  for (std::string line; std::getline(in, line);) {
    const nlohmann::json row = nlohmann::json::parse(line);
    if (row["topic"] == "sensor_gyro") {
      ++gyros;
      EXPECT_TRUE(row.contains("device_id")) << line;
      EXPECT_NEAR(row["rate_hz"].get<double>(), 1.0, 0.3) << line;
    }
    if (!row["used"].empty()) ++used;
  }
  EXPECT_EQ(gyros, 3);
  EXPECT_EQ(used, 2);  // sensor_combined and vehicle_magnetometer 0
  EXPECT_EQ(imucal("decode '" + kLogs + "px4_sample_log_small.ulg' --list -o x.csv 2>/dev/null"), 2);
}

// A protocol named by the user must find frames in the file; a WitMotion decoder run over a
// DataFlash log would otherwise take the rare noise that passes its 8-bit checksum for data.
TEST(real_logs, a_forced_protocol_that_finds_no_frames_is_refused) {
  SKIP_WITHOUT("ardusub_small.BIN");
  const Replay r = replay("ardusub_small.BIN", "--protocol witmotion");
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("no witmotion frames in its first 64 KiB (it looks like a flight log of protocol \"dataflash\")"),
            std::string::npos) << r.err;
}

// The paper method assumes z up; PX4 logs are FRD.
TEST(real_logs, the_paper_method_refuses_a_z_down_log) {
  SKIP_WITHOUT("px4_sample.ulg");
  const Replay r = replay("px4_sample.ulg", "--method paper");
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("not_level_z_up"), std::string::npos) << r.err;
}

// A tlog's tally shows who is on the link.
TEST(real_logs, decode_reports_the_components_of_a_telemetry_log) {
  SKIP_WITHOUT("ardusub_small.tlog");
  const std::string err = output_path("tlog_decode", ".err");
  ASSERT_EQ(imucal("decode '" + kLogs + "ardusub_small.tlog' -o /dev/null 2> '" + err + "'"), 0);
  const nlohmann::json report = imucal::test_support::last_json_line(err);
  ASSERT_TRUE(report.contains("sources")) << report.dump();
  std::uint64_t frames = 0, failures = 0;
  for (const nlohmann::json& c : report["sources"]) {
    frames += c.value("frames", std::uint64_t{0});
    failures += c.value("checksum_errors", std::uint64_t{0}) + c.value("other_checksum_errors", std::uint64_t{0});
  }
  EXPECT_EQ(failures, report["checksum_errors"].get<std::uint64_t>());
  EXPECT_GT(frames, 1000u);
}

}  // namespace
