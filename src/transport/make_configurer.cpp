#include "transport/device_configurer.hpp"
#include "transport/mavlink_configurer.hpp"
#include "transport/witmotion_configurer.hpp"

#include <cstdio>

namespace imucal::transport {

std::string DeviceConfigurer::rate_text(double hz) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f Hz", hz);
  return text;
}

std::unique_ptr<DeviceConfigurer> make_configurer(asio::io_context& io, const DeviceConfig& device,
                                                  protocol::Decoder& decoder,
                                                  DeviceConfigurer::Link link) {
  if (!device.configure.enabled || device.transport != Transport::serial) return nullptr;
  if (device.protocol == "mavlink") {
    auto* mavlink = dynamic_cast<protocol::MavlinkDecoder*>(&decoder);
    if (mavlink == nullptr) return nullptr;
    return std::make_unique<MavlinkConfigurer>(
        io, device, *mavlink, protocol::MavlinkOptions::from_json(device.protocol_options),
        std::move(link.write));
  }
  if (device.protocol == "witmotion") {
    return std::make_unique<WitmotionConfigurer>(
        io, device, protocol::WitmotionOptions::from_json(device.protocol_options), std::move(link));
  }
  return nullptr;
}

}  // namespace imucal::transport
