// The JSON-RPC server (docs/contracts.md §4) against a fake handler over a Unix socket, driven by a raw
// POSIX client: error codes, framing, limits, watch pacing and slow clients.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>
#include <system_error>
#include <thread>

#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include "imucal/core/error.hpp"
#include "raw_client.hpp"
#include "server_harness.hpp"

namespace {

using imucal::api::ServerOptions;
using imucal::test_support::RawClient;
using imucal::test_support::ServerHarness;
using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr const char* kVersion = R"({"jsonrpc":"2.0","id":99,"method":"version"})";

int error_code(const Json& reply) { return reply.at("error").at("code").get<int>(); }

void expect_usable(RawClient& client) {
  const Json reply = client.call(kVersion);
  EXPECT_EQ(reply.at("id"), 99);
  EXPECT_EQ(reply.at("result").at("name"), "imucald");
}

// Waits (generously) for a condition the server reaches asynchronously.
template <typename F>
bool eventually(F condition) {
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  while (Clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return condition();
}

}  // namespace

TEST(rpc_server, every_error_code_leaves_the_connection_usable) {
  ServerHarness server;
  RawClient client(server.socket_path());
  struct Case {
    std::string request;
    int code;
    Json id;
  };
  const Case cases[] = {
      {R"({"jsonrpc":"2.0","id":1,"method":"version")", -32700, nullptr},
      {"\xff\xfe", -32700, nullptr},
      {R"({"jsonrpc":"2.0","id":1,"method":"ver\xffsion"})", -32700, nullptr},
      {"42", -32600, nullptr},
      {R"({"jsonrpc":"1.0","id":2,"method":"version"})", -32600, 2},
      {R"({"id":3,"method":"version"})", -32600, 3},
      {R"({"jsonrpc":"2.0","id":{"a":1},"method":"version"})", -32600, nullptr},
      {R"({"jsonrpc":"2.0","id":[4],"method":"version"})", -32600, nullptr},
      {R"({"jsonrpc":"2.0","id":5,"method":7})", -32600, 5},
      {R"({"jsonrpc":"2.0","id":6})", -32600, 6},
      {R"({"jsonrpc":"2.0","id":7,"method":"no_such_method"})", -32601, 7},
      {R"({"jsonrpc":"2.0","id":8,"method":"version","params":"x"})", -32602, 8},
      {R"({"jsonrpc":"2.0","id":9,"method":"reset","params":{}})", -32602, 9},
      {R"({"jsonrpc":"2.0","id":10,"method":"watch","params":{"rate_hz":-1}})", -32602, 10},
      {R"({"jsonrpc":"2.0","id":11,"method":"watch","params":{"rate_hz":"fast"}})", -32602, 11},
      // below the slowest watch (0.01 Hz): a period of 1e10 s would not fit the clock
      {R"({"jsonrpc":"2.0","id":11,"method":"watch","params":{"rate_hz":1e-10}})", -32602, 11},
      {R"({"jsonrpc":"2.0","id":12,"method":"watch","params":{"streams":["bogus"]}})", -32602, 12},
      {R"({"jsonrpc":"2.0","id":13,"method":"watch","params":{"streams":[]}})", -32602, 13},
      {R"({"jsonrpc":"2.0","id":14,"method":"watch","params":{"colour":"red"}})", -32602, 14},
      {R"({"jsonrpc":"2.0","id":15,"method":"watch","params":{"device":"nope"}})", -32000, 15},
      {R"({"jsonrpc":"2.0","id":"s","method":"calibration","params":{"device":"nope"}})", -32000, "s"},
      {R"({"jsonrpc":"2.0","id":16,"method":"explode"})", -32603, 16},
      {"[]", -32600, nullptr},
      {std::string(100, '[') + std::string(100, ']'), -32600, nullptr},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.request);
    const Json reply = client.call(c.request);
    EXPECT_EQ(reply.at("jsonrpc"), "2.0");
    EXPECT_EQ(error_code(reply), c.code);
    EXPECT_EQ(reply.at("id"), c.id);
    EXPECT_TRUE(reply.at("error").at("message").is_string());
    expect_usable(client);
  }
  EXPECT_EQ(server.stats().errors, std::size(cases));
}

TEST(rpc_server, valid_requests_reach_the_handler_with_their_id) {
  ServerHarness server;
  RawClient client(server.socket_path());
  const Json reply =
      client.call(R"({"jsonrpc":"2.0","id":"abc","method":"calibration","params":{"device":"imu1"}})");
  EXPECT_EQ(reply.at("id"), "abc");
  EXPECT_EQ(reply.at("result").at("device"), "imu1");
  const Json all = client.call(R"({"jsonrpc":"2.0","id":null,"method":"calibration"})");
  EXPECT_TRUE(all.at("id").is_null());
  EXPECT_EQ(all.at("result").size(), 2u);
  EXPECT_EQ(client.call(R"({"jsonrpc":"2.0","id":1.5,"method":"version"})").at("id"), 1.5);
}

TEST(rpc_server, notifications_get_no_reply_even_when_they_fail) {
  ServerHarness server;
  RawClient client(server.socket_path());
  ASSERT_TRUE(client.send(R"({"jsonrpc":"2.0","method":"version"})"
                          "\n"
                          R"({"jsonrpc":"2.0","method":"no_such_method"})"
                          "\n"
                          "\n"));
  // THEN the first line to arrive answers the request after them
  expect_usable(client);
  EXPECT_EQ(server.stats().requests, 3u);
}

TEST(rpc_server, request_split_byte_by_byte_is_reassembled) {
  ServerHarness server;
  RawClient client(server.socket_path());
  const std::string request = std::string(kVersion) + "\r\n";
  for (char c : request) {
    ASSERT_TRUE(client.send(std::string(1, c)));
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  const Json reply = client.read_json();
  EXPECT_EQ(reply.at("id"), 99);
  EXPECT_TRUE(reply.contains("result"));
}

TEST(rpc_server, two_requests_in_one_write_get_two_replies_in_order) {
  ServerHarness server;
  RawClient client(server.socket_path());
  ASSERT_TRUE(client.send(R"({"jsonrpc":"2.0","id":1,"method":"version"})"
                          "\n"
                          R"({"jsonrpc":"2.0","id":2,"method":"devices"})"
                          "\n"));
  EXPECT_EQ(client.read_json().at("id"), 1);
  const Json second = client.read_json();
  EXPECT_EQ(second.at("id"), 2);
  EXPECT_EQ(second.at("result").at(0).at("path"), "/dev/ttyUSB0");
}

TEST(rpc_server, a_batch_gets_one_array_of_the_replies_due) {
  ServerHarness server;
  RawClient client(server.socket_path());
  const Json replies = client.call(R"([{"jsonrpc":"2.0","id":1,"method":"version"},)"
                                   R"({"jsonrpc":"2.0","method":"version"},)"
                                   R"({"jsonrpc":"2.0","id":2,"method":"nope"}, 5])");
  ASSERT_TRUE(replies.is_array());
  ASSERT_EQ(replies.size(), 3u);
  EXPECT_EQ(replies[0].at("id"), 1);
  EXPECT_EQ(error_code(replies[1]), -32601);
  EXPECT_EQ(error_code(replies[2]), -32600);
  // A batch of notifications only: nothing comes back.
  ASSERT_TRUE(client.send(R"([{"jsonrpc":"2.0","method":"version"}])"
                          "\n"));
  expect_usable(client);
}

TEST(rpc_server, a_batch_of_more_than_64_requests_is_refused_whole) {
  ServerHarness server;
  RawClient client(server.socket_path());
  const auto batch = [](int n) {
    std::string line = "[";
    for (int k = 0; k < n; ++k)
      line += std::string(k ? "," : "") + R"({"jsonrpc":"2.0","id":)" + std::to_string(k) + R"(,"method":"version"})";
    return line + "]";
  };
  // GIVEN 64 requests in one batch, THEN 64 replies
  const Json full = client.call(batch(64));
  ASSERT_TRUE(full.is_array());
  EXPECT_EQ(full.size(), 64u);
  // GIVEN 65, THEN one error and no reply to any of them, on a connection that stays usable
  const Json refused = client.call(batch(65));
  ASSERT_TRUE(refused.is_object()) << refused.dump().substr(0, 200);
  EXPECT_EQ(error_code(refused), -32600);
  expect_usable(client);
}

TEST(rpc_server, a_line_at_the_limit_is_served) {
  ServerOptions options;
  options.max_request_bytes = 1000;
  ServerHarness server(options);
  RawClient client(server.socket_path());
  std::string request = R"({"jsonrpc":"2.0","id":1,"method":"version","params":{"pad":""}})";
  request.insert(request.size() - 3, std::string(options.max_request_bytes - request.size(), 'x'));
  ASSERT_EQ(request.size(), options.max_request_bytes);
  EXPECT_TRUE(client.call(request + "\r").contains("result"));
  EXPECT_EQ(server.stats().disconnected_oversize, 0u);
}

TEST(rpc_server, an_oversize_line_closes_only_that_connection) {
  ServerHarness server;
  RawClient bystander(server.socket_path());
  RawClient offender(server.socket_path());
  expect_usable(bystander);
  // WHEN one client sends a 70 KiB line
  const std::string padding(70 * 1024, 'x');
  offender.send(R"({"jsonrpc":"2.0","id":1,"method":"version","params":{"pad":")" + padding +
                "\"}}\n");
  // THEN it gets an error reply and its connection is closed
  const Json reply = offender.read_json();
  EXPECT_EQ(error_code(reply), -32600);
  EXPECT_TRUE(offender.closed_by_peer());
  EXPECT_EQ(server.stats().disconnected_oversize, 1u);
  // AND the other client carries on, as do new ones
  expect_usable(bystander);
  RawClient newcomer(server.socket_path());
  expect_usable(newcomer);
}

TEST(rpc_server, an_oversize_line_without_lf_closes_the_connection) {
  ServerHarness server;
  RawClient offender(server.socket_path());
  offender.send(std::string(70 * 1024, ' '));
  EXPECT_EQ(error_code(offender.read_json()), -32600);
  EXPECT_TRUE(offender.closed_by_peer());
}

TEST(rpc_server, clients_over_the_limit_are_refused_with_an_error_line) {
  ServerOptions options;
  options.max_clients = 2;
  ServerHarness server(options);
  RawClient first(server.socket_path());
  auto second = std::make_unique<RawClient>(server.socket_path());
  expect_usable(first);
  expect_usable(*second);
  // WHEN a third client connects
  RawClient third(server.socket_path());
  // THEN it receives one error line and the connection closes
  const Json refusal = third.read_json();
  EXPECT_EQ(error_code(refusal), -32001);
  EXPECT_TRUE(refusal.at("id").is_null());
  EXPECT_TRUE(third.closed_by_peer());
  EXPECT_EQ(server.stats().refused_full, 1u);
  expect_usable(first);
  // AND once a client leaves there is room again
  second.reset();
  ASSERT_TRUE(eventually([&] { return server.stats().clients == 1; }));
  RawClient fourth(server.socket_path());
  expect_usable(fourth);
}

TEST(rpc_server, at_the_limit_the_longest_idle_client_yields_its_place) {
  // GIVEN a server for two clients, one of them idle, the other watching
  ServerOptions options;
  options.max_clients = 2;
  options.idle_yield = std::chrono::milliseconds(200);
  ServerHarness server(options);
  RawClient idle(server.socket_path());
  expect_usable(idle);
  RawClient watcher(server.socket_path());
  const Json watching = watcher.call(R"({"jsonrpc":"2.0","id":1,"method":"watch"})");
  ASSERT_TRUE(watching.contains("result")) << watching.dump();
  // WHEN a third client connects once the idle one has been idle for longer than idle_yield
  // (a client active within idle_yield keeps its place: clients_over_the_limit_are_refused…)
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  RawClient late(server.socket_path());
  // THEN the idle one is closed and the new one served; the watcher is left alone
  expect_usable(late);
  EXPECT_TRUE(idle.closed_by_peer());
  EXPECT_FALSE(watcher.closed_by_peer(100));
  EXPECT_EQ(server.stats().closed_idle, 1u);
  EXPECT_EQ(server.stats().refused_full, 0u);
}

TEST(rpc_server, a_flood_of_refused_clients_logs_one_line) {
  // GIVEN a full server, and the log captured
  auto captured = std::make_shared<std::ostringstream>();
  auto logger = std::make_shared<spdlog::logger>("captured", std::make_shared<spdlog::sinks::ostream_sink_mt>(*captured));
  const auto previous = spdlog::default_logger();
  spdlog::set_default_logger(logger);
  ServerOptions options;
  options.max_clients = 1;
  {
    ServerHarness server(options);
    RawClient first(server.socket_path());
    expect_usable(first);
    // WHEN 50 more clients connect, one after the other
    for (int k = 0; k < 50; ++k) {
      RawClient refused(server.socket_path());
      EXPECT_EQ(error_code(refused.read_json()), -32001);
    }
    // THEN every one is refused and counted, and the log holds one line for them (the next
    // would come 30 s later, with the count of those suppressed)
    EXPECT_EQ(server.stats().refused_full, 50u);
  }
  spdlog::set_default_logger(previous);
  const std::string log = captured->str();
  std::size_t lines = 0;
  for (std::size_t at = log.find("refusing a client"); at != std::string::npos; at = log.find("refusing a client", at + 1))
    ++lines;
  EXPECT_EQ(lines, 1u) << log;
}

TEST(rpc_server, a_client_half_closing_after_its_request_still_gets_the_reply) {
  ServerHarness server;
  RawClient client(server.socket_path());
  ASSERT_TRUE(client.send(kVersion));  // no LF: end of stream ends the line
  ::shutdown(client.fd(), SHUT_WR);
  EXPECT_EQ(client.read_json().at("id"), 99);
  EXPECT_TRUE(client.closed_by_peer());
}

TEST(rpc_server, watch_delivers_at_most_rate_hz_and_the_latest_value_wins) {
  ServerHarness server;
  RawClient watcher(server.socket_path());
  constexpr double kRateHz = 20.0;
  const Json reply = watcher.call(
      R"({"jsonrpc":"2.0","id":1,"method":"watch","params":{"device":"imu0","rate_hz":20}})");
  EXPECT_EQ(reply.at("result"), Json({{"watching", true}}));
  // WHEN the worker publishes a numbered sequence at about 500 Hz for imu0 and imu1, and
  // samples (not asked for)
  constexpr int kPublishes = 150;
  const auto start = Clock::now();
  for (int k = 0; k < kPublishes; ++k) {
    server.publish("calibration", "imu0", imucal::test_support::fake_calibration("imu0", k));
    server.publish("calibration", "imu1", imucal::test_support::fake_calibration("imu1", k));
    server.publish("sample", "imu0", Json{{"device", "imu0"}, {"t_s", k}});
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  // THEN notifications come for imu0's calibration only, in order, ending with the last value
  int delivered = 0;
  double last = -1.0;
  while (last < kPublishes - 1) {
    const Json n = watcher.read_json();
    ASSERT_EQ(n.at("jsonrpc"), "2.0");
    ASSERT_FALSE(n.contains("id"));
    ASSERT_EQ(n.at("method"), "calibration");
    ASSERT_EQ(n.at("params").at("device"), "imu0");
    const double t = n.at("params").at("time_s").get<double>();
    ASSERT_GT(t, last);
    last = t;
    ++delivered;
  }
  const double elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();
  // AND no more than the rate allows over the time it took (the pacing bound)
  EXPECT_LE(delivered, std::floor(elapsed_s * kRateHz) + 1) << "over " << elapsed_s << " s";
  // (publishing ran for at least 0.3 s, so a pacing that dropped everything after the first
  // value would fail the ordering loop above; one that passed all through would fail here)
  EXPECT_GE(delivered, 2);
}

TEST(rpc_server, watch_rate_is_clamped_to_the_worker_rate) {
  ServerOptions options;
  options.max_watch_rate_hz = 25.0;
  ServerHarness server(options);
  RawClient watcher(server.socket_path());
  watcher.call(
      R"({"jsonrpc":"2.0","id":1,"method":"watch","params":{"rate_hz":100000,"streams":["sample"]}})");
  constexpr int kPublishes = 100;
  const auto start = Clock::now();
  for (int k = 0; k < kPublishes; ++k) {
    server.publish("sample", "imu1", Json{{"device", "imu1"}, {"t_s", k}});
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  int delivered = 0;
  for (double last = -1; last < kPublishes - 1; ++delivered)
    last = watcher.read_json().at("params").at("t_s").get<double>();
  const double elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();
  EXPECT_LE(delivered, std::floor(elapsed_s * options.max_watch_rate_hz) + 1);
}

TEST(rpc_server, unwatch_stops_the_notifications) {
  ServerHarness server;
  RawClient watcher(server.socket_path());
  watcher.call(R"({"jsonrpc":"2.0","id":1,"method":"watch"})");
  server.publish("calibration", "imu0", imucal::test_support::fake_calibration("imu0"));
  EXPECT_EQ(watcher.read_json().at("method"), "calibration");
  // a second value inside the period is held...
  server.publish("calibration", "imu0", imucal::test_support::fake_calibration("imu0"));
  // ...and unwatch discards it
  EXPECT_EQ(watcher.call(R"({"jsonrpc":"2.0","id":2,"method":"unwatch"})").at("result"),
            Json({{"watching", false}}));
  server.publish("calibration", "imu0", imucal::test_support::fake_calibration("imu0"));
  std::this_thread::sleep_for(std::chrono::milliseconds(150));  // past the 10 Hz period
  expect_usable(watcher);  // the next line is the reply, not a notification
}

TEST(rpc_server, a_client_that_never_reads_is_disconnected_without_stalling_others) {
  ServerOptions options;
  options.stall_timeout = std::chrono::milliseconds(300);
  options.max_queued_messages = 16;
  ServerHarness server(options);
  RawClient stalled(server.socket_path(), 4096);
  RawClient reader(server.socket_path());
  const char* kWatchAll =
      R"({"jsonrpc":"2.0","id":1,"method":"watch","params":{"rate_hz":200,"streams":["calibration","sample"]}})";
  stalled.call(kWatchAll);
  reader.call(kWatchAll);
  // WHEN large notifications for many devices keep coming (far more than the socket buffers)
  const Json big{{"device", "d"}, {"t_s", 0}, {"pad", std::string(16 * 1024, 'x')}};
  int rounds = 0;
  const bool disconnected = eventually([&] {
    for (int d = 0; d < 20; ++d) server.publish("sample", "dev" + std::to_string(d), big);
    ++rounds;
    // the reading client drains what it got
    while (reader.read_line(0)) {
    }
    return server.stats().disconnected_stalled == 1;
  });
  // THEN the stalled client is disconnected, its drops are counted...
  EXPECT_TRUE(disconnected) << rounds << " rounds";
  EXPECT_GT(server.stats().notifications_dropped, 0u);
  EXPECT_TRUE(stalled.closed_by_peer());
  // ...and the reading client is still served
  ASSERT_TRUE(reader.send(std::string(kVersion) + "\n"));
  bool got_reply = false;
  for (int i = 0; i < 10000 && !got_reply; ++i) {
    const auto line = reader.read_line();
    ASSERT_TRUE(line.has_value());
    got_reply = Json::parse(*line).contains("id");
  }
  EXPECT_TRUE(got_reply);
  EXPECT_EQ(server.stats().clients, 1u);
}

TEST(rpc_server, listen_unix_replaces_a_stale_socket_but_not_a_live_one) {
  imucal::test_support::TempDir dir;
  const std::string path = dir.file("s.sock");
  {
    // A socket file nobody accepts on, as a crashed daemon leaves it.
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strncpy(address.sun_path, path.c_str(), sizeof(address.sun_path) - 1);
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)), 0);
    ::close(fd);
  }
  imucal::asio::io_context io;
  imucal::test_support::FakeRpcHandler handler;
  imucal::api::RpcServer server(io, handler);
  server.listen_unix(path, 0600);
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  // a second server on the live socket refuses, naming the path
  imucal::api::RpcServer second(io, handler);
  try {
    second.listen_unix(path, 0600);
    ADD_FAILURE() << "listened on a live socket";
  } catch (const std::system_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  // a regular file is never removed
  const std::string file = dir.write("file", "keep");
  EXPECT_THROW(second.listen_unix(file, 0600), std::system_error);
  EXPECT_TRUE(std::filesystem::exists(file));
  // close() removes the socket the server created
  server.close();
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(rpc_server, close_leaves_a_socket_another_server_put_at_its_path) {
  // GIVEN a server on a path, whose socket file another daemon then replaced with its own
  imucal::test_support::TempDir dir;
  const std::string path = dir.file("s.sock");
  imucal::asio::io_context io;
  imucal::test_support::FakeRpcHandler handler;
  imucal::api::RpcServer first(io, handler);
  first.listen_unix(path, 0600);
  ASSERT_TRUE(std::filesystem::remove(path));
  imucal::api::RpcServer second(io, handler);
  second.listen_unix(path, 0600);
  // WHEN the first server closes
  first.close();
  // THEN the second one's socket is still there, and still its own to remove
  EXPECT_TRUE(std::filesystem::exists(path));
  second.close();
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(rpc_server, listen_tcp_refuses_malformed_addresses) {
  imucal::asio::io_context io;
  imucal::test_support::FakeRpcHandler handler;
  imucal::api::RpcServer server(io, handler);
  for (const char* bad : {"", "7878", "127.0.0.1", "127.0.0.1:", "127.0.0.1:0", "127.0.0.1:65536",
                          "127.0.0.1:78x", "localhost:7878", "::1:7878", "[::1]7878", "[::1:7878",
                          "300.0.0.1:7878"}) {
    EXPECT_THROW(server.listen_tcp(bad), imucal::ConfigError) << bad;
  }
}

TEST(rpc_server, serves_the_same_protocol_over_tcp) {
  // A free loopback port from the kernel (the tiny window before listen_tcp is harmless here).
  const int probe = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(probe, reinterpret_cast<sockaddr*>(&address), sizeof(address)), 0);
  socklen_t length = sizeof(address);
  ::getsockname(probe, reinterpret_cast<sockaddr*>(&address), &length);
  ::close(probe);
  const int port = ntohs(address.sin_port);

  imucal::asio::io_context io;
  imucal::test_support::FakeRpcHandler handler;
  imucal::api::RpcServer server(io, handler);
  server.listen_tcp("127.0.0.1:" + std::to_string(port));
  std::thread io_thread([&io] { io.run(); });

  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)), 0);
  const std::string request = std::string(kVersion) + "\n";
  ASSERT_EQ(::send(fd, request.data(), request.size(), MSG_NOSIGNAL),
            static_cast<ssize_t>(request.size()));
  std::string reply;
  char c = 0;
  while (::recv(fd, &c, 1, 0) == 1 && c != '\n') reply.push_back(c);
  ::close(fd);
  io.stop();
  io_thread.join();
  EXPECT_EQ(Json::parse(reply).at("result").at("api"), 1);
}
