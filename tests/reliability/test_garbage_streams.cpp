// Garbage: for every protocol of the protocol table, about 10 MB of
// random bytes (stream protocols) or random records (datagram protocols) with thousands of
// frames from our own encoders interleaved at random positions, fed in random chunks of 1..4096
// bytes (streams) or one record per call (datagrams). Every valid frame must come out, in order,
// equal to what was encoded within the wire format's quantisation and bit for bit equal to a
// clean decode of the frames alone, and every counter must match what the garbage contains.
//
// Exactness. Random bytes can, by chance, contain a frame that passes the protocol's check
// (WitMotion's 8-bit sum passes one random `0x55, type` candidate in 256, about 10 per 10 MB;
// MAVLink's CRC-16 one candidate in 65536), and such a false frame may also swallow a real frame
// that starts inside it. Allowing "extra" frames would make the assertions statistical, so instead the garbage is
// built so that no false frame can exist, and the expected counters are then exact:
//  - WitMotion: fully random bytes (sync bytes, valid types and failing checksums included);
//    after building, every position that is not a real frame's start and whose 11 bytes include
//    a garbage byte is checked with an independent validity test, and a garbage byte is changed
//    wherever a frame would pass (a few per 10 MB). Candidates made only of bytes of two back to
//    back real frames are never looked at (the first frame is accepted whole). So
//    checksum_errors equals the number of garbage `0x55, type` candidates, exactly.
//  - MAVLink and .tlog: garbage never holds a start marker (0xFE/0xFD), so it cannot start a
//    frame; decoys (real frames cut short, and headers claiming an oversize payload) exercise the
//    CRC and length checks and resync. A decoy whose claimed frame, read on into the bytes that
//    follow, would pass its CRC is turned into plain garbage before the stream is used.
//  - CSV and candump lines: every garbage line starts with '~' (no number, no candump record)
//    and contains no '_' or '(' (so it cannot be a header), plus well-formed lines the decoder
//    must reject or ignore (unknown ids, short data, remote frames, comments, oversize lines).
//  - HID and CAN records: garbage records have the wrong size, the wrong report id, too short a
//    payload, invalid lengths, flags or identifiers outside the layout, never a layout id with a
//    usable payload (which would be a valid frame by definition).
// The random generator is our own (splitmix64), so the streams are the same with any standard
// library. IMUCAL_GARBAGE_MB scales the garbage per protocol (default 10; e.g. 2 under
// sanitizers).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "io/sample_csv_writer.hpp"
#include <nlohmann/json.hpp>

#include "protocol/decoder_test_util.hpp"
#include "protocol/can_decoder.hpp"
#include "protocol/dataflash_decoder.hpp"
#include "protocol/dataflash_text_decoder.hpp"
#include "protocol/mcap_decoder.hpp"
#include "protocol/rosbag_decoder.hpp"
#include "support/temp_dir.hpp"
#include "protocol/ulog_decoder.hpp"
#include "protocol/witmotion_record_decoder.hpp"
#include "protocol/can_encoder.hpp"
#include "protocol/can_frame.hpp"
#include "protocol/can_layout.hpp"
#include "protocol/candump_decoder.hpp"
#include "protocol/candump_record.hpp"
#include "protocol/csv_line_decoder.hpp"
#include "protocol/function_sink.hpp"
#include "protocol/hid_decoder.hpp"
#include "protocol/hid_encoder.hpp"
#include "protocol/hid_layout.hpp"
#include "protocol/mavlink_crc.hpp"
#include "protocol/mavlink_decoder.hpp"
#include "protocol/mavlink_encoder.hpp"
#include "protocol/mavlink_framer.hpp"
#include "protocol/mavlink_messages.hpp"
#include "protocol/protocol_descriptor.hpp"
#include "protocol/tlog_decoder.hpp"
#include "protocol/witmotion_decoder.hpp"
#include "protocol/witmotion_encoder.hpp"
#include "protocol/witmotion_frame.hpp"
#include "core/units.hpp"

namespace {

namespace p = imucal::protocol;
using imucal::ImuSample;
using Bytes = std::vector<std::uint8_t>;

constexpr std::size_t kMaxChunkBytes = 4096;

// splitmix64: fully specified, unlike std::uniform_int_distribution.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, n) (n small against 2^64: the bias is negligible and deterministic).
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(next() % n); }
  std::size_t between(std::size_t lo, std::size_t hi) { return lo + below(hi - lo + 1); }
  std::uint8_t byte() { return static_cast<std::uint8_t>(next() >> 56); }
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53;
  }
  bool one_in(std::size_t n) { return below(n) == 0; }

 private:
  std::uint64_t state_;
};

std::size_t garbage_target_bytes() {
  double mb = 10.0;
  if (const char* env = std::getenv("IMUCAL_GARBAGE_MB")) {
    const double v = std::strtod(env, nullptr);
    if (v > 0.0) mb = v;
  }
  return static_cast<std::size_t>(mb * 1e6);
}

// Bytes of garbage before the next frame: often none (frames back to back), often a few,
// sometimes up to ~4 KB; about 500 on average, so 10 MB hold ~20000 frames.
std::size_t gap_bytes(Rng& rng) {
  const std::size_t kind = rng.below(4);
  if (kind == 0) return 0;
  if (kind == 3) return rng.between(1, 3900);
  return rng.between(1, 32);
}

// Sample k at 200 Hz, inside every encoder's range (CAN: +-163 deg/s, +-4.17 g; HID: +-4 g).
ImuSample make_sample(Rng& rng, int k) {
  ImuSample s;
  s.time_ns = 1'000'000'000LL + static_cast<std::int64_t>(k) * 5'000'000LL;
  s.present = ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag;
  for (int a = 0; a < 3; ++a) {
    const auto i = static_cast<std::size_t>(a);
    s.gyro_radps[i] = rng.uniform(-2.5, 2.5);
    s.accel_mps2[i] = rng.uniform(-34.0, 34.0);
    s.mag_uT[i] = rng.uniform(-100.0, 100.0);
  }
  return s;
}

// What a frame must decode to: the encoded sample, within the wire's quantisation.
struct Tolerance {
  double gyro_radps = 0;
  double accel_mps2 = 0;
  double mag_uT = 0;
  // decoded.time_ns - expected.time_ns must lie in [time_lo_ns, time_hi_ns].
  std::int64_t time_lo_ns = 0;
  std::int64_t time_hi_ns = 0;
};

struct Outcome {
  std::vector<ImuSample> samples;
  p::DecoderCounters counters;
  std::size_t bytes_fed = 0;
  std::size_t calls = 0;
  double seconds = 0;
};

// A stream in random chunks; each chunk arrives "at" the stream offset of its end (ns), so
// that an arrival time says which read delivered a frame's last byte.
Outcome feed_stream(p::Decoder& decoder, std::span<const std::uint8_t> stream, Rng& rng) {
  Outcome run;
  p::FunctionSink sink([&](const ImuSample& s) { run.samples.push_back(s); });
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t pos = 0; pos < stream.size();) {
    const std::size_t n = std::min(rng.between(1, kMaxChunkBytes), stream.size() - pos);
    decoder.feed(stream.subspan(pos, n), static_cast<std::int64_t>(pos + n), sink);
    pos += n;
    run.bytes_fed += n;
    ++run.calls;
  }
  decoder.finish(sink);
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.counters = decoder.counters();
  return run;
}

// One record per call, arriving "at" its index (ns).
Outcome feed_records(p::Decoder& decoder, const std::vector<Bytes>& records,
                 const std::vector<std::int64_t>* arrivals = nullptr) {
  Outcome run;
  p::FunctionSink sink([&](const ImuSample& s) { run.samples.push_back(s); });
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < records.size(); ++i) {
    const std::int64_t t = arrivals != nullptr ? (*arrivals)[i] : static_cast<std::int64_t>(i);
    decoder.feed(records[i], t, sink);
    run.bytes_fed += records[i].size();
    ++run.calls;
  }
  decoder.finish(sink);
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.counters = decoder.counters();
  return run;
}

bool same_values(const ImuSample& a, const ImuSample& b) {
  return a.present == b.present &&
         std::memcmp(&a.gyro_radps, &b.gyro_radps, sizeof a.gyro_radps) == 0 &&
         std::memcmp(&a.accel_mps2, &b.accel_mps2, sizeof a.accel_mps2) == 0 &&
         std::memcmp(&a.mag_uT, &b.mag_uT, sizeof a.mag_uT) == 0;
}

bool within(const imucal::Vec3d& a, const imucal::Vec3d& b, double tol) {
  for (std::size_t i = 0; i < 3; ++i) {
    if (!(std::abs(a[i] - b[i]) <= tol)) return false;
  }
  return true;
}

// Samples == expected one to one and in order; values bit for bit as a clean decode gives
// them (and its times when compare_clean_time); every value within quantisation of the source.
void expect_samples(const Outcome& run, const std::vector<ImuSample>& expected,
                    const std::vector<ImuSample>& clean, const Tolerance& tol,
                    bool compare_clean_time) {
  ASSERT_EQ(run.samples.size(), expected.size());
  ASSERT_EQ(clean.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const ImuSample& d = run.samples[i];
    const ImuSample& e = expected[i];
    ASSERT_TRUE(same_values(d, clean[i])) << "sample " << i << " differs from the clean decode";
    if (compare_clean_time) {
      ASSERT_EQ(d.time_ns, clean[i].time_ns) << "sample " << i;
    }
    // the sensors as written; a decoder may add the temperature its frames carry
    constexpr std::uint8_t kSensors = ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag;
    ASSERT_EQ(d.present & kSensors, e.present & kSensors) << "sample " << i;
    if (e.has_temperature()) {
      ASSERT_TRUE(d.has_temperature()) << "sample " << i;
    }
    if (e.has_gyro()) {
      ASSERT_TRUE(within(d.gyro_radps, e.gyro_radps, tol.gyro_radps)) << "gyro of sample " << i;
    }
    if (e.has_accel()) {
      ASSERT_TRUE(within(d.accel_mps2, e.accel_mps2, tol.accel_mps2)) << "accel of sample " << i;
    }
    if (e.has_mag()) {
      ASSERT_TRUE(within(d.mag_uT, e.mag_uT, tol.mag_uT)) << "mag of sample " << i;
    }
    const std::int64_t dt = d.time_ns - e.time_ns;
    ASSERT_TRUE(dt >= tol.time_lo_ns && dt <= tol.time_hi_ns)
        << "time of sample " << i << ": " << d.time_ns << " vs " << e.time_ns;
  }
}

std::vector<ImuSample> decode_clean(p::Decoder& decoder, std::span<const std::uint8_t> stream) {
  std::vector<ImuSample> out;
  p::FunctionSink sink([&](const ImuSample& s) { out.push_back(s); });
  decoder.feed(stream, 0, sink);
  decoder.finish(sink);
  return out;
}

void report(const char* protocol, std::size_t bytes, std::size_t frames, std::size_t garbage,
            const Outcome& run) {
  std::printf("[ garbage  ] %-9s %9zu bytes (%zu garbage), %6zu frames, %6zu calls, %.3f s\n"
              "[ garbage  ]   %s\n",
              protocol, bytes, garbage, frames, run.calls, run.seconds,
              p::to_json(run.counters).dump().c_str());
}

// Every protocol of the table is covered here: for each row there must be a garbage_streams
// test named after it (NAME, or NAME_ and more). The names come from the table, so a new row
// fails this test until its garbage test exists.
TEST(garbage_streams, covers_every_protocol_of_the_table) {
  std::vector<std::string> tests;
  const ::testing::UnitTest& all = *::testing::UnitTest::GetInstance();
  for (int i = 0; i < all.total_test_suite_count(); ++i) {
    const ::testing::TestSuite& suite = *all.GetTestSuite(i);
    if (std::string(suite.name()) != "garbage_streams") continue;
    for (int j = 0; j < suite.total_test_count(); ++j) tests.emplace_back(suite.GetTestInfo(j)->name());
  }
  for (const auto& d : p::protocol_table()) {
    const std::string name(d.name);
    const bool covered = std::any_of(tests.begin(), tests.end(), [&](const std::string& t) {
      return t == name || t.rfind(name + "_", 0) == 0;
    });
    EXPECT_TRUE(covered) << "no garbage_streams test for the protocol \"" << name << "\"";
  }
}

// ---- WitMotion ------------------------------------------------------------------------------

bool witmotion_valid_at(const Bytes& s, std::size_t i) {
  namespace wm = p::witmotion;
  return i + wm::kFrameBytes <= s.size() && s[i] == wm::kSync && wm::is_known_type(s[i + 1]) &&
         wm::checksum(&s[i]) == s[i + wm::kChecksumOffset];
}

TEST(garbage_streams, witmotion) {
  namespace wm = p::witmotion;
  Rng rng(0x5717'0001);
  const std::size_t target = garbage_target_bytes();
  p::WitmotionOptions options;
  const p::WitmotionEncoder encoder(options);
  Bytes stream, clean;
  std::vector<std::uint8_t> real;  // per byte: 1 inside a real frame, 2 at a real frame's start
  std::vector<std::size_t> frame_end;
  std::vector<ImuSample> expected;
  std::size_t garbage = 0, gaps = 0;
  for (int k = 0; garbage < target; ++k) {
    const ImuSample s = make_sample(rng, k);
    Bytes frames;
    encoder.encode(s, frames);  // accel, gyro, mag: one frame each
    for (std::size_t f = 0; f < 3; ++f) {
      const std::size_t n = gap_bytes(rng);
      for (std::size_t g = 0; g < n; ++g) stream.push_back(rng.byte());
      real.resize(stream.size(), 0);
      garbage += n;
      gaps += n > 0 ? 1 : 0;
      const auto* first = frames.data() + f * wm::kFrameBytes;
      stream.insert(stream.end(), first, first + wm::kFrameBytes);
      clean.insert(clean.end(), first, first + wm::kFrameBytes);
      real.resize(stream.size(), 1);
      real[stream.size() - wm::kFrameBytes] = 2;
      frame_end.push_back(stream.size());
      ImuSample e = s;
      e.present = f == 0 ? ImuSample::kAccel : f == 1 ? ImuSample::kGyro : ImuSample::kMag;
      expected.push_back(e);
    }
  }
  // A garbage tail, so that the last frame is followed by noise too.
  for (std::size_t g = 0; g < 100; ++g) stream.push_back(rng.byte());
  real.resize(stream.size(), 0);
  garbage += 100;
  ++gaps;

  // Break every false frame that includes a garbage byte (see the file comment).
  std::size_t repaired = 0;
  for (std::size_t i = 0; i + wm::kFrameBytes <= stream.size();) {
    if (real[i] == 2 || !witmotion_valid_at(stream, i)) {
      ++i;
      continue;
    }
    std::size_t j = i + wm::kFrameBytes;
    while (j > i && real[j - 1] != 0) --j;
    if (j == i) {  // only real bytes: a candidate the decoder never looks at
      ++i;
      continue;
    }
    ++stream[j - 1];
    ++repaired;
    i = j - 1 >= wm::kFrameBytes ? j - wm::kFrameBytes : 0;  // the change may create another
  }
  std::size_t candidates = 0;  // garbage `0x55, type` with a whole frame's bytes behind it
  for (std::size_t i = 0; i + wm::kFrameBytes <= stream.size(); ++i) {
    if (real[i] == 0 && stream[i] == wm::kSync && wm::is_known_type(stream[i + 1])) ++candidates;
  }
  ASSERT_GT(candidates, garbage / 8192) << "the garbage should hold frame-like candidates";

  p::WitmotionDecoder clean_decoder(options);
  const std::vector<ImuSample> clean_samples = decode_clean(clean_decoder, clean);
  p::WitmotionDecoder decoder(options);
  const Outcome run = feed_stream(decoder, stream, rng);
  report("witmotion", stream.size(), expected.size(), garbage, run);
  std::printf("[ garbage  ] witmotion: %zu garbage candidates, %zu false frames broken\n",
              candidates, repaired);

  // A frame's time is the arrival of the read with its last byte, or of a later read when the
  // overlap rule needed look-ahead (at most one more window).
  for (std::size_t i = 0; i < expected.size(); ++i) {
    expected[i].time_ns = static_cast<std::int64_t>(frame_end[i]);
  }
  Tolerance tol;
  tol.accel_mps2 = 0.5 * options.accel_range_g * imucal::units::kStandardGravity_mps2 / 32768 + 1e-12;
  tol.gyro_radps = 0.5 * options.gyro_range_dps * imucal::units::kRadPerDeg / 32768 + 1e-12;
  tol.mag_uT = 0.5 * options.mag_uT_per_count + 1e-12;
  tol.time_hi_ns = static_cast<std::int64_t>(kMaxChunkBytes + 2 * wm::kFrameBytes);
  expect_samples(run, expected, clean_samples, tol, false);

  const p::DecoderCounters& c = run.counters;
  EXPECT_EQ(c.bytes, stream.size());
  EXPECT_EQ(run.bytes_fed, stream.size());
  EXPECT_EQ(c.frames, expected.size());
  EXPECT_EQ(c.samples, expected.size());
  EXPECT_EQ(c.discarded_bytes, garbage);
  EXPECT_EQ(c.resyncs, gaps);  // each garbage run between frames is one loss of sync
  EXPECT_EQ(c.checksum_errors, candidates);
  EXPECT_EQ(c.unknown_messages, 0u);
  EXPECT_EQ(c.malformed, 0u);
  EXPECT_EQ(c.oversize, 0u);
  EXPECT_EQ(c.filtered, 0u);
  EXPECT_EQ(c.sequence_errors, 0u);
}

// ---- MAVLink and .tlog ------------------------------------------------------------------------

std::uint8_t non_stx_byte(Rng& rng) {
  std::uint8_t b = rng.byte();
  while (p::mavlink::is_stx(b)) b = rng.byte();
  return b;
}

struct MavlinkStream {
  Bytes stream, clean;
  std::vector<std::uint8_t> real;  // per byte: inside a real frame (or .tlog record)
  std::vector<ImuSample> expected;
  std::size_t garbage = 0;         // bytes outside real frames (garbage and decoys)
  std::size_t runs = 0;            // maximal runs of such bytes
  std::size_t truncated = 0;       // decoys that must fail their CRC
  std::size_t oversize = 0;        // decoys claiming more than the message's maximum length
};

// A real frame's header: total size from its length and incompat flags.
std::size_t mavlink_frame_size(const std::uint8_t* f) {
  namespace mv = p::mavlink;
  const bool v2 = f[0] == mv::kStxV2;
  const std::size_t header = v2 ? mv::kHeaderBytesV2 : mv::kHeaderBytesV1;
  const bool signed_frame = v2 && (f[2] & mv::kIncompatSigned) != 0;
  return header + f[1] + mv::kCrcBytes + (signed_frame ? mv::kSignatureBytes : 0);
}

// Builds a MAVLink stream, or with tlog a .tlog (8-byte big-endian time in us before each
// packet); the record times avoid start-marker bytes, so that only the packet's own marker can
// align the reader.
MavlinkStream build_mavlink(Rng& rng, bool tlog) {
  namespace mv = p::mavlink;
  MavlinkStream m;
  const std::size_t target = garbage_target_bytes();
  p::MavlinkEncoderOptions o1, o2;
  o1.version = 1;
  p::MavlinkEncoder v1(o1), v2(o2);
  const p::MavlinkFramer framer;
  const std::size_t prefix = tlog ? p::TlogDecoder::kTimestampBytes : 0;
  std::uint64_t tlog_us = 1'700'000'000'000'000ull;
  struct Decoy {
    std::size_t at;  // its start marker
    bool oversize;
  };
  std::vector<Decoy> decoys;
  auto push_garbage = [&](std::size_t n) {
    for (std::size_t g = 0; g < n; ++g) m.stream.push_back(non_stx_byte(rng));
  };
  for (int k = 0; m.stream.size() - m.clean.size() < target; ++k) {
    const std::size_t gap = gap_bytes(rng);
    push_garbage(gap);
    if (rng.one_in(4)) {
      // A decoy: a real frame cut short (no other start marker in it), or its header with an
      // oversize length; behind the timestamp-sized gap a .tlog reader aligns on.
      ImuSample s = make_sample(rng, k);
      Bytes f;
      (rng.one_in(2) ? v1 : v2).encode_scaled_imu(s, f);
      const std::size_t header = f[0] == mv::kStxV2 ? mv::kHeaderBytesV2 : mv::kHeaderBytesV1;
      const bool oversize = rng.one_in(3);
      std::size_t keep = oversize ? header : rng.between(header, f.size() - 1);
      if (oversize) f[1] = 255;  // SCALED_IMU has at most 24 payload bytes
      bool clean_decoy = true;
      for (std::size_t i = 1; i < keep; ++i) clean_decoy = clean_decoy && !mv::is_stx(f[i]);
      if (clean_decoy) {
        push_garbage(prefix);
        decoys.push_back({m.stream.size(), oversize});
        m.stream.insert(m.stream.end(), f.begin(), f.begin() + static_cast<std::ptrdiff_t>(keep));
      }
    }
    m.real.resize(m.stream.size(), 0);

    const ImuSample s = make_sample(rng, k);
    Bytes f;
    p::MavlinkEncoder& enc = rng.one_in(3) ? v1 : v2;
    switch (rng.below(3)) {
      case 0: enc.encode_highres_imu(s, f); break;
      case 1: enc.encode_scaled_imu(s, f); break;
      default: enc.encode_raw_imu(s, f); break;
    }
    Bytes record;
    if (tlog) {
      bool ok = false;
      while (!ok) {
        ++tlog_us;
        ok = true;
        for (int b = 0; b < 8; ++b) ok = ok && !mv::is_stx(static_cast<std::uint8_t>(tlog_us >> (56 - 8 * b)));
      }
      for (int b = 0; b < 8; ++b) record.push_back(static_cast<std::uint8_t>(tlog_us >> (56 - 8 * b)));
      tlog_us += 5000;
    }
    record.insert(record.end(), f.begin(), f.end());
    m.stream.insert(m.stream.end(), record.begin(), record.end());
    m.clean.insert(m.clean.end(), record.begin(), record.end());
    m.real.resize(m.stream.size(), 1);
    m.expected.push_back(s);
  }
  push_garbage(100);
  m.real.resize(m.stream.size(), 0);

  // A cut-off decoy read on into what follows could pass its CRC (1 in 65536): make it garbage.
  for (const Decoy& d : decoys) {
    const std::uint8_t* f = &m.stream[d.at];
    if (d.oversize) {
      ++m.oversize;
      continue;
    }
    const std::size_t size = mavlink_frame_size(f);
    if (d.at + size > m.stream.size()) continue;  // cut off by the end: never complete
    const bool v2f = f[0] == mv::kStxV2;
    const std::size_t header = v2f ? mv::kHeaderBytesV2 : mv::kHeaderBytesV1;
    const std::uint32_t msgid = v2f ? static_cast<std::uint32_t>(f[7] | (f[8] << 8) | (f[9] << 16)) : f[5];
    const mv::MessageInfo* info = framer.find(msgid);
    if (info == nullptr) {
      ADD_FAILURE() << "decoy of unknown message " << msgid;
      continue;
    }
    std::uint16_t crc = mv::crc16(f + 1, header - 1 + f[1]);
    crc = mv::crc16(&info->crc_extra, 1, crc);
    const std::uint16_t wire = static_cast<std::uint16_t>(f[header + f[1]] | (f[header + f[1] + 1] << 8));
    if (crc == wire) {
      m.stream[d.at] = 0x00;
      continue;
    }
    ++m.truncated;
  }
  for (std::size_t i = 0; i < m.stream.size(); ++i) {
    if (m.real[i] == 0) {
      ++m.garbage;
      if (i == 0 || m.real[i - 1] != 0) ++m.runs;
    }
  }
  return m;
}

void expect_mavlink_counters(const MavlinkStream& m, const Outcome& run) {
  const p::DecoderCounters& c = run.counters;
  EXPECT_EQ(c.bytes, m.stream.size());
  EXPECT_EQ(run.bytes_fed, m.stream.size());
  EXPECT_EQ(c.frames, m.expected.size());
  EXPECT_EQ(c.samples, m.expected.size());
  EXPECT_EQ(c.discarded_bytes, m.garbage);
  EXPECT_EQ(c.resyncs, m.runs);
  EXPECT_EQ(c.checksum_errors, m.truncated);
  EXPECT_EQ(c.oversize, m.oversize);
  EXPECT_EQ(c.unknown_messages, 0u);
  EXPECT_EQ(c.malformed, 0u);
  EXPECT_EQ(c.filtered, 0u);
  EXPECT_EQ(c.sequence_errors, 0u);
}

// The coarsest of the three messages: SCALED_IMU in mG, mrad/s, mgauss and ms.
Tolerance mavlink_tolerance() {
  Tolerance tol;
  tol.accel_mps2 = 0.5 * p::mavlink::kMps2PerMilliG + 1e-9;
  tol.gyro_radps = 0.5 * p::mavlink::kRadpsPerMilliRadps + 1e-9;
  tol.mag_uT = 0.5 * p::mavlink::kMicroteslaPerMilligauss + 1e-9;
  tol.time_lo_ns = 0;
  tol.time_hi_ns = 0;  // our times are whole milliseconds
  return tol;
}

// MAVLink frames, raw (mavlink) or in tlog records (tlog), through `Decoder`.
template <typename Decoder>
void run_mavlink_garbage(const char* name, std::uint64_t seed, bool tlog) {
  Rng rng(seed);
  const MavlinkStream m = build_mavlink(rng, tlog);
  ASSERT_GT(m.truncated, m.expected.size() / 20);
  ASSERT_GT(m.oversize, m.expected.size() / 40);
  Decoder clean_decoder;
  const std::vector<ImuSample> clean = decode_clean(clean_decoder, m.clean);
  Decoder decoder;
  const Outcome run = feed_stream(decoder, m.stream, rng);
  report(name, m.stream.size(), m.expected.size(), m.garbage, run);
  expect_samples(run, m.expected, clean, mavlink_tolerance(), true);
  expect_mavlink_counters(m, run);
}

TEST(garbage_streams, mavlink) {
  run_mavlink_garbage<p::MavlinkDecoder>("mavlink", 0x3A71'0002, false);
}

TEST(garbage_streams, tlog) { run_mavlink_garbage<p::TlogDecoder>("tlog", 0x7106'0003, true); }

// ---- Flight-controller logs: ULog and DataFlash ---------------------------------------------
//
// Real logs (../shared/data/logs, skipped when absent) with bursts of noise put in before
// message starts. Neither format has a checksum, so the property is: nothing is invented (every
// sample decoded from the damaged log is one of the clean log's, in order), and for DataFlash,
// whose start marker lets it resynchronise, at most the message before each burst is lost.
// ULog has no marker to resynchronise at: noise before the file header is skipped, and noise
// after it loses what follows (counted as discarded or unknown), but invents nothing.

Bytes read_log(const std::string& name) {
  return imucal::protocol::test::read_bytes(IMUCAL_SOURCE_DIR "/../shared/data/logs/" + name);
}

// Noise (without `avoid`, which would start a frame) before `bursts` of the positions where
// `marker` starts, chosen at random.
Bytes with_noise_bursts(const Bytes& log, const Bytes& marker, std::uint8_t avoid, Rng& rng,
                        std::size_t bursts, std::size_t* inserted) {
  std::vector<std::size_t> starts;
  for (std::size_t i = 0; i + marker.size() <= log.size(); ++i) {
    if (std::equal(marker.begin(), marker.end(), log.begin() + static_cast<std::ptrdiff_t>(i)))
      starts.push_back(i);
  }
  std::vector<bool> noisy(log.size() + 1, false);
  *inserted = 0;
  for (std::size_t k = 0; k < bursts && !starts.empty(); ++k) {
    const std::size_t at = starts[rng.below(starts.size())];
    if (!noisy[at]) ++*inserted;
    noisy[at] = true;
  }
  Bytes out;
  for (std::size_t i = 0; i < log.size(); ++i) {
    if (noisy[i]) {
      const std::size_t n = rng.between(1, 300);
      for (std::size_t j = 0; j < n; ++j) {
        std::uint8_t b = rng.byte();
        while (b == avoid) b = rng.byte();
        out.push_back(b);
      }
    }
    out.push_back(log[i]);
  }
  return out;
}

// Every sample of `damaged` appears in `clean`, in the same order.
bool invented_none(const std::vector<ImuSample>& clean, const std::vector<ImuSample>& damaged) {
  std::size_t j = 0;
  for (const ImuSample& s : damaged) {
    while (j < clean.size() && !(clean[j].time_ns == s.time_ns && same_values(clean[j], s))) ++j;
    if (j == clean.size()) return false;
    ++j;
  }
  return true;
}

TEST(garbage_streams, dataflash_resynchronises_at_the_next_marker_and_invents_nothing) {
  const Bytes log = read_log("ardusub_small.BIN");
  if (log.empty()) GTEST_SKIP() << "ardusub_small.BIN not present";
  Rng rng(0xDF00'0009);
  p::DataflashDecoder clean_decoder;
  const std::vector<ImuSample> clean = feed_stream(clean_decoder, log, rng).samples;
  std::size_t bursts = 0;
  const Bytes damaged = with_noise_bursts(log, {0xA3, 0x95}, 0xA3, rng, 400, &bursts);
  p::DataflashDecoder decoder;
  const Outcome run = feed_stream(decoder, damaged, rng);
  EXPECT_TRUE(invented_none(clean, run.samples));
  EXPECT_GE(run.samples.size() + bursts, clean.size());
  EXPECT_GT(run.counters.resyncs, bursts / 2);
}

// WitMotion's combined records have no checksum either: a record counts only when the next
// start follows it, so noise costs at most the record before it and invents nothing.
TEST(garbage_streams, witmotion_record_loses_at_most_the_record_before_the_noise) {
  Rng rng(0x5761'000B);
  Bytes clean;
  for (int k = 0; k < 3000; ++k) {
    clean.push_back(0x55);
    clean.push_back(0x61);
    for (int i = 0; i < 18; ++i) clean.push_back(rng.byte());
    for (const int f : {26, 12, 20, 14, 30}) clean.push_back(static_cast<std::uint8_t>(f));
    clean.push_back(static_cast<std::uint8_t>(k / 200));
    clean.push_back(static_cast<std::uint8_t>(((k % 200) * 5) & 0xFF));
    clean.push_back(static_cast<std::uint8_t>(((k % 200) * 5) >> 8));
  }
  p::WitmotionOptions options;
  options.time_source = p::WitmotionOptions::TimeSource::kDevice;
  p::WitmotionRecordDecoder clean_decoder(options);
  const std::vector<ImuSample> expected = feed_stream(clean_decoder, clean, rng).samples;
  std::size_t bursts = 0;
  const Bytes damaged = with_noise_bursts(clean, {0x55, 0x61}, 0x55, rng, 300, &bursts);
  p::WitmotionRecordDecoder decoder(options);
  const Outcome run = feed_stream(decoder, damaged, rng);
  EXPECT_TRUE(invented_none(expected, run.samples));
  EXPECT_GE(run.samples.size() + bursts, expected.size());
}

TEST(garbage_streams, ulog_skips_noise_before_its_header_and_invents_nothing_after_it) {
  const Bytes log = read_log("px4_sample_log_small.ulg");
  if (log.empty()) GTEST_SKIP() << "px4_sample_log_small.ulg not present";
  Rng rng(0x0106'000A);
  p::UlogDecoder clean_decoder;
  const std::vector<ImuSample> clean = feed_stream(clean_decoder, log, rng).samples;
  Bytes prefixed;
  for (int i = 0; i < 5000; ++i) {
    std::uint8_t b = rng.byte();
    while (b == 'U') b = rng.byte();
    prefixed.push_back(b);
  }
  prefixed.insert(prefixed.end(), log.begin(), log.end());
  p::UlogDecoder after_noise;
  const Outcome skipped = feed_stream(after_noise, prefixed, rng);
  ASSERT_EQ(skipped.samples.size(), clean.size());
  EXPECT_TRUE(invented_none(clean, skipped.samples));
  EXPECT_EQ(skipped.counters.discarded_bytes, 5000u);

  std::size_t bursts = 0;
  const Bytes damaged = with_noise_bursts(log, {'D'}, 0, rng, 30, &bursts);
  p::UlogDecoder decoder;
  const Outcome run = feed_stream(decoder, damaged, rng);
  EXPECT_TRUE(invented_none(clean, run.samples));
}

// ROS bags: an MCAP file (a ROS 2 bag written by @mcap/core, tests/protocol/mcap_vectors.js) and
// a ROS 1 bag with bz2 chunks (ROS's rosbag, tests/protocol/rosbag_vectors.py). Noise before the
// magic is skipped; noise inside the file breaks the chunk it lands in, whose CRC-32 (MCAP) or
// bz2 stream then fails, or the record structure, which loses what follows; either way it
// invents nothing.
struct BagGarbageCase {
  const char* name;
  const char* writer;   // run in tests/ with the CSV and the output path
  std::uint8_t magic0;  // the magic's first byte, kept out of the noise before it
  std::uint8_t marker;  // a byte at whose places the noise bursts go
};

void bag_garbage_test(const BagGarbageCase& c, const std::function<std::unique_ptr<p::Decoder>()>& make) {
  imucal::test_support::TempDir dir;
  const std::string csv = dir.file("tumble.csv");
  const std::string bag = dir.file("tumble.bag");
  ASSERT_EQ(std::system((std::string(IMUCAL_BINARY_DIR) + "/tools/imucal/imucal sim tumble --seed 9 --duration-s 30 -o " +
                         csv).c_str()),
            0);
  const std::string writer = std::string("cd " IMUCAL_SOURCE_DIR "/tests && ") + c.writer + " '" + csv + "' '" + bag +
                             "' --chunk-size 20000 2>/dev/null";
  if (std::system(writer.c_str()) != 0) GTEST_SKIP() << c.name << ": the bag writer's packages are missing";
  const Bytes log = imucal::protocol::test::read_bytes(bag);
  Rng rng(0x3CA9'0001);
  const auto clean_decoder = make();
  const std::vector<ImuSample> clean = feed_stream(*clean_decoder, log, rng).samples;
  ASSERT_EQ(clean.size(), 2u * 6000u);
  Bytes prefixed;
  for (int i = 0; i < 5000; ++i) {
    std::uint8_t b = rng.byte();
    while (b == c.magic0) b = rng.byte();
    prefixed.push_back(b);
  }
  prefixed.insert(prefixed.end(), log.begin(), log.end());
  const auto after_noise = make();
  const Outcome skipped = feed_stream(*after_noise, prefixed, rng);
  ASSERT_EQ(skipped.samples.size(), clean.size());
  EXPECT_TRUE(invented_none(clean, skipped.samples));
  EXPECT_EQ(skipped.counters.discarded_bytes, 5000u);

  std::size_t bursts = 0;
  const Bytes damaged = with_noise_bursts(log, {c.marker}, 0, rng, 30, &bursts);
  const auto decoder = make();
  const Outcome run = feed_stream(*decoder, damaged, rng);
  EXPECT_TRUE(invented_none(clean, run.samples));
  EXPECT_LT(run.samples.size(), clean.size());
}

TEST(garbage_streams, mcap_skips_noise_before_its_magic_and_invents_nothing_after_it) {
  bag_garbage_test({"mcap", "node protocol/mcap_vectors.js --compression zstd", 0x89, 0x05},
                   [] { return std::make_unique<p::McapDecoder>(); });
}

TEST(garbage_streams, rosbag_skips_noise_before_its_magic_and_invents_nothing_after_it) {
  bag_garbage_test({"rosbag", "/usr/bin/python3 protocol/rosbag_vectors.py --compression bz2", '#', 0x02},
                   [] { return std::make_unique<p::RosbagDecoder>(); });
}

// ---- Text lines: CSV and candump --------------------------------------------------------------

// A line of random bytes that no line decoder can take for data or a header: it starts with
// '~' and holds no '\n', '_' or '('. Its length (without '\n') is `length`.
std::string noise_line(Rng& rng, std::size_t length) {
  std::string line(length, '~');
  for (std::size_t i = 1; i < length; ++i) {
    char c = static_cast<char>(rng.byte());
    while (c == '\n' || c == '_' || c == '(') c = static_cast<char>(rng.byte());
    line[i] = c;
  }
  return line + "\n";
}

struct LineCounts {
  std::size_t lines = 0;       // lines the decoder frames (not oversize)
  std::size_t malformed = 0;
  std::size_t unknown = 0;
  std::size_t oversize = 0;
  std::size_t discarded = 0;   // bytes of oversize lines, newline included
  std::size_t runs = 0;        // runs of consecutive oversize lines
  bool in_oversize = false;
  std::size_t garbage = 0;     // bytes of all garbage lines

  void add(const std::string& line, std::size_t max_line_bytes, bool malformed_if_framed,
           bool unknown_if_framed) {
    garbage += line.size();
    if (line.size() - 1 > max_line_bytes) {
      ++oversize;
      discarded += line.size();
      if (!in_oversize) ++runs;
      in_oversize = true;
      return;
    }
    in_oversize = false;
    ++lines;
    malformed += malformed_if_framed ? 1 : 0;
    unknown += unknown_if_framed ? 1 : 0;
  }
  void framed_line() {
    in_oversize = false;
    ++lines;
  }
};

// The length of a garbage line: mostly short, some around the decoder's bound, a few far over.
std::size_t noise_length(Rng& rng, std::size_t max_line_bytes) {
  const std::size_t kind = rng.below(16);
  if (kind == 0) return 0;
  if (kind == 1) return rng.between(max_line_bytes - 2, max_line_bytes + 2);
  if (kind == 2) return rng.between(max_line_bytes, 3 * kMaxChunkBytes);
  return rng.between(1, 400);
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  for (std::size_t pos = 0; pos < text.size();) {
    const std::size_t nl = text.find('\n', pos);
    lines.push_back(text.substr(pos, nl + 1 - pos));
    pos = nl + 1;
  }
  return lines;
}

TEST(garbage_streams, csv_lines) {
  Rng rng(0xC5F0'0004);
  const std::size_t target = garbage_target_bytes();
  const p::CsvLineOptions options;
  std::vector<ImuSample> expected;
  // Rows from our sample CSV writer (round-trip exact), then cut into lines.
  char* text = nullptr;
  std::size_t text_size = 0;
  std::FILE* mem = open_memstream(&text, &text_size);
  ASSERT_NE(mem, nullptr);
  std::vector<ImuSample> sources;
  {
    imucal::io::SampleCsvWriter writer(mem, "memory");
    for (int k = 0; k < static_cast<int>(target / 350 + 1000); ++k) {
      sources.push_back(make_sample(rng, k));
      writer.write(sources.back());
    }
    writer.finish();
  }
  std::fclose(mem);
  const std::vector<std::string> lines = split_lines(std::string(text, text_size));
  std::free(text);
  ASSERT_EQ(lines.size(), sources.size() + 1);

  std::string stream = lines[0], clean = lines[0];
  LineCounts counts;
  counts.framed_line();  // the header
  std::size_t row = 1;
  while (counts.garbage < target && row < lines.size()) {
    for (std::size_t g = rng.below(4) == 0 ? rng.between(1, 6) : 0; g > 0; --g) {
      const std::string junk = noise_line(rng, noise_length(rng, options.max_line_bytes));
      counts.add(junk, options.max_line_bytes, junk.size() > 1, false);
      stream += junk;
    }
    stream += lines[row];
    clean += lines[row];
    counts.framed_line();
    expected.push_back(sources[row - 1]);
    ++row;
  }
  const std::string tail = noise_line(rng, 50);
  counts.add(tail, options.max_line_bytes, true, false);
  stream += tail;

  p::CsvLineDecoder clean_decoder(options);
  const auto as_bytes = [](const std::string& s) {
    return std::span(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
  };
  const std::vector<ImuSample> clean_samples = decode_clean(clean_decoder, as_bytes(clean));
  p::CsvLineDecoder decoder(options);
  const Outcome run = feed_stream(decoder, as_bytes(stream), rng);
  report("csv", stream.size(), expected.size(), counts.garbage, run);
  expect_samples(run, expected, clean_samples, Tolerance{}, true);  // the CSV round-trips exactly

  const p::DecoderCounters& c = run.counters;
  EXPECT_EQ(c.bytes, stream.size());
  EXPECT_EQ(c.frames, counts.lines);
  EXPECT_EQ(c.samples, expected.size());
  EXPECT_EQ(c.malformed, counts.malformed);
  EXPECT_EQ(c.oversize, counts.oversize);
  EXPECT_EQ(c.discarded_bytes, counts.discarded);
  EXPECT_EQ(c.resyncs, counts.runs);
  EXPECT_EQ(c.unknown_messages, 0u);
  EXPECT_EQ(c.checksum_errors, 0u);
  EXPECT_EQ(c.filtered, 0u);
  EXPECT_EQ(c.sequence_errors, 0u);
}

// DataFlash text logs: IMU and MAG lines as a ground station prints them (floats with %.9g,
// the field in integer mGauss), among garbage lines (unknown names), over-long lines, and
// records the decoder must count and drop: wrong field counts, a word for a number, another
// instance, a name without FMT.
std::string dataflash_imu_line(const ImuSample& s, int instance) {
  char line[256];
  std::snprintf(line, sizeof line, "IMU, %lld, %d, %.9g, %.9g, %.9g, %.9g, %.9g, %.9g\n",
                static_cast<long long>(s.time_ns / 1000), instance, s.gyro_radps[0], s.gyro_radps[1],
                s.gyro_radps[2], s.accel_mps2[0], s.accel_mps2[1], s.accel_mps2[2]);
  return line;
}

TEST(garbage_streams, dataflash_text) {
  Rng rng(0xDF7E'000C);
  const std::size_t target = garbage_target_bytes();
  const std::size_t max_line = p::DataflashTextDecoder::kMaxLineBytes;
  const std::string header =
      "FMT, 128, 89, FMT, BBnNZ, Type,Length,Name,Format,Columns\n"
      "FMT, 162, 36, IMU, QBffffff, TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ\n"
      "FMT, 117, 19, MAG, QBhhhB, TimeUS,I,MagX,MagY,MagZ,Health\n";
  std::string stream = header, clean = header;
  LineCounts counts;
  for (int i = 0; i < 3; ++i) counts.framed_line();
  std::vector<ImuSample> expected;
  std::size_t filtered = 0, unknown_records = 0;
  for (int k = 0; counts.garbage < target; ++k) {
    for (std::size_t g = rng.below(4) == 0 ? rng.between(1, 6) : 0; g > 0; --g) {
      std::string junk;
      bool malformed = false;
      switch (rng.below(8)) {
        case 0: junk = "IMU, 1000, 0, 0.5, 0.25\n"; malformed = true; break;
        case 1: junk = "IMU, 1000, 0, 0.5, 0.25, x, 1, 2\n"; malformed = true; break;
        case 2: junk = "MAG, 1000, 0, 1, 2, 3, 1, 9\n"; malformed = true; break;
        case 3: junk = "NKF1, 1000, 0, 1, 2\n"; ++unknown_records; break;
        default: junk = noise_line(rng, noise_length(rng, max_line)); break;
      }
      const bool noise = junk[0] == '~' || junk == "\n";
      counts.add(junk, max_line, malformed, noise && junk.size() > 1);
      stream += junk;
    }
    const ImuSample s = make_sample(rng, k);
    ImuSample imu = s, mag = s;
    imu.present = ImuSample::kGyro | ImuSample::kAccel;
    mag.present = ImuSample::kMag;
    const std::string imu_text = dataflash_imu_line(s, 0);
    char mag_text[128];
    std::snprintf(mag_text, sizeof mag_text, "MAG, %lld, 0, %d, %d, %d, 1\n",
                  static_cast<long long>(s.time_ns / 1000),
                  static_cast<int>(std::lround(s.mag_uT[0] * 10)),
                  static_cast<int>(std::lround(s.mag_uT[1] * 10)),
                  static_cast<int>(std::lround(s.mag_uT[2] * 10)));
    if (rng.one_in(5)) {
      stream += dataflash_imu_line(s, 1);  // instance 1: filtered
      counts.framed_line();
      ++filtered;
    }
    for (const std::string& line : {imu_text, std::string(mag_text)}) {
      stream += line;
      clean += line;
      counts.framed_line();
    }
    expected.push_back(imu);
    expected.push_back(mag);
  }
  const auto as_bytes = [](const std::string& text) {
    return std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
  };
  p::DataflashTextDecoder clean_decoder;
  const std::vector<ImuSample> clean_samples = decode_clean(clean_decoder, as_bytes(clean));
  p::DataflashTextDecoder decoder;
  const Outcome run = feed_stream(decoder, as_bytes(stream), rng);
  report("dataflash_text", stream.size(), expected.size(), counts.garbage, run);
  // Floats as float32 (an ulp of the largest value), the field in 0.1 uT steps.
  Tolerance tol;
  tol.gyro_radps = 2.5 * 0x1.0p-23;
  tol.accel_mps2 = 34.0 * 0x1.0p-23;
  tol.mag_uT = 0.05 + 1e-9;
  expect_samples(run, expected, clean_samples, tol, true);

  const p::DecoderCounters& c = run.counters;
  EXPECT_EQ(c.bytes, stream.size());
  EXPECT_EQ(c.frames, counts.lines);
  EXPECT_EQ(c.samples, expected.size());
  EXPECT_EQ(c.malformed, counts.malformed);
  EXPECT_EQ(c.unknown_messages, counts.unknown + unknown_records);
  EXPECT_EQ(c.filtered, filtered);
  EXPECT_EQ(c.oversize, counts.oversize);
  EXPECT_EQ(c.discarded_bytes, counts.discarded);
  EXPECT_EQ(c.resyncs, counts.runs);
  EXPECT_EQ(c.checksum_errors, 0u);
  EXPECT_EQ(c.sequence_errors, 0u);
}

// Half a raw step of each mapped signal, in SI units, per sensor.
Tolerance can_tolerance(const p::CanLayout& layout) {
  Tolerance tol;
  for (const auto& msg : layout.messages) {
    for (const auto& sig : msg.signals) {
      if (!sig.target) continue;
      const double half = 0.5 * std::abs(sig.factor * sig.si_per_unit) * (1 + 1e-9) + 1e-12;
      double& t = sig.target->sensor == 0 ? tol.gyro_radps
                  : sig.target->sensor == 1 ? tol.accel_mps2 : tol.mag_uT;
      t = std::max(t, half);
    }
  }
  return tol;
}

bool is_layout_id(const p::CanLayout& layout, std::uint32_t id, bool extended) {
  for (const auto& msg : layout.messages) {
    if (msg.id == id && msg.extended == extended) return true;
  }
  return false;
}

// A frame id (with EFF flag) that the layout does not know.
std::uint32_t foreign_can_id(Rng& rng, const p::CanLayout& layout) {
  for (;;) {
    const bool extended = rng.one_in(3);
    const auto id = static_cast<std::uint32_t>(rng.next() & (extended ? p::kCanEffMask : p::kCanSffMask));
    if (!is_layout_id(layout, id, extended)) return extended ? id | p::kCanEffFlag : id;
  }
}

TEST(garbage_streams, candump) {
  Rng rng(0xCA4D'0005);
  const std::size_t target = garbage_target_bytes();
  const p::CanLayout layout = p::CanLayout::load("bosch-mm7");
  const p::CanEncoder encoder(layout);
  const std::size_t max_line = p::CandumpDecoder::kMaxLineBytes;
  std::string stream, clean;
  std::vector<ImuSample> expected;
  LineCounts counts;
  auto line_of = [](std::int64_t time_ns, const p::CanFdFrame& frame) {
    p::CandumpRecord r;
    r.time_ns = time_ns;
    std::strcpy(r.interface, "can0");
    r.frame = frame;
    return p::format_candump_line(r) + "\n";
  };
  std::vector<p::CanFdFrame> frames;
  for (int k = 0; counts.garbage < target; ++k) {
    ImuSample s = make_sample(rng, k);
    s.present = layout.sensors;
    frames.clear();
    encoder.encode(s, static_cast<std::uint32_t>(k), frames);
    for (const auto& f : frames) {
      // Garbage between any two lines, also inside a group: none of it touches the group.
      for (std::size_t g = rng.below(3) == 0 ? rng.between(1, 4) : 0; g > 0; --g) {
        std::string junk;
        bool malformed = false, unknown = false;
        switch (rng.below(7)) {
          case 0: {
            p::CanFdFrame other;
            other.can_id = foreign_can_id(rng, layout);
            other.len = static_cast<std::uint8_t>(rng.between(0, 8));
            for (auto& b : other.data) b = rng.byte();
            junk = line_of(s.time_ns, other);
            unknown = true;
            break;
          }
          case 1: {  // a layout id with too few data bytes for its signals
            p::CanFdFrame short_frame = f;
            short_frame.len = static_cast<std::uint8_t>(rng.between(0, static_cast<std::size_t>(f.len) - 1));
            junk = line_of(s.time_ns, short_frame);
            malformed = true;
            break;
          }
          case 2: {  // a remote frame of a layout id
            p::CanFdFrame remote = f;
            remote.can_id |= p::kCanRtrFlag;
            remote.len = 0;
            junk = line_of(s.time_ns, remote);
            unknown = true;
            break;
          }
          case 3:
            junk = rng.one_in(2) ? "# comment " + std::to_string(rng.next()) + "\n"
                                 : "DROPCOUNT: " + std::to_string(rng.below(100)) + "\n";
            break;
          default:
            junk = noise_line(rng, noise_length(rng, max_line));
            malformed = junk.size() > 1;
            break;
        }
        counts.add(junk, max_line, malformed, unknown);
        stream += junk;
      }
      const std::string line = line_of(s.time_ns, f);
      stream += line;
      clean += line;
      counts.framed_line();
    }
    expected.push_back(s);
  }
  const std::string tail = noise_line(rng, 50);
  counts.add(tail, max_line, true, false);
  stream += tail;

  const auto as_bytes = [](const std::string& s) {
    return std::span(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
  };
  p::CandumpDecoder clean_decoder(layout);
  const std::vector<ImuSample> clean_samples = decode_clean(clean_decoder, as_bytes(clean));
  p::CandumpDecoder decoder(layout);
  const Outcome run = feed_stream(decoder, as_bytes(stream), rng);
  report("candump", stream.size(), expected.size() * layout.messages.size(), counts.garbage, run);
  Tolerance tol = can_tolerance(layout);
  expect_samples(run, expected, clean_samples, tol, true);  // times: whole microseconds

  const p::DecoderCounters& c = run.counters;
  EXPECT_EQ(c.bytes, stream.size());
  EXPECT_EQ(c.frames, counts.lines);
  EXPECT_EQ(c.samples, expected.size());
  EXPECT_EQ(c.malformed, counts.malformed);
  EXPECT_EQ(c.unknown_messages, counts.unknown);
  EXPECT_EQ(c.oversize, counts.oversize);
  EXPECT_EQ(c.discarded_bytes, counts.discarded);
  EXPECT_EQ(c.resyncs, counts.runs);
  EXPECT_EQ(c.sequence_errors, 0u);
  EXPECT_EQ(c.checksum_errors, 0u);
  EXPECT_EQ(c.filtered, 0u);
}

// ---- Records: SocketCAN and HID ---------------------------------------------------------------

Bytes can_record(const p::CanFdFrame& f, bool fd) {
  Bytes r;
  if (fd) {
    r.resize(p::kCanFdMtu);
    std::memcpy(r.data(), &f, p::kCanFdMtu);
  } else {
    p::CanFrame c;
    c.can_id = f.can_id;
    c.len = f.len;
    std::memcpy(c.data, f.data, p::kCanMaxDataBytes);
    r.resize(p::kCanMtu);
    std::memcpy(r.data(), &c, p::kCanMtu);
  }
  return r;
}

TEST(garbage_streams, can_records) {
  Rng rng(0xCA40'0006);
  const std::size_t target = garbage_target_bytes();
  const p::CanLayout layout = p::CanLayout::load("bosch-mm7");
  const p::CanEncoder encoder(layout);
  std::vector<Bytes> records, clean;
  std::vector<ImuSample> expected;
  std::vector<std::size_t> last_record;  // index of each sample's last frame
  std::size_t garbage = 0, frames = 0, unknown = 0, malformed = 0, oversize = 0, real_frames = 0;
  std::vector<p::CanFdFrame> group;
  for (int k = 0; garbage < target; ++k) {
    ImuSample s = make_sample(rng, k);
    s.present = layout.sensors;
    group.clear();
    encoder.encode(s, static_cast<std::uint32_t>(k), group);
    for (const auto& f : group) {
      for (std::size_t g = rng.below(2) == 0 ? rng.between(1, 12) : 0; g > 0; --g) {
        Bytes r;
        switch (rng.below(6)) {
          case 0: {  // neither struct can_frame nor struct canfd_frame
            std::size_t n = rng.between(0, 100);
            if (n == p::kCanMtu || n == p::kCanFdMtu) ++n;
            for (std::size_t i = 0; i < n; ++i) r.push_back(rng.byte());
            ++malformed;
            break;
          }
          case 1: {  // classic with len > 8, or FD with a length CAN FD does not have
            p::CanFdFrame bad = f;
            const bool fd = rng.one_in(2);
            if (fd) {
              do bad.len = rng.byte(); while (p::is_canfd_length(bad.len));
              r.resize(p::kCanFdMtu);
              std::memcpy(r.data(), &bad, p::kCanFdMtu);
            } else {
              r = can_record(bad, false);
              r[4] = static_cast<std::uint8_t>(rng.between(9, 255));
            }
            ++oversize;
            break;
          }
          case 2: {  // an id outside the layout
            p::CanFdFrame other;
            other.can_id = foreign_can_id(rng, layout);
            other.len = 8;
            for (auto& b : other.data) b = rng.byte();
            r = can_record(other, rng.one_in(4));
            ++frames;
            ++unknown;
            break;
          }
          case 3: {  // a layout id as an error or remote frame
            p::CanFdFrame flagged = f;
            flagged.can_id |= rng.one_in(2) ? p::kCanErrFlag : p::kCanRtrFlag;
            r = can_record(flagged, rng.one_in(4));
            ++frames;
            ++unknown;
            break;
          }
          case 4: {  // a layout id as an extended id: another frame
            p::CanFdFrame ext = f;
            ext.can_id |= p::kCanEffFlag;
            r = can_record(ext, rng.one_in(4));
            ++frames;
            ++unknown;
            break;
          }
          default: {  // a layout id too short for its signals
            p::CanFdFrame short_frame = f;
            short_frame.len = static_cast<std::uint8_t>(rng.between(0, static_cast<std::size_t>(f.len) - 1));
            r = can_record(short_frame, rng.one_in(4));
            ++frames;
            ++malformed;
            break;
          }
        }
        garbage += r.size();
        records.push_back(std::move(r));
      }
      records.push_back(can_record(f, rng.one_in(4)));
      clean.push_back(records.back());
      ++frames;
      ++real_frames;
    }
    last_record.push_back(records.size() - 1);
    expected.push_back(s);
  }
  std::size_t total = 0;
  for (const Bytes& r : records) total += r.size();

  p::CanDecoder clean_decoder(layout);
  const Outcome clean_run = feed_records(clean_decoder, clean);
  p::CanDecoder decoder(layout);
  const Outcome run = feed_records(decoder, records);
  report("can", total, real_frames, garbage, run);
  // Samples carry the arrival time of their group's last frame (its record index here).
  for (std::size_t i = 0; i < expected.size(); ++i) {
    expected[i].time_ns = static_cast<std::int64_t>(last_record[i]);
  }
  expect_samples(run, expected, clean_run.samples, can_tolerance(layout), false);

  const p::DecoderCounters& c = run.counters;
  EXPECT_EQ(c.bytes, total);
  EXPECT_EQ(c.frames, frames);
  EXPECT_EQ(c.samples, expected.size());
  EXPECT_EQ(c.unknown_messages, unknown);
  EXPECT_EQ(c.malformed, malformed);
  EXPECT_EQ(c.oversize, oversize);
  EXPECT_EQ(c.sequence_errors, 0u);
  EXPECT_EQ(c.checksum_errors, 0u);
  EXPECT_EQ(c.resyncs, 0u);
  EXPECT_EQ(c.discarded_bytes, 0u);
  EXPECT_EQ(c.filtered, 0u);
}

void hid_garbage_test(const char* layout_name, std::uint64_t seed) {
  Rng rng(seed);
  const std::size_t target = garbage_target_bytes();
  const p::HidLayout layout = p::HidLayout::load(layout_name);
  const p::HidEncoder encoder(layout);
  std::vector<Bytes> records, clean;
  std::vector<std::int64_t> arrivals, clean_arrivals;
  std::vector<ImuSample> expected;
  std::size_t garbage = 0, unknown = 0, malformed = 0, oversize = 0;
  const std::size_t report_bytes = encoder.encode(ImuSample{}, 0).size();
  for (int k = 0; garbage < target; ++k) {
    ImuSample s = make_sample(rng, k);
    s.present = layout.present_bits();
    for (std::size_t g = rng.below(2) == 0 ? rng.between(1, 10) : 0; g > 0; --g) {
      Bytes r;
      const std::size_t kind = rng.below(layout.report_id ? 4 : 3);
      if (kind == 0 && rng.one_in(50)) {  // beyond any HID report
        r.resize(rng.between(p::HidLayout::kMaxReportBytes + 1, p::HidLayout::kMaxReportBytes + 600));
        for (auto& b : r) b = rng.byte();
        ++oversize;
      } else if (kind <= 1) {  // the right id (if any), too short
        r.resize(rng.between(layout.report_id ? 1 : 0, layout.min_length - 1));
        for (auto& b : r) b = rng.byte();
        if (layout.report_id) r[0] = *layout.report_id;
        if (r.empty() && layout.report_id) {
          ++unknown;
        } else {
          ++malformed;
        }
      } else if (kind == 2) {  // a real report cut short
        r = encoder.encode(s, s.time_ns);
        r.resize(rng.between(layout.report_id ? 1 : 0, layout.min_length - 1));
        if (r.empty() && layout.report_id) {
          ++unknown;
        } else {
          ++malformed;
        }
      } else {  // another report id, of any size
        r.resize(rng.between(1, report_bytes + 20));
        for (auto& b : r) b = rng.byte();
        while (r[0] == *layout.report_id) r[0] = rng.byte();
        ++unknown;
      }
      garbage += r.size();
      records.push_back(std::move(r));
      arrivals.push_back(s.time_ns);
    }
    records.push_back(encoder.encode(s, s.time_ns));
    arrivals.push_back(s.time_ns);
    clean.push_back(records.back());
    clean_arrivals.push_back(s.time_ns);
    expected.push_back(s);
  }
  std::size_t total = 0;
  for (const Bytes& r : records) total += r.size();

  p::HidDecoder clean_decoder(layout);
  const Outcome clean_run = feed_records(clean_decoder, clean, &clean_arrivals);
  p::HidDecoder decoder(layout);
  const Outcome run = feed_records(decoder, records, &arrivals);
  report(layout_name, total, expected.size(), garbage, run);
  // The device clock starts at the first report's ticks: compare times to the clean decode,
  // and the steps between them to the source.
  Tolerance tol;
  tol.gyro_radps = 0.5 * layout.sensors[0].si_per_count * (1 + 1e-9);
  tol.accel_mps2 = 0.5 * layout.sensors[1].si_per_count * (1 + 1e-9);
  tol.mag_uT = 0.5 * layout.sensors[2].si_per_count * (1 + 1e-9);
  std::vector<ImuSample> shifted = expected;
  ASSERT_FALSE(clean_run.samples.empty());
  const std::int64_t origin = clean_run.samples[0].time_ns - expected[0].time_ns;
  const double tick_ns = static_cast<double>(layout.timestamp.tick_ns_num) /
                         static_cast<double>(layout.timestamp.tick_ns_den);
  for (auto& e : shifted) e.time_ns += origin;
  tol.time_lo_ns = -static_cast<std::int64_t>(std::ceil(2 * tick_ns));
  tol.time_hi_ns = static_cast<std::int64_t>(std::ceil(2 * tick_ns));
  expect_samples(run, shifted, clean_run.samples, tol, true);

  const p::DecoderCounters& c = run.counters;
  EXPECT_EQ(c.bytes, total);
  EXPECT_EQ(c.frames, expected.size());
  EXPECT_EQ(c.samples, expected.size());
  EXPECT_EQ(c.unknown_messages, unknown);
  EXPECT_EQ(c.malformed, malformed);
  EXPECT_EQ(c.oversize, oversize);
  EXPECT_EQ(c.checksum_errors, 0u);
  EXPECT_EQ(c.resyncs, 0u);
  EXPECT_EQ(c.discarded_bytes, 0u);
  EXPECT_EQ(c.sequence_errors, 0u);
  EXPECT_EQ(c.filtered, 0u);
}

TEST(garbage_streams, hid_ds4) { hid_garbage_test("ds4", 0x41D0'0007); }
TEST(garbage_streams, hid_dualsense) { hid_garbage_test("dualsense", 0x41D0'0008); }

}  // namespace
