#include "transport/record_reader.hpp"

#include <unistd.h>

namespace imucal::transport {

RecordReader::~RecordReader() { close(); }

std::error_code RecordReader::open(std::string& what) {
  int fd = -1;
  if (device().fd >= 0) {
    if (inherited_used_) {
      what = "the inherited descriptor was closed";
      return std::make_error_code(std::errc::bad_file_descriptor);
    }
    inherited_used_ = true;
    fd = device().fd;
    source_ = "fd " + std::to_string(fd);
  } else {
    std::error_code ec;
    fd = open_fd(what, ec);
    if (fd < 0) return ec ? ec : std::make_error_code(std::errc::no_such_device);
  }
  prepare(fd);
  asio_error_code ec;
  descriptor_.assign(fd, ec);
  if (ec) {
    ::close(fd);
    what = source_ + ": " + ec.message();
    return std::error_code(ec);
  }
  what = source_;
  return {};
}

void RecordReader::start_reading() { read_more(); }

void RecordReader::read_more() {
  descriptor_.async_read_some(asio::buffer(buffer_), [this](const asio_error_code& ec,
                                                            std::size_t n) {
    if (ec == asio::error::operation_aborted || stopping()) return;
    if (ec || n == 0) {
      lost(source_ + ": " + (ec && ec != asio::error::eof ? ec.message() : "device closed"));
      return;
    }
    // exactly one record per read
    deliver(std::span<const std::uint8_t>(buffer_.data(), n));
    read_more();
  });
}

void RecordReader::close() {
  asio_error_code ignored;
  if (descriptor_.is_open()) descriptor_.close(ignored);
}

}  // namespace imucal::transport
