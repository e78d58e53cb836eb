// Reads a serial device (by path, or by USB identity re-found at every open) into its stream
// decoder. See reader.hpp for the lifecycle. Once bytes flow it reads at the points of the io
// thread's wake grid (wake_grid.hpp: non-blocking reads of whatever the kernel gathered), and
// goes back to waiting for readiness when the line falls idle: a device that writes every frame
// on its own costs no wake-up of its own, not one per frame. This costs at most one grid period
// (10 ms, two ticks at 200 Hz) of latency and nothing in accuracy.
#pragma once

#include <array>
#include <chrono>

#include "imucal/transport/reader.hpp"

namespace imucal::transport {

class SerialReader final : public Reader {
 public:
  SerialReader(asio::io_context& io, const daemon::DeviceConfig& device, SampleRing& ring);
  ~SerialReader() override;
  nlohmann::json details() const override;

 private:
  std::error_code open(std::string& what) override;
  void start_reading() override;
  void close() override;
  void read_more();
  void read_on_timer();
  void on_read_error(const asio_error_code& ec);

  static constexpr int kIdlePeriodsBeforeWaiting = 10;  // 10 grid periods (100 ms) without a byte
  int idle_periods_ = 0;

  asio::serial_port port_;
  asio::steady_timer coalescing_timer_;
  std::string opened_path_;
  std::array<std::uint8_t, 4096> buffer_{};
};

}  // namespace imucal::transport
