#include <cmath>
#include <cstdio>

#include "garbage_lines.hpp"
#include "protocol/dataflash_text_decoder.hpp"

namespace imucal::garbage {

namespace {

// DataFlash text logs: IMU and MAG lines as a ground station prints them (floats with %.9g,
// the field in integer mGauss), among garbage lines (unknown names), over-long lines, and
// records the decoder must count and drop: wrong field counts, a word for a number, another
// instance, a name without FMT.
std::string dataflash_imu_line(const ImuSample& s, int instance) {
  char line[256];
  std::snprintf(line, sizeof line, "IMU, %lld, %d, %.9g, %.9g, %.9g, %.9g, %.9g, %.9g\n",
                static_cast<long long>(s.time_ns / 1000), instance, s.gyro_radps[0], s.gyro_radps[1],
                s.gyro_radps[2], s.accel_mps2[0], s.accel_mps2[1], s.accel_mps2[2]);
  return line;
}

void dataflash_text_garbage() {
  Rng rng(0xDF7E'000C);
  const std::size_t target = garbage_target_bytes();
  const std::size_t max_line = p::DataflashTextDecoder::kMaxLineBytes;
  const std::string header =
      "FMT, 128, 89, FMT, BBnNZ, Type,Length,Name,Format,Columns\n"
      "FMT, 162, 36, IMU, QBffffff, TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ\n"
      "FMT, 117, 19, MAG, QBhhhB, TimeUS,I,MagX,MagY,MagZ,Health\n";
  std::string stream = header, clean = header;
  LineCounts counts;
  for (int i = 0; i < 3; ++i) counts.framed_line();
  std::vector<ImuSample> expected;
  std::size_t filtered = 0, unknown_records = 0;
  for (int k = 0; counts.garbage < target; ++k) {
    for (std::size_t g = rng.below(4) == 0 ? rng.between(1, 6) : 0; g > 0; --g) {
      std::string junk;
      bool malformed = false;
      switch (rng.below(8)) {
        case 0: junk = "IMU, 1000, 0, 0.5, 0.25\n"; malformed = true; break;
        case 1: junk = "IMU, 1000, 0, 0.5, 0.25, x, 1, 2\n"; malformed = true; break;
        case 2: junk = "MAG, 1000, 0, 1, 2, 3, 1, 9\n"; malformed = true; break;
        case 3: junk = "NKF1, 1000, 0, 1, 2\n"; ++unknown_records; break;
        default: junk = noise_line(rng, noise_length(rng, max_line)); break;
      }
      const bool noise = junk[0] == '~' || junk == "\n";
      counts.add(junk, max_line, malformed, noise && junk.size() > 1);
      stream += junk;
    }
    const ImuSample s = make_sample(rng, k);
    ImuSample imu = s, mag = s;
    imu.present = ImuSample::kGyro | ImuSample::kAccel;
    mag.present = ImuSample::kMag;
    const std::string imu_text = dataflash_imu_line(s, 0);
    char mag_text[128];
    std::snprintf(mag_text, sizeof mag_text, "MAG, %lld, 0, %d, %d, %d, 1\n",
                  static_cast<long long>(s.time_ns / 1000),
                  static_cast<int>(std::lround(s.mag_uT[0] * 10)),
                  static_cast<int>(std::lround(s.mag_uT[1] * 10)),
                  static_cast<int>(std::lround(s.mag_uT[2] * 10)));
    if (rng.one_in(5)) {
      stream += dataflash_imu_line(s, 1);  // instance 1: filtered
      counts.framed_line();
      ++filtered;
    }
    for (const std::string& line : {imu_text, std::string(mag_text)}) {
      stream += line;
      clean += line;
      counts.framed_line();
    }
    expected.push_back(imu);
    expected.push_back(mag);
  }
  const auto as_bytes = [](const std::string& text) {
    return std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
  };
  p::DataflashTextDecoder clean_decoder;
  const std::vector<ImuSample> clean_samples = decode_clean(clean_decoder, as_bytes(clean));
  p::DataflashTextDecoder decoder;
  const Outcome run = feed_stream(decoder, as_bytes(stream), rng);
  report("dataflash_text", stream.size(), expected.size(), counts.garbage, run);
  // Floats as float32 (an ulp of the largest value), the field in 0.1 uT steps.
  Tolerance tol;
  tol.gyro_radps = 2.5 * 0x1.0p-23;
  tol.accel_mps2 = 34.0 * 0x1.0p-23;
  tol.mag_uT = 0.05 + 1e-9;
  expect_samples(run, expected, clean_samples, tol, true);

  p::DecoderCounters want = counts.expected_counters(stream.size(), expected.size());
  want.unknown_messages += unknown_records;
  want.filtered = filtered;
  expect_counters(run.counters, want);
}

const GarbageRegistration kDataflashTextGarbage("dataflash_text", "dataflash_text", dataflash_text_garbage);

}  // namespace

}  // namespace imucal::garbage
