#include "transport/device_config.hpp"

#include <algorithm>

namespace imucal::transport {

std::string_view to_string(Transport transport) {
  return kTransportNames[static_cast<std::size_t>(transport)];
}

std::optional<Transport> transport_from_string(std::string_view name) {
  const auto it = std::find(kTransportNames.begin(), kTransportNames.end(), name);
  if (it == kTransportNames.end()) return std::nullopt;
  return static_cast<Transport>(it - kTransportNames.begin());
}

nlohmann::json DeviceConfig::decoder_options() const {
  nlohmann::json options = protocol_options;
  if (!layout.empty()) options["layout"] = layout;
  return options;
}

}  // namespace imucal::transport
