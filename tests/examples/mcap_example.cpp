// MCAP, a ROS 2 bag: a header, the Imu and MagneticField schemas and channels, the messages in
// CDR, in zstd chunks of kBagSamplesPerChunk samples, a data end and a footer.
#include <cstring>

#include "bag_example.hpp"

namespace imucal::examples {

namespace {

void mcap_u16(Bytes& b, std::uint16_t v) {
  for (int i = 0; i < 2; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void mcap_u32(Bytes& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void mcap_u64(Bytes& b, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void mcap_string(Bytes& b, const std::string& s) {
  mcap_u32(b, static_cast<std::uint32_t>(s.size()));
  b.insert(b.end(), s.begin(), s.end());
}
void mcap_record(Bytes& out, std::uint8_t op, const Bytes& body) {
  out.push_back(op);
  mcap_u64(out, body.size());
  out.insert(out.end(), body.begin(), body.end());
}

// Schema and channel 1: Imu on /imu; 2: MagneticField on /mag.
Bytes mcap_definitions() {
  Bytes records;
  for (const std::uint16_t id : {std::uint16_t{1}, std::uint16_t{2}}) {
    Bytes schema;
    mcap_u16(schema, id);
    mcap_string(schema, id == 1 ? "sensor_msgs/msg/Imu" : "sensor_msgs/msg/MagneticField");
    mcap_string(schema, "ros2msg");
    mcap_string(schema, "");
    mcap_record(records, 0x03, schema);
    Bytes channel;
    mcap_u16(channel, id);
    mcap_u16(channel, id);
    mcap_string(channel, id == 1 ? "/imu" : "/mag");
    mcap_string(channel, "cdr");
    mcap_u32(channel, 0);  // no metadata
    mcap_record(records, 0x04, channel);
  }
  return records;
}

void mcap_message(Bytes& records, std::uint16_t channel, int i, const std::vector<double>& values) {
  const ImuSample s = example_sample(i);
  const std::uint64_t time_ns = 1'700'000'000'000'000'000ULL + static_cast<std::uint64_t>(s.time_ns);
  Bytes cdr = {0x00, 0x01, 0x00, 0x00};  // CDR, little-endian
  mcap_u32(cdr, static_cast<std::uint32_t>(time_ns / 1'000'000'000));
  mcap_u32(cdr, static_cast<std::uint32_t>(time_ns % 1'000'000'000));
  mcap_string(cdr, std::string("imu\0", 4));
  while ((cdr.size() - 4) % 8 != 0) cdr.push_back(0);
  for (const double d : values) {
    std::uint64_t bits;
    std::memcpy(&bits, &d, 8);
    mcap_u64(cdr, bits);
  }
  Bytes message;
  mcap_u16(message, channel);
  mcap_u32(message, static_cast<std::uint32_t>(i));
  mcap_u64(message, time_ns);  // log time
  mcap_u64(message, time_ns);  // publish time
  message.insert(message.end(), cdr.begin(), cdr.end());
  mcap_record(records, 0x05, message);
}

void mcap_chunk(Bytes& file, const Bytes& records, const std::string& compression) {
  const Bytes packed = compressed(records, compression);
  Bytes chunk;
  mcap_u64(chunk, 0);  // message start and end time: not read
  mcap_u64(chunk, 0);
  mcap_u64(chunk, records.size());
  mcap_u32(chunk, 0);  // no CRC
  mcap_string(chunk, compression);
  mcap_u64(chunk, packed.size());
  chunk.insert(chunk.end(), packed.begin(), packed.end());
  mcap_record(file, 0x06, chunk);
}

std::vector<ExampleStream> mcap_examples(int samples) {
  return {bag_example("Mcap", mcap_bag(samples, "zstd"), samples)};
}

const ExampleRegistration kMcapExample("mcap", mcap_examples);

}  // namespace

Bytes mcap_bag(int samples, const std::string& compression, bool chunked) {
  const Bytes magic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  Bytes file = magic;
  Bytes header;
  mcap_string(header, "ros2");
  mcap_string(header, "imucal examples");
  mcap_record(file, 0x01, header);
  Bytes records = mcap_definitions();
  for (int i = 0; i < samples; ++i) {
    const ImuSample s = example_sample(i);
    mcap_message(records, 1, i, ros_imu_doubles(s));
    mcap_message(records, 2, i, ros_magnetic_field_doubles(s));
    if (chunked && (i + 1) % kBagSamplesPerChunk == 0) {
      mcap_chunk(file, records, compression);
      records.clear();
    }
  }
  if (!chunked) {
    file.insert(file.end(), records.begin(), records.end());
  } else if (!records.empty()) {
    mcap_chunk(file, records, compression);
  }
  mcap_record(file, 0x0F, Bytes(4, 0));   // data end
  mcap_record(file, 0x02, Bytes(20, 0));  // footer
  file.insert(file.end(), magic.begin(), magic.end());
  return file;
}

}  // namespace imucal::examples
