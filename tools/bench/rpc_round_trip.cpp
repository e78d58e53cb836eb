// Round-trip latency of one JSON-RPC request over a Unix stream socket, as a client written
// to cost as little as possible sees it: blocking write of the request line, blocking reads
// until the reply line, one steady_clock reading either side. bench.py runs it against imucald
// and against tools/bench/echo_floor, so the difference is the daemon's own time.
//   rpc_round_trip SOCKET_PATH CALLS REQUEST_LINE
// prints {"calls":N,"p50_us":..,"p99_us":..,"max_us":..,"reply_bytes":..}. Lines without an
// "id" (notifications) are skipped; exits 1 if the server closes or answers with an error.
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

bool write_all(int fd, const std::string& bytes) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + sent, bytes.size() - sent);
    if (n <= 0) return false;
    sent += static_cast<std::size_t>(n);
  }
  return true;
}

// Reads lines into `line` until one that carries an "id" (a reply, not a notification).
bool read_reply(int fd, std::string& pending, std::string& line) {
  char buffer[65536];
  for (;;) {
    const std::size_t end = pending.find('\n');
    if (end != std::string::npos) {
      line.assign(pending, 0, end + 1);
      pending.erase(0, end + 1);
      if (line.find("\"id\"") != std::string::npos) return true;
      continue;
    }
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n <= 0) return false;
    pending.append(buffer, static_cast<std::size_t>(n));
  }
}

double percentile_us(std::vector<double> values_us, double p) {
  std::sort(values_us.begin(), values_us.end());
  const auto k = static_cast<std::size_t>(p / 100.0 * static_cast<double>(values_us.size() - 1) + 0.5);
  return values_us[std::min(k, values_us.size() - 1)];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4 || std::atol(argv[2]) <= 0) {
    std::fprintf(stderr, "usage: rpc_round_trip SOCKET_PATH CALLS REQUEST_LINE\n");
    return 2;
  }
  const auto calls = static_cast<std::size_t>(std::atol(argv[2]));
  const std::string request = std::string(argv[3]) + "\n";
  sockaddr_un address{};
  if (std::strlen(argv[1]) >= sizeof address.sun_path) {
    std::fprintf(stderr, "rpc_round_trip: socket path too long\n");
    return 2;
  }
  address.sun_family = AF_UNIX;
  std::strcpy(address.sun_path, argv[1]);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  if (fd < 0 || ::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    std::perror("rpc_round_trip: connect");
    return 1;
  }
  std::vector<double> latencies_us;
  latencies_us.reserve(calls);
  std::string pending, line;
  for (std::size_t i = 0; i < calls; ++i) {
    const Clock::time_point start = Clock::now();
    if (!write_all(fd, request) || !read_reply(fd, pending, line)) {
      std::fprintf(stderr, "rpc_round_trip: the server closed the connection\n");
      return 1;
    }
    latencies_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
    if (line.find("\"error\"") != std::string::npos) {
      std::fprintf(stderr, "rpc_round_trip: error reply: %s", line.c_str());
      return 1;
    }
  }
  ::close(fd);
  std::printf("{\"calls\":%zu,\"p50_us\":%.1f,\"p99_us\":%.1f,\"max_us\":%.1f,\"reply_bytes\":%zu}\n",
              calls, percentile_us(latencies_us, 50), percentile_us(latencies_us, 99),
              *std::max_element(latencies_us.begin(), latencies_us.end()), line.size());
  return 0;
}
