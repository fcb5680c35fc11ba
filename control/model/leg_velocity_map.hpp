#pragma once
// The velocity maps of a parallel robot whose legs each give one scalar closure equation
// (a rod of fixed length between an actuated point and a platform point): differentiated,
// leg i reads A.row(i) xdot = B(i, i) qdot_i, so A xdot = B qdot with B diagonal
// (the Delta robot and the rotary hexapod, docs/robots_spatial.md). Eigen only.

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/SVD>

namespace fbsim::control {

/// sigma_min / sigma_max of M (0 for the zero matrix): the normalised distance from
/// singularity the robots' measures use.
template <int N>
double inverseConditionNumber(const Eigen::Matrix<double, N, N>& M) {
  const Eigen::JacobiSVD<Eigen::Matrix<double, N, N>> svd(M);
  const Eigen::Matrix<double, N, 1> s = svd.singularValues();
  return s[0] > 0.0 ? s[N - 1] / s[0] : 0.0;
}

/// Forward velocity map xdot = A^-1 B qdot (the caller has checked A, Type II).
template <int N>
Eigen::Matrix<double, N, N> forwardFromLegRows(const Eigen::Matrix<double, N, N>& A,
                                               const Eigen::Matrix<double, N, N>& B) {
  const Eigen::Matrix<double, N, N> Jf = A.fullPivLu().solve(B);
  return Jf;
}

/// Inverse velocity map qdot = B^-1 A xdot, row by row (the caller has checked every
/// B(i, i), Type I).
template <int N>
Eigen::Matrix<double, N, N> inverseFromLegRows(const Eigen::Matrix<double, N, N>& A,
                                               const Eigen::Matrix<double, N, N>& B) {
  Eigen::Matrix<double, N, N> K;
  for (int i = 0; i < N; ++i) K.row(i) = A.row(i) / B(i, i);
  return K;
}

}  // namespace fbsim::control
