// The cheapest possible 200 Hz thread: sleeps until absolute deadlines and does nothing else,
// then prints the CPU it used. bench.py runs it next to the live daemon for the same time, as
// the floor any periodic worker at that rate pays on this machine (the kernel's timer,
// scheduler and context-switch cost per wake-up).
//   wakeup_floor RATE_HZ SECONDS  →  {"rate_hz":…,"seconds":…,"cpu_s":…,"wakeups":…}
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: wakeup_floor RATE_HZ SECONDS\n");
    return 2;
  }
  const double rate_hz = std::atof(argv[1]);
  const double seconds = std::atof(argv[2]);
  if (!(rate_hz > 0.0) || !(seconds > 0.0)) {
    std::fprintf(stderr, "wakeup_floor: RATE_HZ and SECONDS must be positive\n");
    return 2;
  }
  const auto period = std::chrono::nanoseconds(static_cast<long long>(1e9 / rate_hz));
  auto next = std::chrono::steady_clock::now();
  const auto end = next + std::chrono::nanoseconds(static_cast<long long>(seconds * 1e9));
  long long wakeups = 0;
  while (next < end) {
    next += period;
    std::this_thread::sleep_until(next);
    ++wakeups;
  }
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  const double cpu_s = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                       static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) * 1e-6;
  std::printf("{\"rate_hz\":%g,\"seconds\":%g,\"cpu_s\":%.6f,\"wakeups\":%lld}\n", rate_hz, seconds,
              cpu_s, wakeups);
  return 0;
}
