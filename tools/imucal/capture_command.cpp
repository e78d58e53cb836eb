// imucal capture: records a live serial port or hidraw node into an imucal capture file (docs/contracts.md
// §6, protocols/capture/README.md): every read becomes one record stamped with CLOCK_MONOTONIC,
// written live, so that a capture killed at any moment keeps every complete record.
#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/cli_args.hpp"
#include "core/run_main.hpp"
#include "command.hpp"
#include "imucal/core/error.hpp"
#include "capture/capture_writer.hpp"
#include "protocol/protocol_descriptor.hpp"
#include "stop_signals.hpp"

namespace imucal::cli {
namespace {

constexpr const char* kCaptureUsage =
    "usage: imucal capture DEVICE -o OUT --protocol NAME [--layout NAME|FILE] [--options JSON]\n"
    "                      [--baud N] [--transport serial|hidraw] [--duration-s S]\n"
    "  Records what DEVICE (a serial port, pseudo-terminal or /dev/hidraw*) delivers into an\n"
    "  imucal capture file, one record per read (one HID report per record). Stops at\n"
    "  SIGINT/SIGTERM, after --duration-s, or when the device goes away; exits 0.\n";

constexpr OptionSpec kCaptureOptions[] = {
    OptionSpec{"--help", false, "-h"}, OptionSpec{"--output", true, "-o"}, OptionSpec{"--protocol"},
    OptionSpec{"--layout"}, OptionSpec{"--options"}, OptionSpec{"--baud"}, OptionSpec{"--transport"},
    OptionSpec{"--duration-s"}};

constexpr std::size_t kReadBytes = 4096;

std::optional<speed_t> termios_speed(std::uint64_t baud) {
  switch (baud) {
    case 1200: return B1200;
    case 2400: return B2400;
    case 4800: return B4800;
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 2000000: return B2000000;
    default: return std::nullopt;
  }
}

std::int64_t monotonic_ns() {
  timespec t{};
  ::clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  ::gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// The device's descriptor, closed however the capture ends.
struct DeviceFd {
  int fd = -1;
  ~DeviceFd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

int run_capture(int argc, char** argv) {
  return run_main({"imucal capture", kCaptureUsage, nullptr}, [&] {
    std::string device, output;
    capture::CaptureHeader header;
    std::optional<double> duration_s;
    const bool help = parse_command_line([&] {
      const ParsedArgs parsed(argc, argv, kCaptureOptions);
      if (parsed.has("--help")) return true;
      if (parsed.positionals().size() != 1) throw ConfigError("capture: expected one DEVICE");
      device = std::string(parsed.positionals()[0]);
      output = std::string(parsed.value("--output").value_or(""));
      if (output.empty()) throw ConfigError("--output: required");
      header.protocol = std::string(parsed.value("--protocol").value_or(""));
      if (protocol::find_protocol(header.protocol) == nullptr) {
        throw ConfigError("--protocol: expected a protocol name (mavlink, witmotion, csv, hid, ...), "
                          "got '" + header.protocol + "'");
      }
      if (nlohmann::json given = decoder_options_from(parsed); !given.is_null())
        header.options = std::move(given);
      // The options must make a decoder now, not when the capture is replayed.
      protocol::make_decoder(header.protocol, header.options);
      header.transport = std::string(parsed.value("--transport").value_or(
          device.find("hidraw") != std::string::npos ? "hidraw" : "serial"));
      if (header.transport != "serial" && header.transport != "hidraw")
        throw ConfigError("--transport: expected serial or hidraw");
      const bool datagram =
          protocol::find_protocol(header.protocol)->framing == protocol::Framing::kDatagram;
      if (datagram != header.datagrams())
        throw ConfigError("--protocol: '" + header.protocol + "' does not fit transport " +
                          header.transport);
      if (const auto baud = parsed.get_uint("--baud")) {
        if (!termios_speed(*baud)) throw ConfigError("--baud: not a standard rate");
        header.serial.baud = static_cast<std::uint32_t>(*baud);
      }
      duration_s = parsed.get_double("--duration-s");
      if (duration_s && !(*duration_s > 0.0)) throw ConfigError("--duration-s: must be positive");
      return false;
    });
    if (help) {
      std::fputs(kCaptureUsage, stdout);
      return 0;
    }

    DeviceFd device_fd;  // closed however the capture ends
    int& fd = device_fd.fd;
    StopSignals signals;
    fd = ::open(device.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) throw InputError(device + ": cannot open: " + std::strerror(errno));
    if (header.transport == "serial" && ::isatty(fd)) {
      termios t{};
      if (::tcgetattr(fd, &t) != 0) throw InputError(device + ": " + std::strerror(errno));
      ::cfmakeraw(&t);
      const speed_t speed = *termios_speed(header.serial.baud);
      ::cfsetispeed(&t, speed);
      ::cfsetospeed(&t, speed);
      t.c_cflag |= CLOCAL | CREAD;
      if (::tcsetattr(fd, TCSANOW, &t) != 0) throw InputError(device + ": " + std::strerror(errno));
    }
    header.device = device;
    header.clock = "monotonic";
    header.created_utc = utc_now();
    header.program = std::string("imucal ") + IMUCAL_VERSION;
    capture::CaptureWriter writer(output, header, /*live=*/true);
    std::fprintf(stderr, "imucal capture: %s -> %s\n", device.c_str(), output.c_str());
    std::fflush(stderr);

    const auto start = std::chrono::steady_clock::now();
    const auto end = duration_s ? start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                              std::chrono::duration<double>(*duration_s))
                                : std::chrono::steady_clock::time_point::max();
    std::vector<std::uint8_t> buffer(header.datagrams() ? capture::CaptureWriter::kMaxRecordBytes : kReadBytes);
    const char* why = "stopped";
    for (;;) {
      const auto wake = signals.wait(end, fd);
      if (wake == StopSignals::Wake::kStop) break;
      if (wake == StopSignals::Wake::kTimeout) {
        why = "duration reached";
        break;
      }
      const ssize_t n = ::read(fd, buffer.data(), buffer.size());
      if (n > 0) {
        writer.write(monotonic_ns(), std::span(buffer).first(static_cast<std::size_t>(n)));
        continue;
      }
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
      why = "device closed";
      break;
    }
    writer.finish();
    ::close(fd);
    fd = -1;
    std::fprintf(stderr, "imucal capture: %s: %s, %llu records\n", output.c_str(), why,
                 static_cast<unsigned long long>(writer.records()));
    return 0;
  });
}

}  // namespace imucal::cli
