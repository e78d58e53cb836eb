// Example streams: for every protocol of the table (src/protocol/protocol_table.cpp), a clean
// stream of a given number of samples as the protocol carries them, with what decoding it must
// give. One file per protocol here, NAME_example.cpp, registers its maker under the row's
// name; the fuzz seeds (tests/fuzz/make_fuzz_seeds.cpp), the decoder benchmarks
// (tools/bench/bench_decoders.cpp) and the tests take their streams from it, and
// example_streams.every_row_of_the_table_has_one fails for a row without one.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/imu_sample.hpp"

namespace imucal::examples {

using Bytes = std::vector<std::uint8_t>;

// How far a decoded value may lie from the sample written: half a step of the wire's
// quantisation, per sensor.
struct ExampleTolerance {
  double gyro_radps = 0;
  double accel_mps2 = 0;
  double mag_uT = 0;
};

struct ExampleStream {
  std::string label;  // what it shows, in CamelCase: its benchmark is BM_<label>
  nlohmann::json options = nlohmann::json::object();  // make_decoder(protocol, options)
  Bytes bytes;                 // a stream protocol's bytes
  std::vector<Bytes> records;  // a datagram protocol's records, one per read
  // What decoding gives, in order: the sensors flagged (a decoder may add the temperature its
  // frames carry), their values within `tolerance`; times are not part of it.
  std::vector<ImuSample> expected;
  ExampleTolerance tolerance;
  bool serial_reads = false;  // arrives over a serial port (reads of 64 bytes), not from a file
};

// A protocol's examples with `samples` samples each, the main one first.
using ExampleMaker = std::vector<ExampleStream> (*)(int samples);

// One static object in each NAME_example.cpp registers its protocol's maker.
struct ExampleRegistration {
  ExampleRegistration(std::string_view protocol, ExampleMaker make);
};

// The examples of a protocol of the table, empty when none is registered.
std::vector<ExampleStream> example_streams(std::string_view protocol, int samples);

// Sample i of every example: 200 Hz, gyro, accel and mag present, inside every encoder's
// range (CAN: +-163 deg/s, +-4.17 g; HID: +-4 g; WitMotion: +-16 g).
ImuSample example_sample(int i);

// The tolerance of float32 fields: `ulps` steps of float32 at the largest gyro and accel values
// of example_sample() (2.5 rad/s, 16 m/s^2); no magnetometer.
ExampleTolerance float32_tolerance(double ulps);

// The sample with only the sensors in `present`.
ImuSample with_sensors(ImuSample sample, std::uint8_t present);

inline Bytes text_bytes(std::string_view text) { return Bytes(text.begin(), text.end()); }

}  // namespace imucal::examples
