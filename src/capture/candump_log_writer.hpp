// Writes a `candump -l` log (can-utils), the capture format of SocketCAN devices (docs/contracts.md §6):
//   (1700000000.123456) can0 174#0011223344556677
// one line per frame, so that canplayer replays our captures and we replay candump's. The line
// format is the protocol's (protocol/candump_record.hpp); times are written with microseconds.
//
// Buffered (one write per 64 KiB). Not thread-safe. Failures throw InputError naming the file.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#include "protocol/can_frame.hpp"

namespace imucal::capture {

class CandumpLogWriter {
 public:
  // Creates (or truncates) path. Throws InputError("PATH: cannot create: REASON").
  explicit CandumpLogWriter(const std::string& path, std::string interface = "can0");
  ~CandumpLogWriter();
  CandumpLogWriter(const CandumpLogWriter&) = delete;
  CandumpLogWriter& operator=(const CandumpLogWriter&) = delete;

  // One line; fd selects the CAN FD form ("##"). time_ns: the log's clock (Unix time for
  // candump's own logs).
  void write(std::int64_t time_ns, const protocol::CanFdFrame& frame, bool fd = false);
  // Writes out and closes; throws InputError on failure.
  void finish();

  std::uint64_t lines() const { return lines_; }

 private:
  std::string path_;
  std::string interface_;
  std::FILE* file_ = nullptr;
  std::uint64_t lines_ = 0;
};

}  // namespace imucal::capture
