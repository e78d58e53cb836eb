#include "sim/imu_simulator.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "math/so3.hpp"
#include "sim/sensor_model.hpp"
#include "core/units.hpp"
#include "motion_timeline.hpp"
#include "scenario_motion.hpp"
#include "sim_rng.hpp"

namespace imucal::sim {

namespace {

using detail::RngStream;
using detail::SimRng;

constexpr double kJitterClip = 0.4;              // of the nominal interval
constexpr double kDisturbanceMin_s = 2.0;
constexpr double kDisturbanceMax_s = 5.0;
constexpr double kDisturbanceMin_uT = 5.0;
constexpr double kDisturbanceMax_uT = 20.0;
constexpr std::int64_t kOrthonormalizeEvery = 256;  // samples between re-orthonormalisations

Eigen::Vector3d to_eigen(const Vec3d& v) { return {v[0], v[1], v[2]}; }

Eigen::Vector3d normal3(SimRng& rng) {
  const double x = rng.normal();
  const double y = rng.normal();
  const double z = rng.normal();
  return {x, y, z};
}

Eigen::Vector3d random_unit_vector(SimRng& rng) {
  Eigen::Vector3d v = normal3(rng);
  while (v.norm() < 1e-9) v = normal3(rng);
  return v.normalized();
}

// H = diag(scale) (I + M), M's six off-diagonal entries drawn row by row.
Eigen::Matrix3d make_gyro_matrix(const SimConfig& config) {
  SimRng rng(config.seed, RngStream::kMisalignment);
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) {
      if (row != col) m(row, col) = config.misalignment_rad * rng.normal();
    }
  }
  return to_eigen(config.scale).asDiagonal() * (Eigen::Matrix3d::Identity() + m);
}

// Sm = I + D, D symmetric with entries of sigma config.soft_iron, drawn row by row.
Eigen::Matrix3d make_soft_iron(const SimConfig& config) {
  SimRng rng(config.seed, RngStream::kSoftIron);
  Eigen::Matrix3d d = Eigen::Matrix3d::Zero();
  for (int row = 0; row < 3; ++row) {
    for (int col = row; col < 3; ++col) {
      d(row, col) = config.soft_iron * rng.normal();
      d(col, row) = d(row, col);
    }
  }
  return Eigen::Matrix3d::Identity() + d;
}

std::vector<DisturbanceEpisode> make_disturbances(const SimConfig& config, double duration_s) {
  SimRng rng(config.seed, RngStream::kDisturbance);
  std::vector<DisturbanceEpisode> episodes;
  for (int i = 0; i < config.disturbances; ++i) {
    DisturbanceEpisode e;
    const double length_s =
        std::min(rng.uniform(kDisturbanceMin_s, kDisturbanceMax_s), duration_s);
    e.start_s = rng.uniform(0.0, duration_s - length_s);
    e.end_s = e.start_s + length_s;
    const Eigen::Vector3d direction = random_unit_vector(rng);
    e.field_nav_uT = rng.uniform(kDisturbanceMin_uT, kDisturbanceMax_uT) * direction;
    episodes.push_back(e);
  }
  std::stable_sort(episodes.begin(), episodes.end(),
                   [](const auto& a, const auto& b) { return a.start_s < b.start_s; });
  return episodes;
}

// The disturbance field as constant pieces (start, end_s], so that next() needs only a cursor.
struct FieldPiece {
  double end_s = 0.0;
  Eigen::Vector3d field_nav_uT = Eigen::Vector3d::Zero();
};

std::vector<FieldPiece> make_field_pieces(const std::vector<DisturbanceEpisode>& episodes) {
  std::vector<double> instants;
  for (const auto& e : episodes) {
    instants.push_back(e.start_s);
    instants.push_back(e.end_s);
  }
  std::sort(instants.begin(), instants.end());
  instants.erase(std::unique(instants.begin(), instants.end()), instants.end());
  std::vector<FieldPiece> pieces;
  for (std::size_t i = 0; i < instants.size(); ++i) {
    FieldPiece piece;
    piece.end_s = instants[i];
    if (i > 0) {
      const double probe_s = 0.5 * (instants[i - 1] + instants[i]);
      for (const auto& e : episodes) {
        if (e.start_s >= probe_s) break;
        if (e.active_at(probe_s)) piece.field_nav_uT += e.field_nav_uT;
      }
    }
    pieces.push_back(piece);
  }
  return pieces;
}

Eigen::Matrix3d initial_attitude(const SimConfig& config, SimRng& motion_rng) {
  if (config.scenario != Scenario::stationary || !config.random_attitude) {
    return Eigen::Matrix3d::Identity();
  }
  // A normalised 4-D Gaussian is a uniformly distributed rotation.
  const double w = motion_rng.normal();
  const double x = motion_rng.normal();
  const double y = motion_rng.normal();
  const double z = motion_rng.normal();
  return Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
}

}  // namespace

struct ImuSimulator::Impl {
  explicit Impl(const SimConfig& c)
      : config(c),
        duration_s(resolved_duration_s(c)),
        mag_rate_hz(resolved_mag_rate_hz(c)),
        samples(std::llround(duration_s * c.rate_hz)),
        gyro_matrix(make_gyro_matrix(c)),
        accel_matrix(to_eigen(c.accel_scale).asDiagonal()),
        accel_bias_mps2(to_eigen(c.accel_bias_mps2)),
        soft_iron(make_soft_iron(c)),
        hard_iron_uT(to_eigen(c.hard_iron_uT)),
        lever_arm_m(to_eigen(resolved_lever_arm_m(c))),
        earth_nav_uT(earth_field_nav_uT(c.field_uT, c.dip_deg)),
        bias_initial_radps(to_eigen(c.bias_radps)),
        bias_per_degC_radps(to_eigen(c.bias_per_degC_radps)),
        disturbances(make_disturbances(c, duration_s)),
        field_pieces(make_field_pieces(disturbances)),
        jitter_rng(c.seed, RngStream::kJitter),
        gyro_rng(c.seed, RngStream::kGyroNoise),
        bias_rng(c.seed, RngStream::kBiasWalk),
        accel_rng(c.seed, RngStream::kAccelNoise),
        mag_rng(c.seed, RngStream::kMagNoise) {
    SimRng motion_rng(c.seed, RngStream::kMotion);
    state.R_nav_from_body = initial_attitude(c, motion_rng);
    state.bias_walk_radps = bias_initial_radps;
    state.bias_radps = bias_initial_radps;
    state.temperature_degC = temperature_at(0.0);
    switch (c.scenario) {
      case Scenario::paper:
        motion = detail::build_paper_motion(duration_s, c.rotation_rate_radps, c.paper_axes);
        break;
      case Scenario::tumble:
        motion = detail::build_tumble_motion(duration_s, motion_rng);
        break;
      case Scenario::stationary:
        motion = detail::build_static_motion(duration_s);
        break;
    }
    next_mag_index = mag_index(1);
  }

  double temperature_at(double t_s) const {
    if (!config.temperature_degC) return 0.0;
    return *config.temperature_degC +
           config.temperature_rise_degC * -std::expm1(-t_s / config.temperature_time_constant_s);
  }

  // The sample nearest to the nominal instant of magnetometer sample j.
  std::int64_t mag_index(std::int64_t j) const {
    return std::llround(static_cast<double>(j) * config.rate_hz / mag_rate_hz);
  }

  Eigen::Vector3d disturbance_at(double t_s) {
    while (field_cursor < field_pieces.size() && field_pieces[field_cursor].end_s < t_s) {
      ++field_cursor;
    }
    if (field_cursor == field_pieces.size()) return Eigen::Vector3d::Zero();
    return field_pieces[field_cursor].field_nav_uT;
  }

  bool next(ImuSample& out) {
    if (state.index >= samples) return false;
    const std::int64_t k = state.index + 1;
    const double nominal_dt_s = 1.0 / config.rate_hz;
    const double clip_s = kJitterClip * nominal_dt_s;
    const double jitter_s = std::clamp(config.jitter_s * jitter_rng.normal(), -clip_s, clip_s);
    const double t_s = static_cast<double>(k) * nominal_dt_s + jitter_s;
    const double dt_s = t_s - state.time_s;

    // Truth attitude: the interval's exact rotation, re-expressed through its mean rate.
    const Eigen::Vector3d phi = so3::log(motion.rotation_between(state.time_s, t_s));
    state.R_nav_from_body = state.R_nav_from_body * so3::exp(phi);
    if (k % kOrthonormalizeEvery == 0) {
      state.R_nav_from_body = so3::orthonormalize(state.R_nav_from_body);
    }
    state.mean_rate_body_radps = phi / dt_s;
    const detail::BodyMotion motion_k = motion.motion_at(t_s);
    state.omega_body_radps = motion_k.omega_body_radps;
    state.alpha_body_radps2 = motion_k.alpha_body_radps2;
    state.bias_walk_radps += config.bias_rw_radps_per_sqrt_s * std::sqrt(dt_s) * normal3(bias_rng);
    state.temperature_degC = temperature_at(t_s);
    state.bias_radps = state.bias_walk_radps + bias_per_degC_radps * (state.temperature_degC - temperature_at(0.0));
    state.disturbance_nav_uT = disturbance_at(t_s);
    state.index = k;
    state.time_s = t_s;
    state.interval_s = dt_s;

    const Eigen::Vector3d gyro_radps =
        gyro_measured_radps(gyro_matrix, state.mean_rate_body_radps, state.bias_radps) +
        config.gyro_noise_radps * normal3(gyro_rng);
    const Eigen::Vector3d accel_mps2 =
        accel_matrix * specific_force_body_mps2(state.R_nav_from_body, state.omega_body_radps,
                                                state.alpha_body_radps2, lever_arm_m) +
        accel_bias_mps2 + config.accel_noise_mps2 * normal3(accel_rng);

    out = ImuSample{};
    out.time_ns = units::s_to_ns(t_s);
    out.present = ImuSample::kGyro | ImuSample::kAccel;
    if (config.temperature_degC) {
      out.temperature_degC = state.temperature_degC;
      out.present |= ImuSample::kTemperature;
    }
    for (int i = 0; i < 3; ++i) {
      out.gyro_radps[i] = gyro_radps[i];
      out.accel_mps2[i] = accel_mps2[i];
    }
    if (k == next_mag_index) {
      const Eigen::Vector3d mag_uT =
          soft_iron * mag_body_uT(state.R_nav_from_body, earth_nav_uT + state.disturbance_nav_uT) +
          hard_iron_uT + config.mag_noise_uT * normal3(mag_rng);
      for (int i = 0; i < 3; ++i) out.mag_uT[i] = mag_uT[i];
      out.present |= ImuSample::kMag;
      ++mag_count;
      next_mag_index = mag_index(mag_count + 1);
    }
    return true;
  }

  SimTruth truth() const {
    SimTruth t;
    t.scenario = config.scenario;
    t.seed = config.seed;
    t.rate_hz = config.rate_hz;
    t.duration_s = duration_s;
    t.samples = samples;
    t.matrix = gyro_matrix;
    t.scale = gyro_matrix.diagonal();
    t.bias_radps = state.bias_radps;
    t.bias_initial_radps = bias_initial_radps;
    t.bias_rw_radps_per_sqrt_s = config.bias_rw_radps_per_sqrt_s;
    t.gyro_noise_radps = config.gyro_noise_radps;
    t.accel_noise_mps2 = config.accel_noise_mps2;
    t.mag_noise_uT = config.mag_noise_uT;
    t.lever_arm_m = lever_arm_m;
    t.field_uT = config.field_uT;
    t.dip_deg = config.dip_deg;
    t.mag_rate_hz = mag_rate_hz;
    t.jitter_s = config.jitter_s;
    t.disturbances = disturbances;
    t.accel_bias_mps2 = accel_bias_mps2;
    t.accel_scale = accel_matrix.diagonal();
    t.hard_iron_uT = hard_iron_uT;
    t.soft_iron = soft_iron;
    t.reports_temperature = config.temperature_degC.has_value();
    t.temperature_initial_degC = temperature_at(0.0);
    t.temperature_degC = state.temperature_degC;
    t.bias_per_degC_radps = bias_per_degC_radps;
    return t;
  }

  SimConfig config;
  double duration_s;
  double mag_rate_hz;
  std::int64_t samples;
  Eigen::Matrix3d gyro_matrix;  // H
  Eigen::Matrix3d accel_matrix;  // Sa
  Eigen::Vector3d accel_bias_mps2;
  Eigen::Matrix3d soft_iron;  // Sm
  Eigen::Vector3d hard_iron_uT;
  Eigen::Vector3d lever_arm_m;
  Eigen::Vector3d earth_nav_uT;  // Earth field, nav frame
  Eigen::Vector3d bias_initial_radps;
  Eigen::Vector3d bias_per_degC_radps;
  std::vector<DisturbanceEpisode> disturbances;
  std::vector<FieldPiece> field_pieces;
  std::size_t field_cursor = 0;
  detail::MotionTimeline motion;
  SimRng jitter_rng;
  SimRng gyro_rng;
  SimRng bias_rng;
  SimRng accel_rng;
  SimRng mag_rng;
  SimState state;
  std::int64_t mag_count = 0;
  std::int64_t next_mag_index = 0;
};

namespace {
const SimConfig& validated(const SimConfig& config) {
  validate(config);
  return config;
}
}  // namespace

ImuSimulator::ImuSimulator(const SimConfig& config)
    : impl_(std::make_unique<Impl>(validated(config))) {}
ImuSimulator::~ImuSimulator() = default;
ImuSimulator::ImuSimulator(ImuSimulator&&) noexcept = default;
ImuSimulator& ImuSimulator::operator=(ImuSimulator&&) noexcept = default;

bool ImuSimulator::next(ImuSample& out) { return impl_->next(out); }
const SimState& ImuSimulator::state() const { return impl_->state; }
const Eigen::Matrix3d& ImuSimulator::attitude() const { return impl_->state.R_nav_from_body; }
SimTruth ImuSimulator::truth() const { return impl_->truth(); }
std::int64_t ImuSimulator::samples() const { return impl_->samples; }
const SimConfig& ImuSimulator::config() const { return impl_->config; }

}  // namespace imucal::sim
