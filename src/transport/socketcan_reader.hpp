// Reads a SocketCAN CAN_RAW socket on `interface` — or an inherited descriptor delivering the
// same struct can_frame / canfd_frame records, one per read — into the CAN decoder. The kernel
// filters by the layout's message ids (CAN_RAW_FILTER), so the daemon never wakes for other
// traffic; `can_fd` enables CAN FD frames (CAN_RAW_FD_FRAMES).
#pragma once

#include <vector>

#include "transport/record_reader.hpp"

namespace imucal::transport {

class SocketCanReader final : public RecordReader {
 public:
  SocketCanReader(asio::io_context& io, const transport::DeviceConfig& device, SampleRing& ring);

 private:
  int open_fd(std::string& what, std::error_code& ec) override;

  std::vector<std::uint32_t> filter_ids_;  // CAN ids with the EFF flag for extended ones
};

}  // namespace imucal::transport
