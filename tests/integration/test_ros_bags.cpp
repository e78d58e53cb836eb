// ROS bags written by other implementations than imucal's: ROS 2 bags as MCAP
// (tests/protocol/mcap_vectors.js: @mcap/core, @foxglove/rosmsg2-serialization, zstd and lz4
// compressors), ROS 2 bags in sqlite3 storage (tests/protocol/db3_vectors.py: the same CDR in
// tables written by Python's sqlite3) and ROS 1 bags (tests/protocol/rosbag_vectors.py: ROS's own
// rosbag package, bz2 and lz4 chunks). Every sample as written, in any split, through every chunk compression; the
// paper experiment replays to the robust bar; a bag with two IMU topics is refused naming them
// until an option chooses; a damaged chunk gives nothing. Skipped where a writer is missing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "capture/capture_reader.hpp"
#include "cli_support.hpp"
#include "imucal/core/error.hpp"
#include "protocol/crc32.hpp"
#include "protocol/function_sink.hpp"
#include "protocol/mcap_decoder.hpp"
#include "protocol/rosbag_decoder.hpp"
#include "support/temp_dir.hpp"

namespace {

using imucal::test_support::imucal;
using imucal::test_support::last_json_line;
using imucal::test_support::slurp;
using imucal::test_support::TempDir;
using Bytes = std::vector<std::uint8_t>;

// The robust bar of test_replay_protocols: the bag carries doubles, no quantisation.
constexpr double kScaleBar = 5e-4;
constexpr double kBiasBar_radps = 2e-4;

enum class Bag { mcap, db3, ros1 };

// Writes OUT from the CSV with the bag kind's writer; false when it or its packages are absent.
bool write_bag(Bag kind, const std::string& csv, const std::string& out, const std::string& args) {
  const std::string tests = std::string(IMUCAL_SOURCE_DIR) + "/tests";
  const std::string writer = kind == Bag::mcap  ? "node protocol/mcap_vectors.js"
                             : kind == Bag::db3 ? "/usr/bin/python3 protocol/db3_vectors.py"
                                                : "/usr/bin/python3 protocol/rosbag_vectors.py";
  return std::system(("cd '" + tests + "' && " + writer + " '" + csv + "' '" + out + "' " + args + " 2>/dev/null").c_str()) == 0;
}

const char* missing_writer(Bag kind) {
  return kind == Bag::ros1 ? "python3-rosbag or python3-sensor-msgs is missing"
                           : "node or the npm packages of tests/package.json are missing";
}

const char* bag_name(Bag kind) { return kind == Bag::mcap ? "mcap" : kind == Bag::db3 ? "db3" : "ros1"; }

Bytes read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), {});
}

std::vector<std::vector<double>> csv_rows(const std::string& path, std::size_t max_rows) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (rows.size() < max_rows && std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

struct Decoded {
  std::vector<imucal::ImuSample> samples;
  imucal::protocol::DecoderCounters counters;
};

std::unique_ptr<imucal::protocol::Decoder> make_decoder(Bag kind, const imucal::protocol::BagOptions& options) {
  if (kind == Bag::mcap) return std::make_unique<imucal::protocol::McapDecoder>(options);
  return std::make_unique<imucal::protocol::RosbagDecoder>(options);
}

Decoded decode(Bag kind, const Bytes& bag, std::size_t chunk, imucal::protocol::BagOptions options = {}) {
  const auto owned = make_decoder(kind, options);
  imucal::protocol::Decoder& decoder = *owned;
  Decoded out;
  imucal::protocol::FunctionSink sink([&](const imucal::ImuSample& s) { out.samples.push_back(s); });
  for (std::size_t pos = 0; pos < bag.size(); pos += chunk)
    decoder.feed(std::span<const std::uint8_t>(bag).subspan(pos, std::min(chunk, bag.size() - pos)), 0, sink);
  decoder.finish(sink);
  out.counters = decoder.counters();
  return out;
}

TEST(ros_bags, chunk_crc_is_crc32_iso_hdlc) {
  const std::string check = "123456789";
  EXPECT_EQ(imucal::protocol::crc32({reinterpret_cast<const std::uint8_t*>(check.data()), check.size()}),
            0xCBF43926u);
}

// A bit flipped inside a chunk: its CRC (MCAP), or its bz2 stream's (ROS 1), fails, and the
// chunk gives nothing.
class damaged_chunk : public ::testing::TestWithParam<Bag> {};

TEST_P(damaged_chunk, gives_no_samples) {
  TempDir dir;
  const Bag kind = GetParam();
  const std::string csv = dir.file("tumble.csv");
  ASSERT_EQ(imucal("sim tumble --seed 3 --duration-s 5 -o " + csv), 0);
  const std::string bag = dir.file("bag");
  const std::string args = kind == Bag::mcap ? "--compression none --chunk-size 20000" : "--compression bz2 --chunk-size 20000";
  if (!write_bag(kind, csv, bag, args)) GTEST_SKIP() << missing_writer(kind);
  Bytes bytes = read_file(bag);
  const Decoded clean = decode(kind, bytes, bytes.size());
  bytes[bytes.size() / 2] ^= 0x10;
  const Decoded damaged = decode(kind, bytes, bytes.size());
  EXPECT_EQ(damaged.counters.checksum_errors, 1u);
  EXPECT_LT(damaged.samples.size(), clean.samples.size());
  std::size_t j = 0;  // every sample left is one of the clean ones, in order
  for (const imucal::ImuSample& s : damaged.samples) {
    while (j < clean.samples.size() && (clean.samples[j].time_ns != s.time_ns || clean.samples[j].present != s.present))
      ++j;
    ASSERT_LT(j, clean.samples.size());
    EXPECT_EQ(clean.samples[j].gyro_radps, s.gyro_radps);
    ++j;
  }
}

INSTANTIATE_TEST_SUITE_P(bags, damaged_chunk, ::testing::Values(Bag::mcap, Bag::ros1),
                         [](const auto& p) { return std::string(p.param == Bag::mcap ? "mcap" : "ros1"); });

struct Case {
  Bag kind;
  const char* compression;  // "outside": MCAP messages outside chunks
};

class bag_compression : public ::testing::TestWithParam<Case> {};

TEST_P(bag_compression, every_sample_as_written_in_any_split) {
  TempDir dir;
  const std::string csv = dir.file("tumble.csv");
  ASSERT_EQ(imucal("sim tumble --seed 3 --duration-s 5 -o " + csv), 0);
  const std::string bag = dir.file("bag");
  const Case c = GetParam();
  const std::string mode = c.compression;
  const std::string args = mode == "outside" ? "--no-chunks" : "--compression " + mode + " --chunk-size 20000";
  if (!write_bag(c.kind, csv, bag, args)) GTEST_SKIP() << missing_writer(c.kind);
  const Bytes bytes = read_file(bag);
  const Decoded whole = decode(c.kind, bytes, bytes.size());
  const auto rows = csv_rows(csv, 1000);
  // one Imu sample (gyro, accel) and one MagneticField sample per row, in that order
  ASSERT_EQ(whole.samples.size(), 2 * rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const imucal::ImuSample& imu = whole.samples[2 * r];
    const imucal::ImuSample& mag = whole.samples[2 * r + 1];
    ASSERT_TRUE(imu.has_gyro() && imu.has_accel() && !imu.has_mag()) << r;
    ASSERT_TRUE(mag.has_mag() && !mag.has_gyro()) << r;
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(imu.gyro_radps[i], rows[r][1 + i]) << r;  // doubles carried exactly
      EXPECT_EQ(imu.accel_mps2[i], rows[r][4 + i]) << r;
      EXPECT_NEAR(mag.mag_uT[i], rows[r][7 + i], 1e-9 * std::abs(rows[r][7 + i])) << r;  // via tesla
    }
    // the header stamp (1.7e9 s + the row's time), not the log time 3 ms later
    const std::int64_t stamp_ns = 1'700'000'000'000'000'000 + std::llround(rows[r][0] * 1e9);
    EXPECT_EQ(imu.time_ns, stamp_ns) << r;
  }
  EXPECT_EQ(whole.counters.unknown_messages, (rows.size() + 99) / 100);  // the /chatter strings
  EXPECT_EQ(whole.counters.malformed + whole.counters.checksum_errors + whole.counters.oversize, 0u);
  for (std::size_t split : {std::size_t{1}, std::size_t{7}, std::size_t{4093}}) {
    const Decoded cut = decode(c.kind, bytes, split);
    ASSERT_EQ(cut.samples.size(), whole.samples.size()) << split;
    for (std::size_t k = 0; k < cut.samples.size(); ++k) {
      EXPECT_EQ(cut.samples[k].time_ns, whole.samples[k].time_ns);
      EXPECT_EQ(cut.samples[k].gyro_radps, whole.samples[k].gyro_radps);
    }
    EXPECT_TRUE(cut.counters == whole.counters) << split;
  }
  // the log time, when asked for
  imucal::protocol::BagOptions by_log;
  by_log.time_source = imucal::protocol::BagOptions::TimeSource::kLog;
  EXPECT_EQ(decode(c.kind, bytes, bytes.size(), by_log).samples[0].time_ns, whole.samples[0].time_ns + 3'000'000);
}

INSTANTIATE_TEST_SUITE_P(bags, bag_compression,
                         ::testing::Values(Case{Bag::mcap, "zstd"}, Case{Bag::mcap, "lz4"}, Case{Bag::mcap, "none"},
                                           Case{Bag::mcap, "outside"}, Case{Bag::ros1, "bz2"},
                                           Case{Bag::ros1, "lz4"}, Case{Bag::ros1, "none"}),
                         [](const auto& p) {
                           return std::string(p.param.kind == Bag::mcap ? "mcap_" : "ros1_") + p.param.compression;
                         });

class bag_kind : public ::testing::TestWithParam<Bag> {};

TEST_P(bag_kind, paper_experiment_meets_the_robust_bar) {
  TempDir dir;
  const Bag kind = GetParam();
  const std::string csv = dir.file("paper.csv");
  const std::string truth_path = dir.file("truth.json");
  ASSERT_EQ(imucal("sim paper --seed 7 --scale 1.05,0.93,1.08 --bias-radps 0.03,-0.02,0.04 -o " + csv +
                   " --truth " + truth_path),
            0);
  const std::string bag = dir.file("paper.bag");
  if (!write_bag(kind, csv, bag, kind == Bag::mcap ? "--compression zstd" : kind == Bag::db3 ? "" : "--compression bz2"))
    GTEST_SKIP() << missing_writer(kind);
  const std::string out = dir.file("out.json");
  const std::string err = dir.file("err.txt");
  ASSERT_EQ(imucal("replay " + bag + " --protocol auto --speed max --json > " + out + " 2> " + err), 0) << slurp(err);
  EXPECT_NE(slurp(err).find(kind == Bag::ros1 ? "\"protocol\":\"rosbag\"" : "\"protocol\":\"mcap\""),
            std::string::npos);
  const nlohmann::json result = last_json_line(out);
  const nlohmann::json truth = nlohmann::json::parse(slurp(truth_path));
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(result["scale"][i].get<double>() - truth["scale"][i].get<double>()), kScaleBar) << i;
    EXPECT_LE(std::abs(result["bias_radps"][i].get<double>() - truth["bias_radps"][i].get<double>()), kBiasBar_radps) << i;
  }
}

TEST_P(bag_kind, two_imu_topics_are_refused_until_an_option_chooses) {
  TempDir dir;
  const Bag kind = GetParam();
  const std::string csv = dir.file("tumble.csv");
  ASSERT_EQ(imucal("sim tumble --seed 5 --duration-s 60 -o " + csv), 0);
  const std::string bag = dir.file("two.bag");
  if (!write_bag(kind, csv, bag, "--imu-topics /imu/a,/imu/b")) GTEST_SKIP() << missing_writer(kind);
  const std::string err = dir.file("err.txt");
  // GIVEN two sensor_msgs/msg/Imu topics WHEN replayed without options THEN exit 2 naming both
  EXPECT_EQ(imucal("replay " + bag + " --speed max --json > /dev/null 2> " + err), 2);
  const std::string message = slurp(err);
  // (in the order the bag lists its topics)
  EXPECT_TRUE(message.find("/imu/a, /imu/b") != std::string::npos ||
              message.find("/imu/b, /imu/a") != std::string::npos) << message;
  EXPECT_NE(message.find("imu_topic"), std::string::npos) << message;
  // WHEN one is chosen THEN it replays; the second topic's gyro reads 2 % more than the first's
  // (60 s of tumbling find each scale factor to about 1e-3)
  const std::string a = dir.file("a.json");
  const std::string b = dir.file("b.json");
  ASSERT_EQ(imucal("replay " + bag + " --speed max --json --options '{\"imu_topic\":\"/imu/a\"}' > " + a + " 2> " + err), 0)
      << slurp(err);
  ASSERT_EQ(imucal("replay " + bag + " --speed max --json --options '{\"imu_topic\":\"/imu/b\"}' > " + b + " 2> " + err), 0)
      << slurp(err);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(last_json_line(b)["scale"][i].get<double>(), 1.02 * last_json_line(a)["scale"][i].get<double>(), 5e-3) << i;
  // a topic the bag does not have is named with the ones it has
  EXPECT_EQ(imucal("replay " + bag + " --speed max --options '{\"imu_topic\":\"/imu/c\"}' > /dev/null 2> " + err), 2);
  EXPECT_NE(slurp(err).find("/imu/c"), std::string::npos) << slurp(err);
}

INSTANTIATE_TEST_SUITE_P(bags, bag_kind, ::testing::Values(Bag::mcap, Bag::db3, Bag::ros1),
                         [](const auto& p) { return std::string(bag_name(p.param)); });

// ---- ROS 2 bags in sqlite3 storage: read through CaptureReader, decoded by McapDecoder ----------

Decoded decode_db3(const std::string& path, imucal::protocol::BagOptions options = {}) {
  imucal::capture::CaptureReader reader(path);
  EXPECT_EQ(reader.kind(), imucal::capture::CaptureKind::kSqliteBag);
  imucal::protocol::McapDecoder decoder(options);
  Decoded out;
  imucal::protocol::FunctionSink sink([&](const imucal::ImuSample& s) { out.samples.push_back(s); });
  imucal::capture::CaptureRecord record;
  while (reader.next(record)) decoder.feed(record.bytes, record.time_ns, sink);
  decoder.finish(sink);
  EXPECT_EQ(reader.truncated_records(), 0u);
  EXPECT_DOUBLE_EQ(reader.progress(), 1.0);
  out.counters = decoder.counters();
  return out;
}

struct Db3Bag {
  TempDir dir;
  std::string csv = dir.file("tumble.csv");
  std::vector<std::vector<double>> rows;
  bool written = true;
  Db3Bag() {
    EXPECT_EQ(imucal("sim tumble --seed 3 --duration-s 3 -o " + csv), 0);
    rows = csv_rows(csv, 1000);
  }
  std::string write(const std::string& name, const std::string& args) {
    const std::string out = dir.file(name);
    written = written && write_bag(Bag::db3, csv, out, args);
    return out;
  }
};

TEST(ros2_sqlite_bag, every_row_as_written_with_its_stamp) {
  Db3Bag bag;
  const std::string path = bag.write("bag.db3", "");
  if (!bag.written) GTEST_SKIP() << missing_writer(Bag::db3);
  const Decoded d = decode_db3(path);
  ASSERT_EQ(d.samples.size(), 2 * bag.rows.size());
  for (std::size_t r = 0; r < bag.rows.size(); ++r) {
    const imucal::ImuSample& imu = d.samples[2 * r];
    ASSERT_TRUE(imu.has_gyro() && imu.has_accel()) << r;
    ASSERT_TRUE(d.samples[2 * r + 1].has_mag()) << r;
    for (int i = 0; i < 3; ++i) EXPECT_EQ(imu.gyro_radps[i], bag.rows[r][1 + i]) << r;
    EXPECT_EQ(imu.time_ns, 1'700'000'000'000'000'000 + std::llround(bag.rows[r][0] * 1e9)) << r;
  }
  EXPECT_EQ(d.counters.unknown_messages, (bag.rows.size() + 99) / 100);  // the /chatter strings
  EXPECT_EQ(d.counters.malformed + d.counters.oversize, 0u);
  // the row's timestamp (the MCAP writer's log time, 3 ms after the stamp), when asked for
  imucal::protocol::BagOptions by_row;
  by_row.time_source = imucal::protocol::BagOptions::TimeSource::kLog;
  EXPECT_EQ(decode_db3(path, by_row).samples[0].time_ns, d.samples[0].time_ns + 3'000'000);
}

TEST(ros2_sqlite_bag, rows_come_in_time_order_where_the_bag_indexes_it) {
  Db3Bag bag;
  const std::string indexed = bag.write("indexed.db3", "--shuffle");
  const std::string plain = bag.write("plain.db3", "--shuffle --no-index");
  if (!bag.written) GTEST_SKIP() << missing_writer(Bag::db3);
  const auto steps_backwards = [](const Decoded& d) {
    std::size_t backwards = 0;
    for (std::size_t k = 1; k < d.samples.size(); ++k)
      backwards += d.samples[k].time_ns < d.samples[k - 1].time_ns ? 1 : 0;
    return backwards;
  };
  // GIVEN rows stored out of order WHEN the bag has rosbag2's timestamp index THEN time order
  const Decoded sorted = decode_db3(indexed);
  ASSERT_EQ(sorted.samples.size(), 2 * bag.rows.size());
  EXPECT_EQ(steps_backwards(sorted), 0u);
  // WHEN it has none (ROS 2 Foxy) THEN every row still, as stored
  const Decoded stored = decode_db3(plain);
  ASSERT_EQ(stored.samples.size(), sorted.samples.size());
  EXPECT_GT(steps_backwards(stored), 100u);
}

TEST(ros2_sqlite_bag, a_split_bag_directory_reads_every_file_in_order) {
  Db3Bag bag;
  const std::string whole = bag.write("whole.db3", "");
  const std::string split = bag.write("split_bag", "--split 3");
  if (!bag.written) GTEST_SKIP() << missing_writer(Bag::db3);
  const Decoded one = decode_db3(whole);
  const Decoded three = decode_db3(split);
  ASSERT_EQ(three.samples.size(), one.samples.size());
  for (std::size_t k = 0; k < one.samples.size(); ++k) {
    EXPECT_EQ(three.samples[k].time_ns, one.samples[k].time_ns) << k;
    EXPECT_EQ(three.samples[k].gyro_radps, one.samples[k].gyro_radps) << k;
  }
  EXPECT_TRUE(three.counters == one.counters);
  // and imucal replays the directory as the bag
  const std::string err = bag.dir.file("err.txt");
  imucal("decode " + split + " --list > " + bag.dir.file("list.txt") + " 2> " + err);
  EXPECT_NE(slurp(bag.dir.file("list.txt")).find("\"records\":600"), std::string::npos) << slurp(err);
}

TEST(ros2_sqlite_bag, what_is_not_a_bag_is_named) {
  TempDir dir;
  // an SQLite database of something else
  const std::string other = dir.file("other.db3");
  ASSERT_EQ(std::system(("sqlite3 '" + other + "' 'CREATE TABLE notes(id INTEGER)' 2>/dev/null || /usr/bin/python3 -c "
                         "\"import sqlite3; sqlite3.connect('" + other + "').execute('CREATE TABLE notes(id INTEGER)')\"").c_str()),
            0);
  EXPECT_THAT([&] { imucal::capture::CaptureReader r(other); },
              ::testing::ThrowsMessage<imucal::InputError>(::testing::HasSubstr("without the tables of a ROS 2 bag")));
  // a directory without storage files
  const std::string empty = dir.file("empty");
  std::filesystem::create_directory(empty);
  EXPECT_THAT([&] { imucal::capture::CaptureReader r(empty); },
              ::testing::ThrowsMessage<imucal::InputError>(::testing::HasSubstr("without ROS 2 bag storage")));
}

TEST(ros2_sqlite_bag, a_damaged_file_ends_with_an_error_and_keeps_what_came_before) {
  Db3Bag bag;
  const std::string path = bag.write("bag.db3", "");
  if (!bag.written) GTEST_SKIP() << missing_writer(Bag::db3);
  // overwrite the second half of the file with noise, keeping the header and the schema page
  Bytes bytes = read_file(path);
  for (std::size_t k = bytes.size() / 2; k < bytes.size(); ++k) bytes[k] = static_cast<std::uint8_t>(k * 131 + 7);
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(bytes.data()),
                                                                  static_cast<std::streamsize>(bytes.size()));
  std::size_t samples = 0;
  bool failed = false;
  try {
    imucal::capture::CaptureReader reader(path);
    imucal::protocol::McapDecoder decoder;
    imucal::protocol::FunctionSink sink([&](const imucal::ImuSample&) { ++samples; });
    imucal::capture::CaptureRecord record;
    while (reader.next(record)) decoder.feed(record.bytes, record.time_ns, sink);
    failed = reader.truncated_records() == 1;
  } catch (const imucal::InputError&) {
    failed = true;  // the damage reached the tables' first pages
  }
  EXPECT_TRUE(failed);
  EXPECT_LT(samples, 2 * bag.rows.size());
}

}  // namespace
