// Encodes a stream of simulated samples in a device's wire format and writes the capture a
// recording of that device would give (docs/contracts.md §6), for `imucal sim --protocol`:
//   csv        imucal capture (serial): a header line, then one CSV line per sample, printed
//              as a microcontroller would (fixed decimals: time us, deg/s 1e-4, g 1e-5, uT 1e-2)
//   mavlink    imucal capture (serial): one HIGHRES_IMU (or SCALED_IMU / RAW_IMU) v2 frame per
//              sample, a HEARTBEAT every second
//   tlog       MAVLink telemetry log: a HIGHRES_IMU packet per sample, a HEARTBEAT every second
//   witmotion  imucal capture (serial): 0x51 accel, 0x52 gyro, 0x54 mag frames per sample
//   hid        imucal capture (hidraw): one input report per sample, through the layout
//   candump    candump -l log: the layout's frames per sample, with its rolling counter
// Each record is stamped with its sample's time (the "simulation" clock). Sensors the format
// cannot carry are left out.
#pragma once

#include <memory>
#include <string>

#include "core/imu_sample.hpp"

namespace imucal::cli {

struct WireCaptureOptions {
  std::string protocol;        // csv | mavlink | tlog | witmotion | hid | candump
  std::string layout;          // hid, candump: layout name or file
  std::string mavlink_message = "highres_imu";  // highres_imu | scaled_imu | raw_imu
};

class WireCaptureWriter {
 public:
  virtual ~WireCaptureWriter() = default;
  virtual void write(const ImuSample& sample) = 0;
  virtual void finish() = 0;
};

// Throws ConfigError for an unknown protocol or layout, InputError if path cannot be created.
std::unique_ptr<WireCaptureWriter> make_wire_capture_writer(const WireCaptureOptions& options,
                                                            const std::string& path);

}  // namespace imucal::cli
