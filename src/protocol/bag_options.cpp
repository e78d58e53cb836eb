#include "protocol/mcap_options.hpp"

#include "core/option_reader.hpp"

namespace imucal::protocol {

McapOptions McapOptions::from_json(const nlohmann::json& options) {
  OptionReader r(options, "mcap");
  McapOptions o;
  o.imu_topic = r.get_string("imu_topic", "");
  o.mag_topic = r.get_string("mag_topic", "");
  o.time_source = r.get_choice("time_source", "header", {"header", "log"}) == "log" ? TimeSource::kLog
                                                                                     : TimeSource::kHeader;
  r.finish();
  return o;
}

}  // namespace imucal::protocol
