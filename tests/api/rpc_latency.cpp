// Round-trip latency of `calibration` over the Unix socket while N clients watch both streams
// at the worker rate (200 Hz) and a publisher feeds the server as the worker does. Not a test
// (timing): prints p50/p99 per N. Usage: rpc_latency [CALLS] (default 2000).
#include <poll.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <thread>
#include <vector>

#include "api/raw_client.hpp"
#include "api/server_harness.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using imucal::test_support::RawClient;

struct Result {
  double p50_us;
  double p99_us;
  std::uint64_t notifications;
};

Result measure(int watchers, int calls) {
  imucal::test_support::ServerHarness server;
  std::vector<std::unique_ptr<RawClient>> clients;
  for (int i = 0; i < watchers; ++i) {
    clients.push_back(std::make_unique<RawClient>(server.socket_path()));
    clients.back()->call(
        R"({"jsonrpc":"2.0","id":1,"method":"watch","params":{"rate_hz":200,"streams":["calibration","sample"]}})");
  }
  std::atomic<bool> done{false};
  // The watchers read everything they are sent.
  std::thread reader([&] {
    std::vector<pollfd> fds;
    for (const auto& c : clients) fds.push_back({c->fd(), POLLIN, 0});
    char buffer[65536];
    while (!done) {
      if (::poll(fds.data(), fds.size(), 50) <= 0) continue;
      for (auto& p : fds)
        if (p.revents & POLLIN) (void)!::read(p.fd, buffer, sizeof(buffer));
    }
  });
  // The worker's publishing at 200 Hz: one calibration and one sample per tick.
  std::thread publisher([&] {
    auto next = Clock::now();
    for (int k = 0; !done; ++k) {
      next += std::chrono::milliseconds(5);
      server.publish("calibration", "imu0", imucal::test_support::fake_calibration("imu0", k));
      server.publish("sample", "imu0",
                     nlohmann::json{{"device", "imu0"}, {"t_s", k * 0.005},
                                    {"gyr_radps", {0.01, -0.02, 0.03}},
                                    {"gyr_calibrated_radps", {0.01, -0.02, 0.03}},
                                    {"acc_mps2", {0.0, 0.0, 9.81}}});
      std::this_thread::sleep_until(next);
    }
  });
  RawClient caller(server.socket_path());
  std::vector<double> latencies_us;
  for (int i = 0; i < calls; ++i) {
    const auto start = Clock::now();
    caller.call(R"({"jsonrpc":"2.0","id":7,"method":"calibration","params":{"device":"imu0"}})");
    latencies_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
  }
  done = true;
  publisher.join();
  reader.join();
  std::sort(latencies_us.begin(), latencies_us.end());
  const auto at = [&](double q) {
    return latencies_us[static_cast<std::size_t>(q * static_cast<double>(latencies_us.size() - 1))];
  };
  return {at(0.5), at(0.99), server.stats().notifications_sent};
}

}  // namespace

int main(int argc, char** argv) {
  const int calls = argc > 1 ? std::atoi(argv[1]) : 2000;
  std::printf("watchers  p50_us  p99_us  notifications\n");
  for (const int watchers : {0, 1, 10, 50}) {
    const Result r = measure(watchers, calls);
    std::printf("%8d  %6.1f  %6.1f  %llu\n", watchers, r.p50_us, r.p99_us,
                static_cast<unsigned long long>(r.notifications));
  }
  return 0;
}
