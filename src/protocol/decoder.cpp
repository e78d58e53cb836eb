#include "protocol/decoder.hpp"

#include <nlohmann/json.hpp>

namespace imucal::protocol {

nlohmann::json Decoder::describe_sources() const { return nlohmann::json::array(); }

void Decoder::describe_records(nlohmann::json& row, std::uint64_t records, std::uint64_t first_us,
                               std::uint64_t last_us) {
  row["records"] = records;
  if (records == 0) return;
  const double span_s = static_cast<double>(last_us - first_us) * 1e-6;
  row["first_time_s"] = static_cast<double>(first_us) * 1e-6;
  row["last_time_s"] = static_cast<double>(last_us) * 1e-6;
  if (records > 1 && span_s > 0.0) row["rate_hz"] = static_cast<double>(records - 1) / span_s;
}

}  // namespace imucal::protocol
