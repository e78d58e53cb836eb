#include "protocol/dataflash_batch_sampler.hpp"

#include <cmath>

#include <nlohmann/json.hpp>

#include "protocol/dataflash_catalog.hpp"
#include "protocol/decoder.hpp"

namespace imucal::protocol {
namespace {

// Microseconds that fit in int64 nanoseconds, with room for a batch's span after them.
constexpr std::uint64_t kMaxBatchTimeUs = static_cast<std::uint64_t>(INT64_MAX) / 2000u;
constexpr double kMaxSampleRate_hz = 100000.0;

// Finds every label with its format character; false when one is missing or of another type.
template <std::size_t kN>
bool find_columns(const DataflashBatchSampler::ColumnOf& column, std::string_view format,
                  const std::array<std::string_view, kN>& labels, const std::array<char, kN>& types,
                  std::array<int, kN>& out) {
  for (std::size_t i = 0; i < kN; ++i) {
    out[i] = column(labels[i]);
    if (out[i] < 0 || static_cast<std::size_t>(out[i]) >= format.size() ||
        format[static_cast<std::size_t>(out[i])] != types[i])
      return false;
  }
  return true;
}

}  // namespace

void DataflashBatchSampler::reset() noexcept {
  batch_ = Batch{};
  source_count_ = 0;
}

bool DataflashBatchSampler::define_header(const ColumnOf& column, std::string_view format) noexcept {
  static constexpr std::array<std::string_view, kHeaderColumns> kLabels = {"N", "type", "instance", "mul",
                                                                           "smp_cnt", "SampleUS", "smp_rate"};
  static constexpr std::array<char, kHeaderColumns> kTypes = {'H', 'B', 'B', 'H', 'H', 'Q', 'f'};
  return find_columns(column, format, kLabels, kTypes, header_);
}

bool DataflashBatchSampler::define_data(const ColumnOf& column, std::string_view format) noexcept {
  static constexpr std::array<std::string_view, kDataColumns> kLabels = {"N", "seqno", "x", "y", "z"};
  static constexpr std::array<char, kDataColumns> kTypes = {'H', 'H', 'a', 'a', 'a'};
  return find_columns(column, format, kLabels, kTypes, data_);
}

std::size_t DataflashBatchSampler::source_of(std::uint8_t sensor, std::uint8_t instance) noexcept {
  for (std::size_t i = 0; i < source_count_; ++i) {
    if (sources_[i].sensor == sensor && sources_[i].instance == instance) return i;
  }
  if (source_count_ == kMaxSources) return kMaxSources;
  sources_[source_count_] = Source{sensor, instance};
  return source_count_++;
}

void DataflashBatchSampler::on_header(const DataflashRecord& record, DecoderCounters& counters) noexcept {
  const auto number = [&](HeaderColumn c) { return record.number(static_cast<std::size_t>(header_[c])); };
  Batch b;
  b.number = static_cast<std::uint16_t>(number(kNumber));
  const double sensor = number(kType);
  b.instance = static_cast<std::uint8_t>(number(kInstance));
  b.mul = number(kMul);
  b.count = static_cast<std::uint32_t>(number(kCount));
  b.sample_us = record.unsigned_integer(static_cast<std::size_t>(header_[kSampleUs]));
  b.rate_hz = number(kRate);
  if ((sensor != kAccel && sensor != kGyro) || !(b.mul > 0.0) || !(b.rate_hz > 0.0) ||
      !(b.rate_hz <= kMaxSampleRate_hz) || b.sample_us > kMaxBatchTimeUs) {
    ++counters.malformed;
    batch_.valid = false;
    return;
  }
  b.sensor = static_cast<std::uint8_t>(sensor);
  b.valid = true;
  b.source = source_of(b.sensor, b.instance);
  if (b.source < kMaxSources) {
    Source& s = sources_[b.source];
    ++s.batches;
    s.rate_hz = b.rate_hz;
    s.used = s.used || (options_.batch_sampler && b.sensor == kGyro && b.instance == options_.instance);
  }
  batch_ = b;
}

void DataflashBatchSampler::on_data(const DataflashRecord& record, SampleSink& sink,
                                    DecoderCounters& counters) noexcept {
  const auto number = [&](DataColumn c) { return record.number(static_cast<std::size_t>(data_[c])); };
  const auto batch_number = static_cast<std::uint16_t>(number(kDataNumber));
  const auto seqno = static_cast<std::uint32_t>(number(kSeqno));
  if (!batch_.valid || batch_number != batch_.number) {
    ++counters.sequence_errors;  // its header was lost
    return;
  }
  if (seqno != batch_.next_seqno) ++counters.sequence_errors;  // a record lost or repeated
  batch_.next_seqno = seqno + 1;
  const std::uint64_t first = static_cast<std::uint64_t>(seqno) * kSamplesPerRecord;
  if (first + kSamplesPerRecord > batch_.count) {
    ++counters.malformed;  // beyond the batch's sample count
    return;
  }
  std::array<std::array<std::int16_t, kSamplesPerRecord>, 3> raw{};
  for (std::size_t axis = 0; axis < 3; ++axis) {
    if (!record.int16_array(static_cast<std::size_t>(data_[kX + axis]), raw[axis])) {
      ++counters.malformed;
      return;
    }
  }
  const double period_us = 1e6 / batch_.rate_hz;
  if (batch_.source < kMaxSources) {
    Source& s = sources_[batch_.source];
    const auto last_us = batch_.sample_us + static_cast<std::uint64_t>(std::llround(
                                                static_cast<double>(first + kSamplesPerRecord - 1) * period_us));
    if (s.samples == 0) s.first_us = batch_.sample_us;
    s.samples += kSamplesPerRecord;
    s.last_us = last_us;
  }
  if (!options_.batch_sampler || batch_.sensor != kGyro || batch_.instance != options_.instance) {
    ++counters.filtered;
    return;
  }
  const double scale = 1.0 / batch_.mul;  // raw = value × mul (rad/s)
  for (std::size_t k = 0; k < kSamplesPerRecord; ++k) {
    ImuSample sample;
    const double at_us = static_cast<double>(batch_.sample_us) + static_cast<double>(first + k) * period_us;
    sample.time_ns = std::llround(at_us * 1000.0);
    sample.gyro_radps = {raw[0][k] * scale, raw[1][k] * scale, raw[2][k] * scale};
    sample.present = ImuSample::kGyro;
    ++counters.samples;
    sink.on_sample(sample);
  }
}

void DataflashBatchSampler::describe(nlohmann::json& rows) const {
  for (std::size_t i = 0; i < source_count_; ++i) {
    const Source& s = sources_[i];
    nlohmann::json row = {{"message", "ISBD"},
                          {"sensor", s.sensor == kGyro ? "gyro" : "accel"},
                          {"instance", s.instance},
                          {"batches", s.batches},
                          {"sample_rate_hz", s.rate_hz},
                          {"used", s.used}};
    Decoder::describe_records(row, s.samples, s.first_us, s.last_us);
    rows.push_back(row);
  }
}

}  // namespace imucal::protocol
