// The pieces between the decoder and the socket: one sample through the SPSC ring (push then
// pop, one thread, so the figure is the ring's own cost), and serialising the calibration
// object that every `calibration` reply and notification carries, and a whole `calibration`
// request line through the server's dispatcher (parse, validate, call, reply line).
#include <benchmark/benchmark.h>

#include <nlohmann/json.hpp>

#include "api/rpc_handler.hpp"
#include "imucal/filter/calibration.hpp"
#include "pipeline/sample_ring.hpp"
#include "pipeline/triple_buffer.hpp"
#include "request_dispatcher.hpp"

namespace {

using namespace imucal;

void BM_RingPushPop(benchmark::State& state) {
  SampleRing ring(4096);
  ImuSample sample;
  sample.present = ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag;
  double sum = 0.0;
  for (auto _ : state) {
    sample.time_ns += 5'000'000;
    ring.try_push(sample);
    ring.drain([&](const ImuSample& s) { sum += static_cast<double>(s.time_ns); });
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RingPushPop);

// A batch of 200 pushes then one drain: one worker tick of a 40 kHz device at 200 Hz.
void BM_RingBatch200(benchmark::State& state) {
  SampleRing ring(4096);
  ImuSample sample;
  double sum = 0.0;
  for (auto _ : state) {
    for (int i = 0; i < 200; ++i) {
      sample.time_ns += 1'000'000;
      ring.try_push(sample);
    }
    ring.drain([&](const ImuSample& s) { sum += static_cast<double>(s.time_ns); });
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations() * 200);
}
BENCHMARK(BM_RingBatch200);

filter::Calibration example_calibration() {
  filter::Calibration c;
  c.device = "imu0";
  c.matrix.diagonal() << 1.0213, 0.9871, 1.0402;
  c.bias_radps << 0.0121, -0.0203, 0.0049;
  c.scale_sigma << 2.1e-4, 1.7e-4, 3.3e-4;
  c.bias_sigma_radps << 4.1e-5, 3.9e-5, 5.2e-5;
  c.observable = {true, true, true};
  c.converged = true;
  c.samples = 80000;
  c.updates = 1200;
  c.time_s = 400.0;
  return c;
}

void BM_CalibrationToJsonText(benchmark::State& state) {
  const filter::Calibration c = example_calibration();
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string text = filter::to_json_text(c);
    bytes += text.size();
    benchmark::DoNotOptimize(text.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
}
BENCHMARK(BM_CalibrationToJsonText);

// The daemon's `calibration` answer, without the device manager around it.
class CalibrationHandler final : public api::RpcHandler {
 public:
  nlohmann::json call(std::string_view, const nlohmann::json&) override { return nullptr; }
  std::optional<std::string> call_text(std::string_view method, const nlohmann::json&) override {
    if (method != "calibration") return std::nullopt;
    return filter::to_json_text(calibration_);
  }
  bool has_device(std::string_view device) const override { return device == "imu0"; }

 private:
  filter::Calibration calibration_ = example_calibration();
};

void BM_CalibrationRequestLine(benchmark::State& state) {
  CalibrationHandler handler;
  const api::ServerOptions options;
  api::ServerCounters counters;
  api::RequestDispatcher dispatcher(handler, options, counters);
  api::WatchSubscription subscription;
  const std::string line =
      R"({"jsonrpc": "2.0", "id": 17, "method": "calibration", "params": {"device": "imu0"}})";
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string reply = dispatcher.handle_line(line, subscription).now;
    bytes += reply.size();
    benchmark::DoNotOptimize(reply.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
}
BENCHMARK(BM_CalibrationRequestLine);

void BM_TripleBufferPublishTake(benchmark::State& state) {
  TripleBuffer<filter::Calibration> buffer;
  buffer.fill(example_calibration());
  for (auto _ : state) {
    buffer.write_slot().samples += 1;
    buffer.publish();
    benchmark::DoNotOptimize(buffer.take());
    benchmark::DoNotOptimize(buffer.out().samples);
  }
}
BENCHMARK(BM_TripleBufferPublishTake);

}  // namespace

BENCHMARK_MAIN();
