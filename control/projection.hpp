#pragma once
// Projection adaptive law of paper 002, (19)-(21): phihat' = proj{Omega}, with the
// projection acting componentwise on a box [phi_lo, phi_hi] (Assumption 3, (15)):
//
//   proj{Omega_i} = 0        if phihat_i <= phi_lo_i and Omega_i < 0   (at lower bound, outward)
//                 = 0        if phihat_i >= phi_hi_i and Omega_i > 0   (at upper bound, outward)
//                 = Omega_i  otherwise                                  (inside, or pointing inward)
//
// (21) writes "phihat_i = phi_lo_i"; in floating point "at the bound" is read as
// "at or beyond", which is the same thing for an estimate kept inside the box by
// stepProjectedEuler below (its clamp makes equality exact).
//
// Why a componentwise box and a diagonal Gamma: in the Lyapunov derivative the projection
// leaves the term phitilde^T Gamma^{-1} (Omega - proj{Omega}), phitilde = phi - phihat.
// For diagonal Gamma it is a sum of phitilde_i Omega_i / Gamma_ii over frozen components;
// at the lower bound phitilde_i = phi_i - phi_lo_i >= 0 and Omega_i < 0, at the upper
// bound phitilde_i <= 0 and Omega_i > 0, so every such term is <= 0: projection never
// increases V. (With a non-diagonal Gamma that argument fails.)

#include <Eigen/Core>

namespace fbsim::control {

/// Box of admissible parameter values, Assumption 3 (15): lower <= phi <= upper.
struct ParameterBox {
  Eigen::VectorXd lower;  ///< phi_lo, r entries
  Eigen::VectorXd upper;  ///< phi_hi, r entries

  /// @throws std::invalid_argument naming `name` if sizes differ, an entry is not finite or
  ///         lower_i >= upper_i.
  void validate(const char* name = "ParameterBox") const;
  /// True if lower <= phi <= upper componentwise (sizes must match, else throws).
  bool contains(const Eigen::Ref<const Eigen::VectorXd>& phi) const;
};

/// proj{Omega} of (21) at the current estimate phihat (which must lie in the box).
/// @throws std::invalid_argument on size mismatch, non-finite input, or phihat outside box.
Eigen::VectorXd computeProjectedRate(const Eigen::Ref<const Eigen::VectorXd>& phihat,
                                     const Eigen::Ref<const Eigen::VectorXd>& omega,
                                     const ParameterBox& box);
/// The same into `rate` (size r; no allocation).
void computeProjectedRate(const Eigen::Ref<const Eigen::VectorXd>& phihat,
                          const Eigen::Ref<const Eigen::VectorXd>& omega, const ParameterBox& box,
                          Eigen::Ref<Eigen::VectorXd> rate);

/// One explicit Euler step of phihat' = proj{Omega} over dt, followed by a clamp onto the
/// box: phihat_next = clamp(phihat + dt proj{Omega}, lower, upper).
///
/// Why the clamp: (21) keeps the continuous-time estimate in the box, but an Euler step
/// taken from a point strictly inside (where proj{Omega} = Omega) can overshoot a bound by
/// up to dt |Omega_i|. The clamp is the Euclidean projection of the Euler step onto the box
/// (componentwise, consistent with the diagonal-Gamma projection above), so the discrete
/// estimate satisfies Assumption 3 at every step, the bound (39) on |tau| that uses it stays
/// valid, and the next step sees the estimate exactly at the bound and applies (21)'s
/// freeze. In the limit dt -> 0 it reduces to (21).
/// @throws std::invalid_argument as computeProjectedRate, or if dt is not finite or <= 0.
Eigen::VectorXd stepProjectedEuler(const Eigen::Ref<const Eigen::VectorXd>& phihat,
                                   const Eigen::Ref<const Eigen::VectorXd>& omega,
                                   const ParameterBox& box, double dt);
/// The same into `next` (size r; no allocation; may be phihat itself).
void stepProjectedEuler(const Eigen::Ref<const Eigen::VectorXd>& phihat, const Eigen::Ref<const Eigen::VectorXd>& omega,
                        const ParameterBox& box, double dt, Eigen::Ref<Eigen::VectorXd> next);

}  // namespace fbsim::control
