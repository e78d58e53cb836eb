// MAVLink: our encoder's HIGHRES_IMU and SCALED_IMU in v2 frames and RAW_IMU in v1 frames, one
// message a sample.
#include "mavlink_example.hpp"

#include "protocol/mavlink_encoder.hpp"
#include "protocol/mavlink_messages.hpp"

namespace imucal::examples {

ExampleTolerance mavlink_tolerance() {
  ExampleTolerance tol;
  tol.accel_mps2 = 0.5 * protocol::mavlink::kMps2PerMilliG + 1e-9;
  tol.gyro_radps = 0.5 * protocol::mavlink::kRadpsPerMilliRadps + 1e-9;
  tol.mag_uT = 0.5 * protocol::mavlink::kMicroteslaPerMilligauss + 1e-9;
  return tol;
}

namespace {

enum class MavlinkImuMessage { kHighresImu, kScaledImu, kRawImu };

ExampleStream mavlink_example(const char* label, int version, MavlinkImuMessage message, int samples) {
  protocol::MavlinkEncoderOptions o;
  o.version = version;
  protocol::MavlinkEncoder encoder(o);
  ExampleStream e;
  e.label = label;
  e.serial_reads = true;
  for (int i = 0; i < samples; ++i) {
    const ImuSample s = example_sample(i);
    switch (message) {
      case MavlinkImuMessage::kHighresImu: encoder.encode_highres_imu(s, e.bytes); break;
      case MavlinkImuMessage::kScaledImu: encoder.encode_scaled_imu(s, e.bytes); break;
      case MavlinkImuMessage::kRawImu: encoder.encode_raw_imu(s, e.bytes); break;
    }
    e.expected.push_back(s);
  }
  e.tolerance = mavlink_tolerance();
  return e;
}

std::vector<ExampleStream> mavlink_examples(int samples) {
  return {mavlink_example("MavlinkHighresImuV2", 2, MavlinkImuMessage::kHighresImu, samples),
          mavlink_example("MavlinkScaledImuV2", 2, MavlinkImuMessage::kScaledImu, samples),
          mavlink_example("MavlinkRawImuV1", 1, MavlinkImuMessage::kRawImu, samples)};
}

const ExampleRegistration kMavlinkExample("mavlink", mavlink_examples);

}  // namespace

}  // namespace imucal::examples
