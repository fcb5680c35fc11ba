#include "control/stewart_controllers.hpp"

#include "control/model/internal_checks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/LU>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "control/saturation_functions.hpp"

namespace fbsim::control {

namespace {

using internal::checkPositiveEntries;
using internal::checkFiniteEntries;
using internal::checkStepArguments;

StewartVector6 solveLegForces(const StewartMatrix6& J_L_q, const StewartVector6& F, double cond,
                              double max_condition_number);

// The adaptive law's half of a step, after the law's F: Omega (20) and proj{Omega} (21) at
// the current estimate, and which parameters the projection freezes.
void computeAdaptation(const StewartControllerInput& in, const StewartVector6& tanh_for_adaptation,
                       const StewartAdaptiveLawParams& adaptation, const ParameterBox& box,
                       const StewartControllerState& state, StewartControllerOutput& out) {
  out.phihat = state.phihat;
  out.omega = computeAdaptationSignal(in.Y_q, in.qdot, tanh_for_adaptation, adaptation);
  computeProjectedRate(state.phihat, out.omega, box, out.phihat_dot);
  for (int i = 0; i < 3; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    out.projection_froze[ui] = out.phihat_dot[i] != out.omega[i];
    out.projection_clamped[ui] = false;
  }
}

// Explicit Euler on (19)-(21) over dt with the clamp, and the projection statistics.
void advanceAdaptation(double t, double dt, const StewartAdaptiveLawParams& adaptation, const ParameterBox& box,
                       StewartControllerState& state, StewartControllerOutput& out) {
  StewartParamVector next;
  stepProjectedEuler(state.phihat, out.omega, box, dt, next);

  // Projection statistics (observe only; `next` is what stepProjectedEuler returned).
  const StewartParamVector euler = state.phihat + dt * out.phihat_dot;  // before the clamp
  for (int i = 0; i < 3; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    out.projection_clamped[ui] = euler[i] < adaptation.phi_lo[i] || euler[i] > adaptation.phi_hi[i];
    if (out.projection_froze[ui]) ++state.projection_freeze_count[ui];
    if (out.projection_clamped[ui]) ++state.projection_clamp_count[ui];
    if (out.projection_froze[ui] || out.projection_clamped[ui]) {
      ++state.projection_count[ui];
      if (std::isnan(state.first_projection_t[ui])) state.first_projection_t[ui] = t;
      state.max_abs_omega_projected[i] = std::max(state.max_abs_omega_projected[i], std::abs(out.omega[i]));
    }
  }
  // The unprojected law (20), integrated alongside by the same explicit Euler.
  state.phihat_raw += dt * out.omega;
  state.phihat_raw_min = state.phihat_raw_min.cwiseMin(state.phihat_raw);
  state.phihat_raw_max = state.phihat_raw_max.cwiseMax(state.phihat_raw);
  state.phihat = next;
}

void resetState(const StewartAdaptiveLawParams& adaptation, StewartControllerState& state) {
  state = StewartControllerState{};
  state.phihat = adaptation.phihat0;
  state.phihat_raw = adaptation.phihat0;
  state.phihat_raw_min = adaptation.phihat0;
  state.phihat_raw_max = adaptation.phihat0;
}

}  // namespace

// ---- parameter validation ----------------------------------------------------------------

void StewartAdaptiveLawParams::validate(const char* owner) const {
  const std::string o(owner);
  checkPositiveEntries(Gamma, o + ".Gamma");
  if (!std::isfinite(eps) || !(eps > 0.0)) {
    throw std::invalid_argument(o + ".eps must be finite and > 0, got " + std::to_string(eps));
  }
  checkFiniteEntries(phi_lo, o + ".phi_lo");
  checkFiniteEntries(phi_hi, o + ".phi_hi");
  checkFiniteEntries(phihat0, o + ".phihat0");
  for (int i = 0; i < 3; ++i) {
    if (!(phi_lo[i] < phi_hi[i])) {
      throw std::invalid_argument(o + ".phi_lo[" + std::to_string(i) + "] = " +
                                  std::to_string(phi_lo[i]) + " must be < phi_hi[" +
                                  std::to_string(i) + "] = " + std::to_string(phi_hi[i]));
    }
    if (phihat0[i] < phi_lo[i] || phihat0[i] > phi_hi[i]) {
      throw std::invalid_argument(o + ".phihat0[" + std::to_string(i) + "] = " +
                                  std::to_string(phihat0[i]) + " is outside [phi_lo, phi_hi] = [" +
                                  std::to_string(phi_lo[i]) + ", " + std::to_string(phi_hi[i]) + "]");
    }
  }
}

ParameterBox StewartAdaptiveLawParams::box() const {
  ParameterBox b;
  b.lower = phi_lo;
  b.upper = phi_hi;
  return b;
}

void StewartActuatorParams::validate(const char* owner) const {
  const std::string o(owner);
  if (!std::isfinite(tau_max) || !(tau_max > 0.0)) {
    throw std::invalid_argument(o + ".tau_max must be finite and > 0, got " + std::to_string(tau_max));
  }
  if (!std::isfinite(max_condition_number) || !(max_condition_number >= 1.0)) {
    throw std::invalid_argument(o + ".max_condition_number must be finite and >= 1, got " +
                                std::to_string(max_condition_number));
  }
}

void TcacParams::validate() const {
  checkPositiveEntries(L_P1, "TcacParams.L_P1");
  checkPositiveEntries(L_P2, "TcacParams.L_P2");
  checkPositiveEntries(L_D, "TcacParams.L_D");
  checkPositiveEntries(K_P1, "TcacParams.K_P1");
  checkPositiveEntries(K_P2, "TcacParams.K_P2");
  checkPositiveEntries(K_D, "TcacParams.K_D");
  if (!std::isfinite(alpha) || !(alpha > 0.0) || !(alpha < 1.0)) {
    throw std::invalid_argument("TcacParams.alpha must be in (0, 1), got " + std::to_string(alpha));
  }
  adaptation.validate("TcacParams.adaptation");
  actuator.validate("TcacParams.actuator");
}

void AcParams::validate() const {
  checkPositiveEntries(L_P, "AcParams.L_P");
  checkPositiveEntries(L_D, "AcParams.L_D");
  adaptation.validate("AcParams.adaptation");
  actuator.validate("AcParams.actuator");
}

// ---- building blocks -----------------------------------------------------------------------

double computeConditionNumber(const StewartMatrix6& J_L_q) {
  // The eigenvalues of J^T J are the squared singular values; the symmetric eigensolver is
  // several times cheaper than the 6x6 Jacobi SVD (the step's largest cost after Bullet,
  // issue 11). Its smallest eigenvalue carries an error of ~eps sigma_max^2, i.e. a
  // relative error of ~eps cond^2 in cond: below cond = 1e4 that is < 1e-8 (at the
  // platform's cond of 3-650, < 5e-11). Above, or when anything is not finite, the SVD.
  {
    const StewartMatrix6 A = J_L_q.transpose() * J_L_q;
    const Eigen::SelfAdjointEigenSolver<StewartMatrix6> es(A, Eigen::EigenvaluesOnly);
    if (es.info() == Eigen::Success) {
      const auto& l = es.eigenvalues();  // ascending
      if (l[0] > 0.0 && std::isfinite(l[5])) {
        const double c = std::sqrt(l[5] / l[0]);
        if (c < 1e4) return c;
      }
    }
  }
  const Eigen::JacobiSVD<StewartMatrix6> svd(J_L_q);
  const auto& s = svd.singularValues();  // descending
  const double smin = s[5];
  if (!(smin > 0.0)) {
    return std::numeric_limits<double>::infinity();
  }
  return s[0] / smin;
}

namespace {
StewartVector6 solveLegForces(const StewartMatrix6& J_L_q, const StewartVector6& F, double cond,
                              double max_condition_number) {
  if (!std::isfinite(cond) || cond > max_condition_number) {
    throw std::domain_error("leg forces: J_L_q is singular or ill-conditioned (cond = " +
                            std::to_string(cond) + " > max_condition_number = " +
                            std::to_string(max_condition_number) +
                            "); tau = J_L^{-T} F is not defined at this configuration");
  }
  // tau = J^{-1} F with J = J_L^T (leg forces -> task-space generalized forces).
  const Eigen::PartialPivLU<StewartMatrix6> lu(J_L_q.transpose());
  return lu.solve(F);
}
}  // namespace

StewartVector6 computeLegForces(const StewartMatrix6& J_L_q, const StewartVector6& F,
                                double max_condition_number) {
  return solveLegForces(J_L_q, F, computeConditionNumber(J_L_q), max_condition_number);
}

StewartParamVector computeAdaptationSignal(const StewartRegressor& Y_q, const StewartVector6& qdot,
                                           const StewartVector6& tanh_term,
                                           const StewartAdaptiveLawParams& adaptation) {
  // (20): Omega = -Gamma Y^T (q' + eps Tanh(K_P1 dq)); sign derived in the header.
  const StewartParamVector y = Y_q.transpose() * (qdot + adaptation.eps * tanh_term);
  return -(adaptation.Gamma.asDiagonal() * y);
}

double computeInverseJacobianInfNorm(const StewartMatrix6& J_L_q) {
  return computeInverseJacobianInfNorm(J_L_q, computeConditionNumber(J_L_q));
}

double computeInverseJacobianInfNorm(const StewartMatrix6& J_L_q, double cond) {
  if (!std::isfinite(cond) || cond > 1.0 / std::numeric_limits<double>::epsilon()) {
    throw std::domain_error("computeInverseJacobianInfNorm: J_L_q is singular (cond = " +
                            std::to_string(cond) + ")");
  }
  const StewartMatrix6 J_inv = J_L_q.transpose().inverse();  // J^{-1} = J_L^{-T}
  return J_inv.cwiseAbs().rowwise().sum().maxCoeff();
}

double computeRegressorInfNorm(const StewartRegressor& Y_q) {
  return Y_q.cwiseAbs().rowwise().sum().maxCoeff();
}

namespace {
double boundPrefactor(const StewartAdaptiveLawParams& adaptation, double zeta_J, double zeta_Y) {
  if (!std::isfinite(zeta_J) || zeta_J < 0.0) {
    throw std::invalid_argument("computeTauBound39: zeta_J (max ||J^-1||_inf) must be finite and >= 0");
  }
  if (!std::isfinite(zeta_Y) || zeta_Y < 0.0) {
    throw std::invalid_argument("computeTauBound39: zeta_Y (max ||Y||_inf) must be finite and >= 0");
  }
  const StewartParamVector phi_bar = adaptation.phi_lo.cwiseAbs().cwiseMax(adaptation.phi_hi.cwiseAbs());
  return zeta_Y * phi_bar.norm();
}
}  // namespace

double computeTauBound39(const TcacParams& params, double zeta_J, double zeta_Y) {
  params.validate();
  const double gravity = boundPrefactor(params.adaptation, zeta_J, zeta_Y);
  // Diagonal gains: lambda_max = largest diagonal entry.
  return zeta_J * (gravity + params.L_P1.maxCoeff() + params.L_P2.maxCoeff() + params.L_D.maxCoeff());
}

double computeTauBound39(const AcParams& params, double zeta_J, double zeta_Y) {
  params.validate();
  const double gravity = boundPrefactor(params.adaptation, zeta_J, zeta_Y);
  return zeta_J * (gravity + params.L_P.maxCoeff() + params.L_D.maxCoeff());
}

double computeTauBound39(const StewartLawGains& gains, double zeta_J, double zeta_Y) {
  const double gravity = boundPrefactor(gains.adaptation, zeta_J, zeta_Y);
  if (gains.structure == StewartLawStructure::kAc) {
    return zeta_J * (gravity + gains.L_P1.maxCoeff() + gains.L_D.maxCoeff());
  }
  return zeta_J * (gravity + gains.L_P1.maxCoeff() + gains.L_P2.maxCoeff() + gains.L_D.maxCoeff());
}

Theorem1Conditions evaluateTheorem1Conditions(const TcacParams& params, double m_bar) {
  params.validate();
  if (!std::isfinite(m_bar) || !(m_bar > 0.0)) {
    throw std::invalid_argument("evaluateTheorem1Conditions: m_bar must be finite and > 0");
  }
  Theorem1Conditions c;
  const double eps = params.adaptation.eps;
  // lambda_min(K^{-1}) = 1 / lambda_max(K) for diagonal positive K.
  c.condition1_lhs = m_bar * eps * eps;
  c.condition1_rhs = params.L_P1.minCoeff() / params.K_P1.maxCoeff();
  c.condition1 = c.condition1_lhs <= c.condition1_rhs;
  c.condition2_lhs = eps;
  c.condition2_rhs = params.L_P1.minCoeff() / params.K_D.maxCoeff() / params.L_D.minCoeff();
  c.condition2 = c.condition2_lhs <= c.condition2_rhs;
  return c;
}

// ---- the output stage -----------------------------------------------------------------------

void computeActuatorStage(const StewartMatrix6& J_L_q, const StewartActuatorParams& actuator,
                          StewartControllerOutput& out) {
  out.condition_number_J_L = computeConditionNumber(J_L_q);
  out.tau_unsaturated = solveLegForces(J_L_q, out.F, out.condition_number_J_L, actuator.max_condition_number);
  out.tau = out.tau_unsaturated;
  out.n_saturated = 0;
  for (int i = 0; i < 6; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    out.saturated[ui] = false;
    if (actuator.saturate && std::abs(out.tau_unsaturated[i]) > actuator.tau_max) {
      out.tau[i] = std::clamp(out.tau_unsaturated[i], -actuator.tau_max, actuator.tau_max);
      out.saturated[ui] = true;
      ++out.n_saturated;
    }
  }
  out.F_applied = J_L_q.transpose() * out.tau;
}

void recordActuatorStatistics(const StewartControllerOutput& out, double t, StewartControllerState& state) {
  for (int i = 0; i < 6; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (out.saturated[ui]) ++state.saturation_count[ui];
  }
  if (out.n_saturated > 0) ++state.steps_with_saturation;
  state.max_abs_tau_unsaturated = std::max(state.max_abs_tau_unsaturated, out.tau_unsaturated.cwiseAbs().maxCoeff());
  ++state.steps;
  state.last_t = t;
}

// ---- the adaptive controllers ---------------------------------------------------------------

StewartLawGains lawGainsOf(const TcacParams& params) {
  params.validate();
  StewartLawGains g;
  static_cast<TcacParams&>(g) = params;
  g.structure = StewartLawStructure::kTcac;
  return g;
}

StewartLawGains lawGainsOf(const AcParams& params) {
  params.validate();
  StewartLawGains g;  // K_P1 = K_P2 = K_D = I (TcacParams' defaults)
  g.structure = StewartLawStructure::kAc;
  g.L_P1 = params.L_P;
  g.L_P2.setZero();
  g.L_D = params.L_D;
  g.adaptation = params.adaptation;
  g.actuator = params.actuator;
  return g;
}

StewartAdaptiveController::StewartAdaptiveController(const TcacParams& params)
    : gains_(lawGainsOf(params)), box_(gains_.adaptation.box()) {
  reset();
}

StewartAdaptiveController::StewartAdaptiveController(const AcParams& params)
    : gains_(lawGainsOf(params)), box_(gains_.adaptation.box()) {
  reset();
}

void StewartAdaptiveController::reset() {
  resetState(gains_.adaptation, state_);
  out_ = Output{};
  have_output_ = false;
}

const StewartControllerOutput& StewartAdaptiveController::computeOutput(const StewartControllerInput& in) {
  const bool tcac = gains_.structure == StewartLawStructure::kTcac;
  checkStepArguments(tcac ? "TCAC computeOutput" : "AC computeOutput", in);
  have_output_ = false;
  Output out;
  const StewartVector6 dq = in.q - in.q_des;  // (16)
  StewartVector6 T1, TD;
  if (tcac) {
    T1 = computeTanh(StewartVector6(gains_.K_P1.cwiseProduct(dq)));
    TD = computeTanh(StewartVector6(gains_.K_D.cwiseProduct(in.qdot)));
  } else {  // (22): K_P1 = K_D = I
    T1 = computeTanh(dq);
    TD = computeTanh(in.qdot);
  }
  out.F_gravity = in.Y_q * state_.phihat;
  out.F_P1 = gains_.L_P1.cwiseProduct(T1);
  out.F_D = gains_.L_D.cwiseProduct(TD);
  if (tcac) {
    const StewartVector6 T2 = computeTanh(StewartVector6(gains_.K_P2.cwiseProduct(computeSig(dq, gains_.alpha))));
    out.F_P2 = gains_.L_P2.cwiseProduct(T2);
    out.F = out.F_gravity - out.F_P1 - out.F_P2 - out.F_D;  // bracket of (17)
  } else {
    out.F_P2.setZero();
    out.F = out.F_gravity - out.F_P1 - out.F_D;  // (22)
  }
  computeActuatorStage(in.J_L_q, gains_.actuator, out);
  // Adaptive law: (20) with T1 (AC: K_P1 = I, Remark 4, with Table 1's AC Gamma and eps).
  computeAdaptation(in, T1, gains_.adaptation, box_, state_, out);
  out_ = out;
  t_ = in.t;
  have_output_ = true;
  return out_;
}

void StewartAdaptiveController::advance(double dt) {
  internal::checkTimeStep(gains_.structure == StewartLawStructure::kTcac ? "TCAC advance" : "AC advance", dt);
  if (!have_output_) {
    throw std::logic_error("StewartAdaptiveController::advance: computeOutput has not been called since the last advance");
  }
  recordActuatorStatistics(out_, t_, state_);
  advanceAdaptation(t_, dt, gains_.adaptation, box_, state_, out_);
  have_output_ = false;
}

}  // namespace fbsim::control
