#pragma once
// Computed-torque (inverse-dynamics, "feedback linearisation") controller for the Stewart
// platform, in task space. NOT from paper 002 (which has only TCAC (17) and AC (22),
// control/stewart_controllers.hpp): it is the project's end-to-end check that the analytic
// model (control/model/stewart_dynamics.hpp), the leg Jacobian and the Bullet plant agree. With an
// exact model, the closed loop IS the linear error dynamics below, so any deviation of the
// measured error from their closed-form solution measures a disagreement between model and
// plant (a wrong mass or inertia, a wrong Jacobian, a plant that is not M q'' + C q' + G).
//
// Plant (paper 002 (2), control/model/stewart_dynamics.hpp):
//   M(q) q'' + C(q, q') q' + G(q) = J_L(q)^T tau,   q = [X Y Z beta gamma delta],
// q' the EULER-ANGLE RATES for the three angles (the Lagrangian coordinates), tau the six
// leg forces, J_L = dL/dq.
//
// Law:
//   e  = q - q_des,  e' = q' - q_des',
//   v  = q_des'' - K_D e' - K_P e,                       (K_P, K_D diagonal)
//   F  = M(q) v + C(q, q') q' + G(q),                     (M, C, G of the BELIEVED model)
//   tau = J_L^{-T} F   (J_L^T tau = F solved by LU; J_L^{-1} is never formed),
// then each leg force clamped to +-tau_max as in TCAC/AC. Substituting into the plant with
// an exact model and no clamping: M (q'' - v) = 0, M positive definite, so
//   e'' + K_D e' + K_P e = 0,
// six decoupled linear second-order systems. With the defaults below (critically damped,
// omega_n = 10 rad/s) the solution is e(t) = (e0 + (e0' + omega_n e0) t) exp(-omega_n t)
// per axis. That holds for the continuous-time law (the tests evaluate it at every RK4
// stage); held constant over a control period dt (zero-order hold, as in the scenario) the
// closed loop departs from it at first order in omega_n dt.
//
// Which terms come from where:
//   - M, C, G: computeStewartDynamics(model geometry, q, q', options) at the measured state.
//     The model geometry is the one the controller is constructed with (what it believes;
//     a test hands it a perturbed one). G is the model's own, Y(q) phi_model; the input's
//     Y_q is checked for finiteness (the interface is TCAC's) and otherwise not used.
//   - J_L: the input's J_L_q (the measured / plant-side Jacobian, as for TCAC), used for
//     the solve, the condition number and F_applied. The model's J_L at q is reported in
//     lastTerms().model.J_L for comparison.
//   - q_des, q_des', q_des'': by default the set point in.q_des with q_des' = q_des'' = 0 (the
//     paper's task); a desired trajectory can be set (setDesiredTrajectory) or passed to the
//     second computeOutput() overload, for tracking.
//
// Singular J_L: when cond(J_L_q) > actuator.max_condition_number (rcond < 1/that), computeOutput()
// throws StewartSingularityError, the same threshold and the same condition number
// (computeConditionNumber) as the adaptive controllers. NOTE: StewartAdaptiveController throws std::domain_error
// there; this controller throws StewartSingularityError (a std::runtime_error), so a caller
// that catches std::domain_error for TCAC must catch StewartSingularityError too. The model's
// own singularities (|cos beta| tiny, universal-joint gimbal lock) also surface as
// StewartSingularityError from computeStewartDynamics.
//
// Output mapping onto StewartControllerOutput (shared with TCAC/AC), keeping its identity
// F = F_gravity - F_P1 - F_P2 - F_D:
//   F_gravity = G(q)                       (model gravity)
//   F_P1      = M K_P e                    (proportional term)
//   F_D       = M K_D e'                   (derivative term)
//   F_P2      = -(M q_des'' + C q')        (feedforward and Coriolis/centrifugal, sign so that
//                                           the identity holds; zero at rest on a set point)
//   phihat    = stewartMassParameters(model) (the believed masses, constant; no adaptation),
//   omega = phihat_dot = 0, projection flags false.
// State (StewartControllerState): saturation counts per leg, steps, max |tau_unsaturated|,
// last_t; phihat = phihat_raw(_min/_max) = the model's mass parameters; projection counters 0.

#include <functional>

#include "control/stewart_controllers.hpp"
#include "control/model/stewart_dynamics.hpp"
#include "control/model/stewart_geometry.hpp"
#include "control/model/stewart_gravity.hpp"

namespace fbsim::control {

/// Computed-torque parameters. The defaults are CHOSEN (paper 002 has no such controller):
/// critically damped error dynamics per axis with natural frequency omega_n = 10 rad/s,
/// K_P = omega_n^2 = 100 [1/s^2], K_D = 2 omega_n = 20 [1/s]: fast against the seconds of
/// the paper's runs, slow against the control step (omega_n dt = 0.01 at dt = 1 ms), and
/// without overshoot so that the error keeps its sign. Because the gains multiply M, the
/// forces scale with the platform (M K_P e is of order 1e3 N per cm of position error on
/// the paper's 1217 kg platform), far below the 5e5 N bound for centimetre offsets.
struct StewartComputedTorqueParams {
  StewartVector6 K_P = StewartVector6::Constant(100.0);  ///< diag K_P = omega_n^2 [1/s^2]
  StewartVector6 K_D = StewartVector6::Constant(20.0);   ///< diag K_D = 2 zeta omega_n, zeta = 1 [1/s]
  StewartActuatorParams actuator;  ///< tau_max, max_condition_number, saturate (as TCAC/AC)
  /// [m/s^2] gravity of the model's G, along -z of W (must equal the StewartDynamicsOptions'
  /// gravity the controller is constructed with).
  double gravity = kStewartGravity;

  /// @throws std::invalid_argument naming the field (StewartComputedTorqueParams.K_P[i], ...)
  ///         if a gain entry is not finite and > 0, gravity is not finite and >= 0, or the
  ///         actuator parameters are invalid.
  void validate() const;

  /// The config keys, in the order they are written (control/model/serialize.hpp).
  template <class Archive>
  void serialize(Archive& a) {
    a.visit("K_D", K_D, spec::positiveDiagonal());
    a.visit("K_P", K_P, spec::positiveDiagonal());
    a.visit("actuator", actuator);
    a.visit("gravity", gravity, spec::nonNegative());
  }
};

/// Desired motion at one instant: q_des, q_des', q_des'' (m, rad; Euler-angle rates).
struct StewartDesiredMotion {
  StewartVector6 q = StewartVector6::Zero();
  StewartVector6 qdot = StewartVector6::Zero();
  StewartVector6 qddot = StewartVector6::Zero();
};

/// Desired trajectory t -> (q_des(t), q_des'(t), q_des''(t)).
using StewartDesiredTrajectory = std::function<StewartDesiredMotion(double t)>;

/// Everything of one computed-torque step, for logging and tests.
struct StewartComputedTorqueTerms {
  StewartDesiredMotion desired;                ///< reference used this step
  StewartVector6 e = StewartVector6::Zero();     ///< q - q_des
  StewartVector6 edot = StewartVector6::Zero();  ///< q' - q_des'
  StewartVector6 v = StewartVector6::Zero();     ///< q_des'' - K_D e' - K_P e
  StewartDynamicsTerms model;                  ///< M, C, G, J_L of the believed model at (q, q')
};

class StewartComputedTorqueController {
 public:
  /// `model`: the geometry and masses the controller believes; `options`: cross inertia,
  /// singularity thresholds of computeStewartDynamics.
  /// @throws std::invalid_argument if params.validate() throws, the options are invalid,
  ///         or options.gravity != params.gravity (both name it);
  ///         StewartGeometryError if the model geometry is invalid.
  StewartComputedTorqueController(StewartComputedTorqueParams params, StewartGeometry model,
                                  StewartDynamicsOptions options = {});

  using Input = StewartControllerInput;
  using Output = StewartControllerOutput;

  /// The law at in.t with the set point in.q_des (q_des' = q_des'' = 0), or, when a
  /// trajectory is set, with trajectory(in.t) (in.q_des is then ignored). Changes no state.
  /// @throws std::invalid_argument if t or an input is not finite (naming it), or the
  ///         trajectory returns a non-finite value;
  ///         StewartSingularityError if cond(in.J_L_q) > params.actuator.max_condition_number,
  ///         or from computeStewartDynamics at a model singularity.
  const Output& computeOutput(const Input& in);

  /// As above with an explicit desired motion (in.q_des and any set trajectory are ignored).
  const Output& computeOutput(const Input& in, const StewartDesiredMotion& desired);

  /// The law has no internal dynamics: counts the step's saturation (statistics).
  /// @throws std::invalid_argument if dt is not finite and > 0; std::logic_error if
  ///         computeOutput has not been called since the last advance.
  void advance(double dt);

  [[nodiscard]] const Output& output() const { return out_; }

  /// Use trajectory(t) as the reference in computeOutput(in). @throws std::invalid_argument
  /// if the function is empty.
  void setDesiredTrajectory(StewartDesiredTrajectory trajectory);
  /// Back to the set point in.q_des.
  void clearDesiredTrajectory() { trajectory_ = nullptr; }
  bool hasDesiredTrajectory() const { return static_cast<bool>(trajectory_); }

  const StewartControllerState& state() const { return state_; }
  const StewartComputedTorqueParams& params() const { return params_; }
  const StewartGeometry& model() const { return model_; }
  const StewartDynamicsOptions& dynamicsOptions() const { return options_; }
  /// Terms of the last successful step (zeros before the first).
  const StewartComputedTorqueTerms& lastTerms() const { return terms_; }
  /// Zeroed statistics (the trajectory, if set, is kept).
  void reset();

 private:
  StewartComputedTorqueParams params_;
  StewartGeometry model_;
  StewartDynamicsOptions options_;
  StewartParamVector phi_model_ = StewartParamVector::Zero();
  StewartDesiredTrajectory trajectory_;
  StewartControllerState state_;
  StewartComputedTorqueTerms terms_;
  StewartControllerOutput out_;
  double t_ = 0.0;
  bool have_output_ = false;
};

static_assert(Controller<StewartComputedTorqueController>);

}  // namespace fbsim::control
