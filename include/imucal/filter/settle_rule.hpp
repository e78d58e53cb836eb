// What a calibration may claim about its gyro axes (docs/robust_filter.md §7): one rule for
// `observable` and `converged`, which each method fills with its own thresholds.
#pragma once

#include <limits>

#include "imucal/filter/calibration.hpp"

namespace imucal::filter {

struct SettleRule {
  double observable_fraction = 0.25;  // a parameter is observable below this share of its prior σ
  double scale_sigma = 2e-3;          // an observable axis has settled at or below these
  double bias_sigma_radps = std::numeric_limits<double>::infinity();

  bool observable(double sigma, double prior_sigma) const {
    return sigma < observable_fraction * prior_sigma;
  }
  // Sets c.converged from c.observable and the sigmas: every observable axis has settled, and
  // at least one axis is observable.
  void apply_converged(Calibration& c) const {
    bool settled = true;
    bool any_observable = false;
    for (int i = 0; i < 3; ++i) {
      if (!c.observable[i]) continue;
      any_observable = true;
      if (c.scale_sigma[i] > scale_sigma || c.bias_sigma_radps[i] > bias_sigma_radps) settled = false;
    }
    c.converged = settled && any_observable;
  }
};

}  // namespace imucal::filter
