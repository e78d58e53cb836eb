// ArduPilot's IMU batch sampler in a DataFlash log: ISBH opens a batch of one sensor of one
// IMU, ISBD records carry its samples, 32 a record. Source: ArduPilot's
// libraries/AP_InertialSensor/LogStructure.h and AP_InertialSensor_Logging.cpp (layouts below;
// protocols/dataflash/README.md, "Batch sampler").
//
//   ISBH  TimeUS Q, N H (batch number), type B (0 accelerometer, 1 gyro), instance B (the IMU),
//         mul H (raw = value × mul), smp_cnt H (samples in the batch), SampleUS Q (time of the
//         batch's first sample, µs), smp_rate f (Hz)
//   ISBD  TimeUS Q, N H (its batch's number), seqno H (record within the batch), x y z a
//         (int16[32] each)
//
// Sample k of record `seqno` of a batch is sample i = 32·seqno + k, at SampleUS + i/smp_rate,
// with the value raw/mul (rad/s for the gyro, m/s² for the accelerometer). The batches are
// captured one sensor at a time (gyro of IMU 0, then its accelerometer, then the next IMU), so
// a sensor's samples come in bursts of smp_cnt with gaps between them. By default
// (INS_LOG_BAT_OPT = 0) they are the sensor's readings after ArduPilot's own calibration and
// rotation into the body frame, before its filters, at the sensor's rate.
//
// With DataflashOptions::batch_sampler the gyro samples of the chosen IMU come from here (the
// IMU messages then give only the accelerometer and the temperature); otherwise the batches are
// only counted, for describe_sources(). An ISBD whose batch header was not seen, or that
// repeats or skips a record, is counted as a sequence error; its samples still come where the
// header is known. Sized at construction; never allocates or throws while decoding.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

#include "protocol/dataflash_options.hpp"
#include "protocol/decoder_counters.hpp"
#include "protocol/sample_sink.hpp"

namespace imucal::protocol {

class DataflashRecord;

class DataflashBatchSampler {
 public:
  static constexpr std::size_t kSamplesPerRecord = 32;
  static constexpr std::size_t kMaxSources = 8;
  static constexpr std::uint8_t kAccel = 0;
  static constexpr std::uint8_t kGyro = 1;

  explicit DataflashBatchSampler(const DataflashOptions& options) : options_(options) {}
  void reset() noexcept;

  // The columns of ISBH and ISBD, by label (`column` gives the index or -1) and format
  // character (`format`); false when the message lacks one, or it has another type.
  using ColumnOf = std::function<int(std::string_view label)>;
  bool define_header(const ColumnOf& column, std::string_view format) noexcept;
  bool define_data(const ColumnOf& column, std::string_view format) noexcept;

  void on_header(const DataflashRecord& record, DecoderCounters& counters) noexcept;
  void on_data(const DataflashRecord& record, SampleSink& sink, DecoderCounters& counters) noexcept;

  // Rows for describe_sources(): {"message":"ISBD","sensor","instance","batches","records"
  // (samples),"first_time_s","last_time_s","rate_hz" (over the whole span),"sample_rate_hz",
  // "used"}.
  void describe(nlohmann::json& rows) const;

 private:
  enum HeaderColumn { kNumber, kType, kInstance, kMul, kCount, kSampleUs, kRate, kHeaderColumns };
  enum DataColumn { kDataNumber, kSeqno, kX, kY, kZ, kDataColumns };

  struct Batch {
    bool valid = false;
    std::uint16_t number = 0;
    std::uint8_t sensor = 0;
    std::uint8_t instance = 0;
    double mul = 0.0;
    std::uint32_t count = 0;
    std::uint64_t sample_us = 0;
    double rate_hz = 0.0;
    std::uint32_t next_seqno = 0;
    std::size_t source = kMaxSources;  // its row in sources_
  };
  struct Source {
    std::uint8_t sensor = 0;
    std::uint8_t instance = 0;
    std::uint64_t batches = 0;
    std::uint64_t samples = 0;
    std::uint64_t first_us = 0;
    std::uint64_t last_us = 0;
    double rate_hz = 0.0;
    bool used = false;
  };

  std::size_t source_of(std::uint8_t sensor, std::uint8_t instance) noexcept;

  DataflashOptions options_;
  std::array<int, kHeaderColumns> header_{};
  std::array<int, kDataColumns> data_{};
  Batch batch_;
  std::array<Source, kMaxSources> sources_{};
  std::size_t source_count_ = 0;
};

}  // namespace imucal::protocol
