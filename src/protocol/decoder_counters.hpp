// Per-decoder statistics. Counted, never logged per event: a decoder sees hostile input all the
// time (line noise, a device rebooting mid-frame) and reports it here for `status`.
#pragma once

#include <cstdint>

#include <nlohmann/json_fwd.hpp>

namespace imucal::protocol {

struct DecoderCounters {
  std::uint64_t bytes = 0;             // bytes (or record bytes) fed
  std::uint64_t frames = 0;            // well-formed frames accepted (incl. unknown and filtered)
  std::uint64_t samples = 0;           // ImuSample values emitted
  std::uint64_t checksum_errors = 0;   // candidate frames whose checksum/CRC failed
  std::uint64_t resyncs = 0;           // times sync was lost: each run of discarded bytes counts once
  std::uint64_t discarded_bytes = 0;   // bytes skipped while searching for the next frame
  std::uint64_t oversize = 0;          // length claims or records beyond the protocol's bound
  std::uint64_t unknown_messages = 0;  // well-formed frames of a type this decoder does not decode
  std::uint64_t filtered = 0;          // well-formed frames dropped by configuration (ids, instance)
  std::uint64_t malformed = 0;         // framed but unusable content (short record, bad CSV row)
  std::uint64_t sequence_errors = 0;   // incomplete groups dropped (CAN rolling counter mismatch)

  bool operator==(const DecoderCounters&) const = default;
};

// {"bytes":…, "frames":…, …}: the shape `status` reports.
nlohmann::json to_json(const DecoderCounters& counters);

}  // namespace imucal::protocol
