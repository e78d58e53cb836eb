// CSV lines: the sample CSV as our writer writes it, header line first; it reads back exactly.
#include "example_stream.hpp"

#include <cstdio>
#include <cstdlib>

#include "io/sample_csv_writer.hpp"

namespace imucal::examples {

namespace {

std::vector<ExampleStream> csv_examples(int samples) {
  ExampleStream e;
  e.label = "CsvLines";
  e.serial_reads = true;
  char* text = nullptr;
  std::size_t text_size = 0;
  std::FILE* memory = open_memstream(&text, &text_size);
  {
    io::SampleCsvWriter writer(memory, "memory");
    for (int i = 0; i < samples; ++i) {
      e.expected.push_back(example_sample(i));
      writer.write(e.expected.back());
    }
    writer.finish();
  }
  std::fclose(memory);
  e.bytes.assign(text, text + text_size);
  std::free(text);
  return {e};
}

const ExampleRegistration kCsvExample("csv", csv_examples);

}  // namespace

}  // namespace imucal::examples
