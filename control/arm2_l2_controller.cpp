#include "control/arm2_l2_controller.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace fbsim::control {

namespace {

std::string str(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

void requirePositiveDiagonal(const Eigen::Vector2d& d, const char* name) {
  for (int i = 0; i < 2; ++i) {
    if (!std::isfinite(d(i)) || d(i) <= 0.0) {
      throw std::invalid_argument(std::string("Arm2L2Params: ") + name + "[" + std::to_string(i) +
                                  "] must be positive and finite, got " + str(d(i)));
    }
  }
}

Arm2L2Params validated(const Arm2Model& model, const Arm2L2Params& params) {
  validateArm2Model(model);
  validateArm2L2Params(params);
  return params;
}

}  // namespace

std::string toString(Arm2L2Law law) { return law == Arm2L2Law::Full ? "full" : "pre_feedback"; }

Arm2L2Law parseArm2L2Law(const std::string& name) {
  if (name == "full") return Arm2L2Law::Full;
  if (name == "pre_feedback") return Arm2L2Law::PreFeedback;
  throw std::invalid_argument("must be \"full\" or \"pre_feedback\" (got \"" + name + "\")");
}

std::string toString(Arm2GradientTheta mode) { return mode == Arm2GradientTheta::Oracle ? "oracle" : "estimate"; }

Arm2GradientTheta parseArm2GradientTheta(const std::string& name) {
  if (name == "estimate") return Arm2GradientTheta::Estimate;
  if (name == "oracle") return Arm2GradientTheta::Oracle;
  throw std::invalid_argument("must be \"estimate\" or \"oracle\" (got \"" + name + "\")");
}

void validateArm2L2Params(const Arm2L2Params& p) {
  if (!p.q0.allFinite()) throw std::invalid_argument("Arm2L2Params: q0 must be finite");
  requirePositiveDiagonal(p.lambda, "lambda (Lambda)");
  requirePositiveDiagonal(p.k_d, "k_d (K_D)");
  requirePositiveDiagonal(p.k_d1, "k_d1 (K_D1)");
  if (!std::isfinite(p.gamma0) || p.gamma0 <= 0.0) {
    throw std::invalid_argument("Arm2L2Params: gamma0 (Gamma0 = lambda3) must be positive, got " + str(p.gamma0));
  }
  if (!p.Q.allFinite() || (p.Q - p.Q.transpose()).cwiseAbs().maxCoeff() > 1e-12 * std::max(1.0, p.Q.cwiseAbs().maxCoeff())) {
    throw std::invalid_argument("Arm2L2Params: Q must be finite and symmetric");
  }
  Eigen::LLT<Matrix5d> llt(p.Q);
  if (llt.info() != Eigen::Success) {
    throw std::invalid_argument("Arm2L2Params: Q must be positive definite (Cholesky failed)");
  }
  if (!p.h.allFinite() || std::abs(p.h.determinant()) <= 1e-12 * std::max(1.0, p.h.squaredNorm())) {
    throw std::invalid_argument("Arm2L2Params: h (weighting h(X) of (4.1)) must be finite with full column rank");
  }
  if (!std::isfinite(p.delay) || p.delay < 0.0) {
    throw std::invalid_argument("Arm2L2Params: delay h must be >= 0 and finite, got " + str(p.delay));
  }
  if (!std::isfinite(p.dt) || p.dt <= 0.0) {
    throw std::invalid_argument("Arm2L2Params: dt must be positive and finite, got " + str(p.dt));
  }
  if (!std::isfinite(p.gamma) || p.gamma <= 0.0) {
    throw std::invalid_argument("Arm2L2Params: gamma must be positive, got " + str(p.gamma));
  }
  const double gamma2 = p.gamma * p.gamma;
  if (!(gamma2 > p.k_d.maxCoeff())) {
    throw std::invalid_argument("Arm2L2Params: Theorem 4.1 (section 5) needs gamma^2 > max(k_d1, k_d2): gamma^2 = " +
                                str(gamma2) + ", max(k_d) = " + str(p.k_d.maxCoeff()));
  }
  if (!(p.k_d1.minCoeff() >= 1.0 / (2.0 * gamma2))) {
    throw std::invalid_argument(
        "Arm2L2Params: condition (4.6) R - gd gd'/(2 gamma^2) >= 0 needs min(k_d11, k_d22) >= 1/(2 gamma^2): "
        "min(k_d1) = " +
        str(p.k_d1.minCoeff()) + ", 1/(2 gamma^2) = " + str(1.0 / (2.0 * gamma2)));
  }
  if (!std::isfinite(p.thetahat_initial)) throw std::invalid_argument("Arm2L2Params: thetahat_initial must be finite");
  if (!p.qdot_initial.allFinite()) throw std::invalid_argument("Arm2L2Params: qdot_initial must be finite");
  if (p.gradient_theta == Arm2GradientTheta::Oracle && !std::isfinite(p.theta_oracle)) {
    throw std::invalid_argument("Arm2L2Params: gradient_theta = oracle needs a finite theta_oracle (true payload)");
  }
}

namespace {
// dH/dX and H from M(q) or dM/dq2 already evaluated (the public functions and
// Arm2HamiltonianAtPayload share them).
Vector5d hamiltonianGradient(const Arm2L2Params& params, const Eigen::Matrix2d& dM_dq2, double theta,
                             const Eigen::Vector2d& q, const Eigen::Vector2d& qdot, double thetahat) {
  // d/dq_i (1/2 p' M^-1 p) at fixed p = -1/2 q' dM/dq_i q'; M depends on q2 only.
  Vector5d g;
  g(0) = params.lambda(0) * (q(0) - params.q0(0));
  g(1) = -0.5 * qdot.dot(dM_dq2 * qdot) + params.lambda(1) * (q(1) - params.q0(1));
  g(2) = qdot(0);
  g(3) = qdot(1);
  g(4) = params.gamma0 * (thetahat - theta);
  return g;
}

double hamiltonian(const Arm2L2Params& params, const Eigen::Matrix2d& M, double theta, const Eigen::Vector2d& q,
                   const Eigen::Vector2d& qdot, double thetahat) {
  const Eigen::Vector2d e = q - params.q0;
  const double dtheta = thetahat - theta;
  const double kinetic = 0.5 * qdot.dot(M * qdot);  // computeArm2KineticEnergy
  return kinetic + 0.5 * e.dot(params.lambda.cwiseProduct(e)) + 0.5 * params.gamma0 * dtheta * dtheta;
}
}  // namespace

Vector5d computeArm2HamiltonianGradient(const Arm2Model& model, const Arm2L2Params& params, double theta,
                                        const Eigen::Vector2d& q, const Eigen::Vector2d& qdot, double thetahat) {
  return hamiltonianGradient(params, computeArm2MassMatrixDerivativeQ2(model, theta, q), theta, q, qdot, thetahat);
}

double computeArm2Hamiltonian(const Arm2Model& model, const Arm2L2Params& params, double theta,
                              const Eigen::Vector2d& q, const Eigen::Vector2d& qdot, double thetahat) {
  return hamiltonian(params, computeArm2MassMatrix(model, theta, q), theta, q, qdot, thetahat);
}

Arm2HamiltonianAtPayload::Arm2HamiltonianAtPayload(const Arm2Model& model, const Arm2L2Params& params, double theta)
    : params_(params), theta_(theta), lumped_(computeArm2Lumped(model, theta)) {}

Arm2HamiltonianAtPayload::Value Arm2HamiltonianAtPayload::operator()(const Eigen::Vector2d& q,
                                                                    const Eigen::Vector2d& qdot,
                                                                    double thetahat) const {
  const double s2 = std::sin(q(1));
  const double c2 = std::cos(q(1));
  Value v;
  v.H = hamiltonian(params_, computeArm2MassMatrix(lumped_, c2), theta_, q, qdot, thetahat);
  v.dHdX = hamiltonianGradient(params_, computeArm2MassMatrixDerivativeQ2(lumped_, s2), theta_, q, qdot, thetahat);
  return v;
}

namespace {
// The formulas of the public functions below with the gravity terms G0(q) and Phi(q)
// given, so that one controller step evaluates cos q1 and cos(q1 + q2) once instead of
// four times each; the arithmetic is the same, so are the numbers.
Eigen::Vector2d preFeedbackTorque(const Arm2L2Params& params, const Eigen::Vector2d& q, const Eigen::Vector2d& G0,
                                  const Eigen::Vector2d& Phi, const Eigen::Vector2d& qdot,
                                  const Eigen::Vector2d& qdot_delayed, double thetahat, double thetahat_delayed) {
  return G0 + 0.5 * Phi * thetahat + 0.5 * Phi * thetahat_delayed -
         params.lambda.cwiseProduct(q - params.q0) - params.k_d.cwiseProduct(qdot_delayed) -
         params.k_d1.cwiseProduct(qdot);
}

double thetaHatRate(const Arm2L2Params& params, const Eigen::Vector2d& Phi, const Eigen::Vector2d& qdot,
                    const Eigen::Vector2d& qdot_delayed) {
  return -0.5 / params.gamma0 * Phi.dot(qdot) - 0.5 / params.gamma0 * Phi.dot(qdot_delayed);
}

Matrix5d j1MinusR1(const Arm2L2Params& params, const Eigen::Vector2d& Phi) {
  const Eigen::Vector2d b = 0.5 / params.gamma0 * Phi;
  Matrix5d A = Matrix5d::Zero();
  A(2, 2) = -params.k_d(0);
  A(3, 3) = -params.k_d(1);
  A.block<2, 1>(2, 4) = b;
  A.block<1, 2>(4, 2) = -b.transpose();
  return A;
}

Eigen::Vector2d l2Input(const Arm2L2Params& params, const Matrix5d& Q_inv, const Matrix5d& A, const Vector5d& dHdX) {
  // S x with S = Q + (J1 - R1) Q^-1 (J1 - R1)'; gc^+ = gc' picks the momentum rows 2..3.
  const Vector5d Sx = params.Q * dHdX + A * (Q_inv * (A.transpose() * dHdX));
  const Eigen::Vector2d x_p = dHdX.segment<2>(2);  // gc' dH/dX
  return -0.5 * (Sx.segment<2>(2) + params.h.transpose() * (params.h * x_p));
}
}  // namespace

Eigen::Vector2d computeArm2PreFeedbackTorque(const Arm2Model& model, const Arm2L2Params& params,
                                             const Eigen::Vector2d& q, const Eigen::Vector2d& qdot,
                                             const Eigen::Vector2d& qdot_delayed, double thetahat,
                                             double thetahat_delayed) {
  const Eigen::Vector2d Phi = computeArm2GravityRegressor(model, q);
  return preFeedbackTorque(params, q, computeArm2NominalGravity(model, q), Phi, qdot, qdot_delayed, thetahat,
                           thetahat_delayed);
}

double computeArm2ThetaHatRate(const Arm2Model& model, const Arm2L2Params& params, const Eigen::Vector2d& q,
                               const Eigen::Vector2d& qdot, const Eigen::Vector2d& qdot_delayed) {
  const Eigen::Vector2d Phi = computeArm2GravityRegressor(model, q);
  return thetaHatRate(params, Phi, qdot, qdot_delayed);
}

Matrix5d computeArm2JMinusR(const Arm2Model& model, const Arm2L2Params& params, const Eigen::Vector2d& q) {
  const Eigen::Vector2d b = 0.5 / params.gamma0 * computeArm2GravityRegressor(model, q);  // 1/2 Phi Gamma0^-1
  Matrix5d A = Matrix5d::Zero();
  A(0, 2) = 1.0;
  A(1, 3) = 1.0;
  A(2, 0) = -1.0;
  A(3, 1) = -1.0;
  A(2, 2) = -params.k_d1(0);
  A(3, 3) = -params.k_d1(1);
  A.block<2, 1>(2, 4) = b;
  A.block<1, 2>(4, 2) = -b.transpose();
  return A;
}

Matrix5d computeArm2J1MinusR1(const Arm2Model& model, const Arm2L2Params& params, const Eigen::Vector2d& q) {
  const Eigen::Vector2d Phi = computeArm2GravityRegressor(model, q);
  return j1MinusR1(params, Phi);
}

Eigen::Vector2d computeArm2L2Input(const Arm2Model& model, const Arm2L2Params& params, const Matrix5d& Q_inv,
                                   const Eigen::Vector2d& q, const Vector5d& dHdX) {
  const Matrix5d A = computeArm2J1MinusR1(model, params, q);
  return l2Input(params, Q_inv, A, dHdX);
}

Eigen::Vector2d computeArm2PenaltyOutput(const Arm2L2Params& params, const Vector5d& dHdX) {
  return params.h * dHdX.segment<2>(2);
}

Arm2L2Controller::Arm2L2Controller(const Arm2Model& model, const Arm2L2Params& params)
    : model_(model),
      params_(validated(model, params)),
      Q_inv_(Matrix5d::Identity()),
      qdot_line_(DelayLine::withConstantHistory(params.qdot_initial, params.dt, params.delay)),
      thetahat_line_(
          DelayLine::withConstantHistory(Eigen::VectorXd::Constant(1, params.thetahat_initial), params.dt, params.delay)) {
  Q_inv_ = params_.Q.llt().solve(Matrix5d::Identity());
  reset();
}

void Arm2L2Controller::reset() {
  qdot_line_.reset();
  thetahat_line_.reset();
  thetahat_ = params_.thetahat_initial;
  k_ = 0;
  out_ = Arm2L2Output{};
  have_output_ = false;
}

const Arm2L2Output& Arm2L2Controller::computeOutput(const Arm2L2Input& in) {
  const double t = in.t;
  const Eigen::Vector2d& q = in.q;
  const Eigen::Vector2d& qdot = in.qdot;
  const double t_k = static_cast<double>(k_) * params_.dt;
  if (std::abs(t - t_k) > 1e-9 + 1e-9 * std::abs(t)) {
    throw std::logic_error("Arm2L2Controller::computeOutput: expected t = k dt = " + str(t_k) + " (k = " +
                           std::to_string(k_) + "), got t = " + str(t) + "; the controller runs in lockstep at its dt");
  }
  if (have_output_) {
    throw std::logic_error("Arm2L2Controller::computeOutput: called twice for step k = " + std::to_string(k_) +
                           " (the delay lines record one sample per step; call advance(dt) in between)");
  }
  if (!q.allFinite() || !qdot.allFinite()) {
    throw std::invalid_argument("Arm2L2Controller::computeOutput: q or q' is not finite at t = " + str(t));
  }
  // The delay lines record this step's samples q'(t_k), thetahat(t_k), then give t_k - h.
  scratch2_ = qdot;
  qdot_line_.push(scratch2_);
  qdot_line_.delayed(scratch2_);
  out_.qdot_delayed = scratch2_;

  scratch1_(0) = thetahat_;
  thetahat_line_.push(scratch1_);
  thetahat_line_.delayed(scratch1_);
  out_.thetahat = thetahat_;
  out_.thetahat_delayed = scratch1_(0);

  // cos q1, cos(q1 + q2) and sin q2 once per step (the same numbers as the functions of q).
  const double cos_q1 = std::cos(q(0));
  const double cos_q12 = std::cos(q(0) + q(1));
  const Eigen::Vector2d Phi = computeArm2GravityRegressor(model_, cos_q1, cos_q12);
  out_.tau_pre = preFeedbackTorque(params_, q, computeArm2NominalGravity(model_, cos_q1, cos_q12), Phi, qdot,
                                   out_.qdot_delayed, out_.thetahat, out_.thetahat_delayed);
  const double theta_gradient =
      params_.gradient_theta == Arm2GradientTheta::Oracle ? params_.theta_oracle : thetahat_;
  out_.dHdX = hamiltonianGradient(
      params_, computeArm2MassMatrixDerivativeQ2(computeArm2Lumped(model_, theta_gradient), std::sin(q(1))),
      theta_gradient, q, qdot, thetahat_);
  out_.z = computeArm2PenaltyOutput(params_, out_.dHdX);
  if (params_.law == Arm2L2Law::Full) {
    const Matrix5d A = j1MinusR1(params_, Phi);
    out_.u = l2Input(params_, Q_inv_, A, out_.dHdX);
  } else {
    out_.u.setZero();
  }
  out_.tau = out_.tau_pre + out_.u;

  out_.thetahat_rate = thetaHatRate(params_, Phi, qdot, out_.qdot_delayed);
  have_output_ = true;
  return out_;
}

void Arm2L2Controller::advance(double dt) {
  if (!(dt == params_.dt)) {
    throw std::invalid_argument("Arm2L2Controller::advance: dt = " + str(dt) + " differs from the controller's dt = " +
                                str(params_.dt) + " (it runs in lockstep at its dt)");
  }
  if (!have_output_) {
    throw std::logic_error("Arm2L2Controller::advance: computeOutput has not been called since the last advance");
  }
  thetahat_ += params_.dt * out_.thetahat_rate;  // explicit Euler to t_{k+1}
  ++k_;
  have_output_ = false;
}

}  // namespace fbsim::control
