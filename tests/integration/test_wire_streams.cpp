// Streams written by independent encoders (our WitMotion, CSV and candump writers, and
// node-mavlink for MAVLink when it is installed), with random garbage between the frames and
// some frames corrupted: `imucal decode` gives exactly one row per intact frame and rejects
// every corrupted one, whichever way the capture splits the stream into records.
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "capture/candump_log_writer.hpp"
#include "capture/capture_writer.hpp"
#include "io/sample_csv_writer.hpp"
#include "protocol/can_encoder.hpp"
#include "protocol/mavlink_encoder.hpp"
#include "protocol/witmotion_encoder.hpp"
#include "support/temp_dir.hpp"

namespace {

using imucal::ImuSample;
using imucal::test_support::count_lines;
using imucal::test_support::imucal;
using imucal::test_support::slurp;
using imucal::test_support::TempDir;
using Bytes = std::vector<std::uint8_t>;

ImuSample sample(int k) {
  ImuSample s;
  s.time_ns = 1'000'000'000LL + k * 5'000'000LL;
  s.present = ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag;
  s.gyro_radps = {0.01 * (k % 50), -0.2, 0.3};
  s.accel_mps2 = {0.1, -0.3, 9.8};
  s.mag_uT = {21, -3, 42};
  return s;
}

void write_file(const std::string& path, const Bytes& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// The same stream as an imucal capture, split into records of random sizes (1..64 bytes).
void write_split_capture(const std::string& path, const std::string& protocol, const Bytes& stream,
                         std::mt19937& rng) {
  imucal::capture::CaptureHeader h;
  h.protocol = protocol;
  imucal::capture::CaptureWriter w(path, h);
  std::uniform_int_distribution<std::size_t> size(1, 64);
  for (std::size_t pos = 0; pos < stream.size();) {
    const std::size_t n = std::min(size(rng), stream.size() - pos);
    w.write(static_cast<std::int64_t>(pos) * 1000, std::span(stream).subspan(pos, n));
    pos += n;
  }
  w.finish();
}

struct Decoded {
  int rows = -1;
  nlohmann::json counters;
};

Decoded decode(const TempDir& dir, const std::string& input, const std::string& args) {
  const std::string csv = dir.file("out.csv");
  const std::string err = dir.file("counters.json");
  Decoded d;
  if (imucal("decode " + input + " " + args + " -o " + csv + " 2> " + err) != 0) {
    ADD_FAILURE() << slurp(err);
    return d;
  }
  d.rows = count_lines(csv) - 1;  // the header
  d.counters = nlohmann::json::parse(slurp(err), nullptr, false);
  return d;
}

TEST(wire_streams, witmotion_with_garbage_and_corrupted_frames) {
  TempDir dir;
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> byte(0, 255);
  imucal::protocol::WitmotionEncoder encoder;
  Bytes stream;
  int intact = 0, corrupted = 0;
  for (int k = 0; k < 600; ++k) {
    const std::size_t start = stream.size();
    encoder.encode(sample(k), stream);  // three frames: accel, gyro, mag
    if (k % 10 == 3) {
      stream[start + 11 + 10] ^= 0x5A;  // the gyro frame's checksum
      ++corrupted;
      intact += 2;
    } else {
      intact += 3;
    }
    // Garbage never holding the sync byte, so that it cannot start a frame.
    for (int g = byte(rng) % 9; g > 0; --g) {
      const int b = byte(rng);
      stream.push_back(static_cast<std::uint8_t>(b == 0x55 ? 0x54 : b));
    }
  }
  const std::string raw = dir.file("wit.bin");
  write_file(raw, stream);
  const std::string split = dir.file("wit.imucap");
  write_split_capture(split, "witmotion", stream, rng);
  for (const std::string& input : {raw, split}) {
    const Decoded d = decode(dir, input, "--protocol auto");
    EXPECT_EQ(d.rows, intact) << input;
    EXPECT_EQ(d.counters["frames"], intact) << input;
    EXPECT_EQ(d.counters["checksum_errors"], corrupted) << input;
    EXPECT_EQ(d.counters["protocol"], "witmotion");
  }
}

TEST(wire_streams, mavlink_from_our_encoder_with_corrupted_crcs) {
  TempDir dir;
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> byte(0, 255);
  imucal::protocol::MavlinkEncoder encoder;
  Bytes stream;
  int intact = 0, corrupted = 0;
  for (int k = 0; k < 500; ++k) {
    Bytes frame;
    if (k % 3 == 0) encoder.encode_highres_imu(sample(k), frame);
    else if (k % 3 == 1) encoder.encode_scaled_imu(sample(k), frame);
    else encoder.encode_raw_imu(sample(k), frame);
    if (k % 7 == 2) {
      frame[frame.size() - 1] ^= 0x01;  // CRC
      ++corrupted;
    } else {
      ++intact;
    }
    stream.insert(stream.end(), frame.begin(), frame.end());
    for (int g = byte(rng) % 12; g > 0; --g) {
      const int b = byte(rng);
      stream.push_back(static_cast<std::uint8_t>(b == 0xFE || b == 0xFD ? 0x00 : b));
    }
  }
  const std::string raw = dir.file("mav.bin");
  write_file(raw, stream);
  const std::string split = dir.file("mav.imucap");
  write_split_capture(split, "mavlink", stream, rng);
  for (const std::string& input : {raw, split}) {
    const Decoded d = decode(dir, input, "--protocol auto");
    EXPECT_EQ(d.rows, intact) << input;
    // Each corrupted frame fails its CRC; a start marker inside its payload may fail once more.
    EXPECT_GE(d.counters["checksum_errors"].get<int>(), corrupted) << input;
  }
}

TEST(wire_streams, mavlink_written_by_node_mavlink) {
  TempDir dir;
  const std::string script = std::string(IMUCAL_SOURCE_DIR) + "/tests/protocol/mavlink_vectors.js";
  const int rc = std::system(("node '" + script + "' '" + dir.file("nm") + "' 23 700 2>/dev/null").c_str());
  if (rc != 0) GTEST_SKIP() << "node or the npm package node-mavlink is not installed";
  const nlohmann::json expected = nlohmann::json::parse(slurp(dir.file("nm/expected.json")));
  // What the decoder's defaults (IMU 0, any system) give a row for: SCALED_IMU (instance 0),
  // RAW_IMU and HIGHRES_IMU of id 0, the latter only with at least one complete sensor.
  int want = 0;
  for (const auto& m : expected) {
    const int id = m["msgid"];
    if (id == 116 || id == 129) continue;
    if ((id == 27 || id == 105) && m["id"] != 0) continue;
    if (id == 105) {
      const int u = m["fields_updated"];
      if ((u & 7) != 7 && (u & 0x38) != 0x38 && (u & 0x1c0) != 0x1c0) continue;
    }
    ++want;
  }
  ASSERT_GT(want, 100);
  const Decoded d = decode(dir, dir.file("nm/stream.bin"), "--protocol mavlink");
  EXPECT_EQ(d.rows, want);
}

TEST(wire_streams, csv_lines_with_garbage_lines_and_corrupted_rows) {
  TempDir dir;
  std::mt19937 rng(2);
  // Rows from our sample CSV writer, then garbage lines and broken cells in between.
  const std::string clean = dir.file("clean.csv");
  {
    imucal::io::SampleCsvWriter w(clean);
    for (int k = 0; k < 400; ++k) w.write(sample(k));
    w.finish();
  }
  std::ifstream in(clean);
  std::string line, text;
  std::getline(in, line);
  text = line + "\n";
  int intact = 0, rejected = 0, k = 0;
  std::uniform_int_distribution<int> printable(33, 126);
  for (; std::getline(in, line); ++k) {
    if (k % 9 == 4) {
      line[line.find(',') + 1] = 'x';  // a gyro cell that is no number
      ++rejected;
    } else {
      ++intact;
    }
    text += line + "\n";
    if (k % 5 == 0) {
      std::string junk(static_cast<std::size_t>(1 + printable(rng) % 40), ' ');
      for (char& c : junk) c = static_cast<char>(printable(rng) == '0' ? 'q' : printable(rng));
      junk[0] = 'z';  // never a number, never a header
      text += junk + "\n";
      ++rejected;
    }
  }
  const std::string raw = dir.write("lines.csv", text);
  const std::string split = dir.file("lines.imucap");
  write_split_capture(split, "csv", Bytes(text.begin(), text.end()), rng);
  for (const std::string& input : {raw, split}) {
    const Decoded d = decode(dir, input, "--protocol auto");
    EXPECT_EQ(d.rows, intact) << input;
    EXPECT_EQ(d.counters["malformed"], rejected) << input;
  }
}

TEST(wire_streams, candump_log_with_garbage_and_broken_frames) {
  TempDir dir;
  std::mt19937 rng(9);
  const std::string clean = dir.file("clean.log");
  {
    imucal::protocol::CanEncoder encoder(imucal::protocol::CanLayout::load("bosch-mm7"));
    imucal::capture::CandumpLogWriter w(clean);
    std::vector<imucal::protocol::CanFdFrame> frames;
    for (int k = 0; k < 300; ++k) {
      frames.clear();
      ImuSample s = sample(k);
      s.present = ImuSample::kGyro | ImuSample::kAccel;
      encoder.encode(s, static_cast<std::uint32_t>(k), frames);
      for (const auto& f : frames) w.write(s.time_ns, f);
    }
    w.finish();
  }
  std::ifstream in(clean);
  std::string text, line;
  int intact = 0, broken = 0;
  for (int n = 0; std::getline(in, line); ++n) {
    const int group = n / 3;
    if (group % 10 == 6 && n % 3 == group % 3) {
      line[line.find('#')] = '?';  // one frame of the group unreadable: the sample is lost
      ++broken;
    }
    text += line + "\n";
    if (n % 3 == 2) {
      intact += 1;
      if (rng() % 4 == 0) text += "# a comment\n";
      if (rng() % 4 == 0) text += "DROPCOUNT: 2\n";
      if (rng() % 4 == 0) text += "!! line noise " + std::to_string(rng()) + "\n";
    }
  }
  intact -= broken;
  const std::string log = dir.write("can.log", text);
  const Decoded d = decode(dir, log, "--protocol auto --layout bosch-mm7");
  EXPECT_EQ(d.rows, intact);
  EXPECT_EQ(d.counters["sequence_errors"], broken);
  EXPECT_EQ(d.counters["protocol"], "candump");
}

}  // namespace
