#include "capture/capture_writer.hpp"

#include <fcntl.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "imucal/core/error.hpp"
#include "protocol/byte_order.hpp"

namespace imucal::capture {
namespace {

void encode_record_header(std::uint8_t* out, std::int64_t time_ns, std::uint32_t length) {
  protocol::bytes::store_u64_le(out, static_cast<std::uint64_t>(time_ns));
  protocol::bytes::store_u32_le(out + 8, length);
}

}  // namespace

CaptureWriter::CaptureWriter(const std::string& path, const CaptureHeader& header, bool live)
    : path_(path), live_(live), buffer_(new std::uint8_t[kBufferBytes]) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd_ < 0) fail("cannot create", errno);
  const std::string line = header.to_line();
  write_out(reinterpret_cast<const std::uint8_t*>(line.data()), line.size());
}

CaptureWriter::~CaptureWriter() {
  if (fd_ < 0) return;
  try {
    flush();
  } catch (const InputError&) {
    // A destructor cannot report; finish() is the way to learn of errors.
  }
  ::close(fd_);
}

void CaptureWriter::write(std::int64_t time_ns, std::span<const std::uint8_t> bytes) {
  if (fd_ < 0) throw InputError(path_ + ": cannot write: already finished");
  if (bytes.size() > kMaxRecordBytes) {
    throw InputError(path_ + ": cannot write: record of " + std::to_string(bytes.size()) +
                     " bytes exceeds " + std::to_string(kMaxRecordBytes));
  }
  std::uint8_t head[kRecordHeaderBytes];
  encode_record_header(head, time_ns, static_cast<std::uint32_t>(bytes.size()));
  ++records_;
  if (live_) {
    flush();
    // Header and payload in one system call: a kill cannot separate them.
    iovec parts[2] = {{head, sizeof head},
                      {const_cast<std::uint8_t*>(bytes.data()), bytes.size()}};
    std::size_t left = sizeof head + bytes.size();
    int count = 2;
    iovec* part = parts;
    while (left > 0) {
      const ssize_t n = ::writev(fd_, part, count);
      if (n < 0) {
        if (errno == EINTR) continue;
        fail("cannot write", errno);
      }
      auto done = static_cast<std::size_t>(n);
      left -= done;
      bytes_written_ += done;
      while (count > 0 && done >= part->iov_len) {
        done -= part->iov_len;
        ++part;
        --count;
      }
      if (count > 0) {
        part->iov_base = static_cast<std::uint8_t*>(part->iov_base) + done;
        part->iov_len -= done;
      }
    }
    return;
  }
  if (used_ + sizeof head + bytes.size() > kBufferBytes) flush();
  if (sizeof head + bytes.size() > kBufferBytes) {
    write_out(head, sizeof head);
    write_out(bytes.data(), bytes.size());
    return;
  }
  std::memcpy(buffer_.get() + used_, head, sizeof head);
  used_ += sizeof head;
  if (!bytes.empty()) std::memcpy(buffer_.get() + used_, bytes.data(), bytes.size());
  used_ += bytes.size();
}

void CaptureWriter::flush() {
  if (used_ == 0) return;
  const std::size_t n = used_;
  used_ = 0;
  write_out(buffer_.get(), n);
}

void CaptureWriter::finish() {
  if (fd_ < 0) return;
  flush();
  if (::fsync(fd_) != 0 && errno != EINVAL) fail("cannot write", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail("cannot write", errno);
}

void CaptureWriter::write_out(const std::uint8_t* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd_, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("cannot write", errno);
    }
    data += n;
    size -= static_cast<std::size_t>(n);
    bytes_written_ += static_cast<std::size_t>(n);
  }
}

void CaptureWriter::fail(const char* what, int error_number) const {
  throw InputError(path_ + ": " + what + ": " + std::strerror(error_number));
}

}  // namespace imucal::capture
