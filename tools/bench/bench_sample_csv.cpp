// Throughput of the sample CSV reader and writer. The replay tool reads captures of ~80,000
// rows / 9 MB and should spend no more time on it than awk does (~40 ms), i.e. >= 300 MB/s.
//
//   bench_sample_csv [--benchmark_filter=...]
// The BROAD benchmark runs only when the shared data folder is present next to the source tree.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "io/sample_csv.hpp"

namespace {

namespace fs = std::filesystem;
using imucal::ImuSample;

constexpr int kRows = 80'000;

// Rows shaped like the BROAD trials: 8-significant-digit values, 285.714 Hz, and the five
// optical/movement columns after the IMU ones.
std::string synthetic_csv() {
  std::string text =
      "time_s,gyr_x_radps,gyr_y_radps,gyr_z_radps,acc_x_mps2,acc_y_mps2,acc_z_mps2,mag_x_uT,"
      "mag_y_uT,mag_z_uT,opt_qw,opt_qx,opt_qy,opt_qz,movement\n";
  char row[512];
  for (int i = 0; i < kRows; ++i) {
    const double t = i * 0.0035;
    const int n = std::snprintf(
        row, sizeof row, "%.6f,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,,,,,%d\n", t,
        0.5 * std::sin(t), -0.25 * std::cos(1.3 * t), 0.003 * std::sin(7 * t),
        0.12 + 0.3 * std::sin(t), -0.018 * std::cos(t), 9.80665 + 0.1 * std::sin(3 * t),
        -0.48408288 + std::sin(t), 14.644446 * std::cos(t), -41.207035, (i / 1000) % 2);
    text.append(row, static_cast<std::size_t>(n));
  }
  return text;
}

class TempCsv {
 public:
  explicit TempCsv(const std::string& content)
      : path_((fs::temp_directory_path() / ("imucal_bench_" + std::to_string(::getpid()) + ".csv"))
                  .string()) {
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    std::fwrite(content.data(), 1, content.size(), f);
    std::fclose(f);
  }
  ~TempCsv() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

void read_file(benchmark::State& state, const std::string& path) {
  std::size_t bytes = 0;
  std::size_t rows = 0;
  for (auto _ : state) {
    imucal::io::SampleCsvReader reader(path);
    ImuSample sample;
    while (reader.next(sample)) {
      benchmark::DoNotOptimize(sample);
      ++rows;
    }
    bytes += reader.size_bytes();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
  state.SetItemsProcessed(static_cast<std::int64_t>(rows));
}

void BM_ReadSynthetic(benchmark::State& state) {
  static const TempCsv file(synthetic_csv());
  read_file(state, file.path());
}
BENCHMARK(BM_ReadSynthetic)->Unit(benchmark::kMillisecond);

void BM_ReadBroad09(benchmark::State& state) {
  const std::string path =
      IMUCAL_SOURCE_DIR "/../shared/data/broad/09_undisturbed_fast_rotation_with_breaks_B.csv";
  if (!fs::exists(path)) {
    state.SkipWithError("BROAD trial 09 not present");
    return;
  }
  read_file(state, path);
}
BENCHMARK(BM_ReadBroad09)->Unit(benchmark::kMillisecond);

// parse_row alone, as a serial CSV decoder would call it: no file, no line splitting.
void BM_ParseRow(benchmark::State& state) {
  const std::string text = synthetic_csv();
  const std::size_t header_end = text.find('\n');
  const auto map = imucal::io::CsvColumnMap::from_header(text.substr(0, header_end), "bench");
  std::vector<std::string_view> lines;
  for (std::size_t start = header_end + 1; start < text.size();) {
    const std::size_t end = text.find('\n', start);
    lines.emplace_back(text.data() + start, end - start);
    start = end + 1;
  }
  ImuSample sample;
  std::string error;
  std::size_t bytes = 0;
  for (auto _ : state) {
    for (const std::string_view line : lines) {
      if (!map.parse_row(line, sample, error)) state.SkipWithError(error.c_str());
      benchmark::DoNotOptimize(sample);
      bytes += line.size() + 1;
    }
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(lines.size()));
}
BENCHMARK(BM_ParseRow)->Unit(benchmark::kMillisecond);

// Shortest round-trip doubles are the expensive part of writing.
std::size_t write_rows(std::FILE* sink) {
  imucal::io::SampleCsvWriter writer(sink, "sink");
  ImuSample s;
  s.present = ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag;
  for (int i = 0; i < kRows; ++i) {
    const double t = i * 0.0035;
    s.time_ns = i * 3'500'000LL;
    s.gyro_radps = {0.5 * std::sin(t), -0.25 * std::cos(t), 0.003};
    s.accel_mps2 = {0.12, -0.018 * t, 9.80665};
    s.mag_uT = {-0.48 + t, 14.6, -41.2};
    writer.write(s);
  }
  writer.finish();
  return static_cast<std::size_t>(std::ftell(sink));
}

void BM_Write(benchmark::State& state) {
  std::FILE* probe = std::tmpfile();
  const std::size_t file_bytes = write_rows(probe);
  std::fclose(probe);
  std::FILE* sink = std::fopen("/dev/null", "w");
  std::size_t bytes = 0;
  for (auto _ : state) {
    write_rows(sink);
    bytes += file_bytes;
  }
  std::fclose(sink);
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
}
BENCHMARK(BM_Write)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
