// Helpers for decoder tests: feed a stream whole, byte by byte or split anywhere, and compare
// what comes out (samples bit for bit, and every counter).
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <cstring>
#include <functional>
#include <memory>
#include <random>
#include <span>
#include <vector>

#include "protocol/decoder.hpp"
#include "protocol/function_sink.hpp"

namespace imucal::protocol::test {

using Bytes = std::vector<std::uint8_t>;
using MakeDecoder = std::function<std::unique_ptr<Decoder>()>;

struct Decoded {
  std::vector<ImuSample> samples;
  DecoderCounters counters;
};

// The bytes of a file (empty if it cannot be read).
inline Bytes read_bytes(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return {};
  Bytes b;
  std::uint8_t buffer[65536];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) b.insert(b.end(), buffer, buffer + n);
  std::fclose(f);
  return b;
}

inline bool same_sample(const ImuSample& a, const ImuSample& b) {
  return a.time_ns == b.time_ns && a.present == b.present &&
         std::memcmp(&a.gyro_radps, &b.gyro_radps, sizeof a.gyro_radps) == 0 &&
         std::memcmp(&a.accel_mps2, &b.accel_mps2, sizeof a.accel_mps2) == 0 &&
         std::memcmp(&a.mag_uT, &b.mag_uT, sizeof a.mag_uT) == 0;
}

// Feeds data cut at the given offsets (ascending), each chunk with arrival time `arrival_ns`.
inline Decoded decode_cut(const MakeDecoder& make, std::span<const std::uint8_t> data,
                          const std::vector<std::size_t>& cuts, std::int64_t arrival_ns = 0) {
  auto decoder = make();
  Decoded out;
  FunctionSink sink([&](const ImuSample& s) { out.samples.push_back(s); });
  std::size_t begin = 0;
  for (std::size_t cut : cuts) {
    decoder->feed(data.subspan(begin, cut - begin), arrival_ns, sink);
    begin = cut;
  }
  decoder->feed(data.subspan(begin), arrival_ns, sink);
  decoder->finish(sink);
  out.counters = decoder->counters();
  return out;
}

inline Decoded decode_whole(const MakeDecoder& make, std::span<const std::uint8_t> data,
                            std::int64_t arrival_ns = 0) {
  return decode_cut(make, data, {}, arrival_ns);
}

inline Decoded decode_bytewise(const MakeDecoder& make, std::span<const std::uint8_t> data) {
  std::vector<std::size_t> cuts;
  for (std::size_t i = 1; i < data.size(); ++i) cuts.push_back(i);
  return decode_cut(make, data, cuts);
}

inline void expect_same(const Decoded& expected, const Decoded& actual, const std::string& what) {
  ASSERT_EQ(expected.samples.size(), actual.samples.size()) << what;
  for (std::size_t i = 0; i < expected.samples.size(); ++i) {
    ASSERT_TRUE(same_sample(expected.samples[i], actual.samples[i])) << what << " sample " << i;
  }
  EXPECT_EQ(expected.counters, actual.counters) << what;
}

// Every single split point, byte by byte, and a few hundred random multi-way splits must all
// give exactly what one whole-buffer feed gives.
inline void expect_split_invariant(const MakeDecoder& make, std::span<const std::uint8_t> data,
                                   std::size_t random_splits = 200) {
  const Decoded whole = decode_whole(make, data);
  for (std::size_t i = 1; i < data.size(); ++i) {
    expect_same(whole, decode_cut(make, data, {i}), "split at " + std::to_string(i));
    if (::testing::Test::HasFailure()) return;
  }
  expect_same(whole, decode_bytewise(make, data), "byte by byte");
  std::mt19937 rng(12345);
  for (std::size_t k = 0; k < random_splits && data.size() > 2; ++k) {
    std::vector<std::size_t> cuts;
    std::size_t at = 0;
    std::uniform_int_distribution<std::size_t> step(1, 40);
    while ((at += step(rng)) < data.size()) cuts.push_back(at);
    expect_same(whole, decode_cut(make, data, cuts), "random split " + std::to_string(k));
    if (::testing::Test::HasFailure()) return;
  }
}

inline Bytes hex(const char* text) {
  Bytes out;
  unsigned value = 0;
  int digits = 0;
  for (const char* c = text; *c; ++c) {
    int d = -1;
    if (*c >= '0' && *c <= '9') d = *c - '0';
    if (*c >= 'a' && *c <= 'f') d = *c - 'a' + 10;
    if (*c >= 'A' && *c <= 'F') d = *c - 'A' + 10;
    if (d < 0) continue;
    value = value * 16 + static_cast<unsigned>(d);
    if (++digits == 2) {
      out.push_back(static_cast<std::uint8_t>(value));
      value = 0;
      digits = 0;
    }
  }
  return out;
}

inline Bytes random_bytes(std::mt19937& rng, std::size_t n) {
  Bytes out(n);
  std::uniform_int_distribution<int> byte(0, 255);
  for (auto& b : out) b = static_cast<std::uint8_t>(byte(rng));
  return out;
}

inline void append(Bytes& out, const Bytes& more) { out.insert(out.end(), more.begin(), more.end()); }

}  // namespace imucal::protocol::test
