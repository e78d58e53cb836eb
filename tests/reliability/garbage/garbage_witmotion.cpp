// WitMotion: fully random bytes between our encoder's frames, false frames broken, so that
// checksum_errors counts the garbage candidates exactly (test_garbage_streams.cpp).
#include "garbage_support.hpp"
#include "core/units.hpp"
#include "protocol/witmotion_decoder.hpp"
#include "protocol/witmotion_encoder.hpp"
#include "protocol/witmotion_frame.hpp"

namespace imucal::garbage {

namespace {

bool witmotion_valid_at(const Bytes& s, std::size_t i) {
  namespace wm = p::witmotion;
  return i + wm::kFrameBytes <= s.size() && s[i] == wm::kSync && wm::is_known_type(s[i + 1]) &&
         wm::checksum(&s[i]) == s[i + wm::kChecksumOffset];
}

void witmotion_garbage() {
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

  EXPECT_EQ(run.bytes_fed, stream.size());
  expect_counters(run.counters, {.bytes = stream.size(),
                                 .frames = expected.size(),
                                 .samples = expected.size(),
                                 .checksum_errors = candidates,
                                 .resyncs = gaps,  // each garbage run between frames is one loss of sync
                                 .discarded_bytes = garbage});
}

const GarbageRegistration kWitmotionGarbage("witmotion", "witmotion", witmotion_garbage);

}  // namespace

}  // namespace imucal::garbage
