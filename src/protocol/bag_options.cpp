#include "protocol/bag_options.hpp"

#include "core/option_reader.hpp"

namespace imucal::protocol {

BagOptions BagOptions::from_json(const nlohmann::json& options, const char* context) {
  OptionReader r(options, context);
  BagOptions o;
  o.imu_topic = r.get_string("imu_topic", "");
  o.mag_topic = r.get_string("mag_topic", "");
  o.time_source = r.get_choice("time_source", "header", {"header", "log"}) == "log" ? TimeSource::kLog
                                                                                     : TimeSource::kHeader;
  r.finish();
  return o;
}

}  // namespace imucal::protocol
