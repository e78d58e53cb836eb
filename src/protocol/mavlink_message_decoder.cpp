#include "protocol/mavlink_message_decoder.hpp"

#include <cmath>
#include <cstring>

#include "protocol/byte_order.hpp"

namespace imucal::protocol {

using namespace mavlink;

namespace {
// Modular, so that a nonsense time far beyond 2262 cannot overflow (it only wraps).
std::int64_t usec_to_ns(std::uint64_t usec) { return static_cast<std::int64_t>(usec * 1000u); }
}  // namespace

MavlinkMessageDecoder::MavlinkMessageDecoder(const MavlinkOptions& options) : options_(options) {}

bool MavlinkMessageDecoder::is_imu_message(std::uint32_t msgid) noexcept {
  return msgid == kMsgHighresImu || msgid == kMsgScaledImu || msgid == kMsgScaledImu2 ||
         msgid == kMsgScaledImu3 || msgid == kMsgRawImu;
}

void MavlinkMessageDecoder::handle(const MavlinkFrame& frame, std::int64_t arrival_ns,
                                   SampleSink& sink, DecoderCounters& counters) const noexcept {
  int instance = -1;
  std::size_t full_length = 0;
  bool wanted = false;
  switch (frame.msgid) {
    case kMsgHighresImu:
      full_length = highres_imu::kBytes;
      wanted = options_.use_highres_imu;
      break;
    case kMsgScaledImu:
    case kMsgScaledImu2:
    case kMsgScaledImu3:
      full_length = scaled_imu::kBytes;
      wanted = options_.use_scaled_imu;
      instance = frame.msgid == kMsgScaledImu ? 0 : frame.msgid == kMsgScaledImu2 ? 1 : 2;
      break;
    case kMsgRawImu:
      full_length = raw_imu::kBytes;
      wanted = options_.use_raw_imu;
      break;
    default:
      break;
  }
  if (full_length == 0 || !frame.verified || (frame.incompat_flags & ~kIncompatSigned) != 0) {
    ++counters.unknown_messages;
    return;
  }
  if (only_msgid_ != 0 && frame.msgid != only_msgid_) wanted = false;
  if (!wanted || (options_.sysid && frame.sysid != *options_.sysid) ||
      (options_.compid && frame.compid != *options_.compid)) {
    ++counters.filtered;
    return;
  }

  // MAVLink 2 drops trailing zero bytes; restore them (and accept untruncated payloads).
  std::uint8_t payload[kMaxPayloadBytes + 1] = {};
  std::memcpy(payload, frame.payload, frame.payload_length);
  const std::uint8_t* p = payload;

  ImuSample s;
  std::int64_t device_ns = 0;
  auto int16_triplet = [p](std::size_t offset, double scale, Vec3d& v) {
    for (int i = 0; i < 3; ++i) v[i] = bytes::load_i16_le(p + offset + 2 * i) * scale;
  };
  auto centi_degC = [p, &s](std::size_t offset) {
    const std::int16_t t = bytes::load_i16_le(p + offset);
    if (t == kNoTemperature) return;
    s.temperature_degC = t * kDegCPerCentiDegC;
    s.present |= ImuSample::kTemperature;
  };
  switch (frame.msgid) {
    case kMsgHighresImu: {
      instance = p[highres_imu::kId];
      const std::uint16_t updated = bytes::load_u16_le(p + highres_imu::kFieldsUpdated);
      bool finite = true;
      auto floats = [p, &finite](std::size_t offset, double scale, Vec3d& v) {
        for (int i = 0; i < 3; ++i) {
          const float f = bytes::load_f32_le(p + offset + 4 * i);
          finite = finite && std::isfinite(f);
          v[i] = f * scale;
        }
      };
      // Only sensors whose three axes were all updated are samples; stale values are not.
      if ((updated & highres_imu::kAccelUpdated) == highres_imu::kAccelUpdated) {
        floats(highres_imu::kAccel, 1.0, s.accel_mps2);
        s.present |= ImuSample::kAccel;
      }
      if ((updated & highres_imu::kGyroUpdated) == highres_imu::kGyroUpdated) {
        floats(highres_imu::kGyro, 1.0, s.gyro_radps);
        s.present |= ImuSample::kGyro;
      }
      if ((updated & highres_imu::kMagUpdated) == highres_imu::kMagUpdated) {
        floats(highres_imu::kMag, kMicroteslaPerGauss, s.mag_uT);
        s.present |= ImuSample::kMag;
      }
      if ((updated & highres_imu::kTemperatureUpdated) != 0 && s.present != 0) {
        const float t = bytes::load_f32_le(p + highres_imu::kTemperature);
        finite = finite && std::isfinite(t);
        s.temperature_degC = t;
        s.present |= ImuSample::kTemperature;
      }
      // NaN or infinity on the wire (a sender's failed sensor) must not reach the filter.
      if (!finite) {
        ++counters.malformed;
        return;
      }
      device_ns = usec_to_ns(bytes::load_u64_le(p + highres_imu::kTimeUsec));
      break;
    }
    case kMsgRawImu:
      instance = p[raw_imu::kId];
      int16_triplet(raw_imu::kAccel, options_.raw_accel_mps2_per_count, s.accel_mps2);
      int16_triplet(raw_imu::kGyro, options_.raw_gyro_radps_per_count, s.gyro_radps);
      int16_triplet(raw_imu::kMag, options_.raw_mag_uT_per_count, s.mag_uT);
      s.present = ImuSample::kAccel | ImuSample::kGyro | ImuSample::kMag;
      centi_degC(raw_imu::kTemperature);
      device_ns = usec_to_ns(bytes::load_u64_le(p + raw_imu::kTimeUsec));
      break;
    default:  // SCALED_IMU, SCALED_IMU2, SCALED_IMU3
      int16_triplet(scaled_imu::kAccel, kMps2PerMilliG, s.accel_mps2);
      int16_triplet(scaled_imu::kGyro, kRadpsPerMilliRadps, s.gyro_radps);
      int16_triplet(scaled_imu::kMag, kMicroteslaPerMilligauss, s.mag_uT);
      s.present = ImuSample::kAccel | ImuSample::kGyro | ImuSample::kMag;
      centi_degC(scaled_imu::kTemperature);
      device_ns = static_cast<std::int64_t>(bytes::load_u32_le(p + scaled_imu::kTimeBootMs)) *
                  1'000'000;
      break;
  }
  if (instance != options_.imu) {
    ++counters.filtered;
    return;
  }
  if (s.present == 0) return;
  s.time_ns = options_.time_source == MavlinkOptions::TimeSource::kDevice ? device_ns : arrival_ns;
  ++counters.samples;
  sink.on_sample(s);
}

}  // namespace imucal::protocol
