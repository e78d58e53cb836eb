#include "protocol/decoder_counters.hpp"

#include <nlohmann/json.hpp>

namespace imucal::protocol {

nlohmann::json to_json(const DecoderCounters& c) {
  return {{"bytes", c.bytes},
          {"frames", c.frames},
          {"samples", c.samples},
          {"checksum_errors", c.checksum_errors},
          {"resyncs", c.resyncs},
          {"discarded_bytes", c.discarded_bytes},
          {"oversize", c.oversize},
          {"unknown_messages", c.unknown_messages},
          {"filtered", c.filtered},
          {"malformed", c.malformed},
          {"sequence_errors", c.sequence_errors}};
}

}  // namespace imucal::protocol
