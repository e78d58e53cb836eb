// The linear Kalman filter update in Joseph form (paper eq. 4, 7, 9, 11), for fixed-size
// Eigen types. Allocation-free. The update is refused (state untouched) when the innovation
// covariance is not positive definite or the normalised innovation exceeds the gate.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <optional>

namespace imucal::filter {

template <int N>
using StateVector = Eigen::Matrix<double, N, 1>;
template <int N>
using Covariance = Eigen::Matrix<double, N, N>;
template <int M, int N>
using MeasurementMatrix = Eigen::Matrix<double, M, N>;

struct UpdateOutcome {
  bool applied = false;
  double nis = 0.0;  // zᵀ S⁻¹ z, the normalised innovation squared
};

// S⁻¹ of a small symmetric S, or nothing when S is not positive definite. Up to 3×3 the test is
// Sylvester's criterion on the leading minors and the inverse is closed-form; up to 4×4 the
// factorisation decides and the inverse is closed-form (a triangular solve with a matrix
// right-hand side costs several times more at these sizes); beyond, both come from the
// factorisation.
template <int M>
std::optional<Covariance<M>> spd_inverse(const Covariance<M>& S) {
  if constexpr (M == 1) {
    if (!(S(0, 0) > 0.0)) return std::nullopt;
  } else if constexpr (M == 2) {
    if (!(S(0, 0) > 0.0 && S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0) > 0.0)) return std::nullopt;
  } else if constexpr (M == 3) {
    const double minor2 = S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0);
    if (!(S(0, 0) > 0.0 && minor2 > 0.0 && S.determinant() > 0.0)) return std::nullopt;
  } else {
    const Eigen::LLT<Covariance<M>> llt(S);
    if (llt.info() != Eigen::Success) return std::nullopt;
    if constexpr (M > 4) return Covariance<M>(llt.solve(Covariance<M>::Identity()));
  }
  return Covariance<M>(S.inverse());
}

// The Joseph form (I − KC) P (I − KC)ᵀ + K R Kᵀ (docs/robust_filter.md eq. 3.9), right for any gain K, evaluated with
// I − KC as the identity minus a rank-M term: X = (I − KC) P = P − K (P Cᵀ)ᵀ for a symmetric
// P, then X (I − KC)ᵀ + K R Kᵀ = X + (K R − X Cᵀ) Kᵀ. O(N²M) products instead of O(N³).
template <int N, int M>
Covariance<N> joseph_covariance(const Covariance<N>& P, const Eigen::Matrix<double, N, M>& PCt,
                                const Eigen::Matrix<double, N, M>& K,
                                const MeasurementMatrix<M, N>& C, const Covariance<M>& R) {
  const Covariance<N> X = P - K.lazyProduct(PCt.transpose());
  const Eigen::Matrix<double, N, M> KR_minus_XCt = K.lazyProduct(R) - X.lazyProduct(C.transpose());
  return X + KR_minus_XCt.lazyProduct(K.transpose());
}

// T P Tᵀ for T = [A; 0 I 0]: the attitude error's three rows mapped by A (3×N), the next
// kOut − 3 rows (the parameters) kept; what follows them in P (augmented noise) is dropped.
template <int kOut, int N>
Covariance<kOut> map_attitude_rows(const Covariance<N>& P, const Eigen::Matrix<double, 3, N>& A) {
  constexpr int kKept = kOut - 3;
  const Eigen::Matrix<double, 3, N> AP = A.lazyProduct(P);
  Covariance<kOut> out;
  out.template topLeftCorner<3, 3>() = AP.lazyProduct(A.transpose());
  out.template topRightCorner<3, kKept>() = AP.template middleCols<kKept>(3);
  out.template bottomLeftCorner<kKept, 3>() = AP.template middleCols<kKept>(3).transpose();
  out.template bottomRightCorner<kKept, kKept>() = P.template block<kKept, kKept>(3, 3);
  return out;
}

// z: innovation y − C x; C: measurement matrix; R: measurement noise covariance.
template <int N, int M>
UpdateOutcome joseph_update(StateVector<N>& x, Covariance<N>& P, const StateVector<M>& z,
                            const MeasurementMatrix<M, N>& C, const Covariance<M>& R,
                            double gate = std::numeric_limits<double>::infinity()) {
  // small fixed-size products: coefficient-based (lazyProduct), not Eigen's blocked GEMM
  const Eigen::Matrix<double, N, M> PCt = P.lazyProduct(C.transpose());
  const Covariance<M> S = C.lazyProduct(PCt) + R;
  UpdateOutcome outcome;
  const std::optional<Covariance<M>> S_inverse = spd_inverse<M>(S);
  if (!S_inverse) return outcome;
  const Covariance<M>& S_inv = *S_inverse;
  outcome.nis = z.dot(S_inv * z);
  if (!(outcome.nis <= gate)) return outcome;
  // K = P Cᵀ S⁻¹
  const Eigen::Matrix<double, N, M> K = PCt.lazyProduct(S_inv);
  x += K * z;
  const Covariance<N> joseph = joseph_covariance<N, M>(P, PCt, K, C, R);
  P = 0.5 * (joseph + joseph.transpose());
  outcome.applied = true;
  return outcome;
}

template <int N>
bool all_finite(const Covariance<N>& P) {
  return P.allFinite() && (P.diagonal().array() >= 0.0).all();
}

}  // namespace imucal::filter
