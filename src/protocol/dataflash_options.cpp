#include "protocol/dataflash_options.hpp"

#include "core/option_reader.hpp"

namespace imucal::protocol {

DataflashOptions DataflashOptions::from_json(const nlohmann::json& options) {
  OptionReader r(options, "dataflash");
  DataflashOptions o;
  o.instance = static_cast<int>(r.get_integer("instance", 0, 0, 255));
  o.mag_instance = static_cast<int>(r.get_integer("mag_instance", 0, 0, 255));
  o.batch_sampler = r.get_bool("batch_sampler", false);
  r.finish();
  return o;
}

}  // namespace imucal::protocol
