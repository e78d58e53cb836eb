// The property every stream decoder fuzz target checks besides "no crash, no UB, no leak":
// feeding the input whole, byte by byte and in the split the input's first byte picks must
// give the same samples (bit for bit) and the same counters, and the counters must add up.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "protocol/decoder.hpp"
#include "protocol/function_sink.hpp"

namespace imucal::fuzz {

struct Run {
  std::vector<ImuSample> samples;
  protocol::DecoderCounters counters;
};

template <class Make>
Run run(const Make& make, std::span<const std::uint8_t> data, std::uint8_t split_seed) {
  auto decoder = make();
  Run out;
  protocol::FunctionSink sink([&](const ImuSample& s) { out.samples.push_back(s); });
  if (split_seed == 0) {
    decoder->feed(data, 1, sink);
  } else {
    // Chunk sizes from a small LCG seeded by the input: covers 1-byte and long chunks.
    std::uint32_t state = split_seed;
    std::size_t pos = 0;
    while (pos < data.size()) {
      state = state * 1103515245u + 12345u;
      const std::size_t n = split_seed == 1 ? 1 : 1 + (state >> 16) % 97;
      const std::size_t take = n < data.size() - pos ? n : data.size() - pos;
      decoder->feed(data.subspan(pos, take), 1, sink);
      pos += take;
    }
  }
  decoder->finish(sink);
  out.counters = decoder->counters();
  return out;
}

inline bool same(const Run& a, const Run& b) {
  if (a.samples.size() != b.samples.size() || !(a.counters == b.counters)) return false;
  // Field by field: the struct's padding bytes carry no value.
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    const ImuSample& x = a.samples[i];
    const ImuSample& y = b.samples[i];
    if (x.time_ns != y.time_ns || x.present != y.present ||
        std::memcmp(&x.gyro_radps, &y.gyro_radps, sizeof x.gyro_radps) != 0 ||
        std::memcmp(&x.accel_mps2, &y.accel_mps2, sizeof x.accel_mps2) != 0 ||
        std::memcmp(&x.mag_uT, &y.mag_uT, sizeof x.mag_uT) != 0) {
      return false;
    }
  }
  return true;
}

template <class Make>
void check_stream(const Make& make, const std::uint8_t* data, std::size_t size) {
  if (size == 0) return;
  const std::uint8_t seed = data[0];
  const std::span<const std::uint8_t> stream(data + 1, size - 1);
  const Run whole = run(make, stream, 0);
  if (whole.counters.bytes != stream.size() || whole.counters.samples != whole.samples.size() ||
      whole.counters.discarded_bytes > stream.size()) {
    __builtin_trap();
  }
  for (const ImuSample& s : whole.samples) {
    for (const Vec3d* v : {&s.gyro_radps, &s.accel_mps2, &s.mag_uT}) {
      for (double x : *v) {
        if (!(x == x) || x > 1e300 || x < -1e300) __builtin_trap();  // finite values only
      }
    }
  }
  if (!same(whole, run(make, stream, seed < 2 ? 1 : seed))) __builtin_trap();
  if (seed % 8 == 0 && !same(whole, run(make, stream, 1))) __builtin_trap();
}

}  // namespace imucal::fuzz
