// What every garbage case shares: the generator, the garbage's shape, feeding a decoder in
// random chunks or one record per call, and the checks of what comes out (see
// test_garbage_streams.cpp).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/imu_sample.hpp"
#include "example_stream.hpp"
#include "protocol/decoder.hpp"
#include "protocol/decoder_counters.hpp"
#include "protocol/function_sink.hpp"

namespace imucal::garbage {

namespace p = imucal::protocol;
using imucal::ImuSample;
using Bytes = std::vector<std::uint8_t>;

inline constexpr std::size_t kMaxChunkBytes = 4096;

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

inline std::size_t garbage_target_bytes() {
  double mb = 10.0;
  if (const char* env = std::getenv("IMUCAL_GARBAGE_MB")) {
    const double v = std::strtod(env, nullptr);
    if (v > 0.0) mb = v;
  }
  return static_cast<std::size_t>(mb * 1e6);
}

// Bytes of garbage before the next frame: often none (frames back to back), often a few,
// sometimes up to ~4 KB; about 500 on average, so 10 MB hold ~20000 frames.
inline std::size_t gap_bytes(Rng& rng) {
  const std::size_t kind = rng.below(4);
  if (kind == 0) return 0;
  if (kind == 3) return rng.between(1, 3900);
  return rng.between(1, 32);
}

// Sample k at 200 Hz, inside every encoder's range (CAN: +-163 deg/s, +-4.17 g; HID: +-4 g).
inline ImuSample make_sample(Rng& rng, int k) {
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
inline Outcome feed_stream(p::Decoder& decoder, std::span<const std::uint8_t> stream, Rng& rng) {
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
inline Outcome feed_records(p::Decoder& decoder, const std::vector<Bytes>& records,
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

inline bool same_values(const ImuSample& a, const ImuSample& b) {
  return a.present == b.present &&
         std::memcmp(&a.gyro_radps, &b.gyro_radps, sizeof a.gyro_radps) == 0 &&
         std::memcmp(&a.accel_mps2, &b.accel_mps2, sizeof a.accel_mps2) == 0 &&
         std::memcmp(&a.mag_uT, &b.mag_uT, sizeof a.mag_uT) == 0;
}

inline bool within(const imucal::Vec3d& a, const imucal::Vec3d& b, double tol) {
  for (std::size_t i = 0; i < 3; ++i) {
    if (!(std::abs(a[i] - b[i]) <= tol)) return false;
  }
  return true;
}

// Samples == expected one to one and in order; values bit for bit as a clean decode gives
// them (and its times when compare_clean_time); every value within quantisation of the source.
// Every counter of a run against what the garbage holds. Each is compared by name, so that a
// counter a case leaves out of `expected` is checked to be 0, and a counter added to the
// decoders later is checked by every case.
inline void expect_counters(const p::DecoderCounters& actual, const p::DecoderCounters& expected) {
  EXPECT_EQ(actual.bytes, expected.bytes);
  EXPECT_EQ(actual.frames, expected.frames);
  EXPECT_EQ(actual.samples, expected.samples);
  EXPECT_EQ(actual.checksum_errors, expected.checksum_errors);
  EXPECT_EQ(actual.resyncs, expected.resyncs);
  EXPECT_EQ(actual.discarded_bytes, expected.discarded_bytes);
  EXPECT_EQ(actual.oversize, expected.oversize);
  EXPECT_EQ(actual.unknown_messages, expected.unknown_messages);
  EXPECT_EQ(actual.filtered, expected.filtered);
  EXPECT_EQ(actual.malformed, expected.malformed);
  EXPECT_EQ(actual.sequence_errors, expected.sequence_errors);
  EXPECT_EQ(actual, expected) << "a counter not compared above differs";
}

inline void expect_samples(const Outcome& run, const std::vector<ImuSample>& expected,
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

inline std::vector<ImuSample> decode_clean(p::Decoder& decoder, std::span<const std::uint8_t> stream) {
  std::vector<ImuSample> out;
  p::FunctionSink sink([&](const ImuSample& s) { out.push_back(s); });
  decoder.feed(stream, 0, sink);
  decoder.finish(sink);
  return out;
}

inline void report(const char* protocol, std::size_t bytes, std::size_t frames, std::size_t garbage,
            const Outcome& run) {
  std::printf("[ garbage  ] %-9s %9zu bytes (%zu garbage), %6zu frames, %6zu calls, %.3f s\n"
              "[ garbage  ]   %s\n",
              protocol, bytes, garbage, frames, run.calls, run.seconds,
              p::to_json(run.counters).dump().c_str());
}

// A Tolerance of the example stream's quantisation, times exact.
inline Tolerance tolerance_of(const examples::ExampleTolerance& e) {
  Tolerance tol;
  tol.gyro_radps = e.gyro_radps;
  tol.accel_mps2 = e.accel_mps2;
  tol.mag_uT = e.mag_uT;
  return tol;
}

// Registers a garbage case of a protocol of the table under a label (its test's name); one
// static object in each garbage_NAME.cpp.
using GarbageCaseRun = void (*)();
struct GarbageRegistration {
  GarbageRegistration(const char* protocol, const char* label, GarbageCaseRun run);
};

}  // namespace imucal::garbage
