// The magnetometer's hard and soft iron from the field's strength alone, with their covariance
// (docs/robust_filter.md §5.1): every reading of an undisturbed field is m̄ = Sm·m + h with
// |m| = F, so with T = Sm⁻¹
//     r_k = |T·(m̄_k − h)| − F = 0                                                  (eq. 5.6)
// T and F share a free scale, fixed by trace(T) = 3: T = I + E, E symmetric with
// e22 = −e00 − e11. The parameters p = [h (3), e00, e11, e01, e02, e12, F] are found by
// Levenberg–Marquardt over the readings kept so far, regularised by the prior, from the last
// solution at every 16th new reading, and now and then from a sphere fit's; the covariance is
// the inverse information, scaled by the misfit where the readings do not fit an ellipsoid (a
// field disturbed throughout). Sm is
// published normalised to determinant 1, F with the scale it then has. No attitude is needed.
// A linearised recursive fit is not enough here: a single circle of readings leaves T free
// along its normal, and an early wrong T weights every later reading wrongly.
// Readings are kept up to kCapacity (reserved at construction); beyond it, each is merged into
// the nearest kept one. add() does not allocate. Not thread-safe.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "filter/hard_iron_sphere_fit.hpp"

namespace imucal::filter {

class SoftIronEllipsoidFit {
 public:
  static constexpr int kParams = 9;
  static constexpr int kHardIronAt = 0;
  static constexpr int kSoftIronAt = 3;
  static constexpr int kFieldAt = 8;
  static constexpr std::size_t kCapacity = 1024;
  // readings between solutions (each costs a pass over the readings kept, several times)
  static constexpr long kSolveEvery = 16;
  using Params = Eigen::Matrix<double, kParams, 1>;
  using Covariance = Eigen::Matrix<double, kParams, kParams>;

  SoftIronEllipsoidFit();
  // prior: h = 0 with σ prior_hard_iron_sigma_uT per axis, Sm = I with σ prior_soft_iron_sigma
  // per entry; F vague
  void reset(double prior_hard_iron_sigma_uT, double prior_soft_iron_sigma);
  // one reading (µT) with the noise variance of each of its axes; floor_uT: the irreducible
  // error of its norm
  void add(const Eigen::Vector3d& measured_uT, double noise_var_uT2, double floor_uT);

  long count() const { return count_; }
  // solve at every n-th reading instead of every kSolveEvery-th (a multiple of 64: each
  // solution then also starts from the sphere's)
  void set_solve_every(long n) { solve_every_ = n; }
  bool solved_at_last_reading() const { return solved_; }  // the estimate moved with the last add()
  Eigen::Vector3d hard_iron_uT() const { return p_.segment<3>(kHardIronAt); }
  Eigen::Matrix3d hard_iron_covariance_uT2() const;
  Eigen::Matrix3d soft_iron() const;        // Sm, symmetric, determinant 1
  Eigen::Matrix3d soft_iron_sigma() const;  // σ of each entry of Sm
  double field_uT() const;                  // the strength Sm⁻¹(m̄ − h) measures
  // Σ r²/var over the kept readings, per reading (≈ 1 when an ellipsoid fits them; eq. 5.4)
  double normalised_residual() const { return normalised_residual_; }
  double misfit_scale() const;
  // How far the readings are from a sphere: E's five free entries (T = I + E) against zero, in
  // the fit's covariance. About χ² with 5 degrees of freedom on a round field, smaller while E
  // is poorly determined (the prior then holds it near zero), far larger on a soft-iron one.
  double roundness_chi2() const;
  // Σ r²/var per kept reading for a sphere about h of radius F (eq. 5.4): how well a round
  // field's fit explains the same readings, at its solution rather than as it went along
  double sphere_residual(const Eigen::Vector3d& hard_iron_uT, double field_uT) const;

 private:
  struct Reading {
    Eigen::Vector3d sum_uT = Eigen::Vector3d::Zero();
    double count = 0.0;
    double noise_var_uT2 = 0.0;  // of one reading, per axis
    double floor_uT = 0.0;
    Eigen::Vector3d mean() const { return sum_uT / count; }
    double norm_var() const { return noise_var_uT2 / count + floor_uT * floor_uT; }
  };
  static Eigen::Matrix3d t_at(const Params& p);
  // the cost at p; where asked, its Gauss–Newton information and gradient, and the data's χ²
  double evaluate(const Params& p, Covariance* information, Params* gradient, double* data_chi2) const;
  void solve();
  // the cost at the minimum found, with the data's χ² and the information there
  double minimise(Params& p, double* data_chi2, Covariance* information_at_p) const;
  Eigen::Matrix<double, 9, kParams> soft_iron_jacobian() const;

  HardIronSphereFit sphere_;  // a round field's fit of the same readings: a second start
  Params prior_ = Params::Zero();
  Params prior_information_ = Params::Zero();
  std::vector<Reading> readings_;
  Params p_ = Params::Zero();
  Covariance covariance_ = Covariance::Zero();
  long count_ = 0;
  long solve_every_ = kSolveEvery;
  bool solved_ = false;
  double normalised_residual_ = 1.0;
};

}  // namespace imucal::filter
