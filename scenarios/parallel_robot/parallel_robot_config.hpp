#pragma once
// Configuration of the parallel_robot scenario: any SDFormat robot with a task frame
// (docs/sdf_models.md) under the task-space PD with gravity compensation of
// control/task_space_pd.hpp, tracking x_des(t) = x0 + A (1 - cos(2 pi f t)) / 2 from the
// assembled home pose x0 (actuated joints at 0). Every number is CHOSEN (no paper): the
// reason is next to it. docs/parallel_robot.md explains the whole.

#include "engine/loop_closure.hpp"
#include "engine/world.hpp"
#include "scenarios/common/closed_chain_config.hpp"
#include "scenarios/common/config.hpp"
#include "scenarios/common/config_archive.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace fbsim::scenario {

/// A wrong ingredient on purpose, to show that the tracking test can fail (tests only):
///   "jacobian_not_transposed": tau = J_fwd F instead of J_fwd^T F (square J_fwd only);
///   "gravity_sign":            tau_g enters with the wrong sign;
///   "no_gravity":              tau_g left out.
enum class ParallelRobotFault { kNone, kJacobianNotTransposed, kGravitySign, kNoGravity };
ParallelRobotFault parseParallelRobotFault(const std::string& name);
std::string toString(ParallelRobotFault fault);

struct ParallelRobotConfig {
  /// The robot: an SDFormat file relative to assets/ (or an absolute path). CHOSEN: the
  /// 6-6 Stewart platform of the stewart scenario (assets/stewart/mathworks.sdf).
  /// `--robot NAME` sets it to NAME/NAME.sdf (or, for NAME = A_B, to A/B.sdf).
  std::string model = "stewart/mathworks.sdf";
  /// [s] CHOSEN: 1 ms, the project's standard lockstep step (as the stewart scenario).
  double dt = 1e-3;
  /// [s] CHOSEN: 4 s, two periods of the default 0.5 Hz reference.
  double t_end = 4.0;
  /// [m/s^2] along -z of the world. CHOSEN: 9.81, as every scenario.
  double gravity = 9.81;

  /// Bullet's solver for the cut-joint constraints: CHOSEN as the stewart scenario's
  /// measured defaults (docs/stewart.md: loop error and speed per setting) until its
  /// switch to the direct solve (issue 11's seventh pass); "direct" is available here too
  /// (docs/performance.md) and not made the default: the SDF mechanisms' outputs and
  /// their documented figures stay those of sequential impulses.
  engine::ConstraintSolverType solver = engine::ConstraintSolverType::kSequentialImpulse;
  int solver_iterations = 5;
  double erp = 0.8;
  double max_applied_impulse = 1e9;  ///< [N s]; Bullet's default 100 N s cannot hold a 1.2 t platform
  /// CHOSEN as the stewart scenario: after each Bullet step, positions and velocities of
  /// every body go onto the loop manifold in the mass metric (engine/loop_closure.hpp);
  /// "none" and "positions" are for comparison. The drift before it is measured.
  engine::LoopProjection loop_projection = engine::LoopProjection::kPositionsAndVelocities;

  struct Gains {
    /// Automatic gains (when K_P / K_D are empty): K_P,i = Lambda_ii omega_n^2 and
    /// K_D,i = 2 zeta omega_n Lambda_ii with Lambda the task-space inertia at home
    /// (J_fwd M_a^-1 J_fwd^T)^-1 from Bullet's link masses and Jacobians, so that the same
    /// numbers suit a 2 t Stewart platform and a 1 kg four-bar. CHOSEN omega_n = 20 rad/s:
    /// the PD's error for a reference at 2 pi f = 3.1 rad/s is ~(2 pi f / omega_n)^2 ~ 2.5 %
    /// of its swing, while omega_n dt = 0.02 keeps the discrete loop far from instability.
    double omega_n = 20.0;  ///< [rad/s]
    double zeta = 1.0;      ///< CHOSEN: critical damping, no overshoot
    /// Explicit gains per task coordinate (one entry [s]: s for every coordinate); empty:
    /// the automatic ones above. [N/m or N m/rad] and [N s/m or N m s/rad].
    std::vector<double> K_P{};
    std::vector<double> K_D{};
    template <class A>
    void serialize(A& a) {
      a.visit("omega_n", omega_n, control::spec::positive());
      a.visit("zeta", zeta, control::spec::nonNegative());
      a.visit("K_P", K_P, control::spec::nonNegative());
      a.visit("K_D", K_D, control::spec::nonNegative());
    }
  } gains;

  struct Reference {
    /// A per task coordinate [m or rad], x_des = x0 + A (1 - cos(2 pi f t)) / 2 (starts at
    /// rest at x0, swings to x0 + A). Empty: automatic, CHOSEN small against the robot:
    /// translations length_fraction x the robot's size (the largest distance from the task
    /// frame to a link frame at home: 3.61 m for stewart/mathworks, so 7.2 cm), angles
    /// angle_amplitude. One entry [s]: s for every coordinate.
    std::vector<double> amplitude{};
    double length_fraction = 0.02;  ///< CHOSEN: 2 % of the size, well inside any workspace
    double angle_amplitude = 0.05;  ///< [rad] CHOSEN: ~3 deg
    double frequency = 0.5;         ///< [Hz] CHOSEN: as the stewart model check (legs ~0.1 m/s)
    template <class A>
    void serialize(A& a) {
      a.visit("amplitude", amplitude, control::spec::finite());
      a.visit("length_fraction", length_fraction, control::spec::inRange(0.0, 1.0, "be in [0, 1]"));
      a.visit("angle_amplitude", angle_amplitude, control::spec::inRange(0.0, 3.14159, "be in [0, pi)"));
      a.visit("frequency", frequency, control::spec::inRange(0.0, 100.0, "be in (0, 100] Hz", true));
    }
  } reference;

  /// Actuator effort bound |tau_i| [N or N m] per actuator (one entry [s]: s for all);
  /// empty: no saturation (CHOSEN: the SDF files declare no effort limits).
  std::vector<double> effort_limit{};

  struct Stops {
    /// CHOSEN: stop when the loop error after the projection exceeds this [m, rad] (the
    /// projection brings it to ~1e-12; 1e-3 means the chain has come apart).
    double loop_error_limit = 1e-3;
    /// CHOSEN: stop when a translation error exceeds this fraction of the robot's size (the
    /// reference swings 2 % of it), or an angle error exceeds divergence_angle [rad].
    double divergence_fraction = 0.5;
    double divergence_angle = 1.0;
    /// CHOSEN: stop when the Type II measure falls below this (the passive joints are no
    /// longer determined by the actuators: a parallel singularity).
    double type2_limit = 1e-6;
    template <class A>
    void serialize(A& a) {
      a.visit("loop_error_limit", loop_error_limit, control::spec::positive());
      a.visit("divergence_fraction", divergence_fraction, control::spec::positive());
      a.visit("divergence_angle", divergence_angle, control::spec::positive());
      a.visit("type2_limit", type2_limit, control::spec::nonNegative());
    }
  } stops;

  /// CHOSEN: every 10th step to data.csv (100 Hz at 1 ms; the metrics use every step).
  int csv_stride = 10;
  /// Tests only (ParallelRobotFault); "none" in every real run.
  ParallelRobotFault fault = ParallelRobotFault::kNone;

  template <class A>
  void serialize(A& a) {
    namespace sp = control::spec;
    a.visit("model", model);
    a.visit("dt", dt, sp::inRange(0.0, 0.01, "be in (0, 0.01] s", true));
    a.visit("t_end", t_end, sp::inRange(0.0, 1e4, "be in (0, 1e4] s", true));
    a.visit("gravity", gravity, sp::inRange(0.0, 100.0, "be in [0, 100) m/s^2", false, true));
    visitClosedChainSolver(a, *this);
    a.visit("gains", gains);
    a.visit("reference", reference);
    a.visit("effort_limit", effort_limit, sp::positive());
    a.visit("stops", stops);
    a.visit("csv_stride", csv_stride, sp::atLeast(1, "be >= 1"));
    a.visitEnum("fault", fault, [](ParallelRobotFault f) { return toString(f); },
                [](const std::string& s) { return parseParallelRobotFault(s); });
  }

  /// Field ranges (checkSpecs) and the rules across fields that need no robot (t_end a
  /// whole number of steps, a model named). The lengths of the vectors are checked
  /// against the robot when it is loaded (runParallelRobot). @throws ConfigError.
  void validate() const {
    checkSpecs(*this);
    require(t_end >= dt, "t_end", "be at least one step dt", t_end);
    const double steps = t_end / dt;
    require(std::abs(steps - std::round(steps)) <= 1e-9 * steps, "t_end", "be a whole number of steps dt", t_end);
    if (model.empty()) throw ConfigError("config: 'model' must name an SDFormat file (relative to assets/)");
  }
};

inline void to_json(Json& j, const ParallelRobotConfig& c) { j = toConfigJson(c); }
inline void from_json(const Json& j, ParallelRobotConfig& c) { readConfig(j, c, "config"); }

}  // namespace fbsim::scenario
