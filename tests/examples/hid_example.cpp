// HID: our encoder's input reports through the shipped DualSense and DualShock 4 layouts, one
// report per read, with the device's tick counter running at the sample times.
#include "example_stream.hpp"

#include "protocol/hid_encoder.hpp"

namespace imucal::examples {

namespace {

ExampleStream hid_example(const char* label, const char* layout_name, int samples) {
  const protocol::HidLayout layout = protocol::HidLayout::load(layout_name);
  const protocol::HidEncoder encoder(layout);
  ExampleStream e;
  e.label = label;
  e.options = {{"layout", layout_name}};
  for (int i = 0; i < samples; ++i) {
    const ImuSample s = with_sensors(example_sample(i), layout.present_bits());
    e.records.push_back(encoder.encode(s, s.time_ns));
    e.expected.push_back(s);
  }
  e.tolerance.gyro_radps = 0.5 * layout.sensors[0].si_per_count * (1 + 1e-9);
  e.tolerance.accel_mps2 = 0.5 * layout.sensors[1].si_per_count * (1 + 1e-9);
  e.tolerance.mag_uT = 0.5 * layout.sensors[2].si_per_count * (1 + 1e-9);
  return e;
}

std::vector<ExampleStream> hid_examples(int samples) {
  return {hid_example("HidDualSense", "dualsense", samples), hid_example("HidDs4", "ds4", samples)};
}

const ExampleRegistration kHidExample("hid", hid_examples);

}  // namespace

}  // namespace imucal::examples
