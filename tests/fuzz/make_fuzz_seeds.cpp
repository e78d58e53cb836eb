// Writes the seed corpora of the fuzz targets: real-looking frames from our encoders and the
// worked vectors of the protocol READMEs, one small file each.
//   make_fuzz_seeds OUT_DIR      -> OUT_DIR/<target>/seed_NNN
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "capture/candump_log_writer.hpp"
#include "capture/capture_writer.hpp"
#include "protocol/byte_order.hpp"
#include "protocol/can_encoder.hpp"
#include "protocol/candump_record.hpp"
#include "protocol/hid_encoder.hpp"
#include "protocol/layout_lookup.hpp"
#include "protocol/mavlink_encoder.hpp"
#include "protocol/witmotion_encoder.hpp"

#include <bzlib.h>
#include <lz4frame.h>
#include <zstd.h>

using namespace imucal;
using namespace imucal::protocol;
using Bytes = std::vector<std::uint8_t>;

namespace {

std::filesystem::path g_out;

void write(const std::string& target, int index, const Bytes& bytes) {
  const auto dir = g_out / target;
  std::filesystem::create_directories(dir);
  char name[32];
  std::snprintf(name, sizeof name, "seed_%03d", index);
  std::ofstream(dir / name, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                                    static_cast<std::streamsize>(bytes.size()));
}

ImuSample sample(int i) {
  ImuSample s;
  s.time_ns = 1'000'000'000LL + i * 5'000'000LL;
  s.present = ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag;
  s.gyro_radps = {0.01 * i, -0.2, 0.3};
  s.accel_mps2 = {0.1, -0.3 * i, 9.8};
  s.mag_uT = {21, -3, 42};
  return s;
}

// A small ROS 2 bag, MCAP: one Imu and one MagneticField channel, CDR messages, in one chunk
// compressed with `compression` ("", "zstd", "lz4"), or outside chunks when `chunked` is false.
// Built here, after the MCAP and CDR layouts, only to seed the fuzzer; the tests read bags
// written by other implementations (tests/protocol/mcap_vectors.js).
Bytes mcap_seed(bool chunked, const std::string& compression) {
  auto u16 = [](Bytes& b, std::uint16_t v) { b.push_back(v & 0xFF); b.push_back(v >> 8); };
  auto u32 = [](Bytes& b, std::uint32_t v) { for (int i = 0; i < 4; ++i) b.push_back((v >> (8 * i)) & 0xFF); };
  auto u64 = [](Bytes& b, std::uint64_t v) { for (int i = 0; i < 8; ++i) b.push_back((v >> (8 * i)) & 0xFF); };
  auto str = [&](Bytes& b, const std::string& s) { u32(b, static_cast<std::uint32_t>(s.size())); b.insert(b.end(), s.begin(), s.end()); };
  auto f64 = [&](Bytes& b, double d) { std::uint64_t v; std::memcpy(&v, &d, 8); u64(b, v); };
  auto record = [&](Bytes& out, std::uint8_t op, const Bytes& body) { out.push_back(op); u64(out, body.size()); out.insert(out.end(), body.begin(), body.end()); };
  Bytes records;
  for (std::uint16_t id : {1, 2}) {
    Bytes schema;
    u16(schema, id);
    str(schema, id == 1 ? "sensor_msgs/msg/Imu" : "sensor_msgs/msg/MagneticField");
    str(schema, "ros2msg");
    str(schema, "");
    record(records, 0x03, schema);
    Bytes channel;
    u16(channel, id);
    u16(channel, id);
    str(channel, id == 1 ? "/imu" : "/mag");
    str(channel, "cdr");
    u32(channel, 0);
    record(records, 0x04, channel);
  }
  for (int i = 0; i < 6; ++i) {
    for (std::uint16_t channel : {1, 2}) {
      Bytes cdr = {0x00, 0x01, 0x00, 0x00};
      u32(cdr, 1700000000);
      u32(cdr, static_cast<std::uint32_t>(i * 5'000'000));
      str(cdr, std::string("imu\0", 4));
      while ((cdr.size() - 4) % 8 != 0) cdr.push_back(0);
      const int doubles = channel == 1 ? 4 + 9 + 3 + 9 + 3 + 9 : 3 + 9;
      for (int k = 0; k < doubles; ++k) f64(cdr, k < 3 ? 0.01 * i + k : (k == 4 ? -1.0 : 0.5));
      Bytes message;
      u16(message, channel);
      u32(message, static_cast<std::uint32_t>(i));
      u64(message, 1'700'000'000'000'000'000ULL + i * 5'000'000ULL);
      u64(message, 1'700'000'000'000'000'000ULL + i * 5'000'000ULL);
      message.insert(message.end(), cdr.begin(), cdr.end());
      record(records, 0x05, message);
    }
  }
  Bytes file = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  Bytes header;
  str(header, "ros2");
  str(header, "seed");
  record(file, 0x01, header);
  if (!chunked) {
    file.insert(file.end(), records.begin(), records.end());
  } else {
    Bytes packed = records;
    if (compression == "zstd") {
      packed.resize(ZSTD_compressBound(records.size()));
      packed.resize(ZSTD_compress(packed.data(), packed.size(), records.data(), records.size(), 3));
    } else if (compression == "lz4") {
      packed.resize(LZ4F_compressFrameBound(records.size(), nullptr));
      packed.resize(LZ4F_compressFrame(packed.data(), packed.size(), records.data(), records.size(), nullptr));
    }
    Bytes chunk;
    u64(chunk, 0);
    u64(chunk, 0);
    u64(chunk, records.size());
    u32(chunk, 0);  // no CRC
    str(chunk, compression);
    u64(chunk, packed.size());
    chunk.insert(chunk.end(), packed.begin(), packed.end());
    record(file, 0x06, chunk);
  }
  record(file, 0x0F, Bytes(4, 0));  // DataEnd
  record(file, 0x02, Bytes(20, 0));  // Footer
  file.insert(file.end(), {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'});
  return file;
}

// A small ROS 1 bag: one Imu and one MagneticField connection, messages in one chunk
// compressed with `compression` ("none", "bz2", "lz4"). Built here, after the bag format, only
// to seed the fuzzer; the tests read bags written by ROS's rosbag (tests/protocol/rosbag_vectors.py).
Bytes rosbag_seed(const std::string& compression) {
  auto u32 = [](Bytes& b, std::uint32_t v) { for (int i = 0; i < 4; ++i) b.push_back((v >> (8 * i)) & 0xFF); };
  auto f64 = [&](Bytes& b, double d) { std::uint64_t v; std::memcpy(&v, &d, 8); for (int i = 0; i < 8; ++i) b.push_back((v >> (8 * i)) & 0xFF); };
  auto field = [&](Bytes& b, const std::string& name, const Bytes& value) {
    u32(b, static_cast<std::uint32_t>(name.size() + 1 + value.size()));
    b.insert(b.end(), name.begin(), name.end());
    b.push_back('=');
    b.insert(b.end(), value.begin(), value.end());
  };
  auto text = [](const std::string& s) { return Bytes(s.begin(), s.end()); };
  auto le32 = [&](std::uint32_t v) { Bytes b; u32(b, v); return b; };
  auto record = [&](Bytes& out, const Bytes& header, const Bytes& data) {
    u32(out, static_cast<std::uint32_t>(header.size()));
    out.insert(out.end(), header.begin(), header.end());
    u32(out, static_cast<std::uint32_t>(data.size()));
    out.insert(out.end(), data.begin(), data.end());
  };
  Bytes records;
  for (std::uint32_t conn : {0u, 1u}) {
    Bytes header, data;
    field(header, "op", {0x07});
    field(header, "conn", le32(conn));
    field(header, "topic", text(conn == 0 ? "/imu" : "/mag"));
    field(data, "topic", text(conn == 0 ? "/imu" : "/mag"));
    field(data, "type", text(conn == 0 ? "sensor_msgs/Imu" : "sensor_msgs/MagneticField"));
    field(data, "md5sum", text("*"));
    record(records, header, data);
  }
  for (int i = 0; i < 6; ++i) {
    for (std::uint32_t conn : {0u, 1u}) {
      Bytes header, data;
      field(header, "op", {0x02});
      field(header, "conn", le32(conn));
      Bytes time = le32(1700000000);
      u32(time, static_cast<std::uint32_t>(i * 5'000'000));
      field(header, "time", time);
      u32(data, static_cast<std::uint32_t>(i));  // seq
      data.insert(data.end(), time.begin(), time.end());
      u32(data, 3);
      data.insert(data.end(), {'i', 'm', 'u'});
      const int doubles = conn == 0 ? 4 + 9 + 3 + 9 + 3 + 9 : 3 + 9;
      for (int k = 0; k < doubles; ++k) f64(data, k < 3 ? 0.01 * i + k : (k == 4 ? -1.0 : 0.5));
      record(records, header, data);
    }
  }
  Bytes packed = records;
  if (compression == "bz2") {
    unsigned int length = static_cast<unsigned int>(records.size() * 2 + 600);
    packed.resize(length);
    BZ2_bzBuffToBuffCompress(reinterpret_cast<char*>(packed.data()), &length,
                             reinterpret_cast<char*>(records.data()), static_cast<unsigned int>(records.size()), 9, 0, 0);
    packed.resize(length);
  } else if (compression == "lz4") {
    packed.resize(LZ4F_compressFrameBound(records.size(), nullptr));
    packed.resize(LZ4F_compressFrame(packed.data(), packed.size(), records.data(), records.size(), nullptr));
  }
  const std::string magic = "#ROSBAG V2.0\n";
  Bytes file(magic.begin(), magic.end());
  Bytes bag_header;
  field(bag_header, "op", {0x03});
  record(file, bag_header, Bytes(64, ' '));
  Bytes chunk_header;
  field(chunk_header, "op", {0x05});
  field(chunk_header, "compression", text(compression));
  field(chunk_header, "size", le32(static_cast<std::uint32_t>(records.size())));
  record(file, chunk_header, packed);
  return file;
}

Bytes with_split_byte(std::uint8_t split, const Bytes& b) {
  Bytes out{split};
  out.insert(out.end(), b.begin(), b.end());
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_fuzz_seeds OUT_DIR\n");
    return 2;
  }
  g_out = argv[1];

  // MCAP: outside chunks, and in uncompressed, zstd and lz4 chunks, whole and split.
  {
    int k = 0;
    for (const auto& [chunked, compression] :
         std::vector<std::pair<bool, std::string>>{{false, ""}, {true, ""}, {true, "zstd"}, {true, "lz4"}}) {
      for (const std::uint8_t split : {0, 7}) write("mcap", k++, with_split_byte(split, mcap_seed(chunked, compression)));
    }
  }

  // ROS 1 bags: uncompressed, bz2 and lz4 chunks, whole and split.
  {
    int k = 0;
    for (const char* compression : {"none", "bz2", "lz4"}) {
      for (const std::uint8_t split : {0, 7}) write("rosbag", k++, with_split_byte(split, rosbag_seed(compression)));
    }
  }

  // ULog and DataFlash: the first 16 KiB of the real logs where they are present (they are
  // not part of the repository), after a split byte of 0 (whole) and of 7.
  {
    const std::filesystem::path logs = std::filesystem::path(IMUCAL_SOURCE_DIR) / ".." / "shared" / "data" / "logs";
    // Always at least the start of each format: the ULog file header with its flag bits, and
    // the DataFlash FMT that describes FMT.
    Bytes ulog_start{0x00, 'U', 'L', 'o', 'g', 0x01, 0x12, 0x35, 0x01, 0, 0, 0, 0, 0, 0, 0, 0,
                     40, 0, 'B'};
    ulog_start.resize(ulog_start.size() + 40, 0);
    write("ulog", 0, ulog_start);
    Bytes fmt{0x00, 0xA3, 0x95, 0x80, 0x80, 89, 'F', 'M', 'T', 0};
    for (const char* text : {"BBnNZ", "Type,Length,Name,Format,Columns"}) {
      const std::size_t width = std::string(text).size() == 5 ? 16 : 64;
      for (std::size_t i = 0; i < width; ++i) fmt.push_back(i < std::strlen(text) ? text[i] : 0);
    }
    write("dataflash", 0, fmt);
    int k = 1, j = 1;
    for (const char* name : {"px4_sample.ulg", "px4_sample_log_small.ulg", "ardusub_small.BIN"}) {
      std::ifstream in(logs / name, std::ios::binary);
      if (!in) continue;
      Bytes head(16 * 1024);
      in.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()));
      head.resize(static_cast<std::size_t>(in.gcount()));
      const bool ulog = std::string(name).ends_with(".ulg");
      for (const std::uint8_t split : {0, 7}) {
        Bytes seed{split};
        seed.insert(seed.end(), head.begin(), head.end());
        write(ulog ? "ulog" : "dataflash", ulog ? k++ : j++, seed);
      }
    }
  }

  // WitMotion combined records: 20-byte ones, then 28-byte ones with the SD card's time.
  {
    Bytes b{0x00};
    for (int k = 0; k < 6; ++k) {
      const std::uint8_t r[20] = {0x55, 0x61, 0x10, 0x00, 0xF0, 0xFF, 0x00, 0x08,
                                  static_cast<std::uint8_t>(k), 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
      b.insert(b.end(), r, r + 20);
    }
    write("witmotion_record", 0, b);
    Bytes t{0x00};
    for (int k = 0; k < 6; ++k) {
      const std::uint8_t r[28] = {0x55, 0x61, 0x10, 0x00, 0xF0, 0xFF, 0x00, 0x08, static_cast<std::uint8_t>(k),
                                  0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 26, 12, 20, 14, 30, 7,
                                  static_cast<std::uint8_t>(5 * k), 0};
      t.insert(t.end(), r, r + 28);
    }
    write("witmotion_record", 1, t);
  }

  // WitMotion: the WT901SD worked vector, then encoder bursts with noise and a time frame.
  {
    write("witmotion", 0, {0x00, 0x55, 0x51, 0x03, 0x00, 0x0B, 0x00, 0x4D, 0x08, 0xDE, 0x09, 0xF0});
    WitmotionEncoder enc;
    for (int k = 1; k < 6; ++k) {
      Bytes b;
      enc.encode_time(1'700'000'000'000'000'000LL + k, b);
      for (int i = 0; i < 4 * k; ++i) {
        enc.encode(sample(i), b);
        if (i % 3 == 0) b.insert(b.end(), {0x55, 0x12, 0x00});
      }
      write("witmotion", k, with_split_byte(static_cast<std::uint8_t>(k * 37), b));
    }
  }
  // MAVLink: the RAW_IMU v1 worked vector, then v1/v2/signed/truncated mixes.
  {
    const Bytes raw_imu = {0xFE, 0x1A, 0xFB, 0x01, 0x01, 0x1B, 0x5A, 0x3A, 0x46, 0x24, 0x00, 0x00,
                           0x00, 0x00, 0x21, 0x00, 0xF6, 0xFF, 0x19, 0xFC, 0xF7, 0xFF, 0x03, 0x00,
                           0x19, 0xFF, 0x6E, 0xFF, 0x60, 0xFF, 0xE3, 0xFD, 0x5C, 0x7A};
    write("mavlink", 0, with_split_byte(0, raw_imu));
    for (int k = 1; k < 8; ++k) {
      MavlinkEncoderOptions o;
      o.version = k % 3 == 0 ? 1 : 2;
      o.sign = k % 4 == 1;
      o.truncate = k % 2 == 0;
      MavlinkEncoder enc(o);
      Bytes b;
      enc.encode_heartbeat(b);
      enc.encode_highres_imu(sample(k), b);
      enc.encode_scaled_imu(sample(k), b, k % 3);
      enc.encode_raw_imu(sample(k), b);
      enc.encode_message(150, 134, Bytes(42, 0x11), b);
      write("mavlink", k, with_split_byte(static_cast<std::uint8_t>(k * 29), b));
      // The same as .tlog records.
      Bytes t;
      std::size_t begin = 0;
      MavlinkEncoder enc2(o);
      for (int i = 0; i < 4; ++i) {
        std::uint8_t ts[8];
        bytes::store_u64_be(ts, 1'700'000'000'000'000ULL + static_cast<std::uint64_t>(i));
        t.insert(t.end(), ts, ts + 8);
        begin = t.size();
        if (i == 2) {
          enc2.encode_heartbeat(t);
        } else {
          enc2.encode_scaled_imu(sample(i), t);
        }
      }
      (void)begin;
      write("tlog", k, with_split_byte(static_cast<std::uint8_t>(k * 31), t));
    }
  }
  // DataFlash text logs (.log): the description as ArduSub 4.1 logs it, then IMU and MAG
  // records (the first of ardusub_small.BIN), with "\n" and with "\r\n".
  {
    const std::string log =
        "FMT, 128, 89, FMT, BBnNZ, Type,Length,Name,Format,Columns\n"
        "FMT, 178, 76, UNIT, QbZ, TimeUS,Id,Label\n"
        "FMT, 180, 20, MULT, Qbd, TimeUS,Id,Mult\n"
        "FMT, 177, 44, FMTU, QBNN, TimeUS,FmtType,UnitIds,MultIds\n"
        "FMT, 162, 54, IMU, QBffffffIIfBBHH, TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ,EG,EA,T,GH,AH,GHz,AHz\n"
        "FMT, 130, 37, MAG, QBhhhhhhhhhBI, TimeUS,I,MagX,MagY,MagZ,OfsX,OfsY,OfsZ,MOX,MOY,MOZ,Health,S\n"
        "UNIT, 265652649, 115, s\nUNIT, 265652650, 35, instance\nUNIT, 265652651, 69, rad/s\n"
        "UNIT, 265652652, 111, m/s/s\nUNIT, 265652653, 71, Gauss\nUNIT, 265652654, 79, degC\n"
        "UNIT, 265652655, 122, Hz\nUNIT, 265652656, 45, \n"
        "MULT, 265652660, 70, 1e-06\nMULT, 265652661, 48, 1.0\nMULT, 265652662, 67, 0.001\n"
        "FMTU, 265652670, 162, s#EEEooo--O--zz, F-000000-----00\n"
        "FMTU, 265652671, 130, s#GGGGGGGGG-s, F-CCCCCCCCC-F\n"
        "IMU, 265678654, 0, -0.00774979312, -0.00615001842, 0.00251821405, 0.151492462, -0.247631446, "
        "-9.77017403, 0, 0, 51.0491104, 1, 1, 7997, 3998\n"
        "MAG, 265678700, 0, 210, -35, 420, 0, 0, 0, 0, 0, 0, 1, 265678700\n"
        "IMU, 265718654, 0, -0.0077, -0.0061, 0.0025, 0.1515, -0.2476, -9.7702, 0, 0, 51.05, 1, 1, 7997, 3998\n";
    std::string crlf;
    for (const char c : log) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    int k = 0;
    for (const std::string& text : {log, crlf}) {
      for (const std::uint8_t split : {0, 1, 7}) {
        write("dataflash_text", k++, with_split_byte(split, Bytes(text.begin(), text.end())));
      }
    }
  }

  // CSV lines: contract (docs/contracts.md §2) and x-io Fusion headers.
  {
    const char* texts[] = {
        "time_s,gyr_x_radps,gyr_y_radps,gyr_z_radps,acc_x_mps2,acc_y_mps2,acc_z_mps2,mag_x_uT,mag_y_uT,mag_z_uT\n"
        "0.000000,0.0031956979,0.002131047,-0.0042603487,0.11546629,-0.0018427877,9.8600711,-0.48408288,14.644446,-41.207035\n"
        "0.003500,3.9e-19,0.0031956979,-0.0085224427,0.048758288,0.011891212,9.7786481,,,\n",
        "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),Accelerometer Y (g),"
        "Accelerometer Z (g)\r\n0,0.01644619,-0.1517251,0.1080897,0.001015204,-0.02045836,0.9970807\r\n",
        "time_ns,acc_x_g,acc_y_g,acc_z_g\n1000,0,0,1\n2000,0,0,1\nboot\ntime_ns,acc_x_g,acc_y_g,acc_z_g\n3000,1,0,0\n",
        "1.5,-2.25,3e2,0.001,0.002,1.0\n"};
    int k = 0;
    for (const char* t : texts) {
      write("csv", k, with_split_byte(static_cast<std::uint8_t>(k * 2 + 1), Bytes(t, t + std::strlen(t))));
      ++k;
    }
  }
  // candump: an MM7.10 log with other traffic.
  {
    CanEncoder enc(CanLayout::load("bosch-mm7"));
    for (int k = 0; k < 3; ++k) {
      std::string log;
      for (int i = 0; i < 3 + k; ++i) {
        std::vector<CanFdFrame> frames;
        enc.encode(sample(i), static_cast<std::uint32_t>(i), frames);
        for (const auto& f : frames) {
          CandumpRecord r;
          r.time_ns = 1'700'000'000'000'000'000LL + i * 10'000'000LL;
          std::strcpy(r.interface, "can0");
          r.frame = f;
          log += format_candump_line(r) + "\n";
        }
        log += "(1700000000.000000) can0 12345678#DEADBEEF\nDROPCOUNT: dropped 1 CAN frame\n";
      }
      write("candump", k, with_split_byte(static_cast<std::uint8_t>(k + 3), Bytes(log.begin(), log.end())));
    }
  }
  // CAN records: MM7.10 cycles as can_frame records.
  {
    CanEncoder enc(CanLayout::load("bosch-mm7"));
    Bytes b{0x00};
    for (int i = 0; i < 4; ++i) {
      std::vector<CanFdFrame> frames;
      enc.encode(sample(i), static_cast<std::uint32_t>(i), frames);
      for (const auto& f : frames) {
        CanFrame c;
        c.can_id = f.can_id;
        c.len = f.len;
        std::memcpy(c.data, f.data, 8);
        const auto* p = reinterpret_cast<const std::uint8_t*>(&c);
        b.insert(b.end(), p, p + sizeof c);
      }
    }
    write("can", 0, b);
  }
  // HID: DualSense and DS4 reports; a DualSense calibration report first in one seed.
  {
    const HidLayout layouts[2] = {HidLayout::load("dualsense"), HidLayout::load("ds4")};
    for (int l = 0; l < 2; ++l) {
      HidEncoder enc(layouts[l]);
      Bytes b{static_cast<std::uint8_t>(4 | l)};
      for (int i = 0; i < 5; ++i) {
        const Bytes r = enc.encode(sample(i), i * 4'000'000LL);
        b.insert(b.end(), r.begin(), r.end());
      }
      write("hid", l, b);
    }
    Bytes cal{0x06, 0x05};
    const std::int16_t v[17] = {-7, 9, -7, 8958, -8972, 8891, -8871, 8841, -8856, 540, 540,
                                8403, -8441, 8383, -8022, 7868, -8726};
    for (auto x : v) {
      cal.push_back(static_cast<std::uint8_t>(x));
      cal.push_back(static_cast<std::uint8_t>(static_cast<std::uint16_t>(x) >> 8));
    }
    cal.resize(2 + 48 - 1, 0);
    const Bytes r = HidEncoder(layouts[0]).encode(sample(1), 0);
    cal.insert(cal.end(), r.begin(), r.end());
    write("hid", 2, cal);
  }
  // Layout files: the shipped ones.
  {
    int k = 0;
    for (const auto& [kind, name] : {std::pair{"hid", "dualsense"}, {"hid", "ds4"}, {"can", "bosch-mm7"}}) {
      std::ifstream in(find_layout_file(kind, name), std::ios::binary);
      const Bytes b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      write("layouts", k++, b);
    }
  }
  // Capture files: imucal captures (serial and HID), a tlog, a candump log, a sample CSV, each
  // after a mode byte (see fuzz_capture.cpp), plus a capture cut inside its last record.
  {
    const std::filesystem::path tmp = g_out / "capture.tmp";
    auto file_bytes = [&](std::uint8_t mode) {
      std::ifstream in(tmp, std::ios::binary);
      Bytes b{mode};
      b.insert(b.end(), std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      return b;
    };
    int k = 0;
    {
      capture::CaptureHeader h;
      h.protocol = "witmotion";
      capture::CaptureWriter w(tmp.string(), h);
      WitmotionEncoder enc;
      for (int i = 0; i < 6; ++i) {
        Bytes b;
        enc.encode(sample(i), b);
        w.write(i * 5'000'000LL, b);
      }
      w.finish();
      write("capture", k++, file_bytes(0x00));
      write("capture", k++, file_bytes(0x24));
      Bytes cut = file_bytes(0x10);
      cut.resize(cut.size() - 7);
      write("capture", k++, cut);
    }
    {
      capture::CaptureHeader h;
      h.transport = "hidraw";
      h.protocol = "hid";
      h.options = {{"layout", "dualsense"}};
      capture::CaptureWriter w(tmp.string(), h);
      HidEncoder enc(HidLayout::load("dualsense"));
      for (int i = 0; i < 4; ++i) w.write(i * 4'000'000LL, enc.encode(sample(i), i * 4'000'000LL));
      w.finish();
      write("capture", k++, file_bytes(0x05));
    }
    {
      MavlinkEncoder enc;
      Bytes t{0x03};
      for (int i = 0; i < 4; ++i) {
        Bytes f;
        enc.encode_highres_imu(sample(i), f);
        std::uint8_t ts[8];
        bytes::store_u64_be(ts, 1'700'000'000'000'000ULL + static_cast<std::uint64_t>(i) * 5000);
        t.insert(t.end(), ts, ts + 8);
        t.insert(t.end(), f.begin(), f.end());
      }
      write("capture", k++, t);
      Bytes raw{0x02};
      for (int i = 0; i < 4; ++i) enc.encode_scaled_imu(sample(i), raw);
      write("capture", k++, raw);
    }
    {
      capture::CandumpLogWriter w(tmp.string());
      CanEncoder enc(CanLayout::load("bosch-mm7"));
      for (int i = 0; i < 3; ++i) {
        std::vector<CanFdFrame> frames;
        enc.encode(sample(i), static_cast<std::uint32_t>(i), frames);
        for (const auto& f : frames) w.write(sample(i).time_ns, f);
      }
      w.finish();
      write("capture", k++, file_bytes(0x06));
    }
    {
      const std::string csv =
          "time_s,gyr_x_radps,gyr_y_radps,gyr_z_radps,acc_x_mps2,acc_y_mps2,acc_z_mps2\n"
          "0.005,0.1,0.2,0.3,0,0,9.8\n0.010,0.1,0.2,0.3,0,0,9.8\n0.015,x,0.2,0.3,0,0,9.8\n";
      Bytes b{0x01};
      b.insert(b.end(), csv.begin(), csv.end());
      write("capture", k++, b);
    }
    std::filesystem::remove(tmp);
  }

  // The API's request path: docs/contracts.md §4 requests, one per line (the first byte sets the read
  // size), a batch, notifications and a few classic mistakes.
  {
    const char* const requests[] = {
        R"({"jsonrpc":"2.0","id":1,"method":"version"})",
        R"({"jsonrpc":"2.0","id":"s","method":"status"})",
        R"({"jsonrpc":"2.0","id":3,"method":"devices","params":{}})",
        R"({"jsonrpc":"2.0","id":4,"method":"calibration","params":{"device":"imu0"}})",
        R"({"jsonrpc":"2.0","id":5,"method":"watch","params":{"device":"imu0","rate_hz":5,"streams":["calibration","sample"]}})",
        R"({"jsonrpc":"2.0","id":6,"method":"unwatch"})",
        R"({"jsonrpc":"2.0","id":7,"method":"reset","params":{"device":"imu1"}})",
        R"({"jsonrpc":"2.0","id":null,"method":"save","params":{"device":"imu1"}})",
        R"({"jsonrpc":"2.0","method":"status"})",
        R"([{"jsonrpc":"2.0","id":1,"method":"version"},{"jsonrpc":"2.0","method":"save"},{"id":2}])",
        R"({"jsonrpc":"1.0","id":1,"method":"version"})",
        R"({"jsonrpc":"2.0","id":{},"method":"version","params":[1]})",
        R"({"jsonrpc":"2.0","id":9,"method":"internal"})",
        R"({"jsonrpc":"2.0","id":1e400,"method":"version"})",
        "[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]",
    };
    int k = 0;
    for (const char* r : requests) {
      const std::string line = std::string(r) + "\n";
      const auto split = static_cast<std::uint8_t>(k * 7);
      write("rpc_request", k++, with_split_byte(split, Bytes(line.begin(), line.end())));
    }
    std::string all;
    for (const char* r : requests) all += std::string(r) + "\r\n";
    write("rpc_request", k++, with_split_byte(3, Bytes(all.begin(), all.end())));
  }

  // The configuration loader: the docs/contracts.md §5 example and the packaged example file.
  {
    const std::string spec_example = R"({"socket": {"path": "/run/imucald/imucald.sock", "mode": "0660", "tcp": "127.0.0.1:7878"},
 "state_dir": "/var/lib/imucald",
 "rate_hz": 200,
 "filter": {"method": "robust", "model": "scale_bias", "reference": "attitude"},
 "devices": [
   {"name": "imu0", "transport": "serial", "path": "/dev/ttyUSB0", "baud": 115200, "protocol": "witmotion"},
   {"name": "fc",   "transport": "serial", "match": {"vid": "26ac", "pid": "0011"}, "baud": 921600, "protocol": "mavlink"},
   {"name": "pad",  "transport": "hidraw", "match": {"vid": "054c", "pid": "0ce6"}, "protocol": "hid", "layout": "dualsense"},
   {"name": "car",  "transport": "socketcan", "interface": "can0", "protocol": "can", "layout": "bosch-mm7"},
   {"name": "sim",  "transport": "replay", "path": "capture.csv", "protocol": "csv", "speed": 1.0, "loop": true}]}
)";
    write("config", 0, Bytes(spec_example.begin(), spec_example.end()));
    std::ifstream in(std::string(IMUCAL_SOURCE_DIR) + "/systemd/imucald.json", std::ios::binary);
    const std::string packaged((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    write("config", 1, Bytes(packaged.begin(), packaged.end()));
    const std::string minimal = R"({"devices": [{"name": "a", "transport": "replay", "path": "x.imucap", "protocol": "mavlink", "options": {"sysid": 1}, "filter": {"method": "robust"}}]})";
    write("config", 2, Bytes(minimal.begin(), minimal.end()));
  }
  return 0;
}
