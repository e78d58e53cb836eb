#include "protocol/mavlink_encoder.hpp"

#include "protocol/byte_order.hpp"
#include "protocol/mavlink_crc.hpp"
#include "protocol/quantize.hpp"

namespace imucal::protocol {

using namespace mavlink;

MavlinkEncoder::MavlinkEncoder(const MavlinkEncoderOptions& options) : options_(options) {}

std::size_t MavlinkEncoder::encode_message(std::uint32_t msgid, std::uint8_t crc_extra,
                                           std::span<const std::uint8_t> payload,
                                           std::vector<std::uint8_t>& out) {
  const bool v2 = options_.version != 1;
  std::size_t length = std::min(payload.size(), kMaxPayloadBytes);
  if (v2 && options_.truncate) {
    while (length > 1 && payload[length - 1] == 0) --length;
  }
  const std::size_t start = out.size();
  if (v2) {
    const std::uint8_t incompat = options_.sign ? kIncompatSigned : 0;
    out.insert(out.end(), {kStxV2, static_cast<std::uint8_t>(length), incompat, 0, seq_,
                           options_.sysid, options_.compid, static_cast<std::uint8_t>(msgid),
                           static_cast<std::uint8_t>(msgid >> 8),
                           static_cast<std::uint8_t>(msgid >> 16)});
  } else {
    out.insert(out.end(), {kStxV1, static_cast<std::uint8_t>(length), seq_, options_.sysid,
                           options_.compid, static_cast<std::uint8_t>(msgid)});
  }
  out.insert(out.end(), payload.begin(), payload.begin() + static_cast<std::ptrdiff_t>(length));
  std::uint16_t crc = crc16(out.data() + start + 1, out.size() - start - 1);
  crc = crc16(&crc_extra, 1, crc);
  out.push_back(static_cast<std::uint8_t>(crc));
  out.push_back(static_cast<std::uint8_t>(crc >> 8));
  if (v2 && options_.sign) {
    // link id, 48-bit timestamp; the 48-bit MAC is left zero (no key is configured).
    out.push_back(0);
    for (int i = 0; i < 6; ++i) {
      out.push_back(static_cast<std::uint8_t>(options_.signature_timestamp >> (8 * i)));
    }
    out.insert(out.end(), 6, 0);
    ++options_.signature_timestamp;
  }
  ++seq_;
  return out.size() - start;
}

std::size_t MavlinkEncoder::encode_highres_imu(const ImuSample& s, std::vector<std::uint8_t>& out,
                                               std::uint8_t imu_id) {
  std::uint8_t p[highres_imu::kBytes] = {};
  bytes::store_u64_le(p + highres_imu::kTimeUsec, static_cast<std::uint64_t>(s.time_ns / 1000));
  std::uint16_t updated = 0;
  auto floats = [&p](std::size_t offset, const Vec3d& v, double scale) {
    for (int i = 0; i < 3; ++i) bytes::store_f32_le(p + offset + 4 * i, static_cast<float>(v[i] * scale));
  };
  if (s.has_accel()) {
    floats(highres_imu::kAccel, s.accel_mps2, 1.0);
    updated |= highres_imu::kAccelUpdated;
  }
  if (s.has_gyro()) {
    floats(highres_imu::kGyro, s.gyro_radps, 1.0);
    updated |= highres_imu::kGyroUpdated;
  }
  if (s.has_mag()) {
    floats(highres_imu::kMag, s.mag_uT, 1.0 / kMicroteslaPerGauss);
    updated |= highres_imu::kMagUpdated;
  }
  if (s.has_temperature()) {
    bytes::store_f32_le(p + highres_imu::kTemperature, static_cast<float>(s.temperature_degC));
    updated |= highres_imu::kTemperatureUpdated;
  }
  bytes::store_u16_le(p + highres_imu::kFieldsUpdated, updated);
  p[highres_imu::kId] = imu_id;
  const std::size_t length = options_.version == 1 ? highres_imu::kId : highres_imu::kBytes;
  return encode_message(kMsgHighresImu, 93, std::span<const std::uint8_t>(p, length), out);
}

namespace {

void store_counts(std::uint8_t* p, const Vec3d& v, double si_per_count) {
  for (int i = 0; i < 3; ++i) {
    bytes::store_u16_le(p + 2 * i,
                        static_cast<std::uint16_t>(quantize<std::int16_t>(v[i] / si_per_count)));
  }
}

void store_temperature(std::uint8_t* p, const ImuSample& s) {
  if (!s.has_temperature()) return;  // 0 on the wire: not provided
  std::int16_t t = quantize<std::int16_t>(s.temperature_degC / kDegCPerCentiDegC);
  if (t == kNoTemperature) t = 1;  // the message set's spelling of 0 degC
  bytes::store_u16_le(p, static_cast<std::uint16_t>(t));
}

}  // namespace

std::size_t MavlinkEncoder::encode_scaled_imu(const ImuSample& s, std::vector<std::uint8_t>& out,
                                              int instance) {
  std::uint8_t p[scaled_imu::kBytes] = {};
  bytes::store_u32_le(p + scaled_imu::kTimeBootMs,
                      static_cast<std::uint32_t>(s.time_ns / 1'000'000));
  if (s.has_accel()) store_counts(p + scaled_imu::kAccel, s.accel_mps2, kMps2PerMilliG);
  if (s.has_gyro()) store_counts(p + scaled_imu::kGyro, s.gyro_radps, kRadpsPerMilliRadps);
  if (s.has_mag()) store_counts(p + scaled_imu::kMag, s.mag_uT, kMicroteslaPerMilligauss);
  store_temperature(p + scaled_imu::kTemperature, s);
  const std::uint32_t msgid = instance == 1 ? kMsgScaledImu2 : instance == 2 ? kMsgScaledImu3
                                                                              : kMsgScaledImu;
  const std::uint8_t crc_extra = instance == 1 ? 76 : instance == 2 ? 46 : 170;
  const std::size_t length = options_.version == 1 ? scaled_imu::kTemperature : scaled_imu::kBytes;
  return encode_message(msgid, crc_extra, std::span<const std::uint8_t>(p, length), out);
}

std::size_t MavlinkEncoder::encode_raw_imu(const ImuSample& s, std::vector<std::uint8_t>& out,
                                           std::uint8_t imu_id) {
  std::uint8_t p[raw_imu::kBytes] = {};
  bytes::store_u64_le(p + raw_imu::kTimeUsec, static_cast<std::uint64_t>(s.time_ns / 1000));
  if (s.has_accel()) store_counts(p + raw_imu::kAccel, s.accel_mps2, options_.raw_accel_mps2_per_count);
  if (s.has_gyro()) store_counts(p + raw_imu::kGyro, s.gyro_radps, options_.raw_gyro_radps_per_count);
  if (s.has_mag()) store_counts(p + raw_imu::kMag, s.mag_uT, options_.raw_mag_uT_per_count);
  p[raw_imu::kId] = imu_id;
  store_temperature(p + raw_imu::kTemperature, s);
  // v1 carries no extension fields.
  const std::size_t length = options_.version == 1 ? raw_imu::kId : raw_imu::kBytes;
  return encode_message(kMsgRawImu, 144, std::span<const std::uint8_t>(p, length), out);
}

std::size_t MavlinkEncoder::encode_heartbeat(std::vector<std::uint8_t>& out) {
  // custom_mode 0, type MAV_TYPE_QUADROTOR, autopilot MAV_AUTOPILOT_GENERIC, base_mode 0,
  // system_status MAV_STATE_ACTIVE, mavlink_version 3.
  const std::uint8_t p[9] = {0, 0, 0, 0, 2, 0, 0, 4, 3};
  return encode_message(kMsgHeartbeat, 50, p, out);
}

}  // namespace imucal::protocol
