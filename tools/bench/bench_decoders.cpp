// Decoder throughput (MB/s of wire bytes): one benchmark for each example stream of each row
// of the protocol table (tests/examples/), named BM_<label> after the example (BM_Witmotion,
// BM_MavlinkHighresImuV2, BM_CsvLines, BM_HidDualSense, ...; --benchmark_list_tests lists
// them), so a new row is benchmarked without an edit here. Streams of 50000
// samples are fed in reads of a file replay's size (4096 bytes), and those that come over a
// serial port also in reads of its size (64 bytes); datagram protocols get 1000 records, one
// per read (records/s). Targets: >= 200 MB/s for MAVLink and WitMotion, >= 50 MB/s for CSV
// lines. Then the real flight-controller logs, when present.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "example_stream.hpp"
#include "protocol/dataflash_decoder.hpp"
#include "protocol/protocol_descriptor.hpp"
#include "protocol/ulog_decoder.hpp"

namespace {

namespace p = imucal::protocol;
using Bytes = std::vector<std::uint8_t>;
using imucal::examples::ExampleStream;

constexpr int kStreamSamples = 50'000;
constexpr int kRecordSamples = 1'000;

// Keeps the decoded values alive so the work is not optimised away.
class SumSink final : public p::SampleSink {
 public:
  void on_sample(const imucal::ImuSample& s) override { sum_ += s.gyro_radps[0] + s.accel_mps2[2] + s.mag_uT[1]; }
  double sum_ = 0;
};

// A protocol's examples, written on first use (a filtered run writes only the ones it needs).
const ExampleStream& example(const std::string& protocol, std::size_t index) {
  static std::map<std::string, std::vector<ExampleStream>> written;
  auto it = written.find(protocol);
  if (it == written.end()) {
    const bool stream = p::find_protocol(protocol)->framing == p::Framing::kStream;
    it = written.emplace(protocol, imucal::examples::example_streams(protocol, stream ? kStreamSamples : kRecordSamples))
             .first;
  }
  return it->second[index];
}

// A fresh decoder each pass, as a file is read once (definitions and all); its construction
// is nothing beside 50000 samples.
void run_example(benchmark::State& state, const std::string& protocol, std::size_t index) {
  const ExampleStream& e = example(protocol, index);
  const auto chunk = e.records.empty() ? static_cast<std::size_t>(state.range(0)) : 0;
  SumSink sink;
  std::uint64_t samples = 0, rejected = 0;
  for (auto _ : state) {
    const auto decoder = p::make_decoder(protocol, e.options);
    for (std::size_t pos = 0; pos < e.bytes.size(); pos += chunk) {
      decoder->feed({e.bytes.data() + pos, std::min(chunk, e.bytes.size() - pos)}, 0, sink);
    }
    std::int64_t t = 0;
    for (const Bytes& record : e.records) decoder->feed(record, t += 5'000'000, sink);
    decoder->finish(sink);
    benchmark::DoNotOptimize(sink.sum_);
    samples += decoder->counters().samples;
    rejected += decoder->counters().checksum_errors + decoder->counters().malformed;
  }
  if (e.records.empty()) {
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * e.bytes.size()));
  } else {
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * e.records.size()));
  }
  state.counters["samples/s"] = benchmark::Counter(static_cast<double>(samples), benchmark::Counter::kIsRate);
  if (rejected != 0) state.SkipWithError("decoder rejected frames");
}

void register_example_benchmarks() {
  for (const p::ProtocolDescriptor& row : p::protocol_table()) {
    const std::string protocol(row.name);
    const std::vector<ExampleStream> labels = imucal::examples::example_streams(protocol, 1);
    for (std::size_t i = 0; i < labels.size(); ++i) {
      auto* b = benchmark::RegisterBenchmark(("BM_" + labels[i].label).c_str(),
                                             [protocol, i](benchmark::State& state) { run_example(state, protocol, i); });
      if (row.framing != p::Framing::kStream) continue;
      if (labels[i].serial_reads) b->Arg(64);
      b->Arg(4096);
    }
  }
}

// ---- real flight-controller logs (../shared/data/logs, when present) -------------------------
// Target: >= 100 MB/s; BM_LogCopy is the same bytes copied in the same reads, the floor that
// `cat` of the file would give.

const Bytes& real_log(const char* name) {
  static std::vector<std::pair<std::string, Bytes>> logs;
  for (const auto& [n, b] : logs)
    if (n == name) return b;
  Bytes b;
  if (std::FILE* f = std::fopen((std::string(IMUCAL_SOURCE_DIR "/../shared/data/logs/") + name).c_str(), "rb")) {
    std::uint8_t buffer[65536];
    std::size_t n;
    while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) b.insert(b.end(), buffer, buffer + n);
    std::fclose(f);
  }
  logs.emplace_back(name, std::move(b));
  return logs.back().second;
}

void BM_UlogLog(benchmark::State& state) {
  const Bytes& log = real_log("px4_sample.ulg");
  if (log.empty()) return state.SkipWithError("px4_sample.ulg not present");
  SumSink sink;
  std::uint64_t samples = 0;
  for (auto _ : state) {
    p::UlogDecoder d;  // a log is read once: definitions and all
    for (std::size_t pos = 0; pos < log.size(); pos += 4096)
      d.feed({log.data() + pos, std::min<std::size_t>(4096, log.size() - pos)}, 0, sink);
    d.finish(sink);
    samples += d.counters().samples;
  }
  benchmark::DoNotOptimize(sink.sum_);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * log.size()));
  state.counters["samples/s"] = benchmark::Counter(static_cast<double>(samples), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_UlogLog);

void BM_DataflashLog(benchmark::State& state) {
  const Bytes& log = real_log("ardusub_small.BIN");
  if (log.empty()) return state.SkipWithError("ardusub_small.BIN not present");
  SumSink sink;
  for (auto _ : state) {
    p::DataflashDecoder d;
    for (std::size_t pos = 0; pos < log.size(); pos += 4096)
      d.feed({log.data() + pos, std::min<std::size_t>(4096, log.size() - pos)}, 0, sink);
    d.finish(sink);
  }
  benchmark::DoNotOptimize(sink.sum_);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * log.size()));
}
BENCHMARK(BM_DataflashLog);

void BM_LogCopy(benchmark::State& state) {
  const Bytes& log = real_log("px4_sample.ulg");
  if (log.empty()) return state.SkipWithError("px4_sample.ulg not present");
  Bytes out(4096);
  for (auto _ : state) {
    for (std::size_t pos = 0; pos < log.size(); pos += 4096) {
      const std::size_t n = std::min<std::size_t>(4096, log.size() - pos);
      std::memcpy(out.data(), log.data() + pos, n);
      benchmark::ClobberMemory();
    }
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * log.size()));
}
BENCHMARK(BM_LogCopy);

}  // namespace

int main(int argc, char** argv) {
  register_example_benchmarks();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
