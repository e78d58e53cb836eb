// The cheapest possible request/reply server on a Unix stream socket: for every line it reads
// it writes back the same JSON-RPC result line of REPLY_BYTES bytes ({"id":1,"result":"xx…"}),
// with no parsing and no other work. bench.py
// times the same client against it and against imucald's `calibration`, so the socket
// latency figures come with the floor that the kernel, the scheduler and the client itself
// cost on this machine, now.
//   echo_floor SOCKET_PATH REPLY_BYTES   (serves connections one after another until killed)
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

void serve(int connection, const std::string& reply) {
  char buffer[65536];
  for (;;) {
    const ssize_t n = ::read(connection, buffer, sizeof buffer);
    if (n <= 0) return;
    for (ssize_t i = 0; i < n; ++i) {
      if (buffer[i] != '\n') continue;
      std::size_t sent = 0;
      while (sent < reply.size()) {
        const ssize_t w = ::write(connection, reply.data() + sent, reply.size() - sent);
        if (w <= 0) return;
        sent += static_cast<std::size_t>(w);
      }
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: echo_floor SOCKET_PATH REPLY_BYTES\n");
    return 2;
  }
  const long reply_bytes = std::atol(argv[2]);
  const std::string head = "{\"id\":1,\"result\":\"", tail = "\"}\n";
  sockaddr_un address{};
  if (reply_bytes < static_cast<long>(head.size() + tail.size()) ||
      std::strlen(argv[1]) >= sizeof address.sun_path) {
    std::fprintf(stderr, "echo_floor: REPLY_BYTES must be at least %zu and SOCKET_PATH short\n",
                 head.size() + tail.size());
    return 2;
  }
  const std::string reply =
      head + std::string(static_cast<std::size_t>(reply_bytes) - head.size() - tail.size(), 'x') +
      tail;
  const int listener = ::socket(AF_UNIX, SOCK_STREAM, 0);
  address.sun_family = AF_UNIX;
  std::strcpy(address.sun_path, argv[1]);
  ::unlink(argv[1]);
  if (listener < 0 || ::bind(listener, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 ||
      ::listen(listener, 4) != 0) {
    std::perror("echo_floor");
    return 1;
  }
  for (;;) {
    const int connection = ::accept(listener, nullptr, nullptr);
    if (connection < 0) continue;
    serve(connection, reply);
    ::close(connection);
  }
}
