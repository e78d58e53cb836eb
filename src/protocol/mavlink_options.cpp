#include "protocol/mavlink_options.hpp"

#include <string>

#include "core/option_reader.hpp"

namespace imucal::protocol {

MavlinkOptions MavlinkOptions::from_json(const nlohmann::json& options, std::string_view context) {
  OptionReader r(options, std::string(context));
  MavlinkOptions o;
  if (auto v = r.get_optional_integer("sysid", 0, 255)) o.sysid = static_cast<std::uint8_t>(*v);
  if (auto v = r.get_optional_integer("compid", 0, 255)) o.compid = static_cast<std::uint8_t>(*v);
  o.imu = static_cast<int>(r.get_integer("imu", 0, 0, 255));
  if (const nlohmann::json* m = r.raw("messages")) {
    if (!m->is_array() || m->empty()) r.fail("messages", "expected a non-empty array of names");
    o.use_highres_imu = o.use_scaled_imu = o.use_raw_imu = false;
    for (const auto& name : *m) {
      const std::string s = name.is_string() ? name.get<std::string>() : std::string();
      if (s == "highres_imu") {
        o.use_highres_imu = true;
      } else if (s == "scaled_imu") {
        o.use_scaled_imu = true;
      } else if (s == "raw_imu") {
        o.use_raw_imu = true;
      } else {
        r.fail("messages", "expected \"highres_imu\", \"scaled_imu\" or \"raw_imu\"");
      }
    }
  }
  if (const nlohmann::json* raw = r.raw("raw_imu")) {
    OptionReader rr(*raw, r.key_path("raw_imu"));
    o.raw_accel_mps2_per_count =
        rr.get_number("accel_mps2_per_count", o.raw_accel_mps2_per_count, 1e-12, 1e6);
    o.raw_gyro_radps_per_count =
        rr.get_number("gyro_radps_per_count", o.raw_gyro_radps_per_count, 1e-12, 1e6);
    o.raw_mag_uT_per_count = rr.get_number("mag_uT_per_count", o.raw_mag_uT_per_count, 1e-12, 1e6);
    rr.finish();
  }
  o.time_source = r.get_choice("time_source", "device", {"device", "arrival"}) == "arrival"
                      ? TimeSource::kArrival
                      : TimeSource::kDevice;
  if (const nlohmann::json* extra = r.raw("extra_messages")) {
    if (!extra->is_array()) r.fail("extra_messages", "expected an array");
    for (std::size_t i = 0; i < extra->size(); ++i) {
      OptionReader e((*extra)[i], r.key_path("extra_messages") + "[" + std::to_string(i) + "]");
      mavlink::MessageInfo m{};
      m.id = static_cast<std::uint32_t>(e.get_integer("id", -1, 0, 0xFFFFFF));
      m.crc_extra = static_cast<std::uint8_t>(e.get_integer("crc_extra", -1, 0, 255));
      m.max_length = static_cast<std::uint8_t>(e.get_integer("max_length", -1, 1, 255));
      m.min_length = static_cast<std::uint8_t>(e.get_integer("min_length", m.max_length, 1, m.max_length));
      if (!e.has("id") || !e.has("crc_extra") || !e.has("max_length")) {
        e.fail("id", "id, crc_extra and max_length are required");
      }
      e.finish();
      o.extra_messages.push_back(m);
    }
  }
  r.finish();
  return o;
}

}  // namespace imucal::protocol
