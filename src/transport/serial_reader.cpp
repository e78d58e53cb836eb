#include "imucal/transport/serial_reader.hpp"

#include <unistd.h>

#include <cerrno>

#include "imucal/protocol/protocol_descriptor.hpp"
#include "imucal/transport/serial_port.hpp"
#include "imucal/transport/wake_grid.hpp"

namespace imucal::transport {

SerialReader::SerialReader(asio::io_context& io, const daemon::DeviceConfig& device,
                           SampleRing& ring)
    : Reader(io, device, ring, protocol::make_decoder(device.protocol, device.decoder_options())),
      port_(io),
      coalescing_timer_(io) {}

SerialReader::~SerialReader() { close(); }

nlohmann::json SerialReader::details() const {
  nlohmann::json out = nlohmann::json::object();
  if (!opened_path_.empty()) out["node"] = opened_path_;
  return out;
}

std::error_code SerialReader::open(std::string& what) {
  std::string path = device().path;
  if (path.empty()) {
    const auto found = find_serial_port(device().match);
    if (!found) {
      what = "no USB serial port matches";
      return std::make_error_code(std::errc::no_such_device);
    }
    path = *found;
  }
  const std::error_code ec = open_serial_port(port_, path, device().serial, what);
  if (!ec) {
    opened_path_ = path;
    what = path;
  }
  return ec;
}

void SerialReader::start_reading() { read_more(); }

void SerialReader::read_more() {
  // Wait for the first bytes asynchronously; then read on the coalescing timer only.
  port_.async_read_some(asio::buffer(buffer_), [this](const asio_error_code& ec, std::size_t n) {
    if (ec == asio::error::operation_aborted || stopping()) return;
    if (ec) return on_read_error(ec);
    deliver(std::span<const std::uint8_t>(buffer_.data(), n));
    read_on_timer();
  });
}

void SerialReader::read_on_timer() {
  coalescing_timer_.expires_at(wake_point_after(std::chrono::steady_clock::now()));
  coalescing_timer_.async_wait([this](const asio_error_code& wait_error) {
    if (wait_error || stopping() || !port_.is_open()) return;
    // Everything the kernel gathered since, without blocking.
    for (;;) {
      const ssize_t n = ::read(port_.native_handle(), buffer_.data(), buffer_.size());
      if (n > 0) {
        idle_periods_ = 0;
        deliver(std::span<const std::uint8_t>(buffer_.data(), static_cast<std::size_t>(n)));
        if (static_cast<std::size_t>(n) == buffer_.size()) continue;
        return read_on_timer();
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        // a device between frames: keep the timer; a line silent for long: wait for readiness
        if (++idle_periods_ < kIdlePeriodsBeforeWaiting) return read_on_timer();
        return read_more();
      }
      return on_read_error(n == 0 ? asio::error::eof
                                  : asio_error_code(errno, boost::system::generic_category()));
    }
  });
}

void SerialReader::on_read_error(const asio_error_code& ec) {
  // EOF on a pty whose master closed, EIO on an unplugged USB adapter
  lost(opened_path_ + ": " + (ec == asio::error::eof ? "device closed" : ec.message()));
}

void SerialReader::close() {
  coalescing_timer_.cancel();
  asio_error_code ignored;
  if (port_.is_open()) port_.close(ignored);
}

}  // namespace imucal::transport
