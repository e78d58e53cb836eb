#include "unix_socket_file.hpp"

#include <errno.h>
#include <fcntl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>
#include <string>
#include <system_error>

namespace imucal::api {
namespace {

[[noreturn]] void fail(int error, const std::filesystem::path& path, const std::string& what) {
  throw std::system_error(error, std::generic_category(), path.string() + ": " + what);
}

// 0 when something accepts on `path`, else the errno of the connect.
int probe(const std::filesystem::path& path) {
  const std::string& text = path.native();
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (text.size() >= sizeof(address.sun_path)) return ENAMETOOLONG;
  std::memcpy(address.sun_path, text.c_str(), text.size() + 1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) return errno;
  const int rc = ::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address));
  const int error = rc == 0 ? 0 : errno;
  ::close(fd);
  // A full backlog (EAGAIN) still means a live listener.
  return error == EAGAIN ? 0 : error;
}

}  // namespace

void clear_stale_unix_socket(const std::filesystem::path& path) {
  std::error_code ec;
  const auto status = std::filesystem::symlink_status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory) fail(ec.value(), path, ec.message());
  if (!std::filesystem::exists(status)) return;
  if (status.type() != std::filesystem::file_type::socket)
    fail(EEXIST, path, "exists and is not a socket");
  const int error = probe(path);
  if (error == 0) fail(EADDRINUSE, path, "another process is listening on this socket");
  if (error != ECONNREFUSED) fail(error, path, "checking whether a process listens on it");
  if (!std::filesystem::remove(path, ec) && ec) fail(ec.value(), path, "removing the stale socket");
}

}  // namespace imucal::api
