// The "filter" object of the configuration: method, model, reference, accel_model, mag_model,
// the settle targets ("targets": {...}, SettleTargets),
// and the settings of each method ("paper": {...}, "robust": {...}) under the field names of
// filter_options.hpp, whose comments give each unit.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "imucal/filter/filter_options.hpp"

namespace imucal::filter {

// Starts from `base` and applies what `object` sets (null: nothing). Throws ConfigError
// naming `context`.key for an unknown key, a wrong type or an out-of-range value.
FilterOptions parse_filter_options(const nlohmann::json& object,
                                           const FilterOptions& base,
                                           const std::string& context);
nlohmann::json to_json(const FilterOptions& options);

}  // namespace imucal::filter
