#include "garbage_logs.hpp"
#include "protocol/witmotion_record_decoder.hpp"

namespace imucal::garbage {

namespace {

// WitMotion's combined records have no checksum either: a record counts only when the next
// start follows it, so noise costs at most the record before it and invents nothing.
void witmotion_record_garbage() {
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

const GarbageRegistration kWitmotionRecordGarbage("witmotion_record", "witmotion_record_loses_at_most_the_record_before_the_noise", witmotion_record_garbage);

}  // namespace

}  // namespace imucal::garbage
