// A calibration of what an autopilot streams, composed with its current parameters
// (src/autopilot/calibration_parameters.hpp, docs/autopilot_parameters.md eq. A.1–A.4). Each
// test builds a sensor whose raw readings have known errors, corrects them as the autopilot's
// own code does with the current parameters (the formulas written out here, after PX4's
// sensor_calibration and ArduPilot's AP_InertialSensor / AP_Compass), works out the calibration
// imucal finds of that stream, and checks that the composed parameters correct the raw
// readings to the truth.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/LU>

#include "autopilot/calibration_parameters.hpp"
#include "imucal/core/error.hpp"

namespace imucal::autopilot {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;
using Eigen::Matrix3d;
using Eigen::Vector3d;

Vector3d get3(const Parameters& p, const std::string& prefix, const std::string& suffix) {
  return {p.at(prefix + "X" + suffix), p.at(prefix + "Y" + suffix), p.at(prefix + "Z" + suffix)};
}
void set3(Parameters& p, const std::string& prefix, const std::string& suffix, const Vector3d& v) {
  p[prefix + "X" + suffix] = v.x();
  p[prefix + "Y" + suffix] = v.y();
  p[prefix + "Z" + suffix] = v.z();
}
Matrix3d symmetric(const Vector3d& d, const Vector3d& o) {
  Matrix3d m;
  m << d[0], o[0], o[1], o[0], d[1], o[2], o[1], o[2], d[2];
  return m;
}

// The sensor: raw gyro = t + c_g; raw accel = A·f + c_a (A diagonal); raw field = S·m + h_raw.
struct Sensor {
  Vector3d gyro_offset{0.012, -0.007, 0.003};
  Vector3d accel_gain{1.02, 0.985, 1.01};
  Vector3d accel_offset{0.31, -0.12, 0.25};
  Matrix3d soft_iron = symmetric({1.05, 0.97, 0.99}, {0.02, -0.01, 0.015});
  Vector3d hard_iron_uT{22.0, -15.0, 8.0};
};

filter::Calibration converged() {
  filter::Calibration c;
  c.converged = true;
  c.accel_model = filter::AccelModel::scale_bias;
  c.mag_model = filter::MagModel::soft_iron;
  return c;
}

TEST(autopilot_parameters, px4_parameters_correct_the_raw_readings_to_the_truth) {
  const Sensor sensor;
  // the autopilot's current calibration: part of the way there
  Parameters current = {{"SENS_BOARD_ROT", 0}, {"SENS_BOARD_X_OFF", 0}, {"SENS_BOARD_Y_OFF", 0}, {"SENS_BOARD_Z_OFF", 0}};
  const Vector3d o_g{0.010, -0.004, 0.0}, o_a{0.2, 0.0, 0.1}, k_a{1.0, 1.01, 0.99}, o_m{0.1, -0.2, 0.0};
  const Matrix3d m_now = symmetric({1.01, 0.99, 1.0}, {0.0, 0.005, 0.0});
  set3(current, "CAL_GYRO0_", "OFF", o_g);
  set3(current, "CAL_ACC0_", "OFF", o_a);
  set3(current, "CAL_ACC0_", "SCALE", k_a);
  set3(current, "CAL_MAG0_", "OFF", o_m);
  set3(current, "CAL_MAG0_", "SCALE", m_now.diagonal());
  set3(current, "CAL_MAG0_", "ODIAG", {m_now(0, 1), m_now(0, 2), m_now(1, 2)});
  // the stream: PX4's correction of the raw readings, in gauss for the compass
  // gyro s = r − o = t + (c − o); accel s = (A·f + c − o)∘k; mag s = M·(r − o) = M·S·m + M·(h − o)
  filter::Calibration c = converged();
  c.bias_radps = sensor.gyro_offset - o_g;
  c.accel.matrix = k_a.cwiseProduct(sensor.accel_gain).asDiagonal();
  c.accel.bias_mps2 = (sensor.accel_offset - o_a).cwiseProduct(k_a);
  const Matrix3d ms = m_now * sensor.soft_iron;  // imucal finds Sm, h in µT
  c.mag.soft_iron = ms;
  c.mag.hard_iron_uT = m_now * (sensor.hard_iron_uT * 0.01 - o_m) * 100.0;

  const ParameterExport e = compose_parameters(Autopilot::px4, c, current, 0);
  // WHEN the raw readings are corrected with the new parameters THEN they read the truth
  const Vector3d t{0.5, -1.2, 2.0}, f{0.3, -0.4, 9.81}, m_uT{20.0, -3.0, 42.0};
  const Vector3d gyro = (t + sensor.gyro_offset) - get3(e.values, "CAL_GYRO0_", "OFF");
  EXPECT_TRUE(gyro.isApprox(t, 1e-12)) << gyro.transpose();
  const Vector3d raw_a = sensor.accel_gain.cwiseProduct(f) + sensor.accel_offset;
  const Vector3d accel = (raw_a - get3(e.values, "CAL_ACC0_", "OFF")).cwiseProduct(get3(e.values, "CAL_ACC0_", "SCALE"));
  EXPECT_TRUE(accel.isApprox(f, 1e-12)) << accel.transpose();
  const Vector3d raw_m_gauss = (sensor.soft_iron * m_uT + sensor.hard_iron_uT) * 0.01;
  const Matrix3d m_new = symmetric(get3(e.values, "CAL_MAG0_", "SCALE"), get3(e.values, "CAL_MAG0_", "ODIAG"));
  const Vector3d mag_uT = m_new * (raw_m_gauss - get3(e.values, "CAL_MAG0_", "OFF")) * 100.0;
  EXPECT_TRUE(mag_uT.isApprox(m_uT, 1e-9)) << mag_uT.transpose();
  // AND the gyro's scale is said to be left out
  ASSERT_FALSE(e.notes.empty());
  EXPECT_THAT(e.notes.front(), HasSubstr("no gyro scale parameter"));
}

TEST(autopilot_parameters, ardupilot_parameters_correct_the_raw_readings_to_the_truth) {
  const Sensor sensor;
  // second IMU and compass: INS_GYR2OFFS_X, INS_ACC2OFFS_X, INS_ACC2SCAL_X, COMPASS_OFS2_X ...
  Parameters current = {{"AHRS_ORIENTATION", 0}, {"INS_GYRO_CAL", 1}};
  const Vector3d o_g{0.002, 0.001, -0.003}, o_a{0.0, 0.05, -0.1}, k_a{1.0, 1.0, 1.0}, o_m{-150.0, 100.0, -40.0};
  set3(current, "INS_GYR2OFFS_", "", o_g);
  set3(current, "INS_ACC2OFFS_", "", o_a);
  set3(current, "INS_ACC2SCAL_", "", k_a);
  set3(current, "COMPASS_OFS2_", "", o_m);
  set3(current, "COMPASS_DIA2_", "", {1.0, 1.0, 1.0});
  set3(current, "COMPASS_ODI2_", "", {0.0, 0.0, 0.0});
  filter::Calibration c = converged();
  c.bias_radps = sensor.gyro_offset - o_g;
  c.accel.matrix = sensor.accel_gain.asDiagonal();
  c.accel.bias_mps2 = sensor.accel_offset - o_a;
  // ArduPilot adds its offsets, in milligauss: s = M·(r + o)
  c.mag.soft_iron = sensor.soft_iron;
  c.mag.hard_iron_uT = (sensor.hard_iron_uT * 10.0 + o_m) / 10.0;

  const ParameterExport e = compose_parameters(Autopilot::ardupilot, c, current, 1);
  const Vector3d t{-0.3, 0.8, 1.5}, f{9.81, 0.2, -0.1}, m_uT{-10.0, 25.0, 40.0};
  const Vector3d gyro = (t + sensor.gyro_offset) - get3(e.values, "INS_GYR2OFFS_", "");
  EXPECT_TRUE(gyro.isApprox(t, 1e-12));
  const Vector3d accel = (sensor.accel_gain.cwiseProduct(f) + sensor.accel_offset - get3(e.values, "INS_ACC2OFFS_", ""))
                             .cwiseProduct(get3(e.values, "INS_ACC2SCAL_", ""));
  EXPECT_TRUE(accel.isApprox(f, 1e-12));
  const Vector3d raw_mg = (sensor.soft_iron * m_uT + sensor.hard_iron_uT) * 10.0;
  const Matrix3d m_new = symmetric(get3(e.values, "COMPASS_DIA2_", ""), get3(e.values, "COMPASS_ODI2_", ""));
  const Vector3d mag_uT = m_new * (raw_mg + get3(e.values, "COMPASS_OFS2_", "")) / 10.0;
  EXPECT_TRUE(mag_uT.isApprox(m_uT, 1e-9)) << mag_uT.transpose();
  // AND INS_GYRO_CAL = 1 is named: the boot calibration would replace the offsets
  bool boot_note = false;
  for (const std::string& n : e.notes) boot_note = boot_note || n.find("INS_GYRO_CAL = 1") != std::string::npos;
  EXPECT_TRUE(boot_note);
}

// Rotations written out as PX4's and ArduPilot's rotate() code turns a vector: yaw 90 (value 2)
// takes (x, y, z) to (−y, x, z); roll 180 (value 8) to (x, −y, −z).
Matrix3d yaw90() {
  Matrix3d r;
  r << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  return r;
}
Matrix3d roll180() { return Vector3d(1, -1, -1).asDiagonal(); }

TEST(autopilot_parameters, a_rotated_board_is_composed_in_the_sensors_axes) {
  const Sensor sensor;
  // PX4 with SENS_BOARD_ROT = 2 (yaw 90): the stream is R·(correction in the sensor's axes)
  Parameters current = {{"SENS_BOARD_ROT", 2}, {"SENS_BOARD_X_OFF", 0}, {"SENS_BOARD_Y_OFF", 0}, {"SENS_BOARD_Z_OFF", 0},
                        {"CAL_GYRO0_ROT", -1}, {"CAL_ACC0_ROT", -1}, {"CAL_MAG0_ROT", -1}};
  const Vector3d o_g{0.004, 0.0, -0.001}, o_a{0.1, -0.05, 0.0}, k_a{1.0, 1.0, 1.0};
  set3(current, "CAL_GYRO0_", "OFF", o_g);
  set3(current, "CAL_ACC0_", "OFF", o_a);
  set3(current, "CAL_ACC0_", "SCALE", k_a);
  set3(current, "CAL_MAG0_", "OFF", Vector3d::Zero());
  set3(current, "CAL_MAG0_", "SCALE", Vector3d::Ones());
  set3(current, "CAL_MAG0_", "ODIAG", Vector3d::Zero());
  const Matrix3d r = yaw90();
  // the sensor's errors in its own axes; the truth t is in the body's: the sensor reads Rᵀ·t
  filter::Calibration c = converged();
  c.bias_radps = r * (sensor.gyro_offset - o_g);
  c.accel.matrix = r * sensor.accel_gain.asDiagonal() * r.transpose();  // diagonal under a 90° turn
  c.accel.bias_mps2 = r * (sensor.accel_offset - o_a);
  c.mag.soft_iron = r * sensor.soft_iron * r.transpose();
  c.mag.hard_iron_uT = r * sensor.hard_iron_uT;
  const ParameterExport e = compose_parameters(Autopilot::px4, c, current, 0);
  const Vector3d t{0.5, -1.2, 2.0}, f{0.3, -0.4, 9.81}, m_uT{20.0, -3.0, 42.0};
  const Vector3d gyro = r * ((r.transpose() * t + sensor.gyro_offset) - get3(e.values, "CAL_GYRO0_", "OFF"));
  EXPECT_TRUE(gyro.isApprox(t, 1e-12)) << gyro.transpose();
  const Vector3d raw_a = sensor.accel_gain.cwiseProduct(r.transpose() * f) + sensor.accel_offset;
  const Vector3d accel =
      r * (raw_a - get3(e.values, "CAL_ACC0_", "OFF")).cwiseProduct(get3(e.values, "CAL_ACC0_", "SCALE"));
  EXPECT_TRUE(accel.isApprox(f, 1e-12)) << accel.transpose();
  const Vector3d raw_m = (sensor.soft_iron * (r.transpose() * m_uT) + sensor.hard_iron_uT) * 0.01;
  const Matrix3d m_new = symmetric(get3(e.values, "CAL_MAG0_", "SCALE"), get3(e.values, "CAL_MAG0_", "ODIAG"));
  const Vector3d mag = r * m_new * (raw_m - get3(e.values, "CAL_MAG0_", "OFF")) * 100.0;
  EXPECT_TRUE(mag.isApprox(m_uT, 1e-9)) << mag.transpose();

  // ArduPilot with AHRS_ORIENTATION = 8 (roll 180): offsets before the board's rotation
  Parameters ap = {{"AHRS_ORIENTATION", 8}};
  set3(ap, "INS_GYROFFS_", "", o_g);
  const Matrix3d rb = roll180();
  filter::Calibration g = converged();
  g.accel_model = filter::AccelModel::none;
  g.mag_model = filter::MagModel::none;
  g.bias_radps = rb * (sensor.gyro_offset - o_g);
  const ParameterExport a = compose_parameters(Autopilot::ardupilot, g, ap, 0);
  const Vector3d gyro_ap = rb * ((rb.transpose() * t + sensor.gyro_offset) - get3(a.values, "INS_GYROFFS_", ""));
  EXPECT_TRUE(gyro_ap.isApprox(t, 1e-12)) << gyro_ap.transpose();
}

TEST(autopilot_parameters, what_cannot_be_composed_is_refused_by_name) {
  filter::Calibration c = converged();
  c.mag_model = filter::MagModel::none;
  Parameters px4 = {{"SENS_BOARD_ROT", 0}, {"SENS_BOARD_X_OFF", 0}, {"SENS_BOARD_Y_OFF", 0}, {"SENS_BOARD_Z_OFF", 0}};
  set3(px4, "CAL_GYRO0_", "OFF", Vector3d::Zero());
  set3(px4, "CAL_ACC0_", "OFF", Vector3d::Zero());
  set3(px4, "CAL_ACC0_", "SCALE", Vector3d::Ones());
  // a rotation beyond the shared table
  px4["SENS_BOARD_ROT"] = 45;
  EXPECT_THAT([&] { compose_parameters(Autopilot::px4, c, px4, 0); },
              ThrowsMessage<InputError>(HasSubstr("SENS_BOARD_ROT = 45: a rotation outside the shared table")));
  // missing parameters, every one named
  px4["SENS_BOARD_ROT"] = 0;
  px4.erase("CAL_ACC0_YSCALE");
  px4.erase("CAL_GYRO0_ZOFF");
  EXPECT_THAT([&] { compose_parameters(Autopilot::px4, c, px4, 0); },
              ThrowsMessage<InputError>(HasSubstr("lack CAL_GYRO0_ZOFF, CAL_ACC0_YSCALE")));
  // a parameter every sensor needs is named once
  Parameters no_board = px4;
  no_board.erase("SENS_BOARD_ROT");
  try {
    compose_parameters(Autopilot::px4, c, no_board, 0);
    ADD_FAILURE() << "composed without SENS_BOARD_ROT";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find("SENS_BOARD_ROT"), m.rfind("SENS_BOARD_ROT")) << m;
  }
  // a calibration that has not converged
  c.converged = false;
  c.needs = {{"rotate_z", "rotate about z by at least 90° and stop"}};
  EXPECT_THAT([&] { compose_parameters(Autopilot::px4, c, px4, 0); },
              ThrowsMessage<InputError>(HasSubstr("has not converged: rotate about z")));
  // an instance autopilots do not have
  c.converged = true;
  EXPECT_THAT([&] { compose_parameters(Autopilot::px4, c, px4, 3); }, ThrowsMessage<InputError>(HasSubstr("0, 1 and 2")));
}

TEST(autopilot_parameters, an_asymmetric_compass_matrix_is_written_symmetric_and_said) {
  filter::Calibration c = converged();
  c.accel_model = filter::AccelModel::none;
  Matrix3d sm = Matrix3d::Identity();
  sm(0, 1) = 0.04;  // not symmetric
  c.mag.soft_iron = sm;
  Parameters ap = {{"AHRS_ORIENTATION", 0}};
  set3(ap, "INS_GYROFFS_", "", Vector3d::Zero());
  set3(ap, "COMPASS_OFS_", "", Vector3d::Zero());
  set3(ap, "COMPASS_DIA_", "", Vector3d::Ones());
  set3(ap, "COMPASS_ODI_", "", Vector3d::Zero());
  const ParameterExport e = compose_parameters(Autopilot::ardupilot, c, ap, 0);
  EXPECT_NEAR(e.values.at("COMPASS_ODI_X"), -0.02, 1e-12);  // the mean of −0.04 and 0
  bool said = false;
  for (const std::string& n : e.notes) said = said || n.find("asymmetric part (largest 0.02)") != std::string::npos;
  EXPECT_TRUE(said);
  // AND only what was estimated is written: no accelerometer parameters
  EXPECT_EQ(e.values.count("INS_ACCOFFS_X"), 0u);
}

}  // namespace
}  // namespace imucal::autopilot
