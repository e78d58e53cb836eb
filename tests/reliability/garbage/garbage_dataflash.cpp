// DataFlash: a real log with noise bursts before message starts.
#include "garbage_logs.hpp"
#include "protocol/dataflash_decoder.hpp"

namespace imucal::garbage {

namespace {

void dataflash_garbage(const DecodedLog& log, Rng& rng) {
  std::size_t bursts = 0;
  const Bytes damaged = with_noise_bursts(log.bytes, {0xA3, 0x95}, 0xA3, rng, 400, &bursts);
  p::DataflashDecoder decoder;
  const Outcome run = feed_stream(decoder, damaged, rng);
  EXPECT_TRUE(invented_none(log.clean, run.samples));
  EXPECT_GE(run.samples.size() + bursts, log.clean.size());
  EXPECT_GT(run.counters.resyncs, bursts / 2);
}

const GarbageRegistration kDataflashGarbage("dataflash", "dataflash_resynchronises_at_the_next_marker_and_invents_nothing", [] {
  with_decoded_log<p::DataflashDecoder>("ardusub_small.BIN", 0xDF00'0009, dataflash_garbage);
});

}  // namespace

}  // namespace imucal::garbage
