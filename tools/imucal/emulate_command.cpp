// imucal emulate: the mock serial device. Creates a pseudo-terminal, points LINK at its slave
// and writes a capture's bytes into it in real time, as the device once sent them: imucal
// capture records at their timestamps, candump and sample CSV lines at their times, tlog
// packets at theirs, raw dumps at the baud rate. Like a real port nobody reads, bytes that do
// not fit the device's buffer are dropped and counted, never blocking the player.
#include <fcntl.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>

#include "core/cli_args.hpp"
#include "core/run_main.hpp"
#include "command.hpp"
#include "stop_signals.hpp"
#include "imucal/core/error.hpp"
#include "capture/capture_format.hpp"
#include "capture/capture_reader.hpp"
#include "io/pacing_clock.hpp"

namespace imucal::cli {
namespace {

constexpr const char* kEmulateUsage =
    "usage: imucal emulate CAPTURE --pty LINK [--speed F] [--loop] [--baud N]\n"
    "  Plays CAPTURE into a pseudo-terminal whose slave LINK points to, in real time.\n"
    "  CAPTURE: an imucal serial capture, candump -l log, tlog, sample CSV or raw dump\n"
    "  (raw dumps at --baud, default the capture's or 115200, 10 bits a byte).\n"
    "  Prints 'imucal emulate: LINK -> /dev/pts/N' on stderr when ready. SIGTERM or SIGINT\n"
    "  remove LINK and exit 0; so does the end of the capture (unless --loop).\n";

constexpr OptionSpec kEmulateOptions[] = {OptionSpec{"--help", false, "-h"}, OptionSpec{"--pty"},
                                   OptionSpec{"--speed"}, OptionSpec{"--loop", false},
                                   OptionSpec{"--baud"}};

// What a USB-serial adapter and the tty layer hold for a reader that is not reading (bytes).
constexpr int kDeviceBufferBytes = 4096;
// At the end, how long unread bytes may wait for a reader before the device goes away.
constexpr auto kDrainTimeout = std::chrono::seconds(2);
constexpr double kBitsPerByte = 10.0;

[[noreturn]] void fail_errno(const std::string& what) {
  throw InputError(what + ": " + std::strerror(errno));
}

class Pty {
 public:
  Pty() {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (master_ < 0) fail_errno("posix_openpt");
    if (::grantpt(master_) != 0) fail_errno("grantpt");
    if (::unlockpt(master_) != 0) fail_errno("unlockpt");
    char name[128];
    if (::ptsname_r(master_, name, sizeof name) != 0) fail_errno("ptsname");
    slave_name_ = name;
    // Held open so that the pty stays up between readers and its input queue can be measured.
    slave_ = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (slave_ < 0) fail_errno(slave_name_);
    termios t{};
    if (::tcgetattr(slave_, &t) != 0) fail_errno(slave_name_);
    ::cfmakeraw(&t);
    if (::tcsetattr(slave_, TCSANOW, &t) != 0) fail_errno(slave_name_);
    const int flags = ::fcntl(master_, F_GETFL);
    ::fcntl(master_, F_SETFL, flags | O_NONBLOCK);
  }
  ~Pty() {
    if (slave_ >= 0) ::close(slave_);
    if (master_ >= 0) ::close(master_);
  }
  Pty(const Pty&) = delete;
  Pty& operator=(const Pty&) = delete;

  // Bytes the reader side has not read yet.
  int queued() const {
    int n = 0;
    if (::ioctl(slave_, FIONREAD, &n) != 0) return 0;
    return n;
  }
  // Writes what fits; returns the bytes dropped.
  std::size_t write(const std::uint8_t* data, std::size_t size) {
    if (queued() + static_cast<long long>(size) > kDeviceBufferBytes) return size;
    std::size_t done = 0;
    while (done < size) {
      const ssize_t n = ::write(master_, data + done, size - done);
      if (n < 0) {
        if (errno == EINTR) continue;
        break;  // EAGAIN: the pty is full; EIO: nobody attached. Dropped either way.
      }
      done += static_cast<std::size_t>(n);
    }
    return size - done;
  }
  const std::string& slave_name() const { return slave_name_; }

 private:
  int master_ = -1;
  int slave_ = -1;
  std::string slave_name_;
};

// LINK -> the slave, replacing an old link atomically (a re-plug); removed on destruction if
// it still points to our slave.
class Link {
 public:
  Link(std::string link, const std::string& target) : link_(std::move(link)), target_(target) {
    std::error_code ec;
    const auto status = std::filesystem::symlink_status(link_, ec);
    if (!ec && std::filesystem::exists(status) && !std::filesystem::is_symlink(status)) {
      throw ConfigError("--pty: " + link_ + " exists and is not a symbolic link");
    }
    const std::string temp = link_ + ".tmp" + std::to_string(::getpid());
    ::unlink(temp.c_str());
    if (::symlink(target.c_str(), temp.c_str()) != 0) fail_errno(temp);
    if (::rename(temp.c_str(), link_.c_str()) != 0) {
      const int e = errno;
      ::unlink(temp.c_str());
      errno = e;
      fail_errno(link_);
    }
  }
  ~Link() {
    char buf[256];
    const ssize_t n = ::readlink(link_.c_str(), buf, sizeof buf - 1);
    if (n > 0 && std::string(buf, static_cast<std::size_t>(n)) == target_) ::unlink(link_.c_str());
  }
  Link(const Link&) = delete;
  Link& operator=(const Link&) = delete;

 private:
  std::string link_;
  std::string target_;
};

}  // namespace

int run_emulate(int argc, char** argv) {
  return run_main({"imucal emulate", kEmulateUsage, nullptr}, [&] {
    std::string input, link;
    double speed = 1.0;
    bool loop = false;
    std::optional<std::uint64_t> baud;
    const bool help = parse_command_line([&] {
      const ParsedArgs parsed(argc, argv, kEmulateOptions);
      if (parsed.has("--help")) return true;
      if (parsed.positionals().size() != 1) throw ConfigError("emulate: expected one CAPTURE");
      input = std::string(parsed.positionals()[0]);
      link = std::string(parsed.value("--pty").value_or(""));
      if (link.empty()) throw ConfigError("--pty: required (the path of the link to create)");
      if (const auto s = parsed.get_double("--speed")) {
        if (!(*s > 0.0)) throw ConfigError("--speed: must be positive");
        speed = *s;
      }
      loop = parsed.has("--loop");
      baud = parsed.get_uint("--baud");
      if (baud && (*baud == 0 || *baud > 100'000'000)) throw ConfigError("--baud: out of range");
      return false;
    });
    if (help) {
      std::fputs(kEmulateUsage, stdout);
      return 0;
    }

    capture::CaptureReader probe(input);
    const capture::CaptureKind kind = probe.kind();
    if (kind == capture::CaptureKind::kRecords && probe.header()->datagrams()) {
      throw ConfigError(input + ": a HID capture (one report per record) cannot be played over a "
                                "serial line");
    }
    std::uint64_t bits_per_s = 115200;
    if (probe.header()) bits_per_s = probe.header()->serial.baud;
    if (baud) bits_per_s = *baud;
    const double ns_per_byte = kBitsPerByte * 1e9 / static_cast<double>(bits_per_s);
    // Raw dumps go out in pieces of about 5 ms of line time.
    const std::size_t chunk =
        std::clamp<std::size_t>(static_cast<std::size_t>(bits_per_s / 10 / 200), 1, 4096);
    capture::CaptureReader reader(input, kind, chunk);

    StopSignals signals;
    Pty pty;
    Link plug(link, pty.slave_name());
    std::fprintf(stderr, "imucal emulate: %s -> %s\n", link.c_str(), pty.slave_name().c_str());
    std::fflush(stderr);

    io::PacingClock pacing;
    const auto start = std::chrono::steady_clock::now();
    std::uint64_t written = 0, dropped = 0, loops = 0;
    std::int64_t last_time = 0;
    bool stopped = false;
    for (;;) {
      capture::CaptureRecord record;
      if (!reader.next(record)) {
        if (!loop) break;
        reader.rewind();
        pacing.restart();
        ++loops;
        continue;
      }
      std::int64_t raw;
      if (kind == capture::CaptureKind::kRawStream || kind == capture::CaptureKind::kFlightLog) {
        raw = static_cast<std::int64_t>(static_cast<double>(record.offset + record.bytes.size()) *
                                        ns_per_byte);
      } else {
        if (record.timed) last_time = record.time_ns;
        raw = last_time;
      }
      const auto due = io::PacingClock::scaled(pacing.due(raw), speed);
      if (signals.wait_until(start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(due))) {
        stopped = true;
        break;
      }
      const std::size_t lost = pty.write(record.bytes.data(), record.bytes.size());
      dropped += lost;
      written += record.bytes.size() - lost;
    }
    // Give a reader the chance to take what is still queued before the device goes away.
    // The tty layer hands written bytes to the reader side asynchronously: the queue counts as
    // empty only when it was empty at two checks in a row.
    const auto drain_end = std::chrono::steady_clock::now() + kDrainTimeout;
    for (int empty_checks = 0; !stopped && empty_checks < 2 &&
                               std::chrono::steady_clock::now() < drain_end;) {
      if (signals.wait_until(std::chrono::steady_clock::now() + std::chrono::milliseconds(20))) break;
      empty_checks = pty.queued() == 0 ? empty_checks + 1 : 0;
    }
    std::fprintf(stderr, "imucal emulate: %s: %llu bytes written, %llu dropped, %llu loops\n",
                 link.c_str(), static_cast<unsigned long long>(written),
                 static_cast<unsigned long long>(dropped), static_cast<unsigned long long>(loops));
    return 0;
  });
}

}  // namespace imucal::cli
