#pragma once
// Elementwise bounded / fractional-power functions of paper 002 (Zhao, Spurgeon, Liang, Li,
// Zhu, "A new terminal converging adaptive control for 6-DOF parallel robotic manipulators
// with bounded control inputs"), definitions (4)-(9):
//
//   (4) Tanh(x)        = [tanh(x_1), ..., tanh(x_n)]^T
//   (5) sqrt(lnCosh(x)) = [sqrt(ln cosh(x_1)), ..., sqrt(ln cosh(x_n))]^T
//   (6) Sech^2(x)      = [sech^2(x_1), ..., sech^2(x_n)]^T
//   (7) sig(x)^alpha   = [|x_1|^alpha sgn(x_1), ..., |x_n|^alpha sgn(x_n)]^T
//   (8) int_0^{dx} Tanh(K sig(r)^alpha) dr, elementwise with the diagonal gains k_ii
//
// Pure functions over Eigen vectors, no state. Sizes are checked where two vectors meet.

#include <Eigen/Core>

namespace fbsim::control {

/// Sign function with sgn(0) = 0 (the convention under which sig(0)^alpha = 0 for every
/// alpha >= 0, including alpha = 0 where |0|^0 would otherwise read as 1).
double sgn(double x);

/// Scalar sig(x)^alpha = |x|^alpha sgn(x), (7).
/// alpha = 1 gives x, alpha = 0 gives sgn(x); sig(0)^alpha = 0.
/// @throws std::invalid_argument if alpha is negative or not finite (sig(x)^alpha with
///         alpha < 0 is unbounded at x = 0, which no controller of the paper uses).
double sigPow(double x, double alpha);

/// Elementwise sig(x)^alpha, (7).
/// @throws std::invalid_argument as sigPow.
Eigen::VectorXd computeSig(const Eigen::Ref<const Eigen::VectorXd>& x, double alpha);

/// Elementwise tanh, (4).
Eigen::VectorXd computeTanh(const Eigen::Ref<const Eigen::VectorXd>& x);

/// computeSig and computeTanh of a fixed-size vector, without a heap temporary: every entry
/// through the same scalar function, so the same numbers.
template <int N>
  requires(N > 0)
Eigen::Matrix<double, N, 1> computeSig(const Eigen::Matrix<double, N, 1>& x, double alpha) {
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) out[i] = sigPow(x[i], alpha);
  return out;
}
template <int N>
  requires(N > 0)
Eigen::Matrix<double, N, 1> computeTanh(const Eigen::Matrix<double, N, 1>& x) {
  return x.array().tanh().matrix();
}

/// Elementwise sech^2 = 1 - tanh^2, (6) (the derivative of (4)).
Eigen::VectorXd computeSech2(const Eigen::Ref<const Eigen::VectorXd>& x);

/// Scalar ln(cosh(x)), evaluated as log1p(2 sinh^2(x/2)) for |x| <= 1 (accurate x^2/2
/// behaviour near 0) and |x| + log1p(exp(-2|x|)) - ln 2 beyond (no overflow of cosh).
double lnCosh(double x);

/// Elementwise ln(cosh(x)) (the square of (5)).
Eigen::VectorXd computeLnCosh(const Eigen::Ref<const Eigen::VectorXd>& x);

/// Scalar I(a) = int_0^a tanh(k sig(r)^alpha) dr, the one-axis term of (8).
/// The integrand is odd in r, so I(a) = I(|a|) >= 0. Closed forms exist only for special
/// alpha (alpha = 1: ln(cosh(k a))/k; alpha = 0: tanh(k)|a|); in general it is computed by
/// Gauss-Legendre quadrature after the substitution r = |a| u^4, which turns the r^alpha
/// cusp at r = 0 into the smooth factor u^(3 + 4 alpha); fixed nodes make I a smooth
/// function of a (important when it is differentiated numerically in a Lyapunov test).
/// Accuracy: relative error below 1e-12 for k |a|^alpha <= 50 and alpha in [0.1, 1]
/// (worst 5.4e-13 against 30-digit tanh-sinh quadrature on a grid of k, a, alpha; the unit
/// tests check alpha = 0.6 against a series and alpha = 0, 1 against closed forms).
/// @throws std::invalid_argument if k < 0, alpha < 0 or either is not finite.
double integrateTanhSig(double a, double k, double alpha);

/// Elementwise (8): out_i = int_0^{dx_i} tanh(k_i sig(r)^alpha) dr, k the diagonal of K.
/// @throws std::invalid_argument if sizes of dx and k differ, or as integrateTanhSig.
Eigen::VectorXd computeIntegralTanhSig(const Eigen::Ref<const Eigen::VectorXd>& dx,
                                       const Eigen::Ref<const Eigen::VectorXd>& k, double alpha);

}  // namespace fbsim::control
