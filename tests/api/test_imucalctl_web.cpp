// `imucalctl web` over real sockets against the server with the fake handler: the view's files,
// the event stream that relays calibrations, and what it refuses. (The page itself is tested
// in a browser: tests/web.)
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <filesystem>
#include <thread>

#include "fake_rpc_handler.hpp"
#include "imucalctl_process.hpp"
#include "server_harness.hpp"

namespace {

using imucal::test_support::Process;
using imucal::test_support::ServerHarness;

// A view directory with a page of known content.
std::string make_root() {
  const std::string dir = std::filesystem::temp_directory_path() / ("imucal-web-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/index.html") << "<!doctype html><title>view</title>";
  std::ofstream(dir + "/app.js") << "console.log(1);";
  std::ofstream(dir + "/secret.txt") << "not a file of the view";
  return dir;
}

int port_of(const std::string& out) {
  const auto at = out.find("http://127.0.0.1:");
  return at == std::string::npos ? -1 : std::atoi(out.c_str() + at + 17);
}

int connect_to(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Sends `request` and reads until the server closes or `until` appears (at most 5 s).
std::string http_exchange(int port, const std::string& request, const std::string& until = {}) {
  const int fd = connect_to(port);
  if (fd < 0) return "";
  ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  std::string reply;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (std::chrono::steady_clock::now() < deadline) {
    if (!until.empty() && reply.find(until) != std::string::npos) break;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    char buffer[4096];
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) break;
    reply.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return reply;
}

}  // namespace

TEST(imucalctl_web, serves_the_view_and_relays_each_calibration) {
  // GIVEN imucalctl web on a free loopback port, on a daemon with two devices
  ServerHarness server;
  const std::string root = make_root();
  Process web({"--socket", server.socket_path(), "web", "--listen", "127.0.0.1:0", "--root", root});
  web.read_until("imucalctl web: http://127.0.0.1:");
  const int port = port_of(web.out);
  ASSERT_GT(port, 0) << web.out << web.err;

  // WHEN the page is asked for, THEN it comes with its type and the security headers
  const std::string page = http_exchange(port, "GET / HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(page.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << page;
  EXPECT_NE(page.find("Content-Type: text/html"), std::string::npos) << page;
  EXPECT_NE(page.find("Content-Security-Policy: default-src 'self'"), std::string::npos);
  EXPECT_NE(page.find("<title>view</title>"), std::string::npos);
  // AND nothing but the view's own files is served, nor anything but GET
  EXPECT_EQ(http_exchange(port, "GET /secret.txt HTTP/1.1\r\n\r\n").rfind("HTTP/1.1 404", 0), 0u);
  EXPECT_EQ(http_exchange(port, "GET /../../etc/passwd HTTP/1.1\r\n\r\n").rfind("HTTP/1.1 404", 0), 0u);
  EXPECT_EQ(http_exchange(port, "POST / HTTP/1.1\r\nContent-Length: 0\r\n\r\n").rfind("HTTP/1.1 405", 0), 0u);
  EXPECT_EQ(http_exchange(port, "GET /" + std::string(9000, 'a')).rfind("HTTP/1.1 431", 0), 0u);

  // WHEN the daemon publishes calibrations while a browser follows /events
  std::atomic<bool> done{false};
  std::thread publisher([&] {
    for (int k = 0; !done; ++k) {
      server.publish("calibration", "imu1", imucal::test_support::fake_calibration("imu1", k));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  const std::string events = http_exchange(port, "GET /events HTTP/1.1\r\n\r\n", "\"device\":\"imu1\"");
  done = true;
  publisher.join();
  // THEN they arrive as Server-Sent Events, the calibration object as the event's data
  EXPECT_NE(events.find("Content-Type: text/event-stream"), std::string::npos) << events;
  EXPECT_NE(events.find("event: calibration\ndata: {"), std::string::npos) << events;
  EXPECT_NE(events.find("\"device\":\"imu1\""), std::string::npos) << events;
  // AND a browser that connects later first gets where the device stands
  const std::string later = http_exchange(port, "GET /events HTTP/1.1\r\n\r\n", "\"device\":\"imu1\"");
  EXPECT_NE(later.find("\"device\":\"imu1\""), std::string::npos) << later;

  web.signal(SIGINT);
  EXPECT_EQ(web.finish(), 0) << web.err;
  std::filesystem::remove_all(root);
}

TEST(imucalctl_web, a_bad_listen_address_or_root_is_a_usage_error) {
  ServerHarness server;
  for (const char* listen : {"0.0.0.0", "example.org:80", "127.0.0.1:70000"}) {
    Process p({"--socket", server.socket_path(), "web", "--listen", listen});
    EXPECT_EQ(p.finish(), 2) << listen << ": " << p.err;
    EXPECT_NE(p.err.find("--listen"), std::string::npos) << p.err;
  }
  Process p({"--socket", server.socket_path(), "web", "--root", "/nonexistent"});
  EXPECT_EQ(p.finish(), 2) << p.err;
  EXPECT_NE(p.err.find("--root"), std::string::npos) << p.err;
  Process listen_elsewhere({"--socket", server.socket_path(), "status", "--listen", "127.0.0.1:1"});
  EXPECT_EQ(listen_elsewhere.finish(), 2);
}
