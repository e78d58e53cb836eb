#include "garbage_bag.hpp"

#include <cstdlib>

#include "garbage_logs.hpp"
#include "support/temp_dir.hpp"

namespace imucal::garbage {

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

}  // namespace imucal::garbage
