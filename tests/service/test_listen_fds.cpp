// listen_fds_by_name against the socket-activation environment: sockets are found by their
// FileDescriptorName= whatever their order, come back close-on-exec, and a malformed or foreign
// environment is recognised. Checks that place sockets at descriptors 3, 4, … run in a child
// process, so that the test runner's own descriptors are never disturbed.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>

#include "imucal/core/error.hpp"
#include "service/listen_fds.hpp"
#include "support/temp_dir.hpp"

namespace {

using imucal::service::listen_fds_by_name;
using imucal::test_support::TempDir;

int listening_unix_socket(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, path.c_str(), sizeof(addr.sun_path) - 1);
  if (fd < 0 || ::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0 ||
      ::listen(fd, 4) != 0) {
    return -1;
  }
  return fd;
}

// Runs `body` in a child process and returns its exit status (0: every check held; otherwise
// the number of the first failed check). The body runs after `fds` were moved to descriptors
// 3, 4, … without FD_CLOEXEC, as a service manager passes them.
int in_child_with_fds(const std::vector<int>& fds, const std::function<int()>& body) {
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    // Move out of the way first, then into place (a source may sit on a target number).
    std::vector<int> moved;
    for (int fd : fds) moved.push_back(::fcntl(fd, F_DUPFD, 100));
    for (std::size_t i = 0; i < moved.size(); ++i) {
      if (::dup2(moved[i], 3 + static_cast<int>(i)) < 0) ::_exit(100);
    }
    ::_exit(body());
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 200;
}

void set_listen_env(int count, const char* names) {
  ::setenv("LISTEN_PID", std::to_string(::getpid()).c_str(), 1);
  ::setenv("LISTEN_FDS", std::to_string(count).c_str(), 1);
  if (names != nullptr) ::setenv("LISTEN_FDNAMES", names, 1);
}

bool cloexec(int fd) { return (::fcntl(fd, F_GETFD) & FD_CLOEXEC) != 0; }

}  // namespace

TEST(listen_fds, without_socket_activation_there_are_no_sockets) {
  ::unsetenv("LISTEN_FDS");
  ::unsetenv("LISTEN_PID");
  ::unsetenv("LISTEN_FDNAMES");
  EXPECT_TRUE(listen_fds_by_name().empty());
}

TEST(listen_fds, sockets_are_found_by_name_whatever_their_order) {
  TempDir dir;
  const int api = listening_unix_socket(dir.file("api.sock"));
  const int other = listening_unix_socket(dir.file("other.sock"));
  ASSERT_GE(api, 0);
  ASSERT_GE(other, 0);
  // GIVEN the API socket second, after a socket named "tcp"
  const int result = in_child_with_fds({other, api}, [] {
    set_listen_env(2, "tcp:unix");
    const auto fds = listen_fds_by_name();
    if (fds.size() != 2) return 1;
    if (fds.at("unix") != 4 || fds.at("tcp") != 3) return 2;
    if (!cloexec(3) || !cloexec(4)) return 3;
    if (!imucal::service::is_listening_stream_socket(fds.at("unix"), AF_UNIX)) return 4;
    if (imucal::service::is_listening_stream_socket(fds.at("unix"), AF_INET)) return 5;
    // The environment is consumed: a second call (or a child) takes nothing.
    if (std::getenv("LISTEN_FDS") != nullptr || !listen_fds_by_name().empty()) return 6;
    return 0;
  });
  EXPECT_EQ(result, 0) << "check " << result << " failed";
  ::close(api);
  ::close(other);
}

TEST(listen_fds, sockets_passed_to_another_process_are_not_taken) {
  TempDir dir;
  const int api = listening_unix_socket(dir.file("api.sock"));
  ASSERT_GE(api, 0);
  const int result = in_child_with_fds({api}, [] {
    set_listen_env(1, "unix");
    ::setenv("LISTEN_PID", std::to_string(::getppid()).c_str(), 1);
    return listen_fds_by_name().empty() ? 0 : 1;
  });
  EXPECT_EQ(result, 0);
  ::close(api);
}

TEST(listen_fds, unnamed_sockets_are_called_unknown) {
  TempDir dir;
  const int api = listening_unix_socket(dir.file("api.sock"));
  ASSERT_GE(api, 0);
  const int result = in_child_with_fds({api}, [] {
    ::unsetenv("LISTEN_FDNAMES");
    set_listen_env(1, nullptr);
    const auto fds = listen_fds_by_name();
    return fds.size() == 1 && fds.count("unknown") == 1 && fds.at("unknown") == 3 ? 0 : 1;
  });
  EXPECT_EQ(result, 0);
  ::close(api);
}

TEST(listen_fds, a_malformed_environment_is_a_startup_error_naming_the_variable) {
  TempDir dir;
  const int a = listening_unix_socket(dir.file("a.sock"));
  const int b = listening_unix_socket(dir.file("b.sock"));
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  const auto throws_naming = [](const char* text) {
    try {
      (void)listen_fds_by_name();
    } catch (const imucal::ConfigError& e) {
      return std::string(e.what()).find(text) != std::string::npos ? 0 : 2;
    }
    return 1;
  };
  // Two sockets with one name: which one is the API cannot be told.
  EXPECT_EQ(in_child_with_fds({a, b}, [&] {
              set_listen_env(2, "unix:unix");
              return throws_naming("LISTEN_FDNAMES: more than one socket is named \"unix\"");
            }),
            0);
  // A count that is not a number.
  EXPECT_EQ(in_child_with_fds({a}, [&] {
              set_listen_env(1, "unix");
              ::setenv("LISTEN_FDS", "one", 1);
              return throws_naming("LISTEN_FDS");
            }),
            0);
  ::close(a);
  ::close(b);
}

TEST(listen_fds, takes_the_socket_systemd_socket_activate_passes) {
  const std::string activator = IMUCAL_SOCKET_ACTIVATE;
  if (activator.empty()) GTEST_SKIP() << "systemd-socket-activate not installed";
  TempDir dir;
  const std::string path = dir.file("imucald.sock");
  const std::string command =
      activator + " -l " + path + " --fdname=unix " + IMUCAL_LISTEN_FDS_PROBE + " 2>&1";
  FILE* out = ::popen(command.c_str(), "r");
  ASSERT_NE(out, nullptr);
  // The activator starts the program on the first connection (as imucald.socket does).
  const int client = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, path.c_str(), sizeof(addr.sun_path) - 1);
  bool connected = false;
  for (int attempt = 0; attempt < 1000 && !connected; ++attempt) {
    connected = ::connect(client, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) == 0;
    if (!connected) ::usleep(10'000);
  }
  std::string text;
  std::array<char, 256> buffer{};
  while (connected && std::fgets(buffer.data(), buffer.size(), out) != nullptr) text += buffer.data();
  ::close(client);
  const int status = ::pclose(out);
  ASSERT_TRUE(connected) << "the activator never listened on " << path;
  EXPECT_EQ(status, 0) << text;
  EXPECT_NE(text.find("unix 3 cloexec listening\n"), std::string::npos) << text;
  EXPECT_NE(text.find("environment cleared\n"), std::string::npos) << text;
}
