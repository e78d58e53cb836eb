#include <nlohmann/json.hpp>

#include "filter/calibrator.hpp"

namespace imucal::filter {

nlohmann::json to_json(const FilterCounters& c) {
  return {{"static_blocks", c.static_blocks},
          {"moving_blocks", c.moving_blocks},
          {"gravity_fixes", c.gravity_fixes},
          {"mag_fixes", c.mag_fixes},
          {"zero_rate_updates", c.zero_rate_updates},
          {"gated_chi2", c.gated_chi2},
          {"gated_magnetic", c.gated_magnetic},
          {"gaps", c.gaps},
          {"reanchors", c.reanchors},
          {"accel_poses", c.accel_poses},
          {"accel_handed_over", c.accel_handed_over},
          {"hard_iron_handed_over", c.hard_iron_handed_over},
          {"soft_iron_found", c.soft_iron_found},
          {"accel_scale_found", c.accel_scale_found},
          {"numerical_resets", c.numerical_resets},
          {"offset_walk_radps_per_sqrt_s", c.offset_walk_radps_per_sqrt_s}};
}

}  // namespace imucal::filter
