// Damaged logs: the formats without a checksum (flight-controller logs, WitMotion's combined
// records, ROS bags), where the property is that nothing is invented.
#pragma once

#include <string>

#include "protocol/decoder_test_util.hpp"

#include "garbage_support.hpp"

namespace imucal::garbage {

// Real logs (../shared/data/logs, skipped when absent) with bursts of noise put in before
// message starts. Neither format has a checksum, so the property is: nothing is invented (every
// sample decoded from the damaged log is one of the clean log's, in order), and for DataFlash,
// whose start marker lets it resynchronise, at most the message before each burst is lost.
// ULog has no marker to resynchronise at: noise before the file header is skipped, and noise
// after it loses what follows (counted as discarded or unknown), but invents nothing.

inline Bytes read_log(const std::string& name) {
  return imucal::protocol::test::read_bytes(IMUCAL_SOURCE_DIR "/../shared/data/logs/" + name);
}

// A real log and the samples a clean decode of it gives.
struct DecodedLog {
  Bytes bytes;
  std::vector<ImuSample> clean;
};

// Runs `check(log, rng)` on a real log and its clean decode, with an Rng seeded `seed`; the
// case is skipped when the log is absent.
template <class Decoder, class Check>
void with_decoded_log(const std::string& name, std::uint64_t seed, Check check) {
  Rng rng(seed);
  DecodedLog log{read_log(name), {}};
  if (log.bytes.empty()) GTEST_SKIP() << name << " not present";
  Decoder decoder;
  log.clean = feed_stream(decoder, log.bytes, rng).samples;
  check(log, rng);
}

// Noise (without `avoid`, which would start a frame) before `bursts` of the positions where
// `marker` starts, chosen at random.
inline Bytes with_noise_bursts(const Bytes& log, const Bytes& marker, std::uint8_t avoid, Rng& rng,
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
inline bool invented_none(const std::vector<ImuSample>& clean, const std::vector<ImuSample>& damaged) {
  std::size_t j = 0;
  for (const ImuSample& s : damaged) {
    while (j < clean.size() && !(clean[j].time_ns == s.time_ns && same_values(clean[j], s))) ++j;
    if (j == clean.size()) return false;
    ++j;
  }
  return true;
}

}  // namespace imucal::garbage
