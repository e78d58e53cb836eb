// CSV lines: our sample CSV writer's rows among garbage lines (garbage_lines.hpp).
#include <cstdio>
#include <cstdlib>

#include "garbage_lines.hpp"
#include "io/sample_csv_writer.hpp"
#include "protocol/csv_line_decoder.hpp"

namespace imucal::garbage {

namespace {

void csv_garbage() {
  Rng rng(0xC5F0'0004);
  const std::size_t target = garbage_target_bytes();
  const p::CsvLineOptions options;
  std::vector<ImuSample> expected;
  // Rows from our sample CSV writer (round-trip exact), then cut into lines.
  char* text = nullptr;
  std::size_t text_size = 0;
  std::FILE* mem = open_memstream(&text, &text_size);
  ASSERT_NE(mem, nullptr);
  std::vector<ImuSample> sources;
  {
    imucal::io::SampleCsvWriter writer(mem, "memory");
    for (int k = 0; k < static_cast<int>(target / 350 + 1000); ++k) {
      sources.push_back(make_sample(rng, k));
      writer.write(sources.back());
    }
    writer.finish();
  }
  std::fclose(mem);
  const std::vector<std::string> lines = split_lines(std::string(text, text_size));
  std::free(text);
  ASSERT_EQ(lines.size(), sources.size() + 1);

  std::string stream = lines[0], clean = lines[0];
  LineCounts counts;
  counts.framed_line();  // the header
  std::size_t row = 1;
  while (counts.garbage < target && row < lines.size()) {
    for (std::size_t g = rng.below(4) == 0 ? rng.between(1, 6) : 0; g > 0; --g) {
      const std::string junk = noise_line(rng, noise_length(rng, options.max_line_bytes));
      counts.add(junk, options.max_line_bytes, junk.size() > 1, false);
      stream += junk;
    }
    stream += lines[row];
    clean += lines[row];
    counts.framed_line();
    expected.push_back(sources[row - 1]);
    ++row;
  }
  const std::string tail = noise_line(rng, 50);
  counts.add(tail, options.max_line_bytes, true, false);
  stream += tail;

  p::CsvLineDecoder clean_decoder(options);
  const auto as_bytes = [](const std::string& s) {
    return std::span(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
  };
  const std::vector<ImuSample> clean_samples = decode_clean(clean_decoder, as_bytes(clean));
  p::CsvLineDecoder decoder(options);
  const Outcome run = feed_stream(decoder, as_bytes(stream), rng);
  report("csv", stream.size(), expected.size(), counts.garbage, run);
  expect_samples(run, expected, clean_samples, Tolerance{}, true);  // the CSV round-trips exactly

  ASSERT_EQ(counts.unknown, 0u);  // a CSV line is data or malformed
  expect_counters(run.counters, counts.expected_counters(stream.size(), expected.size()));
}

const GarbageRegistration kCsvGarbage("csv", "csv_lines", csv_garbage);

}  // namespace

}  // namespace imucal::garbage
