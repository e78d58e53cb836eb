#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "imucal/error.hpp"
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
