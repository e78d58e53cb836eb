#include "protocol/ros_messages.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/units.hpp"

namespace imucal::protocol::ros {
namespace {


// Reads the primitives of a serialised message: CDR (after its encapsulation header, each
// aligned to its size) or ROS 1 (packed, little-endian).
class FieldReader {
 public:
  FieldReader(std::span<const std::uint8_t> data, Serialization serialization)
      : aligned_(serialization == Serialization::cdr) {
    if (!aligned_) {
      body_ = data;
      return;
    }
    if (data.size() < 4 || data[0] != 0x00 || (data[1] != 0x00 && data[1] != 0x01)) {
      ok_ = false;
      return;
    }
    little_ = data[1] == 0x01;
    body_ = data.subspan(4);
  }
  bool ok() const { return ok_; }

  template <class T>
  T read() {
    align(sizeof(T));
    T value{};
    if (!ok_ || pos_ + sizeof(T) > body_.size()) {
      ok_ = false;
      return value;
    }
    std::uint8_t bytes[sizeof(T)];
    std::memcpy(bytes, body_.data() + pos_, sizeof(T));
    if (!little_) std::reverse(bytes, bytes + sizeof(T));
    std::memcpy(&value, bytes, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }

  void skip_string() {
    const std::uint32_t length = read<std::uint32_t>();
    if (!ok_ || length > body_.size() - pos_) {
      ok_ = false;
      return;
    }
    pos_ += length;
  }

  void skip_doubles(std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) (void)read<double>();
  }

  void read_vector(Vec3d& v) {
    for (int i = 0; i < 3; ++i) v[i] = read<double>();
  }

 private:
  void align(std::size_t n) {
    if (aligned_) pos_ = (pos_ + n - 1) / n * n;
  }

  std::span<const std::uint8_t> body_;
  std::size_t pos_ = 0;
  bool little_ = true;
  bool ok_ = true;
  bool aligned_;
};

std::int64_t read_header(FieldReader& r, Serialization serialization) {
  std::int64_t sec = 0;
  if (serialization == Serialization::ros1) {
    (void)r.read<std::uint32_t>();  // seq
    sec = r.read<std::uint32_t>();
  } else {
    sec = r.read<std::int32_t>();
  }
  const std::uint32_t nanosec = r.read<std::uint32_t>();
  r.skip_string();  // frame_id
  return sec * 1'000'000'000 + nanosec;
}

// Readings beyond these are no measurement (a publisher's uninitialised memory, a damaged
// message): 1e6 rad/s and m/s^2, 1000 T. No IMU or magnetometer comes near them.
constexpr double kMaxRate_radps = 1e6;
constexpr double kMaxAccel_mps2 = 1e6;
constexpr double kMaxField_T = 1e3;

bool plausible(const Vec3d& v, double max_abs) {
  for (double x : v)
    if (!std::isfinite(x) || std::abs(x) > max_abs) return false;
  return true;
}

}  // namespace

std::optional<StampedReading> parse_imu(std::span<const std::uint8_t> data, Serialization serialization) {
  FieldReader r(data, serialization);
  StampedReading out;
  out.stamp_ns = read_header(r, serialization);
  r.skip_doubles(4 + 9);  // orientation and its covariance
  Vec3d gyro{};
  r.read_vector(gyro);
  const double gyro_covariance0 = r.read<double>();
  r.skip_doubles(8);
  Vec3d accel{};
  r.read_vector(accel);
  const double accel_covariance0 = r.read<double>();
  r.skip_doubles(8);
  if (!r.ok()) return std::nullopt;
  if (gyro_covariance0 != -1.0 && !plausible(gyro, kMaxRate_radps)) return std::nullopt;
  if (accel_covariance0 != -1.0 && !plausible(accel, kMaxAccel_mps2)) return std::nullopt;
  if (gyro_covariance0 != -1.0) {
    out.sample.gyro_radps = gyro;
    out.sample.present |= ImuSample::kGyro;
  }
  if (accel_covariance0 != -1.0) {
    out.sample.accel_mps2 = accel;
    out.sample.present |= ImuSample::kAccel;
  }
  return out;
}

std::optional<StampedReading> parse_magnetic_field(std::span<const std::uint8_t> data,
                                                   Serialization serialization) {
  FieldReader r(data, serialization);
  StampedReading out;
  out.stamp_ns = read_header(r, serialization);
  Vec3d field_T{};
  r.read_vector(field_T);
  const double covariance0 = r.read<double>();
  r.skip_doubles(8);
  if (!r.ok()) return std::nullopt;
  if (covariance0 != -1.0 && !plausible(field_T, kMaxField_T)) return std::nullopt;
  if (covariance0 != -1.0) {
    for (int i = 0; i < 3; ++i) out.sample.mag_uT[i] = field_T[i] * units::kMicroteslaPerTesla;
    out.sample.present |= ImuSample::kMag;
  }
  return out;
}

}  // namespace imucal::protocol::ros
