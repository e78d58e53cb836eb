// libFuzzer target: HID and CAN layout files. Any JSON is either rejected with ConfigError or
// yields a layout whose decoder and encoder then run on a few reports without fault.
#include <vector>

#include <nlohmann/json.hpp>

#include "imucal/core/error.hpp"
#include "protocol/can_decoder.hpp"
#include "protocol/can_encoder.hpp"
#include "protocol/function_sink.hpp"
#include "protocol/hid_decoder.hpp"
#include "protocol/hid_encoder.hpp"

using namespace imucal::protocol;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;
  FunctionSink sink([](const imucal::ImuSample&) {});
  imucal::ImuSample s;
  s.present = imucal::ImuSample::kGyro | imucal::ImuSample::kAccel | imucal::ImuSample::kMag;
  s.gyro_radps = {1, -2, 3};
  s.accel_mps2 = {9.8, 0, -1};
  s.mag_uT = {40, 0, -20};
  try {
    const HidLayout layout = HidLayout::from_json(j, "fuzz");
    HidDecoder d(layout);
    HidEncoder e(layout);
    for (int i = 0; i < 3; ++i) d.feed(e.encode(s, i * 1'000'000), i, sink);
    d.feed({data, size}, 4, sink);
    (void)d.apply_feature_report({data, size});
  } catch (const imucal::ConfigError&) {
  }
  try {
    const CanLayout layout = CanLayout::from_json(j, "fuzz");
    CanDecoder d(layout);
    CanEncoder e(layout);
    std::vector<CanFdFrame> frames;
    e.encode(s, 3, frames);
    for (const auto& f : frames) d.feed_frame(f, 1, sink);
  } catch (const imucal::ConfigError&) {
  }
  return 0;
}
