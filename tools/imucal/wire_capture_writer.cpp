#include "wire_capture_writer.hpp"

#include <cerrno>
#include <charconv>
#include <cstring>
#include <cstdio>
#include <vector>

#include "imucal/core/error.hpp"
#include "capture/candump_log_writer.hpp"
#include "capture/capture_writer.hpp"
#include "io/decimal_seconds.hpp"
#include "protocol/can_encoder.hpp"
#include "protocol/can_layout.hpp"
#include "protocol/hid_encoder.hpp"
#include "protocol/hid_layout.hpp"
#include "protocol/mavlink_encoder.hpp"
#include "protocol/witmotion_encoder.hpp"
#include "core/units.hpp"

namespace imucal::cli {
namespace {

constexpr std::int64_t kHeartbeatPeriodNs = 1'000'000'000;

capture::CaptureHeader serial_header(std::string protocol, std::uint32_t baud) {
  capture::CaptureHeader h;
  h.transport = "serial";
  h.protocol = std::move(protocol);
  h.serial.baud = baud;
  h.clock = "simulation";
  h.device = "imucal sim";
  h.program = std::string("imucal ") + IMUCAL_VERSION;
  return h;
}

class CsvLinesWriter final : public WireCaptureWriter {
 public:
  static constexpr const char* kHeader =
      "time_s,gyr_x_dps,gyr_y_dps,gyr_z_dps,acc_x_g,acc_y_g,acc_z_g,mag_x_uT,mag_y_uT,mag_z_uT\n";

  explicit CsvLinesWriter(const std::string& path) : writer_(path, serial_header("csv", 921600)) {}

  void write(const ImuSample& s) override {
    char line[256];
    char* p = line;
    char* const end = line + sizeof line;
    if (!header_written_) {
      const std::string_view h = kHeader;
      writer_.write(s.time_ns, {reinterpret_cast<const std::uint8_t*>(h.data()), h.size()});
      header_written_ = true;
    }
    // Microseconds, as a microcontroller's micros() gives them.
    const std::int64_t us = s.time_ns >= 0 ? (s.time_ns + 500) / 1000 : (s.time_ns - 500) / 1000;
    p = io::seconds_to_chars(p, end, us * 1000).ptr;
    p -= 3;  // nine fraction digits -> six
    auto put = [&](bool present, const Vec3d& v, double scale, int decimals) {
      for (double x : v) {
        *p++ = ',';
        if (present) p = std::to_chars(p, end, x * scale, std::chars_format::fixed, decimals).ptr;
      }
    };
    put(s.has_gyro(), s.gyro_radps, units::kDegPerRad, 4);
    put(s.has_accel(), s.accel_mps2, 1.0 / units::kStandardGravity_mps2, 5);
    put(s.has_mag(), s.mag_uT, 1.0, 2);
    *p++ = '\n';
    writer_.write(s.time_ns, {reinterpret_cast<const std::uint8_t*>(line),
                              static_cast<std::size_t>(p - line)});
  }
  void finish() override { writer_.finish(); }

 private:
  capture::CaptureWriter writer_;
  bool header_written_ = false;
};

class MavlinkWriter final : public WireCaptureWriter {
 public:
  MavlinkWriter(const std::string& path, std::string message)
      : writer_(path, serial_header("mavlink", 921600)), message_(std::move(message)) {
    if (message_ != "highres_imu" && message_ != "scaled_imu" && message_ != "raw_imu") {
      throw ConfigError("--mavlink-message: expected highres_imu, scaled_imu or raw_imu, got '" +
                        message_ + "'");
    }
  }

  void write(const ImuSample& s) override {
    bytes_.clear();
    if (s.time_ns >= next_heartbeat_ns_) {
      encoder_.encode_heartbeat(bytes_);
      next_heartbeat_ns_ = s.time_ns + kHeartbeatPeriodNs;
    }
    if (message_ == "highres_imu") {
      encoder_.encode_highres_imu(s, bytes_);
    } else if (message_ == "scaled_imu") {
      encoder_.encode_scaled_imu(s, bytes_);
    } else {
      encoder_.encode_raw_imu(s, bytes_);
    }
    writer_.write(s.time_ns, bytes_);
  }
  void finish() override { writer_.finish(); }

 private:
  capture::CaptureWriter writer_;
  std::string message_;
  protocol::MavlinkEncoder encoder_;
  std::vector<std::uint8_t> bytes_;
  std::int64_t next_heartbeat_ns_ = INT64_MIN;
};

// A MAVLink telemetry log: each packet after its 8-byte big-endian microsecond timestamp (the
// simulation clock, as a ground station would stamp it on reception).
class TlogWriter final : public WireCaptureWriter {
 public:
  explicit TlogWriter(const std::string& path) : file_(std::fopen(path.c_str(), "wb")), path_(path) {
    if (file_ == nullptr) throw InputError(path + ": cannot create: " + std::strerror(errno));
  }
  ~TlogWriter() override {
    if (file_ != nullptr) std::fclose(file_);
  }
  TlogWriter(const TlogWriter&) = delete;
  TlogWriter& operator=(const TlogWriter&) = delete;

  void write(const ImuSample& s) override {
    if (s.time_ns >= next_heartbeat_ns_) {
      packet_.clear();
      encoder_.encode_heartbeat(packet_);
      put(s.time_ns);
      next_heartbeat_ns_ = s.time_ns + kHeartbeatPeriodNs;
    }
    packet_.clear();
    encoder_.encode_highres_imu(s, packet_);
    put(s.time_ns);
  }
  void finish() override {
    std::FILE* f = file_;
    file_ = nullptr;
    if (f == nullptr) return;
    const bool ok = std::fflush(f) == 0;
    if (std::fclose(f) != 0 || !ok) throw InputError(path_ + ": cannot write: " + std::strerror(errno));
  }

 private:
  void put(std::int64_t time_ns) {
    std::uint8_t stamp[8];
    const auto us = static_cast<std::uint64_t>(time_ns / 1000);
    for (int i = 0; i < 8; ++i) stamp[i] = static_cast<std::uint8_t>(us >> (56 - 8 * i));
    if (std::fwrite(stamp, 1, sizeof stamp, file_) != sizeof stamp ||
        std::fwrite(packet_.data(), 1, packet_.size(), file_) != packet_.size()) {
      throw InputError(path_ + ": cannot write: " + std::strerror(errno));
    }
  }

  std::FILE* file_;
  std::string path_;
  protocol::MavlinkEncoder encoder_;
  std::vector<std::uint8_t> packet_;
  std::int64_t next_heartbeat_ns_ = INT64_MIN;
};

class WitmotionWriter final : public WireCaptureWriter {
 public:
  explicit WitmotionWriter(const std::string& path)
      : writer_(path, serial_header("witmotion", 115200)) {}

  void write(const ImuSample& s) override {
    bytes_.clear();
    encoder_.encode(s, bytes_);
    writer_.write(s.time_ns, bytes_);
  }
  void finish() override { writer_.finish(); }

 private:
  capture::CaptureWriter writer_;
  protocol::WitmotionEncoder encoder_;
  std::vector<std::uint8_t> bytes_;
};

capture::CaptureHeader hid_header(const std::string& layout) {
  capture::CaptureHeader h;
  h.transport = "hidraw";
  h.protocol = "hid";
  h.options = {{"layout", layout}};
  h.clock = "simulation";
  h.device = "imucal sim";
  h.program = std::string("imucal ") + IMUCAL_VERSION;
  return h;
}

class HidWriter final : public WireCaptureWriter {
 public:
  HidWriter(const std::string& path, const std::string& layout)
      : encoder_(protocol::HidLayout::load(layout)), writer_(path, hid_header(layout)) {}

  void write(const ImuSample& s) override {
    const std::vector<std::uint8_t> report = encoder_.encode(s, s.time_ns);
    writer_.write(s.time_ns, report);
  }
  void finish() override { writer_.finish(); }

 private:
  protocol::HidEncoder encoder_;
  capture::CaptureWriter writer_;
};

class CandumpWriter final : public WireCaptureWriter {
 public:
  CandumpWriter(const std::string& path, const std::string& layout)
      : encoder_(protocol::CanLayout::load(layout)), writer_(path) {}

  void write(const ImuSample& s) override {
    frames_.clear();
    encoder_.encode(s, counter_++, frames_);
    for (const auto& frame : frames_) writer_.write(s.time_ns, frame);
  }
  void finish() override { writer_.finish(); }

 private:
  protocol::CanEncoder encoder_;
  capture::CandumpLogWriter writer_;
  std::vector<protocol::CanFdFrame> frames_;
  std::uint32_t counter_ = 0;
};

}  // namespace

std::unique_ptr<WireCaptureWriter> make_wire_capture_writer(const WireCaptureOptions& options,
                                                            const std::string& path) {
  const std::string& p = options.protocol;
  const bool needs_layout = p == "hid" || p == "candump";
  if (needs_layout && options.layout.empty()) {
    throw ConfigError("--layout: required with --protocol " + p + " (a layout name or file)");
  }
  if (!needs_layout && !options.layout.empty()) {
    throw ConfigError("--layout: only for --protocol hid or candump");
  }
  if (p == "csv") return std::make_unique<CsvLinesWriter>(path);
  if (p == "mavlink") return std::make_unique<MavlinkWriter>(path, options.mavlink_message);
  if (p == "tlog") return std::make_unique<TlogWriter>(path);
  if (p == "witmotion") return std::make_unique<WitmotionWriter>(path);
  if (p == "hid") return std::make_unique<HidWriter>(path, options.layout);
  if (p == "candump") return std::make_unique<CandumpWriter>(path, options.layout);
  throw ConfigError("--protocol: expected csv, mavlink, tlog, witmotion, hid or candump, got '" + p +
                    "'");
}

}  // namespace imucal::cli
