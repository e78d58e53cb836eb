#include "protocol/ulog_options.hpp"

#include "core/option_reader.hpp"

namespace imucal::protocol {

UlogOptions UlogOptions::from_json(const nlohmann::json& options) {
  OptionReader r(options, "ulog");
  UlogOptions o;
  const std::string source =
      r.get_choice("source", "auto", {"auto", "sensor_combined", "sensors"});
  o.source = source == "sensor_combined" ? Source::kCombined
             : source == "sensors"       ? Source::kSensors
                                         : Source::kAuto;
  o.instance = static_cast<int>(r.get_integer("instance", 0, 0, 255));
  o.mag_instance = static_cast<int>(r.get_integer("mag_instance", 0, 0, 255));
  if (const nlohmann::json* ids = r.raw("device_id")) {
    const nlohmann::json list = ids->is_array() ? *ids : nlohmann::json::array({*ids});
    for (const nlohmann::json& id : list) {
      const std::optional<std::int64_t> value = parse_json_integer(id);
      if (!value || *value < 0 || *value > 0xFFFFFFFFll) {
        r.fail("device_id", "expected an integer in [0, 4294967295] or a list of them");
      }
      o.device_ids.push_back(static_cast<std::uint32_t>(*value));
    }
    if (o.device_ids.empty()) r.fail("device_id", "expected at least one id");
    if (o.source == Source::kCombined) {
      r.fail("device_id", "selects per-sensor topics; not with \"source\": \"sensor_combined\"");
    }
    o.source = Source::kSensors;
  }
  r.finish();
  return o;
}

}  // namespace imucal::protocol
