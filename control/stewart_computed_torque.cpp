#include "control/stewart_computed_torque.hpp"

#include "control/model/internal_checks.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/LU>

namespace fbsim::control {

namespace {

using internal::checkPositiveEntries;
using internal::checkFiniteEntries;
using internal::checkStepArguments;

constexpr const char* kParamsOwner = "StewartComputedTorqueParams";
constexpr const char* kStepWho = "StewartComputedTorqueController::computeOutput";

void checkDesired(const StewartDesiredMotion& d, const std::string& name) {
  const std::string w(kStepWho);
  checkFiniteEntries(d.q, w + ": " + name + " q");
  checkFiniteEntries(d.qdot, w + ": " + name + " qdot");
  checkFiniteEntries(d.qddot, w + ": " + name + " qddot");
}

}  // namespace

// ---- parameters ---------------------------------------------------------------------------

void StewartComputedTorqueParams::validate() const {
  const std::string o(kParamsOwner);
  checkPositiveEntries(K_P, o + ".K_P");
  checkPositiveEntries(K_D, o + ".K_D");
  if (!std::isfinite(gravity) || !(gravity >= 0.0)) {
    throw std::invalid_argument(o + ".gravity must be finite and >= 0, got " + std::to_string(gravity));
  }
  actuator.validate("StewartComputedTorqueParams.actuator");
}

// ---- controller ---------------------------------------------------------------------------

StewartComputedTorqueController::StewartComputedTorqueController(StewartComputedTorqueParams params,
                                                                 StewartGeometry model,
                                                                 StewartDynamicsOptions options)
    : params_(std::move(params)), model_(std::move(model)), options_(options) {
  params_.validate();
  validateStewartDynamicsOptions(options_, "StewartComputedTorqueController");
  if (!(options_.gravity == params_.gravity)) {
    throw std::invalid_argument("StewartComputedTorqueController: options.gravity = " +
                                std::to_string(options_.gravity) + " differs from params.gravity = " +
                                std::to_string(params_.gravity) +
                                " (the model's G uses one gravity; set both to the same value)");
  }
  validateStewartGeometry(model_, "StewartComputedTorqueController model");
  phi_model_ = stewartMassParameters(model_);
  reset();
}

void StewartComputedTorqueController::reset() {
  state_ = StewartControllerState{};
  state_.phihat = phi_model_;
  state_.phihat_raw = phi_model_;
  state_.phihat_raw_min = phi_model_;
  state_.phihat_raw_max = phi_model_;
  terms_ = StewartComputedTorqueTerms{};
  out_ = StewartControllerOutput{};
  have_output_ = false;
}

void StewartComputedTorqueController::setDesiredTrajectory(StewartDesiredTrajectory trajectory) {
  if (!trajectory) {
    throw std::invalid_argument(
        "StewartComputedTorqueController::setDesiredTrajectory: the trajectory function is empty");
  }
  trajectory_ = std::move(trajectory);
}

const StewartControllerOutput& StewartComputedTorqueController::computeOutput(const StewartControllerInput& in) {
  checkStepArguments(kStepWho, in);
  StewartDesiredMotion desired;
  if (trajectory_) {
    desired = trajectory_(in.t);
    checkDesired(desired, "desired trajectory at t = " + std::to_string(in.t) + ":");
  } else {
    desired.q = in.q_des;  // set point: q_des' = q_des'' = 0
  }
  return computeOutput(in, desired);
}

const StewartControllerOutput& StewartComputedTorqueController::computeOutput(const StewartControllerInput& in,
                                                                             const StewartDesiredMotion& desired) {
  checkStepArguments(kStepWho, in);
  checkDesired(desired, "desired");
  have_output_ = false;

  StewartComputedTorqueTerms terms;
  terms.desired = desired;
  terms.e = in.q - desired.q;
  terms.edot = in.qdot - desired.qdot;
  terms.v = desired.qddot - params_.K_D.cwiseProduct(terms.edot) - params_.K_P.cwiseProduct(terms.e);
  terms.model = computeStewartDynamics(model_, in.q, in.qdot, options_);
  const StewartMatrix6& M = terms.model.M;

  StewartControllerOutput out;
  out.F_gravity = terms.model.G;
  out.F_P1 = M * params_.K_P.cwiseProduct(terms.e);
  out.F_D = M * params_.K_D.cwiseProduct(terms.edot);
  out.F_P2 = -(M * desired.qddot + terms.model.C * in.qdot);
  out.F = M * terms.v + terms.model.C * in.qdot + terms.model.G;

  // tau = J_L^{-T} F and the per-leg clamp, as TCAC/AC; refused near a singular J_L (same
  // threshold and measure), reported as the model's singularity error.
  try {
    computeActuatorStage(in.J_L_q, params_.actuator, out);
  } catch (const std::domain_error&) {
    const double cond = out.condition_number_J_L;
    const double rcond = std::isfinite(cond) ? 1.0 / cond : 0.0;
    throw StewartSingularityError(std::string(kStepWho) + ": the leg Jacobian J_L_q is singular or "
                                  "ill-conditioned (cond = " + std::to_string(cond) +
                                  ", rcond = " + std::to_string(rcond) + " < 1 / actuator.max_condition_number = " +
                                  std::to_string(1.0 / params_.actuator.max_condition_number) +
                                  "); tau = J_L^{-T} F is not defined at this configuration");
  }
  out.phihat = phi_model_;
  out.omega.setZero();
  out.phihat_dot.setZero();

  out_ = out;
  t_ = in.t;
  terms_ = std::move(terms);
  have_output_ = true;
  return out_;
}

void StewartComputedTorqueController::advance(double dt) {
  internal::checkTimeStep("StewartComputedTorqueController::advance", dt);
  if (!have_output_) {
    throw std::logic_error(
        "StewartComputedTorqueController::advance: computeOutput has not been called since the last advance");
  }
  // The law has no internal dynamics: the step only counts (saturation, steps).
  recordActuatorStatistics(out_, t_, state_);
  have_output_ = false;
}

}  // namespace fbsim::control
