#include <algorithm>
#include <string>

#include <nlohmann/json.hpp>

#include "imucal/core/error.hpp"
#include "io/csv_column_map.hpp"
#include "protocol/can_decoder.hpp"
#include "protocol/candump_decoder.hpp"
#include "protocol/candump_record.hpp"
#include "protocol/csv_line_decoder.hpp"
#include "protocol/dataflash_decoder.hpp"
#include "protocol/dataflash_text_decoder.hpp"
#include "protocol/hid_decoder.hpp"
#include "protocol/mavlink_decoder.hpp"
#include "core/option_reader.hpp"
#include "protocol/protocol_descriptor.hpp"
#include "protocol/tlog_decoder.hpp"
#include "protocol/mcap_decoder.hpp"
#include "protocol/rosbag_decoder.hpp"
#include "protocol/ulog_decoder.hpp"
#include "protocol/witmotion_decoder.hpp"
#include "protocol/witmotion_record_decoder.hpp"

namespace imucal::protocol {

namespace {

class NullSink final : public SampleSink {
 public:
  void on_sample(const ImuSample&) override {}
};

// Share of the head that a fresh decoder accepts as frames, 0 if fewer than two frames.
int probe_with(Decoder& decoder, std::span<const std::uint8_t> head) {
  if (head.empty()) return 0;
  NullSink sink;
  decoder.feed(head, 0, sink);
  const DecoderCounters& c = decoder.counters();
  const std::uint64_t good = c.frames - std::min(c.frames, c.malformed);
  if (good < 2) return 0;
  const double framed = 1.0 - static_cast<double>(c.discarded_bytes) / static_cast<double>(c.bytes);
  return static_cast<int>(100.0 * framed * static_cast<double>(good) / static_cast<double>(c.frames));
}

int probe_witmotion(std::span<const std::uint8_t> head) {
  WitmotionDecoder d;
  return probe_with(d, head);
}
int probe_witmotion_record(std::span<const std::uint8_t> head) {
  WitmotionRecordDecoder d;
  return probe_with(d, head);
}
int probe_mavlink(std::span<const std::uint8_t> head) {
  MavlinkDecoder d;
  return probe_with(d, head);
}
int probe_tlog(std::span<const std::uint8_t> head) {
  TlogDecoder d;
  return probe_with(d, head);
}
int probe_csv(std::span<const std::uint8_t> head) {
  const std::string_view text(reinterpret_cast<const char*>(head.data()), head.size());
  return io::CsvColumnMap::looks_like_header(text) ? 90 : 0;
}
int probe_candump(std::span<const std::uint8_t> head) {
  std::string_view text(reinterpret_cast<const char*>(head.data()), head.size());
  int frames = 0, lines = 0;
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    if (nl == std::string_view::npos) break;  // a cut-off last line says nothing
    CandumpRecord record;
    const CandumpLine kind = parse_candump_line(text.substr(0, nl), record);
    if (kind != CandumpLine::kSkip) ++lines;
    if (kind == CandumpLine::kFrame) ++frames;
    text.remove_prefix(nl + 1);
  }
  return frames >= 2 ? 100 * frames / lines : 0;
}
// A log file announces itself by its magic bytes at the start.
int probe_mcap(std::span<const std::uint8_t> head) {
  return head.size() >= mcap::kMagic.size() &&
                 std::equal(mcap::kMagic.begin(), mcap::kMagic.end(), head.begin())
             ? 100
             : 0;
}
int probe_rosbag(std::span<const std::uint8_t> head) {
  return head.size() >= rosbag::kMagic.size() &&
                 std::equal(rosbag::kMagic.begin(), rosbag::kMagic.end(), head.begin())
             ? 100
             : 0;
}
int probe_ulog(std::span<const std::uint8_t> head) {
  return head.size() >= ulog::kMagic.size() &&
                 std::equal(ulog::kMagic.begin(), ulog::kMagic.end(), head.begin())
             ? 100
             : 0;
}
// A DataFlash log starts with the FMT message that describes FMT itself.
int probe_dataflash(std::span<const std::uint8_t> head) {
  return head.size() >= 5 && head[0] == dataflash::kHead1 && head[1] == dataflash::kHead2 &&
                 head[2] == dataflash::kFormatType && head[3] == dataflash::kFormatType &&
                 head[4] == dataflash::kFormatMessageBytes
             ? 100
             : 0;
}
// Its text form starts with an FMT line.
int probe_dataflash_text(std::span<const std::uint8_t> head) {
  return DataflashTextDecoder::looks_like_log(head) ? 100 : 0;
}
int probe_none(std::span<const std::uint8_t>) { return 0; }

std::unique_ptr<Decoder> make_witmotion(const nlohmann::json& o) {
  return std::make_unique<WitmotionDecoder>(WitmotionOptions::from_json(o));
}
// SD-card records carry their own date and time: that is the default clock here.
std::unique_ptr<Decoder> make_witmotion_record(const nlohmann::json& o) {
  WitmotionOptions options = WitmotionOptions::from_json(o);
  if (!o.is_object() || !o.contains("time_source"))
    options.time_source = WitmotionOptions::TimeSource::kDevice;
  return std::make_unique<WitmotionRecordDecoder>(options);
}
std::unique_ptr<Decoder> make_mavlink(const nlohmann::json& o) {
  return std::make_unique<MavlinkDecoder>(MavlinkOptions::from_json(o, "mavlink"));
}
std::unique_ptr<Decoder> make_tlog(const nlohmann::json& o) {
  return std::make_unique<TlogDecoder>(MavlinkOptions::from_json(o, "tlog"));
}
std::unique_ptr<Decoder> make_mcap(const nlohmann::json& o) {
  return std::make_unique<McapDecoder>(BagOptions::from_json(o, "mcap"));
}
std::unique_ptr<Decoder> make_rosbag(const nlohmann::json& o) {
  return std::make_unique<RosbagDecoder>(BagOptions::from_json(o, "rosbag"));
}
std::unique_ptr<Decoder> make_ulog(const nlohmann::json& o) {
  return std::make_unique<UlogDecoder>(UlogOptions::from_json(o));
}
std::unique_ptr<Decoder> make_dataflash(const nlohmann::json& o) {
  return std::make_unique<DataflashDecoder>(DataflashOptions::from_json(o));
}
std::unique_ptr<Decoder> make_dataflash_text(const nlohmann::json& o) {
  return std::make_unique<DataflashTextDecoder>(DataflashOptions::from_json(o));
}
std::unique_ptr<Decoder> make_csv(const nlohmann::json& o) {
  return std::make_unique<CsvLineDecoder>(CsvLineOptions::from_json(o));
}

CanLayout can_layout_from(OptionReader& r) {
  const std::string name = r.get_string("layout", "");
  if (name.empty()) r.fail("layout", "required (a name in protocols/can/ or a path)");
  CanLayout layout = CanLayout::load(name);
  if (const nlohmann::json* ids = r.raw("ids")) layout.override_ids(*ids, r.key_path("ids"));
  return layout;
}

std::unique_ptr<Decoder> make_can(const nlohmann::json& o) {
  OptionReader r(o, "can");
  CanLayout layout = can_layout_from(r);
  r.finish();
  return std::make_unique<CanDecoder>(std::move(layout));
}
std::unique_ptr<Decoder> make_candump(const nlohmann::json& o) {
  OptionReader r(o, "candump");
  CanLayout layout = can_layout_from(r);
  std::string interface = r.get_string("interface", "");
  r.finish();
  return std::make_unique<CandumpDecoder>(std::move(layout), std::move(interface));
}
std::unique_ptr<Decoder> make_hid(const nlohmann::json& o) {
  OptionReader r(o, "hid");
  const std::string name = r.get_string("layout", "");
  if (name.empty()) r.fail("layout", "required (a name in protocols/hid/ or a path)");
  auto decoder = std::make_unique<HidDecoder>(HidLayout::load(name));
  // The calibration feature report as hex, for captures and transports that read it early.
  const std::string hex = r.get_string("feature_report", "");
  if (!hex.empty()) {
    std::vector<std::uint8_t> bytes;
    int digits = 0;
    unsigned value = 0;
    for (char c : hex) {
      if (c == ' ' || c == ':') continue;
      const int d = (c >= '0' && c <= '9') ? c - '0' : (c >= 'a' && c <= 'f') ? c - 'a' + 10
                    : (c >= 'A' && c <= 'F') ? c - 'A' + 10 : -1;
      if (d < 0) r.fail("feature_report", "expected hex bytes");
      value = value * 16 + static_cast<unsigned>(d);
      if (++digits % 2 == 0) {
        bytes.push_back(static_cast<std::uint8_t>(value));
        value = 0;
      }
    }
    if (digits % 2 != 0 || !decoder->apply_feature_report(bytes)) {
      r.fail("feature_report", "does not match the layout's calibration report");
    }
  }
  r.finish();
  return decoder;
}

constexpr ProtocolDescriptor kProtocols[] = {
    {"mavlink", "MAVLink v1/v2 (HIGHRES_IMU, SCALED_IMU[2,3], RAW_IMU)", Framing::kStream, false,
     probe_mavlink, make_mavlink, true, "FRD"},
    {"tlog", "MAVLink telemetry log (.tlog: 8-byte timestamp + packet)", Framing::kStream, false,
     probe_tlog, make_tlog, true, "FRD"},
    {"ulog", "PX4 ULog flight log (.ulg: sensor_combined, sensor_gyro/accel/mag)", Framing::kStream,
     false, probe_ulog, make_ulog, true, "FRD"},
    {"mcap", "MCAP file, ROS 2 bag (sensor_msgs/msg/Imu, MagneticField in CDR; zstd, lz4)",
     Framing::kStream, false, probe_mcap, make_mcap, false, "FLU"},
    {"rosbag", "ROS 1 bag v2.0 (sensor_msgs/Imu, MagneticField; bz2, lz4 chunks)", Framing::kStream,
     false, probe_rosbag, make_rosbag, false, "FLU"},
    {"dataflash", "ArduPilot DataFlash log (.bin: IMU, IMU2, IMU3, MAG through FMT/FMTU)",
     Framing::kStream, false, probe_dataflash, make_dataflash, true, "FRD"},
    {"dataflash_text", "ArduPilot DataFlash log as text (.log: the same messages, one a line)",
     Framing::kStream, false, probe_dataflash_text, make_dataflash_text, true, "FRD"},
    {"witmotion", "WitMotion WT901/JY901 normal protocol (0x55 frames)", Framing::kStream, false,
     probe_witmotion, make_witmotion, true, "sensor"},
    {"witmotion_record", "WitMotion Bluetooth/SD-card records (0x55 0x61: acc, gyro; 0x71 replies)",
     Framing::kStream, false, probe_witmotion_record, make_witmotion_record, true, "sensor"},
    {"csv", "CSV lines with a header (the sample CSV column names)", Framing::kStream, false, probe_csv,
     make_csv, true, "as written"},
    {"candump", "candump -l log lines through a CAN signal layout", Framing::kStream, true,
     probe_candump, make_candump, false, "layout"},
    {"hid", "HID input reports through a report layout", Framing::kDatagram, true, probe_none,
     make_hid, false, "layout"},
    {"can", "SocketCAN frames through a CAN signal layout", Framing::kDatagram, true, probe_none,
     make_can, false, "layout"},
};

}  // namespace

std::span<const ProtocolDescriptor> protocol_table() { return kProtocols; }

const ProtocolDescriptor* find_protocol(std::string_view name) {
  for (const auto& p : kProtocols) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

const ProtocolDescriptor* probe_protocol(std::span<const std::uint8_t> head, int* score,
                                         int min_score) {
  const ProtocolDescriptor* best = nullptr;
  int best_score = min_score;
  for (const auto& p : kProtocols) {
    const int s = p.probe(head);
    if (s > best_score) {
      best = &p;
      best_score = s;
    }
  }
  if (score != nullptr) *score = best != nullptr ? best_score : 0;
  return best;
}

std::unique_ptr<Decoder> make_decoder(std::string_view name, const nlohmann::json& options) {
  if (const ProtocolDescriptor* p = find_protocol(name)) return p->make(options);
  std::string known;
  for (const auto& p : kProtocols) known += (known.empty() ? "" : ", ") + std::string(p.name);
  throw ConfigError("protocol: unknown \"" + std::string(name) + "\" (known: " + known + ")");
}

}  // namespace imucal::protocol
