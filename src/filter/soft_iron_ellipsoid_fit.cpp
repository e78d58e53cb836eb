#include "filter/soft_iron_ellipsoid_fit.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace imucal::filter {

namespace {
constexpr int kMaxIterations = 4;
constexpr double kConvergedStep = 1e-9;  // relative to the parameter's prior σ
constexpr double kVagueField_uT = 1000.0;
constexpr double kInitialField_uT = 50.0;
constexpr long kRestartEvery = 64;  // readings between starts from the sphere's solution

// Sm = T⁻¹ normalised to determinant 1
Eigen::Matrix3d normalised_inverse(const Eigen::Matrix3d& t) {
  const Eigen::Matrix3d sm = t.inverse();
  return sm / std::cbrt(sm.determinant());
}
}  // namespace

SoftIronEllipsoidFit::SoftIronEllipsoidFit() {
  readings_.reserve(kCapacity);
  reset(60.0, 0.1);
}

void SoftIronEllipsoidFit::reset(double prior_hard_iron_sigma_uT, double prior_soft_iron_sigma) {
  readings_.clear();
  count_ = 0;
  sphere_.reset(prior_hard_iron_sigma_uT);
  prior_.setZero();
  prior_[kFieldAt] = kInitialField_uT;
  // T = Sm⁻¹ ≈ I − δSm: the same σ per entry
  for (int i = 0; i < 3; ++i)
    prior_information_[kHardIronAt + i] = 1.0 / (prior_hard_iron_sigma_uT * prior_hard_iron_sigma_uT);
  for (int i = 0; i < 5; ++i)
    prior_information_[kSoftIronAt + i] = 1.0 / (prior_soft_iron_sigma * prior_soft_iron_sigma);
  prior_information_[kFieldAt] = 1.0 / (kVagueField_uT * kVagueField_uT);
  p_ = prior_;
  covariance_ = prior_information_.cwiseInverse().asDiagonal();
  normalised_residual_ = 1.0;
}

Eigen::Matrix3d SoftIronEllipsoidFit::t_at(const Params& p) {
  const auto e = p.segment<5>(kSoftIronAt);
  Eigen::Matrix3d t = Eigen::Matrix3d::Identity();
  t(0, 0) += e[0];
  t(1, 1) += e[1];
  t(2, 2) -= e[0] + e[1];
  t(0, 1) = t(1, 0) = e[2];
  t(0, 2) = t(2, 0) = e[3];
  t(1, 2) = t(2, 1) = e[4];
  return t;
}

void SoftIronEllipsoidFit::add(const Eigen::Vector3d& measured_uT, double noise_var_uT2, double floor_uT) {
  ++count_;
  sphere_.add(measured_uT, noise_var_uT2 + floor_uT * floor_uT);
  if (readings_.size() < kCapacity) {
    readings_.push_back(Reading{measured_uT, 1.0, noise_var_uT2, floor_uT});
  } else {
    std::size_t nearest = 0;
    double best = 1e300;
    for (std::size_t k = 0; k < readings_.size(); ++k) {
      const double d = (readings_[k].mean() - measured_uT).squaredNorm();
      if (d < best) {
        best = d;
        nearest = k;
      }
    }
    readings_[nearest].sum_uT += measured_uT;
    readings_[nearest].count += 1.0;
  }
  solved_ = count_ % solve_every_ == 0;
  if (solved_) solve();
}

double SoftIronEllipsoidFit::evaluate(const Params& p, Covariance* information, Params* gradient,
                                      double* data_chi2) const {
  // Σ r_k²/var_k + (p − p0)ᵀΛ(p − p0), with its Gauss–Newton information and gradient (eq. 5.6)
  const Params offset = p - prior_;
  double cost = offset.dot(prior_information_.cwiseProduct(offset));
  if (information) *information = prior_information_.asDiagonal();
  if (gradient) *gradient = prior_information_.cwiseProduct(offset);
  double chi2 = 0.0;
  const Eigen::Matrix3d t = t_at(p);
  for (const Reading& reading : readings_) {
    const Eigen::Vector3d d = reading.mean() - p.segment<3>(kHardIronAt);
    const Eigen::Vector3d u = t * d;
    const double norm = u.norm();
    const double w = 1.0 / reading.norm_var();
    const double r = norm - p[kFieldAt];
    chi2 += w * r * r;
    if (!information || !(norm > 0.0)) continue;
    const Eigen::Vector3d n = u / norm;
    Params j;
    j.segment<3>(kHardIronAt) = -(t * n);  // ∂|u|/∂h = −nᵀT (T symmetric)
    j[kSoftIronAt + 0] = n[0] * d[0] - n[2] * d[2];
    j[kSoftIronAt + 1] = n[1] * d[1] - n[2] * d[2];
    j[kSoftIronAt + 2] = n[0] * d[1] + n[1] * d[0];
    j[kSoftIronAt + 3] = n[0] * d[2] + n[2] * d[0];
    j[kSoftIronAt + 4] = n[1] * d[2] + n[2] * d[1];
    j[kFieldAt] = -1.0;
    information->noalias() += w * j * j.transpose();
    *gradient += w * r * j;
  }
  if (data_chi2) *data_chi2 = chi2;
  return cost + chi2;
}

void SoftIronEllipsoidFit::solve() {
  // From the last solution; every kRestartEvery readings also from the sphere's solution
  // (a round field), and the lower cost wins: while the readings lie on a few circles, the
  // shape is poorly determined and the last solution can sit in another basin.
  Params from_last = p_;
  double last_chi2 = 0.0;
  Covariance information;
  const double last_cost = minimise(from_last, &last_chi2, &information);
  if (count_ % kRestartEvery == 0) {
    Params from_sphere = prior_;
    from_sphere.segment<3>(kHardIronAt) = sphere_.hard_iron_uT();
    from_sphere[kFieldAt] = std::max(sphere_.field_uT(), 1.0);
    double sphere_chi2 = 0.0;
    Covariance sphere_information;
    const double sphere_cost = minimise(from_sphere, &sphere_chi2, &sphere_information);
    if (sphere_cost < last_cost) {
      p_ = from_sphere;
      last_chi2 = sphere_chi2;
      information = sphere_information;
    } else {
      p_ = from_last;
    }
  } else {
    p_ = from_last;
  }
  covariance_ = information.inverse();
  normalised_residual_ = readings_.empty() ? 1.0 : last_chi2 / static_cast<double>(readings_.size());
}

double SoftIronEllipsoidFit::minimise(Params& p, double* data_chi2, Covariance* information_at_p) const {
  // Levenberg–Marquardt: a step is taken only if it lowers the cost
  Covariance& information = *information_at_p;
  Params gradient;
  double chi2 = 0.0;
  double cost = evaluate(p, &information, &gradient, &chi2);
  double damping = 1e-3;
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    Covariance damped = information;
    damped.diagonal() *= 1.0 + damping;
    const Eigen::LDLT<Covariance> ldlt(damped);
    if (ldlt.info() != Eigen::Success) break;
    const Params step = -ldlt.solve(gradient);
    const Params next = p + step;
    const double next_cost = evaluate(next, nullptr, nullptr, nullptr);
    if (!(next_cost <= cost)) {
      damping *= 10.0;
      if (damping > 1e6) break;
      continue;
    }
    p = next;
    damping = std::max(damping / 10.0, 1e-9);
    const double step_in_sigmas = step.cwiseProduct(prior_information_.cwiseSqrt()).cwiseAbs().maxCoeff();
    cost = evaluate(p, &information, &gradient, &chi2);
    if (step_in_sigmas < kConvergedStep) break;
  }
  *data_chi2 = chi2;
  return cost;
}

double SoftIronEllipsoidFit::misfit_scale() const { return std::max(1.0, normalised_residual_); }

double SoftIronEllipsoidFit::sphere_residual(const Eigen::Vector3d& hard_iron_uT, double field_uT) const {
  if (readings_.empty()) return 1.0;
  double chi2 = 0.0;
  for (const Reading& reading : readings_) {
    const double r = (reading.mean() - hard_iron_uT).norm() - field_uT;
    chi2 += r * r / reading.norm_var();
  }
  return chi2 / static_cast<double>(readings_.size());
}

double SoftIronEllipsoidFit::roundness_chi2() const {
  using Shape = Eigen::Matrix<double, 5, 1>;
  using ShapeCovariance = Eigen::Matrix<double, 5, 5>;
  const Shape e = p_.segment<5>(kSoftIronAt);
  const ShapeCovariance c = misfit_scale() * covariance_.block<5, 5>(kSoftIronAt, kSoftIronAt);
  const Eigen::LDLT<ShapeCovariance> ldlt(c);
  if (ldlt.info() != Eigen::Success) return 0.0;
  return e.dot(ldlt.solve(e));
}

Eigen::Matrix3d SoftIronEllipsoidFit::hard_iron_covariance_uT2() const {
  return misfit_scale() * covariance_.block<3, 3>(kHardIronAt, kHardIronAt);
}

Eigen::Matrix3d SoftIronEllipsoidFit::soft_iron() const { return normalised_inverse(t_at(p_)); }

double SoftIronEllipsoidFit::field_uT() const {
  // |T(m̄ − h)| = F; with Sm normalised, Sm⁻¹ = T·det(T⁻¹)^(1/3), so F scales by the same
  return p_[kFieldAt] * std::cbrt(t_at(p_).inverse().determinant());
}

Eigen::Matrix<double, 9, SoftIronEllipsoidFit::kParams> SoftIronEllipsoidFit::soft_iron_jacobian() const {
  // by central differences: the steps are far below any σ the fit reaches
  Eigen::Matrix<double, 9, kParams> j = Eigen::Matrix<double, 9, kParams>::Zero();
  constexpr double kStep = 1e-7;
  for (int q = 0; q < 5; ++q) {
    Params plus = p_, minus = p_;
    plus[kSoftIronAt + q] += kStep;
    minus[kSoftIronAt + q] -= kStep;
    const Eigen::Matrix3d d = (normalised_inverse(t_at(plus)) - normalised_inverse(t_at(minus))) / (2.0 * kStep);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) j(3 * r + c, kSoftIronAt + q) = d(r, c);
  }
  return j;
}

Eigen::Matrix3d SoftIronEllipsoidFit::soft_iron_sigma() const {
  const Eigen::Matrix<double, 9, kParams> j = soft_iron_jacobian();
  const Eigen::Matrix<double, 9, 1> var = (j * covariance_ * j.transpose()).diagonal() * misfit_scale();
  Eigen::Matrix3d sigma;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) sigma(r, c) = std::sqrt(std::max(var[3 * r + c], 0.0));
  return sigma;
}

}  // namespace imucal::filter
