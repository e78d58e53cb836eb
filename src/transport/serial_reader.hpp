// Reads a serial device (by path, or by USB identity re-found at every open) into its stream
// decoder. See reader.hpp for the lifecycle. Once bytes flow it reads at the points of the io
// thread's wake grid (wake_grid.hpp: non-blocking reads of whatever the kernel gathered), and
// goes back to waiting for readiness when the line falls idle: a device that writes every frame
// on its own costs no wake-up of its own, not one per frame. This costs at most one grid period
// of latency and nothing in accuracy: the bytes of one read are spread in time over the
// interval since the previous read (protocol/arrival_span.hpp), so frames stamped by arrival
// keep their own times. A line fast enough to fill a quarter of the kernel's tty buffer (4 KiB
// for n_tty; beyond it a device without flow control loses bytes) in one grid period is read
// every kWakeGridPeriod instead.
//
// While it reads on the grid the port is not in the io thread's reactor: Asio registers a
// descriptor edge-triggered for as long as it is open, so a registered port wakes the io thread
// at every burst of bytes even with no read pending. The port is opened and configured through
// asio::serial_port on a context of its own that never runs; readiness is awaited through a
// duplicate of its descriptor on the io thread's context, released once bytes arrive.
//
// The reader writes to the port only for its device's configurer (device_configurer.hpp):
// a few short sequences a second at most, each written whole or counted as failed, never
// waited for.
#pragma once

#include <array>
#include <chrono>

#include "transport/reader.hpp"

namespace imucal::transport {

class SerialReader final : public Reader {
 public:
  SerialReader(asio::io_context& io, const transport::DeviceConfig& device, SampleRing& ring);
  ~SerialReader() override;
  nlohmann::json details() const override;

 private:
  std::error_code open(std::string& what) override;
  void start_reading() override;
  void close() override;
  void wait_for_bytes();     // readiness, through the io thread's reactor
  void read_on_timer();      // at the next point of this line's grid
  // The grid's period, or kWakeGridPeriod for a line too fast for it.
  std::chrono::steady_clock::duration read_period() const;
  void read_available();     // everything the kernel holds, without blocking
  void stop_waiting();       // the duplicate leaves the reactor and is closed
  void on_read_error(const asio_error_code& ec);
  // The configurer's only way out: a non-blocking write of one whole sequence to the open port.
  bool write_to_device(std::span<const std::uint8_t> bytes);

  static constexpr int kIdlePeriodsBeforeWaiting = 10;  // grid periods without a byte
  int idle_periods_ = 0;
  static constexpr double kMaxBytesPerRead = 1024.0;
  bool fast_line_ = false;
  std::size_t bytes_since_timer_ = 0;  // read since the last timer was set
  std::int64_t timer_set_ns_ = 0;      // when it was set; 0 after waiting for readiness
  std::int64_t last_read_ns_ = 0;      // the previous read: this read's bytes came after it

  asio::io_context configuration_io_;  // never runs: the port's own registration sleeps here
  asio::serial_port port_;
  asio::posix::stream_descriptor readiness_;
  asio::steady_timer coalescing_timer_;
  std::string opened_path_;
  std::array<std::uint8_t, 4096> buffer_{};
};

}  // namespace imucal::transport
