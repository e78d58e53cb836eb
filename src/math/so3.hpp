// Rotations: the exponential and logarithm maps of SO(3) and the right Jacobian, as used by
// gyro preintegration. Header-only and allocation-free; every function is total (small angles
// use series expansions, so nothing divides by zero).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace imucal::so3 {

using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;

// [v]x such that [v]x w = v × w.
inline Matrix3 skew(const Vector3& v) {
  Matrix3 m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

// The coefficients of Rodrigues' formula and of the right Jacobian at θ² = |φ|²:
//   a = sin θ/θ,   b = (1 − cos θ)/θ²,   c = (θ − sin θ)/θ³.
// Below θ = 0.1 rad (a gyro tick's rotation, nearly always) by their Taylor series to θ⁸, whose
// first omitted term is under 3e-18 there: no trigonometry, and no cancellation in c.
struct RodriguesCoefficients {
  double a;
  double b;
  double c;
};

inline RodriguesCoefficients rodrigues_coefficients(double theta2) {
  constexpr double kSeriesLimit_rad2 = 1e-2;
  if (theta2 < kSeriesLimit_rad2) {
    const double t = theta2;
    // (multiplications by constant reciprocals: a division costs several multiplications)
    constexpr auto inv = [](double n) { return 1.0 / n; };
    return {1.0 - t * inv(6) * (1.0 - t * inv(20) * (1.0 - t * inv(42) * (1.0 - t * inv(72)))),
            0.5 * (1.0 - t * inv(12) * (1.0 - t * inv(30) * (1.0 - t * inv(56) *
                                                                  (1.0 - t * inv(90))))),
            inv(6) * (1.0 - t * inv(20) * (1.0 - t * inv(42) * (1.0 - t * inv(72) *
                                                                  (1.0 - t * inv(110)))))};
  }
  const double theta = std::sqrt(theta2);
  const double s = std::sin(theta);
  return {s / theta, (1.0 - std::cos(theta)) / theta2, (theta - s) / (theta2 * theta)};
}

// α·I + β·φφᵀ + γ·[φ]x (with [φ]x² = φφᵀ − θ²·I, every polynomial in [φ]x has this form).
inline Matrix3 identity_outer_skew(const Vector3& phi, double alpha, double beta, double gamma) {
  Matrix3 m;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) m(r, c) = beta * phi[r] * phi[c];
  m.diagonal().array() += alpha;
  const Vector3 g = gamma * phi;
  m(0, 1) -= g.z();
  m(0, 2) += g.y();
  m(1, 0) += g.z();
  m(1, 2) -= g.x();
  m(2, 0) -= g.y();
  m(2, 1) += g.x();
  return m;
}

// Rodrigues: Exp(phi) = I + a·[φ]x + b·[φ]x² for a rotation vector phi (rad).
inline Matrix3 exp(const Vector3& phi) {
  const double theta2 = phi.squaredNorm();
  const RodriguesCoefficients k = rodrigues_coefficients(theta2);
  return identity_outer_skew(phi, 1.0 - k.b * theta2, k.b, k.a);
}

// Log(R) as a rotation vector with angle in [0, pi].
inline Vector3 log(const Matrix3& r) {
  const double cos_theta = std::clamp((r.trace() - 1.0) * 0.5, -1.0, 1.0);
  const Vector3 w(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  if (cos_theta > 1.0 - 1e-6) {
    // theta/(2 sin theta) ~ 1/2 + theta^2/12
    const double theta2 = 2.0 * (1.0 - cos_theta);
    return (0.5 + theta2 / 12.0) * w;
  }
  const double theta = std::acos(cos_theta);
  if (cos_theta < -1.0 + 1e-6) {
    // Near pi the antisymmetric part vanishes: take the axis from the symmetric part.
    // symmetric part only: cos²(θ/2)·I + sin²(θ/2)·a·aᵀ
    const Matrix3 s = (0.5 * (r + r.transpose()) + Matrix3::Identity()) * 0.5;
    int i = 0;
    s.diagonal().maxCoeff(&i);
    Vector3 axis = s.col(i) / std::sqrt(std::max(s(i, i), 1e-300));
    if (axis.dot(w) < 0.0) axis = -axis;
    return theta * axis.normalized();
  }
  return (theta / (2.0 * std::sin(theta))) * w;
}

// Right Jacobian Jr(phi) = I − b·[φ]x + c·[φ]x²: Exp(phi + d) ~ Exp(phi) Exp(Jr(phi) d).
inline Matrix3 right_jacobian(const Vector3& phi) {
  const double theta2 = phi.squaredNorm();
  const RodriguesCoefficients k = rodrigues_coefficients(theta2);
  return identity_outer_skew(phi, 1.0 - k.c * theta2, k.c, -k.b);
}

// Exp(phi) and Jr(phi) together, sharing the coefficients (the preintegration's hot path).
inline void exp_and_right_jacobian(const Vector3& phi, Matrix3& rotation, Matrix3& jr) {
  const double theta2 = phi.squaredNorm();
  const RodriguesCoefficients k = rodrigues_coefficients(theta2);
  rotation = identity_outer_skew(phi, 1.0 - k.b * theta2, k.b, k.a);
  jr = identity_outer_skew(phi, 1.0 - k.c * theta2, k.c, -k.b);
}

// Re-orthonormalise a rotation matrix that has accumulated rounding error.
inline Matrix3 orthonormalize(const Matrix3& r) {
  return Eigen::Quaterniond(r).normalized().toRotationMatrix();
}

}  // namespace imucal::so3
