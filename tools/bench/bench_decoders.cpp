// Decoder throughput (MB/s of wire bytes) on streams our encoders write, fed in reads of a
// serial port's size (64 bytes) and of a file replay's (4096 bytes). Targets: >= 200 MB/s for
// MAVLink and WitMotion, >= 50 MB/s for CSV lines.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "io/sample_csv_writer.hpp"
#include "protocol/byte_order.hpp"
#include "protocol/can_decoder.hpp"
#include "protocol/can_encoder.hpp"
#include "protocol/candump_decoder.hpp"
#include "protocol/candump_record.hpp"
#include "protocol/csv_line_decoder.hpp"
#include "protocol/dataflash_decoder.hpp"
#include "protocol/dataflash_text_decoder.hpp"
#include "protocol/hid_decoder.hpp"
#include "protocol/hid_encoder.hpp"
#include "protocol/mavlink_decoder.hpp"
#include "protocol/mavlink_encoder.hpp"
#include "protocol/tlog_decoder.hpp"
#include "protocol/ulog_decoder.hpp"
#include "protocol/witmotion_decoder.hpp"
#include "protocol/witmotion_encoder.hpp"

namespace {

using namespace imucal;
using namespace imucal::protocol;
using Bytes = std::vector<std::uint8_t>;

constexpr int kSamples = 50'000;

// Keeps the decoded values alive so the work is not optimised away.
class SumSink final : public SampleSink {
 public:
  void on_sample(const ImuSample& s) override { sum_ += s.gyro_radps[0] + s.accel_mps2[2] + s.mag_uT[1]; }
  double sum_ = 0;
};

ImuSample sample(std::mt19937& rng, int i) {
  std::normal_distribution<double> n(0.0, 1.0);
  ImuSample s;
  s.time_ns = 1'000'000'000LL + i * 5'000'000LL;
  s.present = ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag;
  s.gyro_radps = {n(rng), n(rng), n(rng)};
  s.accel_mps2 = {n(rng), n(rng), 9.8 + n(rng)};
  s.mag_uT = {20 + n(rng), n(rng), 40 + n(rng)};
  return s;
}

void run_stream(benchmark::State& state, Decoder& decoder, const Bytes& stream) {
  const auto chunk = static_cast<std::size_t>(state.range(0));
  SumSink sink;
  for (auto _ : state) {
    for (std::size_t pos = 0; pos < stream.size(); pos += chunk) {
      decoder.feed({stream.data() + pos, std::min(chunk, stream.size() - pos)}, 0, sink);
    }
    benchmark::DoNotOptimize(sink.sum_);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * stream.size()));
  state.counters["samples/s"] = benchmark::Counter(
      static_cast<double>(decoder.counters().samples), benchmark::Counter::kIsRate);
  if (decoder.counters().checksum_errors != 0) state.SkipWithError("decoder rejected frames");
}

const Bytes& witmotion_stream() {
  static const Bytes b = [] {
    Bytes out;
    std::mt19937 rng(1);
    WitmotionEncoder enc;
    for (int i = 0; i < kSamples; ++i) enc.encode(sample(rng, i), out);
    return out;
  }();
  return b;
}

Bytes mavlink_stream(int version, int message) {
  Bytes out;
  std::mt19937 rng(2);
  MavlinkEncoderOptions o;
  o.version = version;
  MavlinkEncoder enc(o);
  for (int i = 0; i < kSamples; ++i) {
    const ImuSample s = sample(rng, i);
    if (message == 0) enc.encode_highres_imu(s, out);
    if (message == 1) enc.encode_scaled_imu(s, out);
    if (message == 2) enc.encode_raw_imu(s, out);
  }
  return out;
}

void BM_Witmotion(benchmark::State& state) {
  WitmotionDecoder d;
  run_stream(state, d, witmotion_stream());
}
BENCHMARK(BM_Witmotion)->Arg(64)->Arg(4096);

void BM_MavlinkHighresImuV2(benchmark::State& state) {
  static const Bytes b = mavlink_stream(2, 0);
  MavlinkDecoder d;
  run_stream(state, d, b);
}
BENCHMARK(BM_MavlinkHighresImuV2)->Arg(64)->Arg(4096);

void BM_MavlinkScaledImuV2(benchmark::State& state) {
  static const Bytes b = mavlink_stream(2, 1);
  MavlinkDecoder d;
  run_stream(state, d, b);
}
BENCHMARK(BM_MavlinkScaledImuV2)->Arg(64)->Arg(4096);

void BM_MavlinkRawImuV1(benchmark::State& state) {
  static const Bytes b = mavlink_stream(1, 2);
  MavlinkDecoder d;
  run_stream(state, d, b);
}
BENCHMARK(BM_MavlinkRawImuV1)->Arg(64)->Arg(4096);

void BM_Tlog(benchmark::State& state) {
  static const Bytes b = [] {
    Bytes out;
    std::mt19937 rng(3);
    MavlinkEncoder enc;
    for (int i = 0; i < kSamples; ++i) {
      std::uint8_t ts[8];
      bytes::store_u64_be(ts, 1'700'000'000'000'000ULL + static_cast<std::uint64_t>(i) * 5000);
      out.insert(out.end(), ts, ts + 8);
      enc.encode_highres_imu(sample(rng, i), out);
    }
    return out;
  }();
  TlogDecoder d;
  run_stream(state, d, b);
}
BENCHMARK(BM_Tlog)->Arg(4096);

void BM_CsvLines(benchmark::State& state) {
  static const Bytes b = [] {
    char* buf = nullptr;
    std::size_t size = 0;
    std::FILE* mem = open_memstream(&buf, &size);
    {
      io::SampleCsvWriter w(mem, "memory");
      std::mt19937 rng(4);
      for (int i = 0; i < kSamples; ++i) w.write(sample(rng, i));
      w.finish();
    }
    std::fclose(mem);
    Bytes out(buf, buf + size);
    std::free(buf);
    return out;
  }();
  // The header line arrives once; benchmark the rows with the map already known.
  CsvLineOptions o;
  o.header = std::string(io::SampleCsvWriter::kHeader);
  CsvLineDecoder d(o);
  const auto first_row = static_cast<std::size_t>(std::find(b.begin(), b.end(), '\n') - b.begin()) + 1;
  const Bytes rows(b.begin() + static_cast<std::ptrdiff_t>(first_row), b.end());
  run_stream(state, d, rows);
}
BENCHMARK(BM_CsvLines)->Arg(64)->Arg(4096);

void BM_Candump(benchmark::State& state) {
  static const CanLayout layout = CanLayout::load("bosch-mm7");
  static const Bytes b = [] {
    std::string log;
    std::mt19937 rng(5);
    CanEncoder enc(layout);
    for (int i = 0; i < kSamples / 5; ++i) {
      std::vector<CanFdFrame> frames;
      ImuSample s = sample(rng, i);
      s.accel_mps2 = {0.1, 0.2, 9.8};
      enc.encode(s, static_cast<std::uint32_t>(i & 0xF), frames);
      for (const auto& f : frames) {
        CandumpRecord r;
        r.time_ns = s.time_ns;
        std::strcpy(r.interface, "can0");
        r.frame = f;
        log += format_candump_line(r) + "\n";
      }
    }
    return Bytes(log.begin(), log.end());
  }();
  CandumpDecoder d(layout);
  run_stream(state, d, b);
}
BENCHMARK(BM_Candump)->Arg(4096);

void BM_HidDualSense(benchmark::State& state) {
  static const HidLayout layout = HidLayout::load("dualsense");
  std::vector<Bytes> reports;
  std::mt19937 rng(6);
  HidEncoder enc(layout);
  for (int i = 0; i < 1000; ++i) reports.push_back(enc.encode(sample(rng, i), i * 4'000'000LL));
  HidDecoder d(layout);
  SumSink sink;
  std::int64_t t = 0;
  for (auto _ : state) {
    for (const auto& r : reports) d.feed(r, t += 4'000'000, sink);
  }
  benchmark::DoNotOptimize(sink.sum_);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * reports.size()));
}
BENCHMARK(BM_HidDualSense);

void BM_CanMm7(benchmark::State& state) {
  static const CanLayout layout = CanLayout::load("bosch-mm7");
  std::vector<CanFdFrame> frames;
  std::mt19937 rng(7);
  CanEncoder enc(layout);
  for (int i = 0; i < 1000; ++i) {
    ImuSample s = sample(rng, i);
    s.accel_mps2 = {0.1, 0.2, 9.8};
    enc.encode(s, static_cast<std::uint32_t>(i & 0xF), frames);
  }
  CanDecoder d(layout);
  SumSink sink;
  for (auto _ : state) {
    for (const auto& f : frames) d.feed_frame(f, 0, sink);
  }
  benchmark::DoNotOptimize(sink.sum_);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * frames.size()));
}
BENCHMARK(BM_CanMm7);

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
    UlogDecoder d;  // a log is read once: definitions and all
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
    DataflashDecoder d;
    for (std::size_t pos = 0; pos < log.size(); pos += 4096)
      d.feed({log.data() + pos, std::min<std::size_t>(4096, log.size() - pos)}, 0, sink);
    d.finish(sink);
  }
  benchmark::DoNotOptimize(sink.sum_);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * log.size()));
}
BENCHMARK(BM_DataflashLog);

// A DataFlash text log: IMU lines and a MAG line every fourth, floats printed with %.9g.
const Bytes& dataflash_text_stream() {
  static const Bytes b = [] {
    std::string s =
        "FMT, 128, 89, FMT, BBnNZ, Type,Length,Name,Format,Columns\n"
        "FMT, 162, 40, IMU, QBffffffcB, TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ,T,GH\n"
        "FMT, 117, 19, MAG, QBhhhB, TimeUS,I,MagX,MagY,MagZ,Health\n";
    std::mt19937 rng(6);
    char line[256];
    for (int i = 0; i < kSamples; ++i) {
      const ImuSample x = sample(rng, i);
      const auto t_us = static_cast<long long>(x.time_ns / 1000);
      std::snprintf(line, sizeof line, "IMU, %lld, 0, %.9g, %.9g, %.9g, %.9g, %.9g, %.9g, 41.25, 1\n",
                    t_us, x.gyro_radps[0], x.gyro_radps[1], x.gyro_radps[2], x.accel_mps2[0],
                    x.accel_mps2[1], x.accel_mps2[2]);
      s += line;
      if (i % 4 == 0) {
        std::snprintf(line, sizeof line, "MAG, %lld, 0, %d, %d, %d, 1\n", t_us,
                      static_cast<int>(x.mag_uT[0] * 10), static_cast<int>(x.mag_uT[1] * 10),
                      static_cast<int>(x.mag_uT[2] * 10));
        s += line;
      }
    }
    return Bytes(s.begin(), s.end());
  }();
  return b;
}

void BM_DataflashText(benchmark::State& state) {
  DataflashTextDecoder d;
  run_stream(state, d, dataflash_text_stream());
}
BENCHMARK(BM_DataflashText)->Arg(4096);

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

BENCHMARK_MAIN();
