// ROS 1 bag v2.0: the magic, a bag header, then chunks of kBagSamplesPerChunk samples (lz4),
// the first with the /imu and /mag connections; no index (the decoder reads the chunks).
#include <cstring>

#include "bag_example.hpp"

namespace imucal::examples {

namespace {

void rosbag_u32(Bytes& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void rosbag_field(Bytes& b, const std::string& name, const Bytes& value) {
  rosbag_u32(b, static_cast<std::uint32_t>(name.size() + 1 + value.size()));
  b.insert(b.end(), name.begin(), name.end());
  b.push_back('=');
  b.insert(b.end(), value.begin(), value.end());
}
Bytes rosbag_le32(std::uint32_t v) {
  Bytes b;
  rosbag_u32(b, v);
  return b;
}
void rosbag_record(Bytes& out, const Bytes& header, const Bytes& data) {
  rosbag_u32(out, static_cast<std::uint32_t>(header.size()));
  out.insert(out.end(), header.begin(), header.end());
  rosbag_u32(out, static_cast<std::uint32_t>(data.size()));
  out.insert(out.end(), data.begin(), data.end());
}

// Connection 0: /imu (sensor_msgs/Imu); 1: /mag (sensor_msgs/MagneticField).
void rosbag_connections(Bytes& records) {
  for (const std::uint32_t conn : {0u, 1u}) {
    Bytes header, data;
    const std::string topic = conn == 0 ? "/imu" : "/mag";
    rosbag_field(header, "op", {0x07});
    rosbag_field(header, "conn", rosbag_le32(conn));
    rosbag_field(header, "topic", text_bytes(topic));
    rosbag_field(data, "topic", text_bytes(topic));
    rosbag_field(data, "type", text_bytes(conn == 0 ? "sensor_msgs/Imu" : "sensor_msgs/MagneticField"));
    rosbag_field(data, "md5sum", text_bytes("*"));
    rosbag_record(records, header, data);
  }
}

void rosbag_message(Bytes& records, std::uint32_t conn, int i, const std::vector<double>& values) {
  const ImuSample s = example_sample(i);
  const std::uint64_t time_ns = 1'700'000'000'000'000'000ULL + static_cast<std::uint64_t>(s.time_ns);
  Bytes header, data;
  rosbag_field(header, "op", {0x02});
  rosbag_field(header, "conn", rosbag_le32(conn));
  Bytes time = rosbag_le32(static_cast<std::uint32_t>(time_ns / 1'000'000'000));
  rosbag_u32(time, static_cast<std::uint32_t>(time_ns % 1'000'000'000));
  rosbag_field(header, "time", time);
  rosbag_u32(data, static_cast<std::uint32_t>(i));  // seq
  data.insert(data.end(), time.begin(), time.end());
  rosbag_u32(data, 3);
  data.insert(data.end(), {'i', 'm', 'u'});
  for (const double d : values) {
    std::uint8_t raw[8];
    std::memcpy(raw, &d, 8);
    data.insert(data.end(), raw, raw + 8);
  }
  rosbag_record(records, header, data);
}

void rosbag_chunk(Bytes& file, const Bytes& records, const std::string& compression) {
  Bytes header;
  rosbag_field(header, "op", {0x05});
  rosbag_field(header, "compression", text_bytes(compression));
  rosbag_field(header, "size", rosbag_le32(static_cast<std::uint32_t>(records.size())));
  rosbag_record(file, header, compressed(records, compression));
}

std::vector<ExampleStream> rosbag_examples(int samples) {
  return {bag_example("Rosbag", rosbag_bag(samples, "lz4"), samples)};
}

const ExampleRegistration kRosbagExample("rosbag", rosbag_examples);

}  // namespace

Bytes rosbag_bag(int samples, const std::string& compression) {
  Bytes file = text_bytes("#ROSBAG V2.0\n");
  Bytes bag_header;
  rosbag_field(bag_header, "op", {0x03});
  rosbag_record(file, bag_header, Bytes(64, ' '));
  Bytes records;
  rosbag_connections(records);
  for (int i = 0; i < samples; ++i) {
    const ImuSample s = example_sample(i);
    rosbag_message(records, 0, i, ros_imu_doubles(s));
    rosbag_message(records, 1, i, ros_magnetic_field_doubles(s));
    if ((i + 1) % kBagSamplesPerChunk == 0) {
      rosbag_chunk(file, records, compression);
      records.clear();
    }
  }
  if (!records.empty()) rosbag_chunk(file, records, compression);
  return file;
}

}  // namespace imucal::examples
