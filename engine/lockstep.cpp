#include "engine/lockstep.hpp"

#include "engine/errors.hpp"

#include <sstream>
#include <stdexcept>

namespace fbsim::engine {

JointLockstep::JointLockstep(World& world, MultiBody& body, Eigen::VectorXd effort_limit)
    : world_(world), body_(body), effort_limit_(std::move(effort_limit)) {
  if (effort_limit_.size() != body_.numDofs())
    throw std::invalid_argument("JointLockstep: effort_limit needs one value per joint (" +
                                std::to_string(body_.numDofs()) + ")");
  if ((effort_limit_.array() <= 0.0).any() || effort_limit_.hasNaN())
    throw std::invalid_argument("JointLockstep: effort limits must be positive");
}

JointMeasurement JointLockstep::measure() const { return {world_.time(), body_.q(), body_.qdot()}; }

void JointLockstep::measure(JointMeasurement& out) const {
  out.t = world_.time();
  body_.readState(out.q, out.qdot);
}

void JointLockstep::advanceInto(const Eigen::VectorXd& tau_command, const Eigen::VectorXd& disturbance,
                                LockstepStep& step) {
  const Eigen::Index n = effort_limit_.size();
  saturateInto(tau_command, step);
  if (disturbance.size() == 0) {
    step.disturbance.setZero(n);
  } else {
    step.disturbance = disturbance;
  }
  applyInPlace(step);
}

void JointLockstep::requireCommandSize(const Eigen::VectorXd& tau_command) const {
  if (tau_command.size() != effort_limit_.size())
    throw std::invalid_argument("JointLockstep: command has " + std::to_string(tau_command.size()) +
                                " entries, expected " + std::to_string(effort_limit_.size()));
}

void JointLockstep::saturateInto(const Eigen::VectorXd& tau_command, LockstepStep& step) const {
  requireCommandSize(tau_command);
  step.t = world_.time();
  step.tau_command = tau_command;
  step.tau_actuator = tau_command.cwiseMax(-effort_limit_).cwiseMin(effort_limit_);
  step.saturated_count = static_cast<int>((step.tau_actuator.array() != tau_command.array()).count());
}

void JointLockstep::applyInPlace(const LockstepStep& step) {
  if (step.disturbance.size() != step.tau_actuator.size())
    throw std::invalid_argument("JointLockstep: disturbance has the wrong size");
  if (!step.tau_command.allFinite() || !step.disturbance.allFinite()) {
    std::ostringstream os;
    os << "non-finite effort at t = " << step.t << " s (command " << step.tau_command.transpose() << ", disturbance "
       << step.disturbance.transpose() << ")";
    throw SimulationError(os.str());
  }
  applied_ = step.tau_actuator + step.disturbance;
  body_.addJointEfforts(applied_);
  world_.step();
  body_.readState(check_q_, check_qdot_);
  if (!check_q_.allFinite() || !check_qdot_.allFinite()) {
    std::ostringstream os;
    os << "state became non-finite at t = " << world_.time() << " s";
    throw SimulationError(os.str());
  }
}

Eigen::VectorXd JointLockstep::saturate(const Eigen::VectorXd& tau_command, int& count) const {
  requireCommandSize(tau_command);
  Eigen::VectorXd out = tau_command.cwiseMax(-effort_limit_).cwiseMin(effort_limit_);
  count = static_cast<int>(((out - tau_command).array() != 0.0).count());
  return out;
}

LockstepStep JointLockstep::advance(const Eigen::VectorXd& tau_command, const Eigen::VectorXd& disturbance) {
  LockstepStep step;
  advanceInto(tau_command, disturbance, step);
  return step;
}

LockstepStep JointLockstep::advanceWithFunction(const Eigen::VectorXd& tau_command,
                                                const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& disturbance) {
  LockstepStep step;
  advanceWithFunctionInto(
      tau_command, [&](const Eigen::VectorXd& tau_actuator, Eigen::VectorXd& w) { w = disturbance(tau_actuator); },
      step);
  return step;
}

}  // namespace fbsim::engine
