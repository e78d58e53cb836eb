// Asks a device for the stream calibration needs, over the link its reader already has open:
// a MAVLink autopilot for its IMU message at the configured rate, a WitMotion sensor for its
// return rate and content (docs/device_configuration.md). The reader owns it, tells it when
// the device comes and goes, hands it the link messages its decoder verifies and the samples
// that arrive, and lends it the only way to write: bytes go to the reader's open device and
// nowhere else. A configurer writes only the sequences of its protocol, built by itself;
// nothing a socket client sends reaches it.
//
// Threading: every member runs on the reader's io thread. Failure behaviour: never throws
// after construction; a device that does not answer is reported in status() and problem().
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include <nlohmann/json.hpp>

#include "core/asio.hpp"
#include "core/imu_sample.hpp"
#include "pipeline/input_monitor.hpp"
#include "protocol/decoder.hpp"
#include "transport/device_config.hpp"
#include "transport/sample_rate_meter.hpp"

namespace imucal::transport {

class DeviceConfigurer : public protocol::LinkObserver {
 public:
  using Clock = std::chrono::steady_clock;
  // How long after an answer the rate is judged, and the fraction of the rate asked for that
  // counts as streaming.
  static constexpr std::chrono::seconds kSettle{3};
  static constexpr double kLowRateFraction = 0.8;

  // Writes to the open device; false when nothing or only part of it could be written.
  using Write = std::function<bool(std::span<const std::uint8_t>)>;
  // What the reader lends: the write, and for a serial port, a change of its bit rate (false
  // when the port refused it).
  struct Link {
    Write write;
    std::function<bool(unsigned baud)> set_baud;
  };

  ~DeviceConfigurer() override = default;

  // The device was opened (again): everything it was asked before is forgotten.
  virtual void connected() = 0;
  // It was closed or lost: nothing is written until connected().
  virtual void disconnected() = 0;
  // For `status`: what was asked, what was answered, the rate measured.
  virtual nlohmann::json status() const = 0;
  // Set while the device does not stream what was asked ("rate_too_low").
  virtual std::optional<InputProblem> problem() const = 0;

  // Every sample the decoder produced; the rate is measured by the samples' own clock.
  void on_sample(const ImuSample& sample) noexcept {
    if (sample.has_gyro()) rate_.add(sample.time_ns);
  }

 protected:
  // The rate meter restarts (a new connection): nothing measured yet.
  void restart_rate(Clock::time_point now) {
    rate_.restart();
    measured_rate_hz_ = 0.0;
    next_rate_reading_ = now + std::chrono::seconds(1);
  }
  // Once a second: the rate over the last second, by the samples' own clock.
  void read_rate(Clock::time_point now) {
    if (now < next_rate_reading_) return;
    measured_rate_hz_ = rate_.take_rate_hz();
    next_rate_reading_ = now + std::chrono::seconds(1);
  }
  bool rate_reaches(double asked_hz) const { return measured_rate_hz_ >= kLowRateFraction * asked_hz; }
  double measured_rate_hz() const { return measured_rate_hz_; }
  // "200.0 Hz", for messages.
  static std::string rate_text(double hz);

  SampleRateMeter rate_;

 private:
  double measured_rate_hz_ = 0.0;
  Clock::time_point next_rate_reading_{};
};

// The configurer for a device, or null: `configure` off, a transport that cannot write (only
// serial links are configured) or a protocol with nothing to ask. The decoder is the one the
// reader feeds; the configurer observes its link messages.
std::unique_ptr<DeviceConfigurer> make_configurer(asio::io_context& io, const DeviceConfig& device,
                                                  protocol::Decoder& decoder,
                                                  DeviceConfigurer::Link link);

}  // namespace imucal::transport
