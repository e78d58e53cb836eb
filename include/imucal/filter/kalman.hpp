// The linear Kalman filter update in Joseph form (paper eq. 4, 7, 9, 11), for fixed-size
// Eigen types. Allocation-free. The update is refused (state untouched) when the innovation
// covariance is not positive definite or the normalised innovation exceeds the gate.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <limits>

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

// S⁻¹ of a small symmetric positive definite S whose Cholesky factorisation succeeded: closed
// form up to 4×4 (Eigen's fixed-size inverse; a triangular solve with a matrix right-hand side
// costs several times more at these sizes), otherwise through the factorisation.
template <int M>
Covariance<M> spd_inverse(const Covariance<M>& S, const Eigen::LLT<Covariance<M>>& llt) {
  if constexpr (M <= 4) return S.inverse();
  else return llt.solve(Covariance<M>::Identity());
}

// z: innovation y − C x; C: measurement matrix; R: measurement noise covariance.
template <int N, int M>
UpdateOutcome joseph_update(StateVector<N>& x, Covariance<N>& P, const StateVector<M>& z,
                            const MeasurementMatrix<M, N>& C, const Covariance<M>& R,
                            double gate = std::numeric_limits<double>::infinity()) {
  // small fixed-size products: coefficient-based (lazyProduct), not Eigen's blocked GEMM
  const Eigen::Matrix<double, N, M> PCt = P.lazyProduct(C.transpose());
  const Covariance<M> S = C.lazyProduct(PCt) + R;
  const Eigen::LLT<Covariance<M>> llt(S);
  UpdateOutcome outcome;
  if (llt.info() != Eigen::Success) return outcome;
  const Covariance<M> S_inv = spd_inverse<M>(S, llt);
  outcome.nis = z.dot(S_inv * z);
  if (!(outcome.nis <= gate)) return outcome;
  // K = P Cᵀ S⁻¹
  const Eigen::Matrix<double, N, M> K = PCt.lazyProduct(S_inv);
  x += K * z;
  const Covariance<N> I_KC = Covariance<N>::Identity() - K.lazyProduct(C);
  const Covariance<N> joseph =
      I_KC.lazyProduct(P).lazyProduct(I_KC.transpose()) + K.lazyProduct(R).lazyProduct(K.transpose());
  P = joseph;
  P = 0.5 * (P + P.transpose());
  outcome.applied = true;
  return outcome;
}

template <int N>
bool all_finite(const Covariance<N>& P) {
  return P.allFinite() && (P.diagonal().array() >= 0.0).all();
}

}  // namespace imucal::filter
