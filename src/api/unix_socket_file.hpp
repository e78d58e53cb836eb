// The file of a listening Unix socket: a stale one left by a crashed daemon is replaced, a live
// one or a non-socket is never touched.
#pragma once

#include <filesystem>

namespace imucal::api {

// Makes `path` free for bind(): nothing there, or a socket nobody accepts on (removed).
// Throws std::system_error naming the path: EADDRINUSE when a process listens on it, EEXIST
// when it is not a socket, or the error of the check or removal.
void clear_stale_unix_socket(const std::filesystem::path& path);

}  // namespace imucal::api
