// Writes the seed corpora of the fuzz targets, one small file each: for every row of the
// protocol table its example streams (tests/examples/, a few samples, whole and split), then
// what the examples do not show (the worked vectors of the protocol READMEs, mixes of message
// kinds, noise, the start of real logs), and the seeds of the other targets (layout files,
// captures, API requests, configuration files).
//   make_fuzz_seeds OUT_DIR      -> OUT_DIR/<target>/seed_NNN
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "bag_example.hpp"
#include "capture/candump_log_writer.hpp"
#include "capture/capture_writer.hpp"
#include "example_stream.hpp"
#include "protocol/byte_order.hpp"
#include "protocol/can_encoder.hpp"
#include "protocol/candump_record.hpp"
#include "protocol/hid_encoder.hpp"
#include "protocol/layout_lookup.hpp"
#include "protocol/mavlink_encoder.hpp"
#include "protocol/protocol_descriptor.hpp"
#include "protocol/witmotion_encoder.hpp"

namespace imucal::protocol {

namespace {

using Bytes = std::vector<std::uint8_t>;

std::filesystem::path g_out;

// OUT_DIR/<target>/seed_NNN, numbered in the order written.
void write(const std::string& target, const Bytes& bytes) {
  static std::map<std::string, int> written;
  const auto dir = g_out / target;
  std::filesystem::create_directories(dir);
  char name[32];
  std::snprintf(name, sizeof name, "seed_%03d", written[target]++);
  std::ofstream(dir / name, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                                    static_cast<std::streamsize>(bytes.size()));
}

ImuSample sample(int i) { return examples::example_sample(i); }

Bytes with_split_byte(std::uint8_t split, const Bytes& b) {
  Bytes out{split};
  out.insert(out.end(), b.begin(), b.end());
  return out;
}

// The first byte of a datagram target's input: how fuzz_hid.cpp and fuzz_can.cpp cut the rest
// into records (HID: 64-byte reports, bit 0 the layout; CAN: every record a struct can_frame).
int datagram_mode(const std::string& protocol, const examples::ExampleStream& e) {
  if (protocol == "hid") return e.options.value("layout", "") == "ds4" ? 5 : 4;
  if (protocol == "can") return 0x00;
  return -1;
}

// Every row's example streams: a stream whole and in the split its first byte picks, the
// records of a datagram protocol in its target's input. 1 if a row has none.
int write_example_seeds() {
  int missing = 0;
  for (const ProtocolDescriptor& row : protocol_table()) {
    const std::string protocol(row.name);
    const std::vector<examples::ExampleStream> streams = examples::example_streams(protocol, 6);
    if (streams.empty()) {
      std::fprintf(stderr, "make_fuzz_seeds: no example stream for the protocol \"%s\"\n", protocol.c_str());
      missing = 1;
    }
    for (const examples::ExampleStream& e : streams) {
      if (row.framing == Framing::kStream) {
        for (const std::uint8_t split : {0, 7}) write(protocol, with_split_byte(split, e.bytes));
        continue;
      }
      const int mode = datagram_mode(protocol, e);
      if (mode < 0) {
        std::fprintf(stderr, "make_fuzz_seeds: no input format for the datagram target \"%s\"\n", protocol.c_str());
        missing = 1;
        continue;
      }
      Bytes b{static_cast<std::uint8_t>(mode)};
      for (const Bytes& record : e.records) b.insert(b.end(), record.begin(), record.end());
      write(protocol, b);
    }
  }
  return missing;
}

// ROS bags in the other chunk forms: MCAP outside chunks and in uncompressed and lz4 chunks,
// ROS 1 uncompressed and in bz2 chunks, whole and split.
void write_bag_seeds() {
  for (const std::uint8_t split : {0, 7}) {
    write("mcap", with_split_byte(split, examples::mcap_bag(6, "", false)));
    write("mcap", with_split_byte(split, examples::mcap_bag(6, "")));
    write("mcap", with_split_byte(split, examples::mcap_bag(6, "lz4")));
    write("rosbag", with_split_byte(split, examples::rosbag_bag(6, "none")));
    write("rosbag", with_split_byte(split, examples::rosbag_bag(6, "bz2")));
  }
}

// ULog and DataFlash: the start of each format (the ULog file header with its flag bits, the
// DataFlash FMT that describes FMT), then the first 16 KiB of the real logs where they are
// present (they are not part of the repository), whole and after a split byte of 7.
void write_log_seeds() {
  const std::filesystem::path logs = std::filesystem::path(IMUCAL_SOURCE_DIR) / ".." / "shared" / "data" / "logs";
  Bytes ulog_start{0x00, 'U', 'L', 'o', 'g', 0x01, 0x12, 0x35, 0x01, 0, 0, 0, 0, 0, 0, 0, 0,
                   40, 0, 'B'};
  ulog_start.resize(ulog_start.size() + 40, 0);
  write("ulog", ulog_start);
  Bytes fmt{0x00, 0xA3, 0x95, 0x80, 0x80, 89, 'F', 'M', 'T', 0};
  for (const char* text : {"BBnNZ", "Type,Length,Name,Format,Columns"}) {
    const std::size_t width = std::string(text).size() == 5 ? 16 : 64;
    for (std::size_t i = 0; i < width; ++i) fmt.push_back(i < std::strlen(text) ? text[i] : 0);
  }
  write("dataflash", fmt);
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
      write(ulog ? "ulog" : "dataflash", seed);
    }
  }
}

// WitMotion combined records of 20 bytes, without the SD card's time.
void write_witmotion_record_seeds() {
  Bytes b{0x00};
  for (int k = 0; k < 6; ++k) {
    const std::uint8_t r[20] = {0x55, 0x61, 0x10, 0x00, 0xF0, 0xFF, 0x00, 0x08,
                                static_cast<std::uint8_t>(k), 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    b.insert(b.end(), r, r + 20);
  }
  write("witmotion_record", b);
  Bytes t{0x00};
  for (int k = 0; k < 6; ++k) {
    const std::uint8_t r[28] = {0x55, 0x61, 0x10, 0x00, 0xF0, 0xFF, 0x00, 0x08, static_cast<std::uint8_t>(k),
                                0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 26, 12, 20, 14, 30, 7,
                                static_cast<std::uint8_t>(5 * k), 0};
    t.insert(t.end(), r, r + 28);
  }
  write("witmotion_record", t);
}

// WitMotion: the WT901SD worked vector, then encoder bursts with noise and a time frame.
void write_witmotion_seeds() {
  write("witmotion", {0x00, 0x55, 0x51, 0x03, 0x00, 0x0B, 0x00, 0x4D, 0x08, 0xDE, 0x09, 0xF0});
  WitmotionEncoder enc;
  for (int k = 1; k < 6; ++k) {
    Bytes b;
    enc.encode_time(1'700'000'000'000'000'000LL + k, b);
    for (int i = 0; i < 4 * k; ++i) {
      enc.encode(sample(i), b);
      if (i % 3 == 0) b.insert(b.end(), {0x55, 0x12, 0x00});
    }
    write("witmotion", with_split_byte(static_cast<std::uint8_t>(k * 37), b));
  }
}

// MAVLink: the RAW_IMU v1 worked vector, then v1/v2/signed/truncated mixes, also as .tlog records.
void write_mavlink_seeds() {
  const Bytes raw_imu = {0xFE, 0x1A, 0xFB, 0x01, 0x01, 0x1B, 0x5A, 0x3A, 0x46, 0x24, 0x00, 0x00,
                         0x00, 0x00, 0x21, 0x00, 0xF6, 0xFF, 0x19, 0xFC, 0xF7, 0xFF, 0x03, 0x00,
                         0x19, 0xFF, 0x6E, 0xFF, 0x60, 0xFF, 0xE3, 0xFD, 0x5C, 0x7A};
  write("mavlink", with_split_byte(0, raw_imu));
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
    write("mavlink", with_split_byte(static_cast<std::uint8_t>(k * 29), b));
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
    write("tlog", with_split_byte(static_cast<std::uint8_t>(k * 31), t));
  }
}

// DataFlash text logs (.log): the description as ArduSub 4.1 logs it, then IMU and MAG
// records (the first of ardusub_small.BIN), with "\n" and with "\r\n".
void write_dataflash_text_seeds() {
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
  for (const std::string& text : {log, crlf}) {
    for (const std::uint8_t split : {0, 1, 7}) {
      write("dataflash_text", with_split_byte(split, Bytes(text.begin(), text.end())));
    }
  }
}

// CSV lines: contract (docs/contracts.md §2) and x-io Fusion headers, a header again after a
// reboot, and rows without a header.
void write_csv_seeds() {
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
    write("csv", with_split_byte(static_cast<std::uint8_t>(k * 2 + 1), Bytes(t, t + std::strlen(t))));
    ++k;
  }
}

// candump: an MM7.10 log among other traffic and DROPCOUNT lines.
void write_candump_seeds() {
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
    write("candump", with_split_byte(static_cast<std::uint8_t>(k + 3), Bytes(log.begin(), log.end())));
  }
}

// HID: a DualSense calibration feature report before a report (mode 6: DualSense, feature
// report first, 64-byte reports).
void write_hid_seeds() {
  Bytes cal{0x06, 0x05};
  const std::int16_t v[17] = {-7, 9, -7, 8958, -8972, 8891, -8871, 8841, -8856, 540, 540,
                              8403, -8441, 8383, -8022, 7868, -8726};
  for (auto x : v) {
    cal.push_back(static_cast<std::uint8_t>(x));
    cal.push_back(static_cast<std::uint8_t>(static_cast<std::uint16_t>(x) >> 8));
  }
  cal.resize(2 + 48 - 1, 0);
  const Bytes r = HidEncoder(HidLayout::load("dualsense")).encode(sample(1), 0);
  cal.insert(cal.end(), r.begin(), r.end());
  write("hid", cal);
}

// The targets besides the protocols': layout files, captures, API requests, configuration.
void write_other_targets_seeds() {
  // Layout files: the shipped ones.
  {
    for (const auto& [kind, name] : {std::pair{"hid", "dualsense"}, {"hid", "ds4"}, {"can", "bosch-mm7"}}) {
      std::ifstream in(find_layout_file(kind, name), std::ios::binary);
      const Bytes b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      write("layouts", b);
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
      write("capture", file_bytes(0x00));
      write("capture", file_bytes(0x24));
      Bytes cut = file_bytes(0x10);
      cut.resize(cut.size() - 7);
      write("capture", cut);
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
      write("capture", file_bytes(0x05));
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
      write("capture", t);
      Bytes raw{0x02};
      for (int i = 0; i < 4; ++i) enc.encode_scaled_imu(sample(i), raw);
      write("capture", raw);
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
      write("capture", file_bytes(0x06));
    }
    {
      const std::string csv =
          "time_s,gyr_x_radps,gyr_y_radps,gyr_z_radps,acc_x_mps2,acc_y_mps2,acc_z_mps2\n"
          "0.005,0.1,0.2,0.3,0,0,9.8\n0.010,0.1,0.2,0.3,0,0,9.8\n0.015,x,0.2,0.3,0,0,9.8\n";
      Bytes b{0x01};
      b.insert(b.end(), csv.begin(), csv.end());
      write("capture", b);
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
      const auto split = static_cast<std::uint8_t>(k++ * 7);
      write("rpc_request", with_split_byte(split, Bytes(line.begin(), line.end())));
    }
    std::string all;
    for (const char* r : requests) all += std::string(r) + "\r\n";
    write("rpc_request", with_split_byte(3, Bytes(all.begin(), all.end())));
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
    write("config", Bytes(spec_example.begin(), spec_example.end()));
    std::ifstream in(std::string(IMUCAL_SOURCE_DIR) + "/systemd/imucald.json", std::ios::binary);
    const std::string packaged((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    write("config", Bytes(packaged.begin(), packaged.end()));
    const std::string minimal = R"({"devices": [{"name": "a", "transport": "replay", "path": "x.imucap", "protocol": "mavlink", "options": {"sysid": 1}, "filter": {"method": "robust"}}]})";
    write("config", Bytes(minimal.begin(), minimal.end()));
  }
}

}  // namespace

}  // namespace imucal::protocol

int main(int argc, char** argv) {
  namespace p = imucal::protocol;
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_fuzz_seeds OUT_DIR\n");
    return 2;
  }
  p::g_out = argv[1];
  if (p::write_example_seeds() != 0) return 1;
  p::write_bag_seeds();
  p::write_log_seeds();
  p::write_witmotion_record_seeds();
  p::write_witmotion_seeds();
  p::write_mavlink_seeds();
  p::write_dataflash_text_seeds();
  p::write_csv_seeds();
  p::write_candump_seeds();
  p::write_hid_seeds();
  p::write_other_targets_seeds();
  return 0;
}
