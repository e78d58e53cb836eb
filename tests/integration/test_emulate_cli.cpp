// `imucal emulate`: the mock serial device. A reader opening LINK gets exactly the bytes of the
// capture; SIGTERM removes LINK and exits 0; a second emulator on the same LINK re-plugs it.
// `imucal capture` records such a device back into a capture with the same bytes.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "capture/capture_reader.hpp"
#include "capture/capture_writer.hpp"
#include "support/temp_dir.hpp"

namespace {

using imucal::test_support::TempDir;
using Bytes = std::vector<std::uint8_t>;

// An emulator child process; waits for its "ready" line on stderr.
class Emulator {
 public:
  Emulator(const std::string& capture, const std::string& link, const std::string& extra = {}) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe");
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fds[1], STDERR_FILENO);
      ::close(fds[0]);
      ::close(fds[1]);
      const std::string cmd = "exec '" + imucal::test_support::kImucal + "' emulate '" + capture +
                              "' --pty '" + link + "' " + extra;
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(fds[1]);
    err_ = fds[0];
    ready_line_ = read_line(std::chrono::seconds(10));
  }
  ~Emulator() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (err_ >= 0) ::close(err_);
  }
  Emulator(const Emulator&) = delete;
  Emulator& operator=(const Emulator&) = delete;

  const std::string& ready_line() const { return ready_line_; }
  // Sends a signal and returns the exit code (-1 if killed by a signal).
  int stop(int signal_number) {
    ::kill(pid_, signal_number);
    return wait();
  }
  int wait() {
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string read_line(std::chrono::milliseconds timeout) {
    std::string line;
    const auto end = std::chrono::steady_clock::now() + timeout;
    char c;
    while (std::chrono::steady_clock::now() < end) {
      pollfd p{err_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      if (::read(err_, &c, 1) != 1) break;
      if (c == '\n') break;
      line += c;
    }
    return line;
  }

 private:
  pid_t pid_ = -1;
  int err_ = -1;
  std::string ready_line_;
};

// A serial capture of `records` records of 40 bytes each, 10 ms apart.
Bytes write_capture(const std::string& path, int records) {
  imucal::capture::CaptureHeader h;
  h.protocol = "witmotion";
  imucal::capture::CaptureWriter w(path, h);
  Bytes all;
  for (int r = 0; r < records; ++r) {
    Bytes b(40);
    for (std::size_t i = 0; i < b.size(); ++i) b[i] = static_cast<std::uint8_t>(r * 40 + i);
    w.write(r * 10'000'000LL, b);
    all.insert(all.end(), b.begin(), b.end());
  }
  w.finish();
  return all;
}

Bytes read_until(int fd, std::size_t want, std::chrono::seconds timeout) {
  Bytes got;
  const auto end = std::chrono::steady_clock::now() + timeout;
  std::uint8_t buf[512];
  while (got.size() < want && std::chrono::steady_clock::now() < end) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n <= 0) break;
    got.insert(got.end(), buf, buf + n);
  }
  return got;
}

TEST(emulate_cli, a_reader_of_the_link_gets_the_capture_bytes) {
  TempDir dir;
  const Bytes expected = write_capture(dir.file("c.imucap"), 20);
  const std::string link = dir.file("ttyIMU");
  Emulator emu(dir.file("c.imucap"), link);
  ASSERT_EQ(emu.ready_line().rfind("imucal emulate: " + link + " -> /dev/pts/", 0), 0u)
      << emu.ready_line();
  ASSERT_TRUE(std::filesystem::is_symlink(link));
  const int fd = ::open(link.c_str(), O_RDONLY | O_NOCTTY);
  ASSERT_GE(fd, 0);
  const Bytes got = read_until(fd, expected.size(), std::chrono::seconds(10));
  ::close(fd);
  EXPECT_EQ(got, expected);
  // The end of the capture ends the device and removes the link.
  EXPECT_EQ(emu.wait(), 0);
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::symlink_status(link)));
}

TEST(emulate_cli, sigterm_unplugs_and_a_new_emulator_replugs) {
  TempDir dir;
  write_capture(dir.file("c.imucap"), 2000);  // 20 s
  const std::string link = dir.file("ttyIMU");
  {
    Emulator first(dir.file("c.imucap"), link);
    ASSERT_FALSE(first.ready_line().empty());
    // Nobody reads: the emulator drops rather than blocks, and still obeys SIGTERM.
    EXPECT_EQ(first.stop(SIGTERM), 0);
    EXPECT_FALSE(std::filesystem::exists(std::filesystem::symlink_status(link)));
  }
  Emulator second(dir.file("c.imucap"), link, "--loop");
  ASSERT_FALSE(second.ready_line().empty());
  EXPECT_TRUE(std::filesystem::is_symlink(link));
  const int fd = ::open(link.c_str(), O_RDONLY | O_NOCTTY);
  ASSERT_GE(fd, 0);
  EXPECT_FALSE(read_until(fd, 40, std::chrono::seconds(5)).empty());
  ::close(fd);
  EXPECT_EQ(second.stop(SIGINT), 0);
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::symlink_status(link)));
}

TEST(capture_cli, records_what_an_emulated_device_sends) {
  TempDir dir;
  const Bytes expected = write_capture(dir.file("c.imucap"), 50);  // 0.5 s
  const std::string link = dir.file("ttyIMU");
  Emulator emu(dir.file("c.imucap"), link);
  ASSERT_FALSE(emu.ready_line().empty());
  // WHEN recorded until the emulated device goes away
  const std::string out = dir.file("rec.imucap");
  ASSERT_EQ(imucal::test_support::imucal("capture " + link + " -o " + out +
                                         " --protocol witmotion --baud 115200 2>/dev/null"),
            0);
  EXPECT_EQ(emu.wait(), 0);
  // THEN the records hold the bytes in order, stamped with non-decreasing monotonic times
  imucal::capture::CaptureReader reader(out);
  ASSERT_TRUE(reader.header().has_value());
  EXPECT_EQ(reader.header()->protocol, "witmotion");
  EXPECT_EQ(reader.header()->clock, "monotonic");
  Bytes got;
  imucal::capture::CaptureRecord r;
  std::int64_t last = 0;
  while (reader.next(r)) {
    EXPECT_GE(r.time_ns, last);
    last = r.time_ns;
    got.insert(got.end(), r.bytes.begin(), r.bytes.end());
  }
  EXPECT_EQ(got, expected);
  EXPECT_EQ(reader.truncated_records(), 0u);
}

TEST(emulate_cli, a_hid_capture_cannot_be_a_serial_device) {
  TempDir dir;
  imucal::capture::CaptureHeader h;
  h.transport = "hidraw";
  h.protocol = "hid";
  imucal::capture::CaptureWriter(dir.file("h.imucap"), h).finish();
  EXPECT_EQ(imucal::test_support::imucal("emulate " + dir.file("h.imucap") + " --pty " +
                                         dir.file("l") + " 2>/dev/null"),
            2);
}

}  // namespace
