// imucalctl run as a child process, its standard output and error on pipes, for the tests
// that drive it end to end.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

extern char** environ;

namespace imucal::test_support {

inline const std::string kImucalctl = std::string(IMUCAL_BINARY_DIR) + "/tools/imucalctl/imucalctl";

// A running imucalctl with its standard output and error on pipes.
class Process {
 public:
  explicit Process(const std::vector<std::string>& args, const std::vector<std::string>& env = {}) {
    int out_pipe[2];
    int err_pipe[2];
    if (::pipe2(out_pipe, O_CLOEXEC) != 0 || ::pipe2(err_pipe, O_CLOEXEC) != 0)
      throw std::runtime_error("pipe");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, out_pipe[1], 1);
    posix_spawn_file_actions_adddup2(&actions, err_pipe[1], 2);
    std::vector<std::string> argv_text{kImucalctl};
    argv_text.insert(argv_text.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_text) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<std::string> env_text;
    for (char** e = environ; *e != nullptr; ++e) {
      if (std::string_view(*e).starts_with("IMUCALD_SOCKET=")) continue;
      env_text.emplace_back(*e);
    }
    env_text.insert(env_text.end(), env.begin(), env.end());
    std::vector<char*> envp;
    for (auto& e : env_text) envp.push_back(e.data());
    envp.push_back(nullptr);
    if (posix_spawn(&pid_, kImucalctl.c_str(), &actions, nullptr, argv.data(), envp.data()) != 0)
      throw std::runtime_error("posix_spawn " + kImucalctl);
    posix_spawn_file_actions_destroy(&actions);
    ::close(out_pipe[1]);
    ::close(err_pipe[1]);
    out_ = out_pipe[0];
    err_ = err_pipe[0];
  }
  ~Process() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      wait();
    }
    ::close(out_);
    ::close(err_);
  }

  // Reads both pipes until `stdout_has` appears in standard output or both pipes close.
  void read_until(const std::string& stdout_has = {}) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    bool out_open = true;
    bool err_open = true;
    while ((out_open || err_open) && std::chrono::steady_clock::now() < deadline) {
      if (!stdout_has.empty() && out.find(stdout_has) != std::string::npos) return;
      pollfd p[2] = {{out_open ? out_ : -1, POLLIN, 0}, {err_open ? err_ : -1, POLLIN, 0}};
      if (::poll(p, 2, 100) <= 0) continue;
      char buffer[4096];
      for (int i = 0; i < 2; ++i) {
        if (p[i].revents == 0) continue;
        const ssize_t n = ::read(p[i].fd, buffer, sizeof(buffer));
        if (n <= 0) {
          (i == 0 ? out_open : err_open) = false;
        } else {
          (i == 0 ? out : err).append(buffer, static_cast<std::size_t>(n));
        }
      }
    }
  }
  int wait() {
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  int finish() {
    read_until();
    return wait();
  }
  void signal(int number) { ::kill(pid_, number); }

  std::string out;
  std::string err;

 private:
  pid_t pid_ = -1;
  int out_ = -1;
  int err_ = -1;
};

}  // namespace imucal::test_support
