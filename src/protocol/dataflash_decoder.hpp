// Decoder for ArduPilot DataFlash binary logs (.bin; layout in dataflash_format.hpp and
// protocols/dataflash/README.md).
//
// Everything is read through the log's own description: FMT gives each message's length and
// columns, FMTU each column's unit and multiplier, UNIT and MULT what those ids mean. The IMU
// comes from the IMU messages (GyrX..AccZ, T; IMU2/IMU3 or the "I" column for the instance), the
// magnetometer from MAG (MagX..). Samples carry TimeUS. Axes are ArduPilot's body frame, FRD
// (x forward, y right, z down), as logged. This file frames the binary messages; what they
// mean is DataflashCatalog's (dataflash_catalog.hpp), shared with the text form's decoder.
//
// DataFlash has no checksum: a message counts only when the next one's start marker follows it
// (or the file ends), so a corrupt length cannot make up samples.
#pragma once

#include <cstdint>

#include "protocol/dataflash_catalog.hpp"
#include "protocol/dataflash_options.hpp"
#include "protocol/stream_decoder.hpp"

namespace imucal::protocol {

class DataflashDecoder final : public StreamDecoder {
 public:
  static constexpr std::size_t kMaxColumns = DataflashCatalog::kMaxColumns;
  static constexpr std::size_t kMaxSources = DataflashCatalog::kMaxSources;

  explicit DataflashDecoder(const DataflashOptions& options = {});

  // [{"message", "instance", "records", "first_time_s", "last_time_s", "rate_hz", "used"}]
  nlohmann::json describe_sources() const override;

 private:
  ParseResult parse(const Window& window, SampleSink& sink) noexcept override;
  void on_reset() noexcept override;
  void on_format(const std::uint8_t* message) noexcept;

  DataflashCatalog catalog_;
};

}  // namespace imucal::protocol
