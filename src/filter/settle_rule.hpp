// When a calibration may call a parameter observable (docs/robust_filter.md §7): its σ has
// fallen below a share of its prior σ. Each method fills it with its own share; whether the
// calibration has converged is assess()'s (guidance.hpp).
#pragma once

namespace imucal::filter {

struct SettleRule {
  double observable_fraction = 0.25;  // a parameter is observable below this share of its prior σ

  bool observable(double sigma, double prior_sigma) const {
    return sigma < observable_fraction * prior_sigma;
  }
};

}  // namespace imucal::filter
