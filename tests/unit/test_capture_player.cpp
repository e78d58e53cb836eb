// The replay transport: pacing against a synthetic clock (the elapsed values passed in, never
// wall time), speed, looping, bad rows, and which decoder a capture gets.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <chrono>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "imucal/core/error.hpp"
#include "capture/capture_player.hpp"
#include "capture/capture_writer.hpp"
#include "protocol/function_sink.hpp"
#include "protocol/hid_encoder.hpp"
#include "protocol/witmotion_encoder.hpp"
#include "support/temp_dir.hpp"

namespace imucal::capture {
namespace {

using std::chrono::milliseconds;
using std::chrono::nanoseconds;
using ::testing::HasSubstr;
using imucal::test_support::TempDir;

constexpr std::int64_t kMs = 1'000'000;

// A gyro-only sample CSV: n rows at 100 Hz starting at t0_s.
std::string csv_rows(int n, double t0_s = 10.0) {
  std::string s = "time_s,gyr_x_radps,gyr_y_radps,gyr_z_radps\n";
  for (int i = 0; i < n; ++i) {
    char line[80];
    std::snprintf(line, sizeof line, "%.3f,%d,0,0\n", t0_s + 0.01 * i, i);
    s += line;
  }
  return s;
}

struct Collected {
  std::vector<ImuSample> samples;
  protocol::FunctionSink<std::function<void(const ImuSample&)>> sink{
      [this](const ImuSample& s) { samples.push_back(s); }};
};

CapturePlayerOptions at_speed(double speed, bool loop = false) {
  CapturePlayerOptions o;
  o.speed = speed;
  o.loop = loop;
  return o;
}

TEST(capture_player, delivers_each_sample_when_it_is_due) {
  TempDir dir;
  CapturePlayer player(dir.write("a.csv", csv_rows(5)), at_speed(1.0));
  EXPECT_EQ(player.protocol(), "csv");
  Collected got;
  // GIVEN rows 10 ms apart; WHEN play starts THEN only the first is due, the next at 10 ms
  EXPECT_EQ(player.play(nanoseconds(0), got.sink), nanoseconds(10 * kMs));
  ASSERT_EQ(got.samples.size(), 1u);
  EXPECT_EQ(got.samples[0].time_ns, 10'000'000'000);  // the capture's own clock
  EXPECT_EQ(player.play(nanoseconds(10 * kMs - 1), got.sink), nanoseconds(10 * kMs));
  EXPECT_EQ(got.samples.size(), 1u);
  EXPECT_EQ(player.play(nanoseconds(25 * kMs), got.sink), nanoseconds(30 * kMs));
  EXPECT_EQ(got.samples.size(), 3u);
  // AND at the end nullopt, with everything delivered in order
  EXPECT_EQ(player.play(nanoseconds(1000 * kMs), got.sink), std::nullopt);
  ASSERT_EQ(got.samples.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(got.samples[i].gyro_radps[0], i);
  EXPECT_EQ(player.samples(), 5u);
  EXPECT_DOUBLE_EQ(player.progress(), 1.0);
}

TEST(capture_player, speed_scales_the_due_times_and_max_samples_bounds_a_call) {
  TempDir dir;
  const std::string path = dir.write("a.csv", csv_rows(10));
  CapturePlayer fast(path, at_speed(2.0));
  Collected got;
  EXPECT_EQ(fast.play(nanoseconds(0), got.sink), nanoseconds(5 * kMs));
  // Rows up to 40 ms of capture time are due at 20 ms; three per call at most.
  const auto next = fast.play(nanoseconds(20 * kMs), got.sink, 3);
  EXPECT_EQ(got.samples.size(), 4u);
  ASSERT_TRUE(next);
  EXPECT_LE(*next, nanoseconds(20 * kMs));  // stopped early: more is due already
  EXPECT_EQ(fast.play(nanoseconds(20 * kMs), got.sink), nanoseconds(25 * kMs));
  EXPECT_EQ(got.samples.size(), 5u);
}

TEST(capture_player, as_fast_as_possible_delivers_everything_at_once) {
  TempDir dir;
  CapturePlayer player(dir.write("a.csv", csv_rows(100)), at_speed(0.0));
  Collected got;
  EXPECT_EQ(player.play(nanoseconds(0), got.sink, 30), nanoseconds(0));
  EXPECT_EQ(got.samples.size(), 30u);
  while (player.play(nanoseconds(0), got.sink, 30)) {
  }
  EXPECT_EQ(got.samples.size(), 100u);
}

TEST(capture_player, a_pipe_is_read_once_for_the_format_probe_and_the_rows) {
  // GIVEN a sample CSV of 20,000 rows (more than the probe's 64 KiB) coming through a pipe, as
  // from `imucal replay <(command)`
  TempDir dir;
  const std::string fifo = dir.file("capture.csv");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string text = csv_rows(20'000);
  ASSERT_GT(text.size(), 64u * 1024u);
  std::thread writer([&] { std::ofstream(fifo, std::ios::binary) << text; });

  // WHEN it is played as fast as possible
  std::size_t samples = 0;
  {
    CapturePlayer player(fifo, at_speed(0.0));
    Collected got;
    while (player.play(nanoseconds(0), got.sink)) {
    }
    samples = got.samples.size();
    EXPECT_EQ(player.format(), "sample CSV");
  }
  writer.join();

  // THEN every row arrives: the probe's look at the start took none of them
  EXPECT_EQ(samples, 20'000u);
}

TEST(capture_player, a_piped_capture_s_errors_name_the_pipe) {
  TempDir dir;
  const std::string fifo = dir.file("bad.csv");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::thread writer([&] { std::ofstream(fifo, std::ios::binary) << csv_rows(3) << "x,1,2,3\n"; });
  CapturePlayerOptions options = at_speed(0.0);
  options.strict = true;
  try {
    CapturePlayer player(fifo, options);
    Collected got;
    while (player.play(nanoseconds(0), got.sink)) {
    }
    ADD_FAILURE() << "no error for the malformed row";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(fifo + ":5:"));
  }
  writer.join();
}

TEST(capture_player, looping_continues_the_clock_and_the_sample_times) {
  TempDir dir;
  CapturePlayer player(dir.write("a.csv", csv_rows(3)), at_speed(1.0, /*loop=*/true));
  Collected got;
  // Three rows span 20 ms; the second pass starts one period (10 ms) after the last row.
  auto next = player.play(nanoseconds(55 * kMs), got.sink);
  ASSERT_TRUE(next);
  EXPECT_EQ(*next, nanoseconds(60 * kMs));
  ASSERT_EQ(got.samples.size(), 6u);
  for (std::size_t i = 0; i < got.samples.size(); ++i) {
    EXPECT_EQ(got.samples[i].time_ns, 10'000'000'000 + static_cast<std::int64_t>(i) * 10 * kMs);
  }
  // The third pass has begun: its first row is the one due at 60 ms.
  EXPECT_EQ(player.loops(), 2u);
  // Never the end while looping.
  EXPECT_TRUE(player.play(nanoseconds(10'000 * kMs), got.sink, 100'000));
  EXPECT_EQ(player.loops(), 333u);
}

TEST(capture_player, a_clock_going_back_does_not_stall_play) {
  TempDir dir;
  // The device restarted its clock between rows 2 and 3.
  const std::string path = dir.write("a.csv",
                                     "time_s,gyr_x_radps,gyr_y_radps,gyr_z_radps\n"
                                     "5.00,0,0,0\n5.01,1,0,0\n0.00,2,0,0\n0.01,3,0,0\n");
  CapturePlayer player(path, at_speed(1.0));
  Collected got;
  EXPECT_EQ(player.play(nanoseconds(10 * kMs), got.sink), nanoseconds(20 * kMs));
  EXPECT_EQ(got.samples.size(), 3u);  // the step back is due at once, after its predecessor
  EXPECT_EQ(got.samples[2].time_ns, 0);
  EXPECT_EQ(player.play(nanoseconds(20 * kMs), got.sink), std::nullopt);
}

TEST(capture_player, malformed_rows_are_counted_or_reported) {
  TempDir dir;
  const std::string path = dir.write("bad.csv",
                                     "time_s,gyr_x_radps,gyr_y_radps,gyr_z_radps\n"
                                     "0.00,0,0,0\n0.01,x,0,0\n0.02,2,0,0\n");
  {
    CapturePlayer player(path, at_speed(0.0));
    Collected got;
    while (player.play(nanoseconds(0), got.sink)) {
    }
    EXPECT_EQ(got.samples.size(), 2u);
    EXPECT_EQ(player.decoder_counters().malformed, 1u);
    EXPECT_EQ(player.decoder_counters().frames, 3u);
    EXPECT_EQ(player.decoder_counters().samples, 2u);
  }
  CapturePlayerOptions strict = at_speed(0.0);
  strict.strict = true;
  CapturePlayer player(path, strict);
  Collected got;
  EXPECT_THAT([&] { player.play(nanoseconds(0), got.sink); },
              ::testing::ThrowsMessage<InputError>(HasSubstr(path + ":3:")));
}

// A WitMotion capture: one record per instant (accel, gyro, mag frames), `n` instants 5 ms apart.
std::string witmotion_capture(const TempDir& dir, int n, bool live = false) {
  const std::string path = dir.file("wit.imucap");
  CaptureHeader h;
  h.protocol = "witmotion";
  CaptureWriter w(path, h, live);
  protocol::WitmotionEncoder encoder;
  for (int i = 0; i < n; ++i) {
    ImuSample s;
    s.present = ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag;
    s.gyro_radps = {0.001 * i, 0, 0};
    std::vector<std::uint8_t> bytes;
    encoder.encode(s, bytes);
    w.write(1'000 * kMs + i * 5 * kMs, bytes);
  }
  w.finish();
  return path;
}

TEST(capture_player, records_are_paced_by_their_arrival_time) {
  TempDir dir;
  CapturePlayer player(witmotion_capture(dir, 4), at_speed(1.0));
  EXPECT_EQ(player.protocol(), "witmotion");
  EXPECT_EQ(player.format(), "imucal capture");
  Collected got;
  // Three samples (one per frame) per record, all due with their record.
  EXPECT_EQ(player.play(nanoseconds(0), got.sink), nanoseconds(5 * kMs));
  ASSERT_EQ(got.samples.size(), 3u);
  for (const auto& s : got.samples) EXPECT_EQ(s.time_ns, 1'000 * kMs);  // arrival time
  EXPECT_EQ(player.play(nanoseconds(12 * kMs), got.sink), nanoseconds(15 * kMs));
  EXPECT_EQ(got.samples.size(), 9u);
  EXPECT_EQ(player.play(nanoseconds(15 * kMs), got.sink), std::nullopt);
  EXPECT_EQ(player.decoder_counters().frames, 12u);
  EXPECT_EQ(player.decoder_counters().checksum_errors, 0u);
}

TEST(capture_player, a_capture_cut_off_plays_its_complete_records) {
  TempDir dir;
  const std::string path = witmotion_capture(dir, 4);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 5);
  CapturePlayer player(path, at_speed(0.0));
  Collected got;
  while (player.play(nanoseconds(0), got.sink)) {
  }
  EXPECT_EQ(got.samples.size(), 9u);
  EXPECT_EQ(player.truncated_records(), 1u);
}

TEST(capture_player, raw_dumps_arrive_at_the_baud_rate) {
  TempDir dir;
  protocol::WitmotionEncoder encoder;
  std::vector<std::uint8_t> bytes;
  for (int i = 0; i < 1000; ++i) {  // 11,000 bytes: read in three chunks
    ImuSample s;
    s.present = ImuSample::kGyro;
    encoder.encode(s, bytes);
  }
  const std::string path = dir.file("wit.bin");
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                              static_cast<std::streamsize>(bytes.size()));
  CapturePlayerOptions o = at_speed(0.0);
  o.protocol = "auto";
  o.decoder_options = {{"baud", 1100}};  // 110 bytes/s: a 11-byte frame every 100 ms
  CapturePlayer player(path, o);
  Collected got;
  while (player.play(nanoseconds(0), got.sink)) {
  }
  ASSERT_EQ(got.samples.size(), 1000u);
  // Each frame carries the time its last byte came on the line, wherever the chunks the file
  // is read in end (to 1 us: nanosecond rounding of the byte times).
  for (std::size_t i = 0; i < got.samples.size(); ++i) {
    const double end_s = 0.1 * static_cast<double>(i + 1);
    EXPECT_NEAR(static_cast<double>(got.samples[i].time_ns), end_s * 1e9, 1e3) << i;
  }
}

TEST(capture_player, protocol_and_option_errors_name_the_problem) {
  TempDir dir;
  const std::string wit = witmotion_capture(dir, 2);
  CapturePlayerOptions o;
  o.protocol = "morse";
  EXPECT_THAT([&] { CapturePlayer p(wit, o); },
              ::testing::ThrowsMessage<ConfigError>(HasSubstr("protocol: unknown \"morse\"")));
  o.protocol = "mavlink";
  EXPECT_THAT([&] { CapturePlayer p(wit, o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("of protocol \"witmotion\"")));
  o.protocol = "auto";
  o.decoder_options = {{"gyro_range", 5}};
  EXPECT_THAT([&] { CapturePlayer p(wit, o); },
              ::testing::ThrowsMessage<ConfigError>(HasSubstr("gyro_range")));
  const std::string csv = dir.write("a.csv", csv_rows(2));
  o.protocol = "hidrec";
  o.decoder_options = nullptr;
  EXPECT_THAT([&] { CapturePlayer p(csv, o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("needs an imucal capture")));
  o.protocol = "auto";
  const std::string junk = dir.write("junk.bin", std::string(100, '\x01'));
  EXPECT_THROW(CapturePlayer(junk, o), InputError);
  EXPECT_THROW(CapturePlayer(dir.file("missing.csv"), o), InputError);
}

}  // namespace
}  // namespace imucal::capture

namespace imucal::capture {
namespace {

TEST(capture_player, a_looped_hid_capture_keeps_its_sample_times_increasing) {
  TempDir dir;
  const std::string path = dir.file("pad.imucap");
  {
    CaptureHeader h;
    h.transport = "hidraw";
    h.protocol = "hid";
    h.options = {{"layout", "dualsense"}};
    CaptureWriter w(path, h);
    protocol::HidEncoder encoder(protocol::HidLayout::load("dualsense"));
    for (int i = 0; i < 50; ++i) {
      ImuSample s;
      s.present = ImuSample::kGyro | ImuSample::kAccel;
      s.accel_mps2 = {0, 0, 9.8};
      w.write(i * 4 * kMs, encoder.encode(s, 7'000 * kMs + i * 4 * kMs));
    }
    w.finish();
  }
  CapturePlayer player(path, at_speed(0.0, /*loop=*/true));
  EXPECT_EQ(player.protocol(), "hid");
  Collected got;
  player.play(nanoseconds(0), got.sink, 160);
  ASSERT_EQ(got.samples.size(), 160u);
  EXPECT_EQ(player.loops(), 3u);
  for (std::size_t i = 1; i < got.samples.size(); ++i) {
    // The report clock ticks in 1/3 us: each step is 4 ms to within a tick.
    EXPECT_NEAR(static_cast<double>(got.samples[i].time_ns - got.samples[i - 1].time_ns), 4e6, 334)
        << i;
  }
}

}  // namespace
}  // namespace imucal::capture
