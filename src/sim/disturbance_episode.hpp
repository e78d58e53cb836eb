// One magnetic-disturbance episode of a simulation: a constant nav-frame field added to the
// Earth field for start_s < t <= end_s (simulation time, s).
#pragma once

#include <Eigen/Core>

namespace imucal::sim {

struct DisturbanceEpisode {
  double start_s = 0.0;                                   // s
  double end_s = 0.0;                                     // s
  Eigen::Vector3d field_nav_uT = Eigen::Vector3d::Zero(); // uT, nav frame, added to the Earth field

  bool active_at(double t_s) const { return t_s > start_s && t_s <= end_s; }
};

}  // namespace imucal::sim
