#include "transport/serial_reader.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>

#include "protocol/protocol_descriptor.hpp"
#include "transport/serial_port.hpp"
#include "transport/wake_grid.hpp"

namespace imucal::transport {

SerialReader::SerialReader(asio::io_context& io, const transport::DeviceConfig& device,
                           SampleRing& ring)
    : Reader(io, device, ring, protocol::make_decoder(device.protocol, device.decoder_options())),
      port_(configuration_io_),
      readiness_(io),
      coalescing_timer_(io) {
  DeviceConfigurer::Link link;
  link.write = [this](std::span<const std::uint8_t> bytes) { return write_to_device(bytes); };
  link.set_baud = [this](unsigned baud) {
    asio_error_code ec;
    if (port_.is_open()) port_.set_option(asio::serial_port::baud_rate(baud), ec);
    return port_.is_open() && !ec;
  };
  attach_configurer(make_configurer(io, device, decoder(), std::move(link)));
}

bool SerialReader::write_to_device(std::span<const std::uint8_t> bytes) {
  if (!port_.is_open()) return false;
  ssize_t n = 0;
  do {
    n = ::write(port_.native_handle(), bytes.data(), bytes.size());
  } while (n < 0 && errno == EINTR);
  // the port is non-blocking: a full output buffer loses the sequence, not the io thread's time
  return n == static_cast<ssize_t>(bytes.size());
}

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

void SerialReader::start_reading() { wait_for_bytes(); }

void SerialReader::wait_for_bytes() {
  const int duplicate = ::dup(port_.native_handle());
  if (duplicate < 0)
    return on_read_error(asio_error_code(errno, boost::system::generic_category()));
  asio_error_code ec;
  readiness_.assign(duplicate, ec);
  if (ec) {
    ::close(duplicate);
    return on_read_error(ec);
  }
  readiness_.async_wait(asio::posix::stream_descriptor::wait_read,
                        [this](const asio_error_code& wait_error) {
                          if (wait_error == asio::error::operation_aborted || stopping()) return;
                          stop_waiting();
                          if (wait_error) return on_read_error(wait_error);
                          idle_periods_ = 0;
                          // the bytes that woke us arrived just now; no rate across silence
                          last_read_ns_ = monotonic_now_ns();
                          timer_set_ns_ = 0;
                          read_available();
                        });
}

void SerialReader::stop_waiting() {
  if (!readiness_.is_open()) return;
  ::close(readiness_.release());  // release() takes it out of the reactor (EPOLL_CTL_DEL)
}

std::chrono::steady_clock::duration SerialReader::read_period() const {
  const auto grid = wake_grid_period();
  return fast_line_ ? std::min<std::chrono::steady_clock::duration>(grid, kWakeGridPeriod) : grid;
}

void SerialReader::read_on_timer() {
  const auto now = std::chrono::steady_clock::now();  // CLOCK_MONOTONIC, as arrival times are
  const std::int64_t now_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(now.time_since_epoch()).count();
  // The line's byte rate since the last timer decides whether the grid is slow enough.
  if (timer_set_ns_ != 0 && now_ns > timer_set_ns_) {
    const double bytes_per_ns =
        static_cast<double>(bytes_since_timer_) / static_cast<double>(now_ns - timer_set_ns_);
    const double grid_ns = static_cast<double>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(wake_grid_period()).count());
    fast_line_ = bytes_per_ns * grid_ns > kMaxBytesPerRead;
  }
  timer_set_ns_ = now_ns;
  bytes_since_timer_ = 0;
  coalescing_timer_.expires_at(wake_point_after(now, read_period()));
  coalescing_timer_.async_wait([this](const asio_error_code& wait_error) {
    if (wait_error || stopping() || !port_.is_open()) return;
    read_available();
  });
}

void SerialReader::read_available() {
  for (;;) {
    const std::int64_t now_ns = monotonic_now_ns();
    const ssize_t n = ::read(port_.native_handle(), buffer_.data(), buffer_.size());
    if (n > 0) {
      idle_periods_ = 0;
      bytes_since_timer_ += static_cast<std::size_t>(n);
      // Gathered since the previous read; a late wake-up spreads them over two periods at most.
      const std::int64_t longest_ns =
          2 * std::chrono::duration_cast<std::chrono::nanoseconds>(read_period()).count();
      const std::int64_t since_ns = std::max(last_read_ns_, now_ns - longest_ns);
      last_read_ns_ = now_ns;
      deliver(std::span<const std::uint8_t>(buffer_.data(), static_cast<std::size_t>(n)),
              protocol::ArrivalSpan(since_ns, now_ns));
      if (static_cast<std::size_t>(n) == buffer_.size()) continue;
      return read_on_timer();
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      last_read_ns_ = now_ns;
      // a device between frames: keep the timer; a line silent for long: wait for readiness
      if (++idle_periods_ < kIdlePeriodsBeforeWaiting) return read_on_timer();
      return wait_for_bytes();
    }
    return on_read_error(n == 0 ? asio::error::eof
                                : asio_error_code(errno, boost::system::generic_category()));
  }
}

void SerialReader::on_read_error(const asio_error_code& ec) {
  // EOF on a pty whose master closed, EIO on an unplugged USB adapter
  lost(opened_path_ + ": " + (ec == asio::error::eof ? "device closed" : ec.message()));
}

void SerialReader::close() {
  coalescing_timer_.cancel();
  stop_waiting();
  asio_error_code ignored;
  if (port_.is_open()) port_.close(ignored);
}

}  // namespace imucal::transport
