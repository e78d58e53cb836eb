// Decoder for WitMotion's combined records (witmotion_record_frame.hpp): accelerometer, gyro
// and angles in one 0x61 record, with the SD card's date and time in the 28-byte form, and the
// 0x71 register replies that carry the magnetometer and the temperature when asked for.
//
// Without a checksum, a record counts only when the next record's start (0x55 0x61 or 0x55
// 0x71) follows it, or the input ends there; the length (20 or 28) is the one the following
// start confirms, so a stream of either form is read, and noise invents nothing that does not
// look like a whole run of records. Angles are the device's own fusion and not used. Axes are
// the sensor's printed ones (z up at rest reads +1 g).
//
// Time: the record's own date and time where it has one (time_source "device", the default
// for this protocol's SD files) else the arrival time.
#pragma once

#include "protocol/stream_decoder.hpp"
#include "protocol/witmotion_options.hpp"
#include "protocol/witmotion_record_frame.hpp"

namespace imucal::protocol {

class WitmotionRecordDecoder final : public StreamDecoder {
 public:
  explicit WitmotionRecordDecoder(const WitmotionOptions& options = {});

 private:
  ParseResult parse(const Window& window, SampleSink& sink) noexcept override;
  void on_reset() noexcept override;

  // The record length the next start confirms, 0 if none does (yet: `need_more`).
  std::size_t confirmed_length(const Window& w, bool& need_more) const noexcept;
  void on_data(const std::uint8_t* r, std::size_t length, std::int64_t arrival_ns,
               SampleSink& sink) noexcept;
  void on_registers(const std::uint8_t* r) noexcept;

  WitmotionOptions options_;
  double accel_mps2_per_count_;
  double gyro_radps_per_count_;
  std::size_t data_length_ = 0;  // 20 or 28 once seen; tried first
  bool have_temperature_ = false;
  double temperature_degC_ = 0.0;
  bool have_mag_ = false;
  Vec3d mag_uT_{};
};

}  // namespace imucal::protocol
