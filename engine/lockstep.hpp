#pragma once
// The lockstep loop between a controller and a joint-space multibody, one fixed step at
// a time:  measure (t, q, q') -> controller -> saturate -> add disturbance -> step.
// The controller is the caller's (control/ never sees Bullet); this class owns the
// order of operations, the actuator saturation and the divergence check.

#include "engine/multibody.hpp"
#include "engine/world.hpp"

#include <Eigen/Core>

#include <functional>
#include <type_traits>
#include <utility>

namespace fbsim::engine {

struct JointMeasurement {
  double t = 0.0;      ///< [s]
  Eigen::VectorXd q;   ///< joint positions
  Eigen::VectorXd qdot;  ///< joint rates
};

struct LockstepStep {
  double t = 0.0;                   ///< time at which the efforts were applied [s]
  Eigen::VectorXd tau_command;      ///< what the controller asked for
  Eigen::VectorXd tau_actuator;     ///< after saturation
  Eigen::VectorXd disturbance;      ///< additive, not subject to saturation
  int saturated_count = 0;          ///< joints whose command was clipped this step
};

class JointLockstep {
 public:
  /// `effort_limit` (size n, > 0; +inf for none) bounds |tau_i| at the actuator.
  /// @throws std::invalid_argument on size or non-positive limits.
  JointLockstep(World& world, MultiBody& body, Eigen::VectorXd effort_limit);

  /// The measured state now.
  [[nodiscard]] JointMeasurement measure() const;
  /// The same into `out` (no allocation once out.q and out.qdot have the size).
  void measure(JointMeasurement& out) const;

  /// Clips a command to the actuator limits; `count` receives how many were clipped.
  [[nodiscard]] Eigen::VectorXd saturate(const Eigen::VectorXd& tau_command, int& count) const;

  /// Applies saturate(tau_command) + disturbance for one step of dt and steps the world.
  /// `disturbance` may be empty (none). @throws std::invalid_argument on sizes;
  /// SimulationError when the command or the new state is not finite.
  LockstepStep advance(const Eigen::VectorXd& tau_command, const Eigen::VectorXd& disturbance = {});

  /// As advance(tau_command, disturbance) (same numbers, same checks and errors), the
  /// record written into `step`: no allocation on the step path once step's vectors
  /// have the joint count (the first call sizes them).
  void advanceInto(const Eigen::VectorXd& tau_command, const Eigen::VectorXd& disturbance, LockstepStep& step);

  /// As advance(), with the disturbance computed from the saturated actuator effort
  /// (for disturbances that depend on the applied input, like coupling terms). Eigen
  /// vectors are themselves callable (index access), so this overload is restricted to
  /// non-Eigen callables: advance(tau, Eigen::Vector2d(...)) picks the vector overload.
  template <class F, std::enable_if_t<!std::is_base_of_v<Eigen::EigenBase<std::decay_t<F>>, std::decay_t<F>> &&
                                          std::is_invocable_r_v<Eigen::VectorXd, F, const Eigen::VectorXd&>,
                                      int> = 0>
  LockstepStep advance(const Eigen::VectorXd& tau_command, F&& disturbance) {
    return advanceWithFunction(tau_command, std::function<Eigen::VectorXd(const Eigen::VectorXd&)>(std::forward<F>(disturbance)));
  }

  /// As advance(tau_command, disturbance) with a disturbance of the saturated effort, into
  /// a reused record: `disturbance(tau_actuator, out)` writes the disturbance into `out`
  /// (sized to the joints). The same numbers, checks and errors; no allocation on the step
  /// path once step's vectors have the joint count.
  template <class F>
  void advanceWithFunctionInto(const Eigen::VectorXd& tau_command, F&& disturbance, LockstepStep& step) {
    saturateInto(tau_command, step);
    step.disturbance.resize(tau_command.size());
    disturbance(std::as_const(step.tau_actuator), step.disturbance);
    applyInPlace(step);
  }

 private:
  // @throws std::invalid_argument unless tau_command has one entry per joint.
  void requireCommandSize(const Eigen::VectorXd& tau_command) const;
  // step.t, step.tau_command, step.tau_actuator and step.saturated_count for tau_command.
  void saturateInto(const Eigen::VectorXd& tau_command, LockstepStep& step) const;
  LockstepStep advanceWithFunction(const Eigen::VectorXd& tau_command,
                                   const std::function<Eigen::VectorXd(const Eigen::VectorXd& tau_actuator)>& disturbance);
  void applyInPlace(const LockstepStep& step);
  World& world_;
  MultiBody& body_;
  Eigen::VectorXd effort_limit_;
  Eigen::VectorXd applied_;  // tau_actuator + disturbance of advanceInto
  Eigen::VectorXd check_q_, check_qdot_;  // the state after the step, for the finiteness check
};

}  // namespace fbsim::engine
