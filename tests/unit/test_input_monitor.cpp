// Input that cannot be calibrated is named with what was measured and what is needed.
#include <gtest/gtest.h>

#include <cmath>

#include "pipeline/input_monitor.hpp"

namespace {

using imucal::ImuSample;
using imucal::InputMonitor;

ImuSample sample(double t_s, double wx, double ax = 0.0) {
  ImuSample s;
  s.time_ns = static_cast<std::int64_t>(std::llround(t_s * 1e9));
  s.gyro_radps = {wx, 0.001, -0.002};
  s.accel_mps2 = {ax, 0.0, 9.81};
  s.present = ImuSample::kGyro | ImuSample::kAccel;
  return s;
}

// A turn of 1 rad/s for 2 s in the middle, tiny noise elsewhere.
InputMonitor stream(double rate_hz, double duration_s, bool turning = true) {
  InputMonitor m;
  const int n = static_cast<int>(rate_hz * duration_s);
  for (int k = 0; k < n; ++k) {
    const double t = k / rate_hz;
    const double turn = turning && t > 4.0 && t < 6.0 ? 1.0 : 0.0;
    m.observe(sample(t, turn + 1e-4 * ((k * 7919) % 13 - 6), 0.01 * (k % 5)));
  }
  return m;
}

TEST(input_monitor, a_stream_fast_enough_and_turning_is_no_problem) {
  const InputMonitor m = stream(25.0, 10.0);
  EXPECT_NEAR(m.gyro_rate_hz(), 25.0, 1e-6);
  EXPECT_FALSE(m.problem(200, true, "dataflash"));
}

TEST(input_monitor, a_slow_gyro_is_refused_with_its_rate_and_where_to_raise_it) {
  const InputMonitor m = stream(4.0, 60.0);  // a ground station's stream
  EXPECT_NEAR(m.gyro_rate_hz(), 4.0, 1e-6);
  const auto p = m.problem(0, true, "tlog");
  ASSERT_TRUE(p);
  EXPECT_EQ(p->code, "rate_too_low");
  EXPECT_NE(p->message.find("4.0 Hz"), std::string::npos) << p->message;
  EXPECT_NE(p->message.find("12.5 Hz"), std::string::npos) << p->message;
  EXPECT_NE(p->message.find("SRn_RAW_SENS"), std::string::npos) << p->message;
  // while streaming, the daemon's own window rate decides
  EXPECT_EQ(m.live_problem(4.0, "mavlink")->code, "rate_too_low");
  EXPECT_FALSE(m.live_problem(200.0, "mavlink"));
}

TEST(input_monitor, a_clock_slightly_slow_still_passes) {
  const InputMonitor m = stream(12.45, 20.0);
  EXPECT_FALSE(m.problem(100, true, "csv"));
}

TEST(input_monitor, bursts_between_long_gaps_are_measured_over_the_whole_input) {
  InputMonitor m;
  for (int k = 0; k < 50; ++k) {  // pairs 10 ms apart, one pair a second
    m.observe(sample(k, 0.5 * (k % 2)));
    m.observe(sample(k + 0.01, 0.5 * (k % 2)));
  }
  EXPECT_LT(m.gyro_rate_hz(), 3.0);
  EXPECT_EQ(m.problem(50, true, "mavlink")->code, "rate_too_low");
}

TEST(input_monitor, a_device_that_never_turned_cannot_give_scale_factors) {
  const InputMonitor m = stream(200.0, 10.0, false);
  const auto p = m.problem(2000, true, "ulog");
  ASSERT_TRUE(p);
  EXPECT_EQ(p->code, "no_motion");
  EXPECT_FALSE(m.live_problem(200.0, "ulog"));  // not yet: the person may still start
}

TEST(input_monitor, a_sensor_stuck_at_one_value_is_named) {
  InputMonitor m;
  for (int k = 0; k < 400; ++k) m.observe(sample(k * 0.005, 0.25));
  EXPECT_EQ(m.problem(400, true, "csv")->code, "gyro_stuck");
  EXPECT_EQ(m.live_problem(200.0, "csv")->code, "gyro_stuck");
  InputMonitor a;
  for (int k = 0; k < 400; ++k) a.observe(sample(k * 0.005, std::sin(k * 0.01), 0.5));
  EXPECT_EQ(a.problem(400, true, "csv")->code, "accel_stuck");
}

TEST(input_monitor, no_gyro_and_no_ticks_are_named) {
  InputMonitor none;
  ImuSample mag;
  mag.present = ImuSample::kMag;
  none.observe(mag);
  EXPECT_EQ(none.problem(0, true, "csv")->code, "no_gyro");
  const InputMonitor m = stream(100.0, 5.0);
  EXPECT_EQ(m.problem(0, true, "csv")->code, "gaps_only");
}

}  // namespace

// The paper method's start must be level with z up; an FRD device reads gravity on -z.
TEST(input_monitor, the_paper_method_needs_a_level_start_with_z_up) {
  InputMonitor up = stream(200.0, 2.0);
  EXPECT_FALSE(up.paper_start_problem());
  InputMonitor down;
  for (int k = 0; k < 100; ++k) {
    ImuSample s = sample(k * 0.005, 0.01 * (k % 3));
    s.accel_mps2 = {0.1, -0.2, -9.8};
    down.observe(s);
  }
  const auto p = down.paper_start_problem();
  ASSERT_TRUE(p);
  EXPECT_EQ(p->code, "not_level_z_up");
  EXPECT_NE(p->message.find("FRD"), std::string::npos) << p->message;
  InputMonitor few;
  few.observe(sample(0.0, 0.0));
  EXPECT_FALSE(few.paper_start_problem());  // not before the start is known
}
