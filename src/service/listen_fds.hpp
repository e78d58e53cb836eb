// Sockets passed in by the service manager (socket activation, sd_listen_fds_with_names(3)).
//
// systemd (imucald.socket) and systemd-socket-activate pass listening sockets as file
// descriptors 3, 4, … with LISTEN_FDS, LISTEN_PID and LISTEN_FDNAMES. imucald finds its Unix
// API socket by name (FileDescriptorName= in the socket unit), so neither the order of
// ListenStream= lines nor extra sockets matter.
//
// Threading: call once, from the main thread, before any other thread is started (it reads and
// by default clears the environment, which is not thread-safe).
#pragma once

#include <map>
#include <string>
#include <string_view>

namespace imucal::service {

// The name imucald.socket gives the Unix API socket (FileDescriptorName=).
inline constexpr std::string_view kUnixSocketFdName = "unix";
// The name a TCP socket unit added by the administrator gives its socket.
inline constexpr std::string_view kTcpSocketFdName = "tcp";

// Name → file descriptor of every socket passed to this process, each with FD_CLOEXEC set.
// Empty when none were passed (LISTEN_FDS unset, or LISTEN_PID names another process).
// Sockets without a name in LISTEN_FDNAMES are named "unknown" (as by libsystemd).
// `unset_environment`: remove LISTEN_FDS, LISTEN_PID and LISTEN_FDNAMES afterwards, so that
// a second call, or a child process, does not take the sockets again.
// The caller owns the returned descriptors; close those it does not use.
// Throws imucal::ConfigError naming the variable when the environment is malformed, or when
// two sockets carry the same name.
std::map<std::string, int, std::less<>> listen_fds_by_name(bool unset_environment = true);

// True when `fd` is a listening stream socket of the given family (AF_UNIX, AF_INET, …),
// checked with sd_is_socket(3). For validating a passed socket before use.
bool is_listening_stream_socket(int fd, int family) noexcept;

}  // namespace imucal::service
