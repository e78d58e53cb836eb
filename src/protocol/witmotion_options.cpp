#include "protocol/witmotion_options.hpp"

#include "core/option_reader.hpp"

namespace imucal::protocol {

WitmotionOptions WitmotionOptions::from_json(const nlohmann::json& options) {
  OptionReader r(options, "witmotion");
  WitmotionOptions o;
  o.accel_range_g = r.get_number("accel_range_g", o.accel_range_g, 0.001, 1000.0);
  o.gyro_range_dps = r.get_number("gyro_range_dps", o.gyro_range_dps, 0.001, 100000.0);
  o.mag_uT_per_count = r.get_number("mag_uT_per_count", o.mag_uT_per_count, 1e-9, 1e6);
  o.time_source = r.get_choice("time_source", "arrival", {"arrival", "device"}) == "device"
                      ? TimeSource::kDevice
                      : TimeSource::kArrival;
  o.persist = r.get_bool("persist", false);
  r.finish();
  return o;
}

}  // namespace imucal::protocol
