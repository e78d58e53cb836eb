// The table of wire protocols: one small descriptor per protocol (as gpsd's driver table),
// through which the daemon, `imucal replay --protocol NAME|auto` and the tests find decoders.
// Adding a protocol = one row here plus its files (protocols/README.md has the checklist).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

#include "protocol/decoder.hpp"

namespace imucal::protocol {

struct ProtocolDescriptor {
  std::string_view name;     // configuration value of "protocol"
  std::string_view summary;  // one line for --help and `devices`
  Framing framing;           // how the transport must deliver bytes
  bool needs_layout;         // options must name a "layout"
  // Confidence 0..100 that `head` (the first bytes of a stream capture) is this protocol;
  // 0 for datagram protocols, which the transport determines. Never throws.
  int (*probe)(std::span<const std::uint8_t> head);
  // A decoder configured from the protocol's options object (null or {} for defaults).
  // Throws ConfigError naming the key.
  std::unique_ptr<Decoder> (*make)(const nlohmann::json& options);
  bool reports_temperature;  // its samples may carry the sensor's temperature
  // The axes its samples come in, as the decoder passes them on unchanged: "FRD" (x forward,
  // y right, z down: PX4, ArduPilot, MAVLink), "sensor" (the axes printed on the device, z up
  // at rest), "as written" (CSV) or "layout" (HID and CAN: the layout file's).
  std::string_view axes;
};

// All protocols, in a fixed order.
std::span<const ProtocolDescriptor> protocol_table();

// nullptr if unknown.
const ProtocolDescriptor* find_protocol(std::string_view name);

// The stream protocol with the highest probe score above `min_score`, or nullptr.
const ProtocolDescriptor* probe_protocol(std::span<const std::uint8_t> head, int* score = nullptr,
                                         int min_score = 50);

// find_protocol + make; ConfigError("protocol: unknown \"NAME\" (known: ...)") if unknown.
std::unique_ptr<Decoder> make_decoder(std::string_view name, const nlohmann::json& options);

}  // namespace imucal::protocol
