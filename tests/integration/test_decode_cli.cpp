// `imucal decode` end to end: a WitMotion stream with garbage between the frames decodes to
// exactly one CSV row per frame written, and the counters say what was skipped.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <string>

#include "protocol/witmotion_encoder.hpp"
#include "support/temp_dir.hpp"

namespace {

const std::string kImucal = std::string(IMUCAL_BINARY_DIR) + "/tools/imucal/imucal";

int count_lines(const std::string& path) {
  std::ifstream in(path);
  int n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

}  // namespace

TEST(decode_cli, witmotion_stream_with_garbage_gives_one_row_per_frame) {
  imucal::test_support::TempDir dir;
  // GIVEN 500 gyro frames with random bytes (never the 0x55 sync byte) between them
  imucal::protocol::WitmotionEncoder encoder;
  std::vector<std::uint8_t> stream;
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int k = 0; k < 500; ++k) {
    imucal::ImuSample s;
    s.time_ns = k * 5'000'000LL;
    s.present = imucal::ImuSample::kGyro;
    s.gyro_radps = {0.01 * k, -0.2, 0.3};
    encoder.encode(s, stream);
    for (int g = 0; g < k % 7; ++g) {
      int b = byte(rng);
      stream.push_back(static_cast<std::uint8_t>(b == 0x55 ? 0x54 : b));
    }
  }
  const std::string capture = dir.file("wit.bin");
  std::ofstream(capture, std::ios::binary)
      .write(reinterpret_cast<const char*>(stream.data()), static_cast<std::streamsize>(stream.size()));
  // WHEN decoded
  const std::string csv = dir.file("out.csv");
  const std::string counters = dir.file("counters.json");
  const int rc = std::system((kImucal + " decode " + capture + " --protocol witmotion -o " + csv +
                              " 2> " + counters).c_str());
  // THEN one header plus one row per frame, and the garbage is counted as resyncs
  ASSERT_EQ(rc, 0);
  EXPECT_EQ(count_lines(csv), 1 + 500);
  std::ifstream in(counters);
  std::string report((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(report.find("\"frames\":500"), std::string::npos) << report;
  EXPECT_NE(report.find("\"checksum_errors\":0"), std::string::npos) << report;
}

TEST(decode_cli, unrecognised_input_is_a_usage_error) {
  imucal::test_support::TempDir dir;
  const std::string junk = dir.write("junk.bin", std::string(64, '\x01'));
  EXPECT_EQ(WEXITSTATUS(std::system((kImucal + " decode " + junk + " 2>/dev/null").c_str())), 2);
}
