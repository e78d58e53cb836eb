// ULog: a real log after noise, and with noise bursts before data messages.
#include "garbage_logs.hpp"
#include "protocol/ulog_decoder.hpp"

namespace imucal::garbage {

namespace {

void ulog_garbage() {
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

const GarbageRegistration kUlogGarbage("ulog", "ulog_skips_noise_before_its_header_and_invents_nothing_after_it", ulog_garbage);

}  // namespace

}  // namespace imucal::garbage
