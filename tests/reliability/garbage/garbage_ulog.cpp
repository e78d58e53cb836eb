// ULog: a real log after noise, and with noise bursts before data messages.
#include "garbage_logs.hpp"
#include "protocol/ulog_decoder.hpp"

namespace imucal::garbage {

namespace {

void ulog_garbage(const DecodedLog& log, Rng& rng) {
  Bytes prefixed;
  for (int i = 0; i < 5000; ++i) {
    std::uint8_t b = rng.byte();
    while (b == 'U') b = rng.byte();
    prefixed.push_back(b);
  }
  prefixed.insert(prefixed.end(), log.bytes.begin(), log.bytes.end());
  p::UlogDecoder after_noise;
  const Outcome skipped = feed_stream(after_noise, prefixed, rng);
  ASSERT_EQ(skipped.samples.size(), log.clean.size());
  EXPECT_TRUE(invented_none(log.clean, skipped.samples));
  EXPECT_EQ(skipped.counters.discarded_bytes, 5000u);

  std::size_t bursts = 0;
  const Bytes damaged = with_noise_bursts(log.bytes, {'D'}, 0, rng, 30, &bursts);
  p::UlogDecoder decoder;
  const Outcome run = feed_stream(decoder, damaged, rng);
  EXPECT_TRUE(invented_none(log.clean, run.samples));
}

const GarbageRegistration kUlogGarbage("ulog", "ulog_skips_noise_before_its_header_and_invents_nothing_after_it", [] {
  with_decoded_log<p::UlogDecoder>("px4_sample_log_small.ulg", 0x0106'000A, ulog_garbage);
});

}  // namespace

}  // namespace imucal::garbage
