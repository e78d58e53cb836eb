// SocketCAN: MM7.10 frames as struct can_frame records, one per read.
#include "can_example.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "protocol/can_encoder.hpp"

namespace imucal::examples {

namespace {

constexpr const char* kExampleCanLayout = "bosch-mm7";

}  // namespace

ExampleStream can_layout_example(const char* label, int samples, const CanFramesWriter& write) {
  const protocol::CanLayout layout = protocol::CanLayout::load(kExampleCanLayout);
  const protocol::CanEncoder encoder(layout);
  ExampleStream e;
  e.label = label;
  e.options = {{"layout", kExampleCanLayout}};
  std::vector<protocol::CanFdFrame> frames;
  for (int i = 0; i < samples; ++i) {
    const ImuSample s = with_sensors(example_sample(i), layout.sensors);
    frames.clear();
    encoder.encode(s, static_cast<std::uint32_t>(i), frames);
    write(e, s, frames);
    e.expected.push_back(s);
  }
  e.tolerance = can_tolerance(layout);
  return e;
}

ExampleTolerance can_tolerance(const protocol::CanLayout& layout) {
  ExampleTolerance tol;
  for (const auto& message : layout.messages) {
    for (const auto& signal : message.signals) {
      if (!signal.target) continue;
      const double half = 0.5 * std::abs(signal.factor * signal.si_per_unit) * (1 + 1e-9) + 1e-12;
      double& t = signal.target->sensor == 0   ? tol.gyro_radps
                  : signal.target->sensor == 1 ? tol.accel_mps2
                                               : tol.mag_uT;
      t = std::max(t, half);
    }
  }
  return tol;
}

namespace {

void write_can_records(ExampleStream& e, const ImuSample&, const std::vector<protocol::CanFdFrame>& frames) {
  for (const auto& f : frames) {
    protocol::CanFrame record;
    record.can_id = f.can_id;
    record.len = f.len;
    std::memcpy(record.data, f.data, protocol::kCanMaxDataBytes);
    const auto* bytes = reinterpret_cast<const std::uint8_t*>(&record);
    e.records.emplace_back(bytes, bytes + sizeof record);
  }
}

std::vector<ExampleStream> can_examples(int samples) {
  return {can_layout_example("CanMm7", samples, write_can_records)};
}

const ExampleRegistration kCanExample("can", can_examples);

}  // namespace

}  // namespace imucal::examples
