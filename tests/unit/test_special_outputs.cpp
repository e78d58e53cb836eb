// A device or a pipe named as an output is written to, never replaced: the atomic writers
// (a temporary file renamed over the target) would otherwise leave a regular file where
// /dev/null or a FIFO was, for every other program on the machine. A FIFO stands in for
// /dev/null here, so that a regression cannot damage the machine the tests run on.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <functional>
#include <string>
#include <thread>

#include "io/atomic_file.hpp"
#include "io/sample_csv_writer.hpp"
#include "support/temp_dir.hpp"

namespace {

using imucal::test_support::TempDir;

bool is_fifo(const std::string& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0 && S_ISFIFO(st.st_mode);
}

// Reads a FIFO to its end on a thread, so that writers do not block.
std::string drain_fifo(const std::string& path, const std::function<void()>& write) {
  std::string got;
  std::thread reader([&] {
    const int fd = ::open(path.c_str(), O_RDONLY);
    char buffer[4096];
    for (ssize_t n; (n = ::read(fd, buffer, sizeof buffer)) > 0;) got.append(buffer, static_cast<std::size_t>(n));
    ::close(fd);
  });
  write();
  reader.join();
  return got;
}

TEST(special_outputs, a_fifo_stays_a_fifo_and_gets_the_content) {
  TempDir dir;
  const std::string fifo = dir.file("out.fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(drain_fifo(fifo, [&] { imucal::io::write_file_atomically(fifo, "{\"a\":1}\n"); }), "{\"a\":1}\n");
  EXPECT_TRUE(is_fifo(fifo));
  const std::string csv = drain_fifo(fifo, [&] {
    imucal::io::SampleCsvWriter writer(fifo, false);
    imucal::ImuSample s;
    s.time_ns = 5'000'000;
    s.present = imucal::ImuSample::kGyro;
    s.gyro_radps = {0.5, 0.0, -0.25};
    writer.write(s);
    writer.finish();
  });
  EXPECT_EQ(csv.substr(0, 7), "time_s,");
  EXPECT_NE(csv.find("\n0.005000000,0.5,0,-0.25,"), std::string::npos) << csv;
  EXPECT_TRUE(is_fifo(fifo));
}

}  // namespace
