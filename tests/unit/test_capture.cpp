// Capture files (protocols/capture/README.md): the writer and the record reader, every capture
// kind, a capture cut off while being written, and recognising a file by its content.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "imucal/core/error.hpp"
#include "capture/candump_log_writer.hpp"
#include "capture/capture_format.hpp"
#include "capture/capture_reader.hpp"
#include "capture/capture_writer.hpp"
#include "protocol/mavlink_encoder.hpp"
#include "protocol/witmotion_encoder.hpp"
#include "support/temp_dir.hpp"

namespace imucal::capture {
namespace {

using ::testing::HasSubstr;
using imucal::test_support::TempDir;
using Bytes = std::vector<std::uint8_t>;

Bytes bytes_of(std::string_view s) { return Bytes(s.begin(), s.end()); }

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_all(const std::string& path, const std::string& content) {
  std::ofstream(path, std::ios::binary) << content;
}

CaptureHeader serial_header() {
  CaptureHeader h;
  h.transport = "serial";
  h.protocol = "witmotion";
  h.options = {{"gyro_range_dps", 1000}};
  h.serial.baud = 230400;
  h.device = "/dev/ttyUSB0";
  return h;
}

std::vector<CaptureRecord> read_records(CaptureReader& reader) {
  std::vector<CaptureRecord> out;
  CaptureRecord r;
  while (reader.next(r)) out.push_back(r);
  return out;
}

TEST(capture_file, header_and_records_round_trip) {
  TempDir dir;
  const std::string path = dir.file("c.imucap");
  // GIVEN three records, one of them empty, written through the buffered writer
  {
    CaptureWriter w(path, serial_header());
    w.write(1000, bytes_of("abc"));
    w.write(-5, {});
    w.write(std::int64_t{1} << 62, bytes_of(std::string(70000, 'x')));  // beyond the buffer
    w.finish();
    EXPECT_EQ(w.records(), 3u);
  }
  // WHEN read back
  CaptureReader reader(path);
  // THEN the header and every record come back exactly
  EXPECT_EQ(reader.kind(), CaptureKind::kRecords);
  ASSERT_TRUE(reader.header().has_value());
  EXPECT_EQ(reader.header()->protocol, "witmotion");
  EXPECT_EQ(reader.header()->serial.baud, 230400u);
  EXPECT_EQ(reader.header()->options["gyro_range_dps"], 1000);
  EXPECT_EQ(reader.header()->device, "/dev/ttyUSB0");
  EXPECT_EQ(reader.protocol(), "witmotion");
  const auto records = read_records(reader);
  ASSERT_EQ(records.size(), 3u);
  EXPECT_EQ(records[0].time_ns, 1000);
  EXPECT_TRUE(records[0].timed);
  EXPECT_EQ(std::string(records[0].bytes.begin(), records[0].bytes.end()), "abc");
  EXPECT_EQ(records[1].time_ns, -5);
  EXPECT_TRUE(records[1].bytes.empty());
  EXPECT_EQ(records[2].time_ns, std::int64_t{1} << 62);
  EXPECT_EQ(records[2].bytes.size(), 70000u);
  EXPECT_EQ(reader.truncated_records(), 0u);
  EXPECT_DOUBLE_EQ(reader.progress(), 1.0);
  // AND the documented byte layout: the record header follows the header line
  const std::string raw = read_all(path);
  const std::size_t body = raw.find('\n') + 1;
  EXPECT_EQ(raw.substr(0, 17), "imucal-capture 1 ");
  EXPECT_EQ(reader.body_offset(), body);
  EXPECT_EQ(static_cast<unsigned char>(raw[body]), 0xE8u);      // 1000 = 0x3E8, little-endian
  EXPECT_EQ(static_cast<unsigned char>(raw[body + 1]), 0x03u);
  EXPECT_EQ(static_cast<unsigned char>(raw[body + 8]), 3u);     // length
  EXPECT_EQ(raw.substr(body + 12, 3), "abc");
  // AND rewind starts again at the first record
  reader.rewind();
  EXPECT_EQ(read_records(reader).size(), 3u);
}

TEST(capture_file, every_cut_leaves_the_complete_records_readable) {
  TempDir dir;
  const std::string path = dir.file("full.imucap");
  {
    CaptureWriter w(path, serial_header(), /*live=*/true);
    for (int i = 0; i < 4; ++i) w.write(i * 10, bytes_of(std::string(static_cast<std::size_t>(5 + i), 'a')));
    // Live records are in the file before finish(): a reader sees them now.
    CaptureReader early(path);
    EXPECT_EQ(read_records(early).size(), 4u);
  }
  const std::string full = read_all(path);
  const std::size_t body = full.find('\n') + 1;
  std::vector<std::size_t> ends;  // offsets where a record ends
  std::size_t pos = body;
  for (int i = 0; i < 4; ++i) ends.push_back(pos += 12 + static_cast<std::size_t>(5 + i));
  ASSERT_EQ(ends.back(), full.size());
  // GIVEN the file cut at every byte after the header (a kill at any moment)
  for (std::size_t cut = body; cut <= full.size(); ++cut) {
    const std::string p = dir.file("cut.imucap");
    write_all(p, full.substr(0, cut));
    CaptureReader reader(p);
    const auto records = read_records(reader);
    // THEN exactly the records that ended before the cut are read, and a partial one is counted
    const auto complete = static_cast<std::size_t>(
        std::count_if(ends.begin(), ends.end(), [&](std::size_t e) { return e <= cut; }));
    ASSERT_EQ(records.size(), complete) << "cut at " << cut;
    const bool partial = std::find(ends.begin(), ends.end(), cut) == ends.end() && cut != body;
    EXPECT_EQ(reader.truncated_records(), partial ? 1u : 0u) << "cut at " << cut;
    for (std::size_t i = 0; i < records.size(); ++i) {
      EXPECT_EQ(records[i].time_ns, static_cast<std::int64_t>(i) * 10);
      EXPECT_EQ(records[i].bytes.size(), 5 + i);
    }
  }
}

TEST(capture_file, a_length_beyond_the_bound_ends_the_file) {
  TempDir dir;
  const std::string path = dir.file("bad.imucap");
  std::string content = serial_header().to_line();
  content += std::string("\x01\0\0\0\0\0\0\0", 8) + std::string("\xFF\xFF\xFF\x7F", 4) + "xyz";
  write_all(path, content);
  CaptureReader reader(path);
  EXPECT_TRUE(read_records(reader).empty());
  EXPECT_EQ(reader.truncated_records(), 1u);
}

TEST(capture_file, bad_headers_name_the_file_and_key) {
  TempDir dir;
  const std::string a = dir.file("a.imucap");
  write_all(a, "imucal-capture 2 {}\n");
  EXPECT_THAT([&] { CaptureReader r(a); }, ::testing::ThrowsMessage<InputError>(HasSubstr("unsupported version")));
  write_all(a, "imucal-capture 1 {\"protocol\":\"mavlink\"}\n");
  EXPECT_THAT([&] { CaptureReader r(a); },
              ::testing::ThrowsMessage<InputError>(HasSubstr(a + ": header: transport: missing")));
  write_all(a, "imucal-capture 1 {\"transport\":\"serial\",\"protocol\":\"mavlink\",\"serial\":{\"baud\":\"fast\"}}\n");
  EXPECT_THAT([&] { CaptureReader r(a); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("baud: expected an integer")));
  write_all(a, "imucal-capture 1 {not json\n");
  EXPECT_THAT([&] { CaptureReader r(a); }, ::testing::ThrowsMessage<InputError>(HasSubstr("not valid JSON")));
  EXPECT_THROW(CaptureReader(dir.file("missing")), InputError);
}

TEST(capture_file, candump_logs_are_written_and_read_line_by_line) {
  TempDir dir;
  const std::string path = dir.file("can.log");
  {
    CandumpLogWriter w(path, "can1");
    protocol::CanFdFrame f;
    f.can_id = 0x174;
    f.len = 2;
    f.data[0] = 0xAB;
    f.data[1] = 0x01;
    w.write(1'700'000'000'123'456'000, f);
    w.write(1'700'000'000'124'456'000, f);
    w.finish();
  }
  // A candump log with a comment and a DROPCOUNT notice between the frames.
  std::string text = read_all(path);
  EXPECT_THAT(text, HasSubstr("(1700000000.123456) can1 174#AB01\n"));
  text.insert(text.find('\n') + 1, "# comment\nDROPCOUNT: 3\n");
  write_all(path, text);
  CaptureReader reader(path);
  EXPECT_EQ(reader.kind(), CaptureKind::kCandumpLog);
  const auto records = read_records(reader);
  ASSERT_EQ(records.size(), 4u);
  EXPECT_TRUE(records[0].timed);
  EXPECT_EQ(records[0].time_ns, 1'700'000'000'123'456'000);
  EXPECT_FALSE(records[1].timed);
  EXPECT_FALSE(records[2].timed);
  EXPECT_EQ(records[3].time_ns, 1'700'000'000'124'456'000);
  EXPECT_EQ(records[3].bytes.back(), '\n');
}

TEST(capture_file, tlog_entries_become_timed_packets) {
  TempDir dir;
  protocol::MavlinkEncoder encoder;
  std::string tlog;
  std::vector<Bytes> packets;
  for (int i = 0; i < 3; ++i) {
    ImuSample s;
    s.time_ns = i * 5'000'000;
    s.present = ImuSample::kGyro;
    Bytes packet;
    encoder.encode_highres_imu(s, packet);
    const std::uint64_t us = 1'600'000'000'000'000ULL + static_cast<std::uint64_t>(i) * 5000;
    for (int b = 7; b >= 0; --b) tlog.push_back(static_cast<char>((us >> (8 * b)) & 0xFF));
    tlog.append(packet.begin(), packet.end());
    packets.push_back(packet);
  }
  const std::string path = dir.file("f.tlog");
  write_all(path, tlog);
  CaptureReader reader(path);
  EXPECT_EQ(reader.kind(), CaptureKind::kTlog);
  const auto records = read_records(reader);
  ASSERT_EQ(records.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(records[i].timed);
    EXPECT_EQ(records[i].time_ns, static_cast<std::int64_t>(1'600'000'000'000'000'000LL + i * 5'000'000));
    EXPECT_EQ(Bytes(records[i].bytes.begin(), records[i].bytes.end()), packets[i]);
  }
}

TEST(capture_file, sample_csv_lines_are_timed_by_their_time_column) {
  TempDir dir;
  const std::string path = dir.write("s.csv",
                                     "time_s,gyr_x_radps,gyr_y_radps,gyr_z_radps\n"
                                     "0.5,1,2,3\n"
                                     "bad,1,2,3\n"
                                     "0.75,1,2,3\n");
  CaptureReader reader(path);
  EXPECT_EQ(reader.kind(), CaptureKind::kSampleCsv);
  const auto records = read_records(reader);
  ASSERT_EQ(records.size(), 4u);
  EXPECT_FALSE(records[0].timed);  // the header line
  EXPECT_EQ(records[1].time_ns, 500'000'000);
  EXPECT_FALSE(records[2].timed);
  EXPECT_EQ(records[3].time_ns, 750'000'000);
}

TEST(capture_file, raw_dumps_come_in_untimed_chunks) {
  TempDir dir;
  protocol::WitmotionEncoder encoder;
  Bytes stream;
  for (int i = 0; i < 10; ++i) {
    ImuSample s;
    s.present = ImuSample::kGyro | ImuSample::kAccel;
    encoder.encode(s, stream);
  }
  const std::string path = dir.file("wit.bin");
  write_all(path, std::string(stream.begin(), stream.end()));
  CaptureReader reader(path, CaptureKind::kUnknown, 16);
  EXPECT_EQ(reader.kind(), CaptureKind::kRawStream);
  EXPECT_EQ(reader.protocol(), "witmotion");
  std::size_t total = 0;
  for (const auto& r : read_records(reader)) {
    EXPECT_FALSE(r.timed);
    EXPECT_LE(r.bytes.size(), 16u);
    EXPECT_EQ(r.offset, total);
    total += r.bytes.size();
  }
  EXPECT_EQ(total, stream.size());
}

TEST(capture_file, content_detection) {
  auto detect = [](std::string_view s) {
    return detect_capture_format({reinterpret_cast<const std::uint8_t*>(s.data()), s.size()});
  };
  EXPECT_EQ(detect("imucal-capture 1 {}\n").kind, CaptureKind::kRecords);
  EXPECT_EQ(detect("time_s,gyr_x_radps,gyr_y_radps,gyr_z_radps\n0,1,2,3\n").kind,
            CaptureKind::kSampleCsv);
  EXPECT_EQ(detect("(1.000000) can0 174#00\n(1.000100) can0 178#00\n").kind,
            CaptureKind::kCandumpLog);
  const CaptureFormat text_log = detect("FMT, 128, 89, FMT, BBnNZ, Type,Length,Name,Format,Columns\n");
  EXPECT_EQ(text_log.kind, CaptureKind::kFlightLog);
  EXPECT_EQ(text_log.protocol, "dataflash_text");
  EXPECT_EQ(detect(std::string(100, '\x01')).kind, CaptureKind::kUnknown);
  EXPECT_EQ(detect("").kind, CaptureKind::kUnknown);
  TempDir dir;
  const std::string junk = dir.write("junk.bin", std::string(64, '\x01'));
  EXPECT_THROW(CaptureReader r(junk), UnrecognisedCaptureError);
}

TEST(capture_file, records_read_before_the_pages_were_given_back_stay_valid) {
  TempDir dir;
  const std::string path = dir.file("long.raw");
  // GIVEN a raw capture of 40 MiB, more than two release steps of the reader
  std::string content(std::size_t{40} << 20, '\0');
  for (std::size_t k = 0; k < content.size(); ++k) content[k] = static_cast<char>((k * 2654435761u) >> 13);
  write_all(path, content);
  CaptureReader reader(path, CaptureKind::kRawStream, 1 << 16);
  CaptureRecord first;
  ASSERT_TRUE(reader.next(first));
  CaptureRecord r;
  std::size_t total = first.bytes.size();
  while (reader.next(r)) {
    // WHEN read to its end THEN every record has the file's bytes
    ASSERT_EQ(0, std::memcmp(r.bytes.data(), content.data() + r.offset, r.bytes.size())) << r.offset;
    total += r.bytes.size();
  }
  EXPECT_EQ(total, content.size());
  // AND the first record, whose pages were given back, still reads as the file
  EXPECT_EQ(0, std::memcmp(first.bytes.data(), content.data(), first.bytes.size()));
  // AND a rewind reads the same again
  reader.rewind();
  ASSERT_TRUE(reader.next(r));
  EXPECT_EQ(0, std::memcmp(r.bytes.data(), content.data(), r.bytes.size()));
}

}  // namespace
}  // namespace imucal::capture
