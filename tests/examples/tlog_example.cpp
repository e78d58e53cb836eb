// MAVLink telemetry log: HIGHRES_IMU packets from our encoder, each after its 8-byte
// big-endian time in microseconds, as a ground station records them.
#include "mavlink_example.hpp"

#include "protocol/byte_order.hpp"
#include "protocol/mavlink_encoder.hpp"

namespace imucal::examples {

namespace {

std::vector<ExampleStream> tlog_examples(int samples) {
  protocol::MavlinkEncoder encoder;
  ExampleStream e;
  e.label = "Tlog";
  for (int i = 0; i < samples; ++i) {
    const ImuSample s = example_sample(i);
    std::uint8_t time_us[8];
    protocol::bytes::store_u64_be(time_us, 1'700'000'000'000'000ULL + static_cast<std::uint64_t>(i) * 5000);
    e.bytes.insert(e.bytes.end(), time_us, time_us + 8);
    encoder.encode_highres_imu(s, e.bytes);
    e.expected.push_back(s);
  }
  e.tolerance = mavlink_tolerance();
  return {e};
}

const ExampleRegistration kTlogExample("tlog", tlog_examples);

}  // namespace

}  // namespace imucal::examples
