// Decoder for PX4 ULog files (.ulg; layout in ulog_format.hpp and protocols/ulog/README.md).
//
// It reads the format definitions and topic subscriptions as they come, then takes the IMU from
// the logged topics: sensor_combined, or sensor_gyro / sensor_accel, and the magnetometer from
// sensor_combined's own field (older logs), vehicle_magnetometer or sensor_mag (UlogOptions).
// Samples carry the logged timestamps. Axes are PX4's body frame, FRD (x forward, y right,
// z down), as logged.
//
// A log with incompatibility bits this decoder does not know is refused (every message counted
// as unknown), as the specification asks. Appended data (flag bits) is followed from its offset on; a message cut off at an appended
// offset or at the end of the file is dropped. Dropout messages mark lost data: the gap shows
// in the samples' times.
//
// Memory: definitions are kept in storage sized at construction (ulog_formats.hpp); at most
// kMaxTracked IMU topic instances are followed.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "protocol/stream_decoder.hpp"
#include "protocol/ulog_format.hpp"
#include "protocol/ulog_formats.hpp"
#include "protocol/ulog_options.hpp"

namespace imucal::protocol {

class UlogDecoder final : public StreamDecoder {
 public:
  static constexpr std::size_t kMaxTracked = 32;

  explicit UlogDecoder(const UlogOptions& options = {});

  // [{"topic", "instance", "records", "first_time_s", "last_time_s", "rate_hz", "device_id"
  // (when the topic has one), "used" (sensors taken from it: "gyro", "accel", "mag")}].
  nlohmann::json describe_sources() const override;

 private:
  enum class Topic : std::uint8_t { kCombined, kGyro, kAccel, kMag, kVehicleMag };

  static constexpr std::size_t kAbsent = static_cast<std::size_t>(-1);

  // Byte offsets of the fields a topic's struct provides (kAbsent where it has none).
  struct Plan {
    std::size_t timestamp = kAbsent;         // uint64 us
    std::size_t timestamp_sample = kAbsent;  // uint64 us, when the sensor was sampled
    std::array<std::size_t, 3> gyro{kAbsent, kAbsent, kAbsent};   // float rad/s
    std::array<std::size_t, 3> accel{kAbsent, kAbsent, kAbsent};  // float m/s^2
    std::array<std::size_t, 3> mag{kAbsent, kAbsent, kAbsent};    // float gauss
    std::size_t accel_relative = kAbsent;    // int32 us after timestamp
    std::size_t mag_relative = kAbsent;      // int32 us after timestamp
    std::size_t temperature = kAbsent;       // float degC
    std::size_t device_id = kAbsent;         // uint32
    std::size_t min_bytes = 0;               // the struct must be at least this long
  };

  enum Use : std::uint8_t { kUseGyro = 1, kUseAccel = 2, kUseMag = 4 };

  struct Tracked {
    Topic topic = Topic::kCombined;
    std::uint8_t multi_id = 0;
    std::uint16_t msg_id = 0;
    bool active = false;  // not removed
    Plan plan;
    std::uint8_t use = 0;  // Use bits, set by select_sources()
    std::uint64_t records = 0;
    bool has_device_id = false;
    std::uint32_t device_id = 0;  // of the first record
    std::uint64_t first_us = 0;
    std::uint64_t last_us = 0;
    // sensor_combined repeats a slower sensor's reading until it updates: a reading at the
    // same time as the previous one is not a new sample
    std::int64_t last_accel_ns = -1;
    std::int64_t last_mag_ns = -1;
  };

  ParseResult parse(const Window& window, SampleSink& sink) noexcept override;
  void on_reset() noexcept override;

  ParseResult advance(ParseResult result) noexcept;
  void on_flag_bits(const std::uint8_t* payload, std::size_t size) noexcept;
  void on_format(const std::uint8_t* payload, std::size_t size) noexcept;
  void on_add_logged(const std::uint8_t* payload, std::size_t size) noexcept;
  void on_remove_logged(const std::uint8_t* payload, std::size_t size) noexcept;
  void on_data(const std::uint8_t* payload, std::size_t size, SampleSink& sink) noexcept;
  bool make_plan(Topic topic, std::string_view format, Plan& plan) const noexcept;
  void select_sources() noexcept;
  bool wants_device(const Tracked& t, std::uint32_t device_id) const noexcept;
  void emit(Tracked& t, const std::uint8_t* data, SampleSink& sink) noexcept;

  UlogOptions options_;
  ulog::Formats formats_;
  std::unique_ptr<std::uint8_t[]> tracked_of_msg_id_;  // index into tracked_, or kNotTracked
  std::array<Tracked, kMaxTracked> tracked_{};
  std::size_t tracked_count_ = 0;
  bool selected_ = false;          // select_sources() ran for the current subscriptions
  bool combined_chosen_ = false;   // kAuto resolved to sensor_combined
  bool mode_fixed_ = false;        // kAuto resolved once data arrived

  bool header_seen_ = false;
  std::uint64_t position_ = 0;  // file offset of the window's start
  std::uint64_t skip_to_ = 0;   // drop bytes up to this appended offset
  bool incompatible_ = false;   // unknown incompatibility bits: no message is read
  std::array<std::uint64_t, ulog::kAppendedOffsetCount> appended_{};
  std::size_t appended_count_ = 0;
};

}  // namespace imucal::protocol
