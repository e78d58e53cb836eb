#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <nlohmann/json.hpp>
#include <random>

#include "imucal/core/error.hpp"
#include "imucal/filter/calibration.hpp"

using namespace imucal::filter;

TEST(calibration_json, has_the_spec_keys_and_round_trips) {
  Calibration c;
  c.device = "imu7";
  c.model = GyroModel::full;
  c.matrix << 1.01, 0.002, 0.0, -0.001, 0.99, 0.0, 0.0, 0.003, 1.02;
  c.bias_radps << 0.01, -0.02, 0.03;
  c.scale_sigma << 1e-4, 2e-4, 3e-4;
  c.bias_sigma_radps << 1e-5, 2e-5, 3e-5;
  c.observable = {true, true, false};
  c.converged = true;
  c.samples = 80000;
  c.updates = 1200;
  c.time_s = 400.0;
  const auto j = to_json(c);
  for (const char* key : {"device", "method", "model", "reference", "scale", "scale_sigma",
                          "bias_radps", "bias_sigma_radps", "matrix", "observable", "converged",
                          "samples", "updates", "time_s"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["scale"][1].get<double>(), 0.99);
  const Calibration back = calibration_from_json(nlohmann::json::parse(j.dump()));
  EXPECT_EQ(back.device, "imu7");
  EXPECT_EQ(back.model, GyroModel::full);
  EXPECT_LT((back.matrix - c.matrix).norm(), 1e-15);
  EXPECT_LT((back.bias_radps - c.bias_radps).norm(), 1e-15);
  EXPECT_EQ(back.observable[2], false);
}

TEST(calibration_json, never_writes_null) {
  Calibration c;
  c.bias_radps[0] = std::nan("");
  const auto text = to_json(c).dump();
  EXPECT_EQ(text.find("null"), std::string::npos);
}

TEST(calibration_json, malformed_object_names_the_key) {
  auto j = to_json(Calibration{});
  j["bias_radps"] = "x";
  try {
    calibration_from_json(j);
    FAIL();
  } catch (const imucal::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bias_radps"), std::string::npos);
  }
}

TEST(calibration_json, text_reads_back_as_the_same_values_and_types) {
  // GIVEN calibrations of both layouts with awkward numbers: integral doubles, tiny and large
  // magnitudes, a device name that needs escaping, counts beyond 32 bits
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-12, 12);
  for (int trial = 0; trial < 200; ++trial) {
    Calibration c;
    c.device = trial % 2 ? "imu\"0\\\n" : "gyro";
    c.model = trial % 3 ? GyroModel::scale_bias : GyroModel::full;
    const auto number = [&] {
      return trial % 5 == 0 ? 1.0 : std::ldexp(mantissa(rng), exponent(rng) * 4);
    };
    for (int i = 0; i < 9; ++i) c.matrix(i / 3, i % 3) = number();
    for (int i = 0; i < 9; ++i) c.matrix_sigma(i / 3, i % 3) = number();
    for (int i = 0; i < 3; ++i) {
      c.bias_radps[i] = number();
      c.scale_sigma[i] = number();
      c.bias_sigma_radps[i] = number();
      c.observable[static_cast<std::size_t>(i)] = (trial >> i) & 1;
    }
    c.converged = trial % 2;
    c.samples = (std::uint64_t{1} << 40) + static_cast<std::uint64_t>(trial);
    c.updates = static_cast<std::uint64_t>(trial);
    c.time_s = trial % 7 == 0 ? 400.0 : number();

    // WHEN written as text
    const std::string text = to_json_text(c);

    // THEN it parses, and every number comes back bit for bit, doubles as doubles (not as
    // integers)
    const nlohmann::json parsed = nlohmann::json::parse(text);
    ASSERT_TRUE(parsed["time_s"].is_number_float()) << text;
    EXPECT_EQ(parsed["time_s"].get<double>(), c.time_s);
    for (int i = 0; i < 3; ++i) {
      ASSERT_TRUE(parsed["bias_radps"][i].is_number_float()) << text;
      EXPECT_EQ(parsed["scale"][i].get<double>(), c.matrix(i, i));
    }
    const Calibration back = calibration_from_json(parsed);
    EXPECT_EQ(back.device, c.device);
    EXPECT_EQ(back.model, c.model);
    EXPECT_EQ(back.matrix, c.matrix);
    EXPECT_EQ(back.bias_radps, c.bias_radps);
    EXPECT_EQ(back.scale_sigma, c.scale_sigma);
    EXPECT_EQ(back.bias_sigma_radps, c.bias_sigma_radps);
    EXPECT_EQ(back.observable, c.observable);
    EXPECT_EQ(back.converged, c.converged);
    EXPECT_EQ(back.samples, c.samples);
    EXPECT_EQ(back.updates, c.updates);
    ASSERT_EQ(parsed.contains("matrix_sigma"), c.model == GyroModel::full);
    if (c.model == GyroModel::full) {
      for (int i = 0; i < 9; ++i)
        EXPECT_EQ(parsed["matrix_sigma"][i / 3][i % 3].get<double>(), c.matrix_sigma(i / 3, i % 3));
    }
  }
}

namespace {

// A calibration that estimates every error: gyro, accelerometer (full) and magnetometer (soft
// iron), with values of the size a real device has.
Calibration with_every_sensor() {
  Calibration c;
  c.device = "imu3";
  c.accel_model = AccelModel::full;
  c.mag_model = MagModel::soft_iron;
  c.matrix.diagonal() << 1.01, 0.99, 1.02;
  c.bias_radps << 0.01, -0.02, 0.03;
  c.scale_sigma << 1e-4, 2e-4, 3e-4;
  c.bias_sigma_radps << 1e-5, 2e-5, 3e-5;
  c.accel.matrix << 1.003, 0.001, 0.0, -0.002, 0.998, 0.0005, 0.0, 0.0015, 1.004;
  c.accel.bias_mps2 << 0.12, -0.08, 0.25;
  c.accel.bias_sigma_mps2 << 0.004, 0.005, 0.006;
  c.accel.scale_sigma << 0.0007, 0.0008, 0.0009;
  c.accel.matrix_sigma << 0.0007, 0.0011, 0.0012, 0.0, 0.0008, 0.0013, 0.0, 0.0, 0.0009;
  c.accel.observable = {true, false, true};
  c.mag.hard_iron_uT << 12.5, -30.25, 4.0;
  c.mag.hard_iron_sigma_uT << 0.3, 0.4, 0.5;
  c.mag.soft_iron << 1.02, 0.01, -0.02, 0.01, 0.97, 0.005, -0.02, 0.005, 1.01;
  c.mag.soft_iron_sigma << 1e-3, 2e-3, 3e-3, 2e-3, 1.5e-3, 2.5e-3, 3e-3, 2.5e-3, 1.2e-3;
  c.mag.field_uT = 48.75;
  c.mag.observable = {true, true, false};
  c.samples = 80000;
  c.updates = 1200;
  c.time_s = 400.0;
  return c;
}

// Keys in nlohmann::json's sorted order at every level: the text read keeping its own key order
// dumps as it does read into sorted objects (both dumps write numbers alike).
bool sorted_at_every_level(const std::string& text) {
  return nlohmann::ordered_json::parse(text).dump() == nlohmann::json::parse(text).dump();
}

}  // namespace

TEST(calibration_json, accel_and_mag_members_round_trip_in_sorted_order) {
  // GIVEN a calibration that estimates the accelerometer's and the magnetometer's errors
  const Calibration c = with_every_sensor();

  // WHEN written as text and read back
  const std::string text = to_json_text(c);
  const nlohmann::json parsed = nlohmann::json::parse(text);
  const Calibration back = calibration_from_json(parsed);

  // THEN its keys are sorted at every level, the nested objects included, it carries both
  // models and both members with their keys, and every value comes back
  EXPECT_TRUE(sorted_at_every_level(text)) << text;
  EXPECT_EQ(parsed["accel_model"], "full");
  EXPECT_EQ(parsed["mag_model"], "soft_iron");
  for (const char* key :
       {"bias_mps2", "bias_sigma_mps2", "matrix", "matrix_sigma", "observable", "scale", "scale_sigma"})
    EXPECT_TRUE(parsed["accel"].contains(key)) << key;
  for (const char* key :
       {"field_uT", "hard_iron_sigma_uT", "hard_iron_uT", "observable", "soft_iron", "soft_iron_sigma"})
    EXPECT_TRUE(parsed["mag"].contains(key)) << key;
  EXPECT_EQ(parsed["accel"].size(), 7u);
  EXPECT_EQ(parsed["mag"].size(), 6u);
  EXPECT_EQ(parsed["accel"]["scale"][1].get<double>(), 0.998);
  EXPECT_EQ(back.accel_model, AccelModel::full);
  EXPECT_EQ(back.mag_model, MagModel::soft_iron);
  EXPECT_EQ(back.accel.matrix, c.accel.matrix);
  EXPECT_EQ(back.mag.soft_iron_sigma, c.mag.soft_iron_sigma);
  EXPECT_EQ(back.accel.bias_mps2, c.accel.bias_mps2);
  EXPECT_EQ(back.accel.bias_sigma_mps2, c.accel.bias_sigma_mps2);
  EXPECT_EQ(back.accel.scale_sigma, c.accel.scale_sigma);
  EXPECT_EQ(back.accel.matrix_sigma, c.accel.matrix_sigma);
  EXPECT_EQ(back.accel.observable, c.accel.observable);
  EXPECT_EQ(back.mag.hard_iron_uT, c.mag.hard_iron_uT);
  EXPECT_EQ(back.mag.hard_iron_sigma_uT, c.mag.hard_iron_sigma_uT);
  EXPECT_EQ(back.mag.soft_iron, c.mag.soft_iron);
  EXPECT_EQ(back.mag.field_uT, c.mag.field_uT);
  EXPECT_EQ(back.mag.observable, c.mag.observable);
  EXPECT_EQ(back.matrix, c.matrix);
}

TEST(calibration_json, keys_are_sorted_with_and_without_each_member) {
  // GIVEN the gyro-only calibration and one with each of the accel and mag members alone
  for (int members = 0; members < 4; ++members) {
    Calibration c = with_every_sensor();
    c.accel_model = members & 1 ? AccelModel::bias : AccelModel::none;
    c.mag_model = members & 2 ? MagModel::hard_iron : MagModel::none;

    // WHEN written as text
    const std::string text = to_json_text(c);

    // THEN its keys are sorted at every level, and a member is there only with its model
    const nlohmann::json parsed = nlohmann::json::parse(text);
    EXPECT_TRUE(sorted_at_every_level(text)) << text;
    EXPECT_EQ(parsed.contains("accel"), (members & 1) != 0) << text;
    EXPECT_EQ(parsed.contains("mag"), (members & 2) != 0) << text;
    EXPECT_EQ(parsed["accel_model"], members & 1 ? "bias" : "none");
    EXPECT_EQ(parsed["mag_model"], members & 2 ? "hard_iron" : "none");
  }
}

TEST(calibration_json, an_object_without_the_models_reads_as_gyro_only) {
  // GIVEN a calibration object written before the accelerometer and magnetometer were estimated
  auto j = to_json(Calibration{});
  j.erase("accel_model");
  j.erase("mag_model");

  // WHEN read
  const Calibration back = calibration_from_json(j);

  // THEN both models are none and their members keep their neutral values
  EXPECT_EQ(back.accel_model, AccelModel::none);
  EXPECT_EQ(back.mag_model, MagModel::none);
  EXPECT_EQ(back.accel.matrix, Eigen::Matrix3d::Identity());
  EXPECT_EQ(back.mag.hard_iron_uT, Eigen::Vector3d::Zero());
}

TEST(calibration_json, malformed_accel_or_mag_names_the_key) {
  // GIVEN objects whose accel or mag member, or model, is broken in one way each
  const auto broken = [](const char* pointer, const nlohmann::json& value) {
    auto j = to_json(with_every_sensor());
    if (value.is_null())
      j.at(nlohmann::json::json_pointer(pointer).parent_pointer())
          .erase(nlohmann::json::json_pointer(pointer).back());
    else
      j[nlohmann::json::json_pointer(pointer)] = value;
    return j;
  };
  const struct {
    nlohmann::json object;
    const char* key;
  } cases[] = {
      {broken("/accel", "x"), "'accel'"},
      {broken("/accel", nullptr), "'accel'"},
      {broken("/accel/bias_mps2", {1.0, 2.0}), "'accel.bias_mps2'"},
      {broken("/accel/matrix/1", {1.0, "a", 0.0}), "'accel.matrix'"},
      {broken("/accel/observable", {true, 1, false}), "'accel.observable'"},
      {broken("/accel_model", "wobbly"), "'accel_model'"},
      {broken("/mag", 3), "'mag'"},
      {broken("/mag/field_uT", "strong"), "'mag.field_uT'"},
      {broken("/mag/hard_iron_uT", nullptr), "'mag.hard_iron_uT'"},
      {broken("/mag/soft_iron", {{1.0, 0.0, 0.0}}), "'mag.soft_iron'"},
      {broken("/mag_model", 1), "'mag_model'"},
  };
  for (const auto& k : cases) {
    // WHEN read THEN an InputError names the key
    try {
      calibration_from_json(k.object);
      ADD_FAILURE() << "no error for " << k.key;
    } catch (const imucal::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(k.key), std::string::npos) << e.what();
    }
  }
}

TEST(calibration_json, correct_inverts_the_accel_and_mag_error_models) {
  // GIVEN the errors of a calibration and a true specific force and field
  const Calibration c = with_every_sensor();
  const Eigen::Vector3d f(0.3, -0.2, 9.81);
  const Eigen::Vector3d m(22.0, -3.0, -41.0);

  // WHEN measured through those errors and corrected
  const Eigen::Vector3d f_back = c.accel.correct(c.accel.matrix * f + c.accel.bias_mps2);
  const Eigen::Vector3d m_back = c.mag.correct(c.mag.soft_iron * m + c.mag.hard_iron_uT);

  // THEN the true values come back
  EXPECT_LT((f_back - f).norm(), 1e-12);
  EXPECT_LT((m_back - m).norm(), 1e-12);
}

TEST(calibration_json, the_thermal_member_round_trips_and_carries_the_offset_to_a_temperature) {
  // GIVEN a calibration whose offset holds at 35 °C and moves by (1, −2, 0.5)e-4 rad/s per °C
  Calibration c;
  c.bias_radps << 0.01, -0.02, 0.03;
  c.has_thermal = true;
  c.thermal.temperature_degC = 35.0;
  c.thermal.offset_slope_radps_per_degC << 1e-4, -2e-4, 5e-5;
  c.thermal.offset_slope_sigma_radps_per_degC << 1e-6, 2e-6, 3e-6;
  c.thermal.rest_min_degC = 21.5;
  c.thermal.rest_max_degC = 35.0;
  c.thermal.observable = {true, true, false};
  // WHEN it goes through its JSON text
  const Calibration back = calibration_from_json(to_json(c));
  // THEN every member reads back
  ASSERT_TRUE(back.has_thermal);
  EXPECT_EQ(back.thermal.temperature_degC, 35.0);
  EXPECT_EQ(back.thermal.offset_slope_radps_per_degC, c.thermal.offset_slope_radps_per_degC);
  EXPECT_EQ(back.thermal.offset_slope_sigma_radps_per_degC, c.thermal.offset_slope_sigma_radps_per_degC);
  EXPECT_EQ(back.thermal.rest_min_degC, 21.5);
  EXPECT_EQ(back.thermal.rest_max_degC, 35.0);
  EXPECT_EQ(back.thermal.observable, c.thermal.observable);
  // AND at 25 °C the offset is 10 °C of slope lower, and the corrected rate subtracts that one
  const Eigen::Vector3d at_25 = back.bias_at(25.0);
  EXPECT_NEAR(at_25.x(), 0.01 - 1e-3, 1e-15);
  EXPECT_NEAR(at_25.y(), -0.02 + 2e-3, 1e-15);
  EXPECT_NEAR(at_25.z(), 0.03 - 5e-4, 1e-15);
  EXPECT_LT((back.correct(at_25, 25.0)).norm(), 1e-15);
  // AND without a thermal member nothing depends on the temperature
  Calibration plain;
  plain.bias_radps = c.bias_radps;
  EXPECT_FALSE(to_json(plain).contains("thermal"));
  EXPECT_EQ(plain.bias_at(80.0), plain.bias_radps);
}

TEST(calibration_json, a_malformed_thermal_member_names_the_key) {
  Calibration c;
  c.has_thermal = true;
  nlohmann::json j = to_json(c);
  j["thermal"].erase("temperature_degC");
  try {
    calibration_from_json(j);
    FAIL();
  } catch (const imucal::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("thermal.temperature_degC"), std::string::npos) << e.what();
  }
}

TEST(calibration_json, the_object_and_the_text_hold_the_same_members_and_values) {
  // GIVEN calibrations with every optional member, or none of them, and values that are not finite
  for (int variant = 0; variant < 8; ++variant) {
    Calibration c = with_every_sensor();
    c.accel_model = variant & 1 ? AccelModel::full : AccelModel::none;
    c.mag_model = variant & 2 ? MagModel::soft_iron : MagModel::none;
    c.has_thermal = (variant & 4) != 0;
    c.thermal.temperature_degC = 31.25;
    c.needs = {{"rotate_z", "turn it about z"}, {"rest", "hold it still"}};
    c.eta_s = variant % 3 == 0 ? std::optional<double>(12.5) : std::nullopt;
    c.device = "imu\"1";
    c.bias_sigma_radps[1] = std::numeric_limits<double>::quiet_NaN();
    c.time_s = std::numeric_limits<double>::infinity();

    // WHEN built as an object and written as text
    const nlohmann::json object = to_json(c);
    const nlohmann::json from_text = nlohmann::json::parse(to_json_text(c));

    // THEN both hold the same members with the same values, non-finite numbers as 0
    EXPECT_EQ(object, from_text) << object.dump() << "\n" << from_text.dump();
    EXPECT_EQ(object["time_s"].get<double>(), 0.0);
    EXPECT_EQ(object.contains("thermal"), c.has_thermal);
  }
}
