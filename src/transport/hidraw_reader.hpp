// Reads a hidraw device — by path, by USB identity (sysfs, re-found at every open), or an
// inherited descriptor — one input report per read, into the HID decoder. At each open it
// fetches the layout's calibration feature report when the layout names one; when that fails
// (or for an inherited descriptor that is not a hidraw node) the layout's nominal scales apply.
#pragma once

#include "transport/record_reader.hpp"

namespace imucal::transport {

class HidrawReader final : public RecordReader {
 public:
  HidrawReader(asio::io_context& io, const transport::DeviceConfig& device, SampleRing& ring);
  nlohmann::json details() const override;

 private:
  int open_fd(std::string& what, std::error_code& ec) override;
  void prepare(int fd) override;

  bool calibrated_ = false;
};

}  // namespace imucal::transport
