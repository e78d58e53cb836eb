// Run by systemd-socket-activate in test_listen_fds: prints, per passed socket, the name, the
// descriptor, whether it is close-on-exec and whether it is a listening Unix stream socket,
// one line each ("unix 3 cloexec listening"), then whether the environment was cleared.
#include <fcntl.h>
#include <sys/socket.h>

#include <cstdio>
#include <cstdlib>
#include <exception>

#include "service/listen_fds.hpp"

int main() {
  try {
    for (const auto& [name, fd] : imucal::service::listen_fds_by_name()) {
      const bool cloexec = (::fcntl(fd, F_GETFD) & FD_CLOEXEC) != 0;
      const bool listening = imucal::service::is_listening_stream_socket(fd, AF_UNIX);
      std::printf("%s %d %s %s\n", name.c_str(), fd, cloexec ? "cloexec" : "inherit",
                  listening ? "listening" : "other");
    }
    std::printf("environment %s\n", std::getenv("LISTEN_FDS") == nullptr ? "cleared" : "kept");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}
