#include "transport/hidraw_reader.hpp"
#include "transport/reader.hpp"
#include "transport/replay_reader.hpp"
#include "transport/serial_reader.hpp"
#include "transport/socketcan_reader.hpp"

namespace imucal::transport {

std::unique_ptr<Reader> make_reader(asio::io_context& io, const transport::DeviceConfig& device,
                                    SampleRing& ring) {
  switch (device.transport) {
    case transport::Transport::serial: return std::make_unique<SerialReader>(io, device, ring);
    case transport::Transport::hidraw: return std::make_unique<HidrawReader>(io, device, ring);
    case transport::Transport::socketcan: return std::make_unique<SocketCanReader>(io, device, ring);
    case transport::Transport::replay: return std::make_unique<ReplayReader>(io, device, ring);
  }
  return nullptr;
}

}  // namespace imucal::transport
