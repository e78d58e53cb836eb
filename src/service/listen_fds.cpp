#include "service/listen_fds.hpp"

#include <fcntl.h>
#include <sys/socket.h>
#include <systemd/sd-daemon.h>

#include <cstdlib>
#include <cstring>

#include "imucal/core/error.hpp"

namespace imucal::service {

std::map<std::string, int, std::less<>> listen_fds_by_name(bool unset_environment) {
  char** names = nullptr;
  const int n = sd_listen_fds_with_names(unset_environment ? 1 : 0, &names);
  if (n < 0) {
    throw ConfigError("LISTEN_PID/LISTEN_FDS/LISTEN_FDNAMES: cannot take the sockets passed by the service "
                      "manager: " + std::string(std::strerror(-n)));
  }
  std::map<std::string, int, std::less<>> by_name;
  std::string duplicate;
  for (int i = 0; i < n; ++i) {
    const int fd = SD_LISTEN_FDS_START + i;
    std::string name = names != nullptr && names[i] != nullptr ? names[i] : "unknown";
    // libsystemd already marks them close-on-exec; the contract here does not depend on that.
    const int flags = ::fcntl(fd, F_GETFD);
    if (flags >= 0) ::fcntl(fd, F_SETFD, flags | FD_CLOEXEC);
    if (by_name.contains(name)) {
      if (duplicate.empty()) duplicate = name;
      continue;
    }
    by_name.emplace(std::move(name), fd);
  }
  if (names != nullptr) {
    for (int i = 0; i < n; ++i) std::free(names[i]);
    std::free(names);
  }
  if (!duplicate.empty()) {
    throw ConfigError("LISTEN_FDNAMES: more than one socket is named \"" + duplicate +
                      "\"; give each socket its own FileDescriptorName=");
  }
  return by_name;
}

bool is_listening_stream_socket(int fd, int family) noexcept {
  return sd_is_socket(fd, family, SOCK_STREAM, 1) > 0;
}

}  // namespace imucal::service
