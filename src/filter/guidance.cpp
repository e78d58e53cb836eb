#include "filter/guidance.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace imucal::filter {
namespace {

constexpr double kRightAngle_rad = 1.5707963267948966;
constexpr double kRadToDeg = 57.29577951308232;
// A device moved this long without a fix the estimate accepted needs to rest: the static track
// learns only from rests (docs/robust_filter.md §6).
constexpr double kLongWithoutRest_s = 20.0;
// The sphere fit wants the field from every side; below this share the need says to turn.
constexpr double kFieldSphereWanted = 0.5;

constexpr const char* kAxisNames[3] = {"x", "y", "z"};

std::size_t index(ParameterKind kind) { return static_cast<std::size_t>(kind); }

bool model_has_offset(GyroModel model) { return model != GyroModel::scale; }

// the largest σ off the diagonal in column `axis`
double column_misalignment_sigma(const Eigen::Matrix3d& sigma, int axis) {
  double worst = 0.0;
  for (int row = 0; row < 3; ++row)
    if (row != axis) worst = std::max(worst, sigma(row, axis));
  return worst;
}

struct SettledFlags {
  std::array<std::array<bool, 3>, kParameterKinds> axis{};
  bool kind(ParameterKind k, const ParameterSigmas& s) const {
    if (!s.estimated[index(k)]) return true;
    const auto& a = axis[index(k)];
    return a[0] && a[1] && a[2];
  }
};

void add_need(std::vector<Need>& needs, std::string code, std::string text) {
  for (const Need& n : needs)
    if (n.code == code) return;
  needs.push_back(Need{std::move(code), std::move(text)});
}

std::string rotate_text(int axis, double turned_rad) {
  const std::string name = kAxisNames[axis];
  if (turned_rad < kRightAngle_rad)
    return "rotate about " + name + " by at least 90° and stop (turned " +
           std::to_string(static_cast<int>(std::lround(turned_rad * kRadToDeg))) + "° so far)";
  return "rotate about " + name + " again, by at least 90°, and stop";
}

std::string percent(double share) { return std::to_string(static_cast<int>(std::lround(share * 100.0))) + " %"; }

// The needs, most urgent first (docs/guidance.md §4).
std::vector<Need> needs_for(const Calibration& c, const ParameterSigmas& s, const SettledFlags& settled,
                            const SettleInputs& inputs) {
  std::vector<Need> needs;
  const Coverage& cov = c.coverage;
  if (cov.field_disturbed && c.reference == Reference::attitude)
    add_need(needs, "magnetic_disturbance", "magnetic disturbance: move away from metal and magnets");
  if (cov.since_rest_s > kLongWithoutRest_s && c.method == Method::robust)
    add_need(needs, "hold_still",
             "hold still for 2 s (no rest for " + std::to_string(static_cast<int>(cov.since_rest_s)) + " s)");
  for (int axis = 0; axis < 3; ++axis) {
    const auto a = static_cast<std::size_t>(axis);
    const bool scale_open = s.estimated[index(ParameterKind::gyro_scale)] &&
                            !settled.axis[index(ParameterKind::gyro_scale)][a];
    const bool misalignment_open = s.estimated[index(ParameterKind::gyro_misalignment)] &&
                                   !settled.axis[index(ParameterKind::gyro_misalignment)][a];
    if (scale_open || misalignment_open)
      add_need(needs, std::string("rotate_") + kAxisNames[axis], rotate_text(axis, cov.rotation_rad[axis]));
  }
  const bool accel_open = !settled.kind(ParameterKind::accel_offset, s) ||
                          !settled.kind(ParameterKind::accel_scale, s) ||
                          !settled.kind(ParameterKind::accel_misalignment, s);
  if (accel_open && cov.static_poses < inputs.accel_poses_needed)
    add_need(needs, "place_face",
             "place the device on another face and hold it still: " + std::to_string(cov.static_poses) + " of " +
                 std::to_string(inputs.accel_poses_needed) + " poses");
  else if (accel_open)
    add_need(needs, "hold_still", "hold still for 2 s on each face");
  if (!settled.kind(ParameterKind::gyro_offset, s)) add_need(needs, "hold_still", "hold still for 2 s");
  const bool field_open = !settled.kind(ParameterKind::hard_iron, s) || !settled.kind(ParameterKind::soft_iron, s);
  if (field_open && cov.field_sphere < kFieldSphereWanted)
    add_need(needs, "turn_all_ways",
             "turn the device to point each face up, down and around: " + percent(cov.field_sphere) +
                 " of the field's directions seen");
  else if (field_open)
    add_need(needs, "keep_turning", "keep turning the device through every direction, stopping now and then");
  if (needs.empty())
    add_need(needs, "keep_moving", "keep turning about every axis and stopping now and then");
  return needs;
}

}  // namespace

double target_sigma(const SettleTargets& t, ParameterKind kind) {
  switch (kind) {
    case ParameterKind::gyro_scale: return t.gyro_scale;
    case ParameterKind::gyro_misalignment: return t.gyro_misalignment;
    case ParameterKind::gyro_offset: return t.gyro_offset_radps;
    case ParameterKind::accel_offset: return t.accel_offset_mps2;
    case ParameterKind::accel_scale: return t.accel_scale;
    case ParameterKind::accel_misalignment: return t.accel_misalignment;
    case ParameterKind::hard_iron: return t.hard_iron_uT;
    case ParameterKind::soft_iron: return t.soft_iron;
  }
  return t.gyro_scale;
}

ParameterSigmas parameter_sigmas(const Calibration& c, const SettleInputs& inputs) {
  ParameterSigmas s;
  const auto set = [&](ParameterKind kind, int axis, double sigma, std::optional<bool> observable) {
    const std::size_t k = index(kind);
    const auto a = static_cast<std::size_t>(axis);
    s.estimated[k] = true;
    s.sigma[k][a] = sigma;
    s.observable[k][a] = observable ? *observable : sigma < inputs.observable_fraction * inputs.prior_sigma[k];
  };
  for (int i = 0; i < 3; ++i) {
    const auto a = static_cast<std::size_t>(i);
    set(ParameterKind::gyro_scale, i, c.scale_sigma[i], c.observable[a]);
    if (c.model == GyroModel::full)
      set(ParameterKind::gyro_misalignment, i, column_misalignment_sigma(c.matrix_sigma, i), std::nullopt);
    if (model_has_offset(c.model)) set(ParameterKind::gyro_offset, i, c.bias_sigma_radps[i], std::nullopt);
    if (c.accel_model != AccelModel::none)
      set(ParameterKind::accel_offset, i, c.accel.bias_sigma_mps2[i], c.accel.observable[a]);
    if (c.accel_model == AccelModel::scale_bias || c.accel_model == AccelModel::full)
      set(ParameterKind::accel_scale, i, c.accel.scale_sigma[i], c.accel.observable[a]);
    if (c.accel_model == AccelModel::full)
      set(ParameterKind::accel_misalignment, i, column_misalignment_sigma(c.accel.matrix_sigma, i), std::nullopt);
    if (c.mag_model != MagModel::none)
      set(ParameterKind::hard_iron, i, c.mag.hard_iron_sigma_uT[i], c.mag.observable[a]);
    if (c.mag_model == MagModel::soft_iron)
      set(ParameterKind::soft_iron, i, c.mag.soft_iron_sigma.row(i).maxCoeff(), c.mag.observable[a]);
  }
  return s;
}

double settle_progress(double sigma, double prior_sigma, double target) {
  if (!std::isfinite(sigma)) return 0.0;
  if (sigma <= target) return 1.0;
  if (!(prior_sigma > target) || !(sigma > 0.0)) return 0.0;
  // eq. G.1
  const double p = std::log(prior_sigma / sigma) / std::log(prior_sigma / target);
  return std::clamp(p, 0.0, 1.0);
}

void SettleClock::record(double time_s, const ParameterSigmas& sigmas) {
  samples_[next_] = Sample{time_s, sigmas};
  next_ = (next_ + 1) % kSamples;
  count_ = std::min(count_ + 1, kSamples);
}

std::optional<double> SettleClock::eta_s(double now_s, const ParameterSigmas& now, const SettleTargets& targets) const {
  if (count_ == 0) return std::nullopt;
  // the oldest sample held: up to kSamples·kSample_s back
  const Sample& then = samples_[count_ < kSamples ? 0 : next_];
  const double span_s = now_s - then.time_s;
  if (span_s < kMinSpan_s) return std::nullopt;
  double eta = 0.0;
  for (std::size_t k = 0; k < kParameterKinds; ++k) {
    if (!now.estimated[k]) continue;
    const double target = target_sigma(targets, static_cast<ParameterKind>(k));
    for (std::size_t a = 0; a < 3; ++a) {
      const double sigma = now.sigma[k][a];
      if (sigma <= target && now.observable[k][a]) continue;
      if (!then.sigmas.estimated[k]) return std::nullopt;
      // eq. G.2: information 1/σ² gained at the recent rate
      const double info_now = 1.0 / (sigma * sigma);
      const double info_then = 1.0 / (then.sigmas.sigma[k][a] * then.sigmas.sigma[k][a]);
      const double rate_per_s = (info_now - info_then) / span_s;
      if (!(rate_per_s > 0.0) || !std::isfinite(rate_per_s)) return std::nullopt;
      eta = std::max(eta, (1.0 / (target * target) - info_now) / rate_per_s);
    }
  }
  return eta;
}

void assess(Calibration& c, const SettleTargets& targets, const SettleInputs& inputs, const SettleClock* clock) {
  const ParameterSigmas s = parameter_sigmas(c, inputs);
  SettledFlags settled;
  bool converged = true;
  c.progress = Progress{};
  for (std::size_t k = 0; k < kParameterKinds; ++k) {
    if (!s.estimated[k]) continue;
    c.progress.estimated[k] = true;
    const double target = target_sigma(targets, static_cast<ParameterKind>(k));
    for (std::size_t a = 0; a < 3; ++a) {
      const double sigma = s.sigma[k][a];
      c.progress.value[k][a] = settle_progress(sigma, inputs.prior_sigma[k], target);
      settled.axis[k][a] = s.observable[k][a] && sigma <= target;
      converged = converged && settled.axis[k][a];
    }
  }
  c.converged = converged;
  c.needs.clear();
  c.eta_s.reset();
  if (converged) return;
  c.needs = needs_for(c, s, settled, inputs);
  if (clock) c.eta_s = clock->eta_s(c.time_s, s, targets);
}

}  // namespace imucal::filter
