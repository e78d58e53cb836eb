#include "capture/candump_log_writer.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "imucal/core/error.hpp"
#include "protocol/candump_record.hpp"

namespace imucal::capture {

CandumpLogWriter::CandumpLogWriter(const std::string& path, std::string interface)
    : path_(path), interface_(std::move(interface)) {
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) throw InputError(path + ": cannot create: " + std::strerror(errno));
  std::setvbuf(file_, nullptr, _IOFBF, 64 * 1024);
}

CandumpLogWriter::~CandumpLogWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

void CandumpLogWriter::write(std::int64_t time_ns, const protocol::CanFdFrame& frame, bool fd) {
  if (file_ == nullptr) throw InputError(path_ + ": cannot write: already finished");
  protocol::CandumpRecord record;
  record.time_ns = time_ns;
  const std::size_t n = std::min(interface_.size(), sizeof record.interface - 1);
  std::memcpy(record.interface, interface_.data(), n);
  record.frame = frame;
  record.fd = fd;
  char line[256];
  const std::size_t length = protocol::format_candump_line(record, line, sizeof line - 1);
  line[length] = '\n';
  if (std::fwrite(line, 1, length + 1, file_) != length + 1) {
    throw InputError(path_ + ": cannot write: " + std::strerror(errno));
  }
  ++lines_;
}

void CandumpLogWriter::finish() {
  if (file_ == nullptr) return;
  std::FILE* f = file_;
  file_ = nullptr;
  const bool ok = std::fflush(f) == 0;
  const int error_number = errno;
  if (std::fclose(f) != 0 || !ok) {
    throw InputError(path_ + ": cannot write: " + std::strerror(ok ? errno : error_number));
  }
}

}  // namespace imucal::capture
