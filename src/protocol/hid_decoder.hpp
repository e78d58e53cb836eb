// Decoder for HID input reports following a HidLayout (Framing::kDatagram: one report per
// feed(), as one read(2) of /dev/hidrawN returns it, report id byte first when the device uses
// ids). Timestamps: the report's tick counter unwrapped to a monotonic int64 ns (wrap-arounds
// longer than half a period between reports are recovered from the arrival times), else the
// arrival time.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "protocol/decoder.hpp"
#include "protocol/hid_layout.hpp"

namespace imucal::protocol {

class HidDecoder final : public Decoder {
 public:
  explicit HidDecoder(HidLayout layout);

  void feed(std::span<const std::uint8_t> report, ArrivalSpan arrival,
            SampleSink& sink) noexcept override;
  void finish(SampleSink&) noexcept override {}
  void reset() noexcept override { have_time_ = false; }
  Framing framing() const noexcept override { return Framing::kDatagram; }

  // Applies the per-device calibration from the layout's feature report (bytes as
  // HIDIOCGFEATURE returns them, report id first). Returns false, keeping the nominal scales,
  // if the layout has none or the report does not fit it. Call before decoding.
  bool apply_feature_report(std::span<const std::uint8_t> report) noexcept;
  bool calibrated() const noexcept { return calibrated_; }

  const HidLayout& layout() const noexcept { return layout_; }

 private:
  struct AxisScale {
    double bias_counts = 0.0;
    double si_per_count = 0.0;
  };

  std::int64_t device_time_ns(std::uint64_t raw_ticks, std::int64_t arrival_ns) noexcept;

  HidLayout layout_;
  std::array<std::array<AxisScale, 3>, 3> scale_{};  // [sensor][body axis]
  bool calibrated_ = false;
  std::uint8_t present_ = 0;
  std::uint64_t tick_modulus_ = 0;  // 2^bits of the timestamp field
  bool have_time_ = false;
  std::uint64_t last_raw_ticks_ = 0;
  std::uint64_t ticks_ = 0;
  std::int64_t last_arrival_ns_ = 0;
};

}  // namespace imucal::protocol
