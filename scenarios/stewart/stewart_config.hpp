#pragma once
// Configuration of the Stewart platform scenario (paper 002, Zhao et al.), with every
// default in one place. Numbers the paper gives carry the equation or section they
// feed; numbers it does not give are marked CHOSEN with the reason.
//
// Task coordinates: q = [X, Y, Z, beta, gamma, delta] (m, m, m, rad, rad, rad), the
// platform centre and the angles of R = Ry(gamma) Rx(beta) Rz(delta) (Appendix), with Z
// measured from the neutral height: the paper's q(0) and qd are offsets from the home
// pose (docs/stewart.md).

#include "control/stewart_computed_torque.hpp"
#include "control/stewart_controllers.hpp"
#include "engine/render/camera.hpp"
#include "engine/explicit_point_constraint.hpp"
#include "engine/loop_closure.hpp"
#include "engine/world.hpp"
#include "scenarios/common/closed_chain_config.hpp"
#include "scenarios/common/config.hpp"
#include "scenarios/common/config_archive.hpp"
#include "scenarios/stewart/stewart_recovery.hpp"

#include <filesystem>

#include <string>
#include <vector>

namespace fbsim::scenario {

struct StewartImpulse {
  // Section 4, second run: "an impulsive external disturbance was added to the actuators
  // during the time period 0.4-0.41 s with amplitude 50000 N".
  double amplitude = 5e4;  ///< [N], added to every leg force after saturation
  double t_on = 0.4;       ///< [s]
  double t_off = 0.41;     ///< [s], the impulse acts for t_on <= t < t_off

  template <class Archive>
  void serialize(Archive& a) {
    a.visit("amplitude", amplitude, control::spec::finite());
    a.visit("t_on", t_on, control::spec::nonNegative());
    a.visit("t_off", t_off);  // later than t_on: validate()
  }
};

/// One named set of controller gains: an override of the base `tcac` / `ac` parameters
/// (keys as in the TcacParams / AcParams JSON, control/stewart_controllers.hpp; a gain
/// diagonal may be one number s for s I). The runs of a set are named "<set>/<run>" (e.g.
/// "table1/tcac") and write into <out>/<set>/<run>/; the paper's claims are checked per set.
struct StewartGainSet {
  std::string name;  ///< [A-Za-z0-9_-]+, used as a folder name
  std::string note;  ///< why the set exists (kept in config.json)
  Json tcac = Json::object();  ///< override of the base tcac parameters ({} = Table 1)
  Json ac = Json::object();    ///< override of the base ac parameters

  /// Written as "<name>": {note, tcac, ac} under gain_set_overrides (config_archive.hpp);
  /// tcac and ac are partial TcacParams / AcParams objects, merged key by key (null
  /// removes a key) and read onto the base when the set is used (tcacParams, acParams).
  static constexpr bool kKeyedByName = true;
  template <class Archive>
  void serialize(Archive& a) {
    a.visit("note", note);
    a.visit("tcac", tcac);
    a.visit("ac", ac);
  }
};

/// The end-to-end check that the analytic model (control/model/stewart_dynamics.hpp), the leg
/// Jacobian and the Bullet plant agree: a computed-torque controller with the exact model
/// (control/stewart_computed_torque.hpp; NOT from the paper) tracks a smooth trajectory
/// near home, written to <out>/model_check/ct/. With an exact model the closed loop is the
/// linear error dynamics e'' + K_D e' + K_P e = 0, so the tracking error is set only by
/// what the model and the plant disagree on. CHOSEN throughout (the paper has no such run).
struct StewartModelCheck {
  bool enabled = true;
  /// Gains of the computed-torque law (critically damped, omega_n = 10 rad/s).
  control::StewartComputedTorqueParams computed_torque;
  /// q_des(t) = amplitude (1 - cos(2 pi frequency t)) per axis [m, rad]: starts at home at
  /// rest, swings 2 x 0.1 m / 0.1 rad at 0.5 Hz (leg rates ~0.4 m/s), far from singularities
  /// (the straight path of section 4 crosses det J_L = 0, docs/stewart_kinematics.md).
  std::vector<double> amplitude{0.1, 0.1, 0.1, 0.1, 0.1, 0.1};
  double frequency = 0.5;  ///< [Hz]
  double t_end = 2.0;      ///< [s]
  /// The check holds when, after settle_time, every |q - q_des| stays below
  /// tracking_tolerance [m or rad], Bullet's leg rates equal J_L q' to
  /// jacobian_tolerance (relative to the largest leg rate; with the mass-metric velocity
  /// projection they agree to rounding, otherwise to O(dt)), and Bullet's one-step
  /// task-space accelerations equal the model's to residual_tolerance (RMS, relative; the
  /// step is first order: O(dt) of the motion's jerk over its acceleration). Measured with
  /// the defaults at dt = 1 ms (docs/stewart.md): tracking 9.2e-5 (it halves with dt: the
  /// law is held over a step of semi-implicit Euler), residual 2.9e-4, Jacobian 2e-15; the
  /// tolerances leave a margin of 3 (tracking), 30 and 1e8 over them, and each is exceeded
  /// by the faults of StewartFault (tests/test_stewart_scenario.cpp).
  double settle_time = 0.5;           ///< [s]
  double tracking_tolerance = 3e-4;   ///< [m or rad]
  double jacobian_tolerance = 1e-6;   ///< relative
  double residual_tolerance = 1e-2;   ///< relative RMS

  template <class Archive>
  void serialize(Archive& a) {
    a.visit("enabled", enabled);
    a.visit("computed_torque", computed_torque);
    a.visit("amplitude", amplitude);  // 6 entries within +-0.5: validate()
    a.visit("frequency", frequency, control::spec::inRange(0.0, 10.0, "be in (0, 10] Hz", true));
    a.visit("t_end", t_end, control::spec::inRange(0.0, 100.0, "be in (0, 100] s", true));
    a.visit("settle_time", settle_time);  // in [0, t_end): validate()
    a.visit("tracking_tolerance", tracking_tolerance, control::spec::positive());
    a.visit("jacobian_tolerance", jacobian_tolerance, control::spec::positive());
    a.visit("residual_tolerance", residual_tolerance, control::spec::positive());
  }
};

/// What a run is given wrong on purpose, to show that the checks can fail ("none" in
/// every real run; the tests build the scenario with each one):
///   "jacobian":         the controllers receive J_L with its angular columns 10 % too large;
///   "platform_inertia": the Bullet platform's inertia is ten times the preset's (the
///                       controllers and the analytic model keep the preset's);
///   "regressor_sign":   the controllers receive -Y(q) (gravity compensation inverted).
enum class StewartFault { kNone, kJacobian, kPlatformInertia, kRegressorSign };
StewartFault parseStewartFault(const std::string& name);
std::string toString(StewartFault fault);

/// The default gain sets, Table 1's and the scaled one, side by side in one run:
///   "table1": Table 1 unchanged (no override).
///   "scaled": CHOSEN, not in the paper: the proportional gains of Table 1 divided by 10,
///     every other gain and every ratio kept (TCAC L_P1 = L_P2 = 1e5 N, AC L_P = 2e5 N =
///     L_P1 + L_P2, as Table 1 has 2e6 = 1e6 + 1e6). Why: with Table 1's gains the Bullet
///     platform does not settle (proportional terms of 2e6 N against a damping term that
///     saturates at L_D = 4.5e4 N throw it out of its workspace within a second, and the
///     paper's own Conditions 1-2 are violated, docs/stewart.md); with the scaled gains
///     it does, so the claims can be judged on a motion that converges.
std::vector<StewartGainSet> defaultStewartGainSets();

/// Bytes per step of one run's error series kept by StewartRunResult (t: 1 double, e: 6).
inline constexpr double kStewartBytesPerSampleKept = 7 * sizeof(double);
/// Bytes per step of the running run's metrics temporaries (the 6-column error matrix and
/// one column copy).
inline constexpr double kStewartBytesPerSampleRunning = 7 * sizeof(double);

struct StewartScenarioConfig {
  /// CHOSEN: the geometry preset (assets/stewart/<name>.json). "mathworks" is the 6-6
  /// platform whose masses the paper uses (section 4, ref [26]).
  std::string geometry = "mathworks";
  /// The plant's model file: "" builds the chain by hand from the geometry preset
  /// (engine/stewart_model.hpp); an SDFormat file (relative to assets/, e.g.
  /// "stewart/mathworks.sdf", or absolute) builds it by the generic closed-chain code
  /// (engine/mechanism.hpp). The file must agree with the geometry preset.
  std::string model_file;
  /// CHOSEN: 1 ms, the project's standard step; the paper does not give its solver step.
  double dt = 1e-3;
  /// CHOSEN: 5 s; the paper's figures are not in the text. Long enough for both
  /// controllers to settle (measured: docs/stewart.md).
  double t_end = 5.0;
  /// Section 4: initial pose q(0) = [0.6 m, 0.4 m, 1.2 m, 0.4 rad, 1 rad, 2 rad], at rest.
  std::vector<double> q0{0.6, 0.4, 1.2, 0.4, 1.0, 2.0};
  /// Section 4: desired pose qd = [0.3 m, 0.2 m, 0.6 m, 0.2 rad, 0.5 rad, 1 rad].
  std::vector<double> qd{0.3, 0.2, 0.6, 0.2, 0.5, 1.0};
  /// Gravity [m/s^2] of the Bullet world and of the regressor Y(q) (3). CHOSEN: 9.81.
  double gravity = 9.81;
  /// Which runs to make in every gain set: controller "tcac" or "ac", with "_impulse" for
  /// the second run of section 4. Default: all four.
  std::vector<std::string> runs{"tcac", "ac", "tcac_impulse", "ac_impulse"};
  StewartImpulse impulse;
  /// Base parameters of every gain set. TCAC (17), (19)-(21), Table 1; actuator bound
  /// 5e5 N (section 4).
  control::TcacParams tcac;
  /// AC (22), Table 1.
  control::AcParams ac;
  /// Which gain sets to run, in this order (names from gain_set_overrides).
  std::vector<std::string> gain_sets{"table1", "scaled"};
  /// The gain sets by name, each an override of tcac / ac (defaultStewartGainSets()).
  std::vector<StewartGainSet> gain_set_overrides = defaultStewartGainSets();
  /// Band of the impulse recovery time (stewart_recovery.hpp): CHOSEN 1 mm / 1 mrad.
  RecoveryBand recovery_band;
  /// The computed-torque model check (its own run, outside the gain sets).
  StewartModelCheck model_check;
  /// A wrong ingredient on purpose (tests only); "none" by default.
  StewartFault fault = StewartFault::kNone;

  /// The velocity-level solve of the six platform joints (18 bilateral rows) in each
  /// step. CHOSEN "direct": the rows solved exactly by one factorisation between Bullet's
  /// articulated-body pass and its position integration (engine/world.hpp,
  /// LoopClosure::solveVelocities), J v+ = -erp phi / dt to rounding. Bullet's sequential
  /// impulses ("sequential_impulse", the default before issue 11's seventh pass) stop
  /// after solver_iterations sweeps short of that solution, and the motion depends on the
  /// count: scaled/tcac's pose moves by 1.8e-6 relative between 5 sweeps and the direct
  /// solve, by 2.3e-7 between 100 or 1000 sweeps (which agree with each other to 5e-13)
  /// and the direct solve; that rest is the velocity projection's metric (the step
  /// start's M after Bullet's solver, the projected point's after the direct solve, where
  /// it is also the next solve's). The loop error a step leaves before the projection is
  /// the same with both (8.7e-5 m in scaled/tcac, 3.3e-3 m in table1/tcac): it comes from
  /// moving along the curved constraint for dt, not from the solver. The direct solve is
  /// 1.5x faster (docs/performance.md, "Seventh pass"). It solves equalities only: with
  /// leg_stroke_limits (unilateral) choose "sequential_impulse" or "mlcp_dantzig".
  engine::ConstraintSolverType solver = engine::ConstraintSolverType::kDirect;
  /// Bullet's solver sweeps (sequential_impulse, mlcp_dantzig); unused by "direct".
  int solver_iterations = 5;
  double erp = 0.8;
  double max_applied_impulse = 1e9;  ///< [N s]; Bullet's default 100 N s cannot hold 1.2 t
  /// CHOSEN from the measurements in docs/stewart.md: after every Bullet step, project
  /// positions and velocities of platform and legs together onto the closed-chain
  /// manifold in the mass metric of the whole system (engine/loop_closure.hpp), which
  /// completes the solver's impulse instead of overriding it. "none" leaves Bullet's
  /// solver alone, "positions" projects positions only. The drift a Bullet step leaves
  /// before the projection is measured and reported.
  engine::LoopProjection loop_projection = engine::LoopProjection::kPositionsAndVelocities;
  /// How the six platform joints' rows for Bullet's solver are formed: "explicit" (the
  /// default: btMultiBodyPoint2Point's rows, with M^-1 J^T from the loop closure's
  /// explicit algebra once per step, engine/explicit_point_constraint.hpp) or "bullet"
  /// (btMultiBodyPoint2Point itself, one articulated-body pass per row and side). The two
  /// agree to rounding (rows to ~1e-15 relative, tests/test_explicit_point_constraint.cpp;
  /// outputs docs/performance.md, "Fourth pass"); CHOSEN "explicit" for speed (the step
  /// 1.13x fewer instructions). Unused by the "direct" solver, and with model_file (the
  /// SDF build's joints are its mechanism's own constraints).
  engine::SolverRowAlgebra solver_rows = engine::SolverRowAlgebra::kExplicit;
  /// CHOSEN: a run is stopped (and reported as stopped) when the loop-closure error
  /// exceeds this [m] (the target is 1e-6 m; 1e-3 m means the chain has come apart), when
  /// |q - qd| exceeds divergence_limit in any axis, when the platform centre goes below the
  /// base plane, or when J_L turns singular.
  double loop_error_limit = 1e-3;
  /// CHOSEN: 5 m or rad, five times the largest initial error of section 4.
  double divergence_limit = 5.0;
  /// CHOSEN: cond(J_L) above this is reported as "near a singularity" (the controllers
  /// refuse to invert J_L above tcac/ac.actuator.max_condition_number, 1e8).
  double condition_warning = 1e3;
  /// CHOSEN: the paper's SimMechanics model has no leg stroke limits, and its q(0) needs
  /// legs up to 5.3 m on the mathworks geometry, longer than the telescope of the preset
  /// (docs/stewart.md). The Bullet legs have no stroke limit either; leaving the preset's
  /// range is reported, and is an error only when this is true.
  bool enforce_leg_limits = false;
  /// CHOSEN off, as in the paper's model: when true, each prismatic leg joint gets Bullet
  /// joint limits at the preset's [leg_length_min, leg_length_max] (a unilateral
  /// constraint, btMultiBodyJointLimitConstraint): the telescope's stroke is enforced by
  /// the physics instead of only reported (summary leg_lengths).
  bool leg_stroke_limits = false;
  /// Write every n-th step to data.csv (metrics use every step).
  int csv_stride = 1;
  /// Camera for --frames: CHOSEN to see the whole platform from the side.
  engine::Camera camera = defaultCamera();

  static engine::Camera defaultCamera();

  /// The config keys, in the order they are written (control/model/serialize.hpp).
  template <class Archive>
  void serialize(Archive& a) {
    namespace sp = control::spec;
    a.visit("geometry", geometry);
    a.visit("model_file", model_file);
    a.visit("dt", dt, sp::inRange(0.0, 0.01, "be in (0, 0.01] s", true));
    a.visit("t_end", t_end, sp::inRange(0.0, 1e4, "be in (0, 1e4] s", true));
    a.visit("q0", q0);  // 6 finite entries: validate()
    a.visit("qd", qd);
    a.visit("gravity", gravity, sp::inRange(0.0, 100.0, "be in [0, 100) m/s^2", false, true));
    a.visit("runs", runs);
    a.visit("impulse", impulse);
    a.visit("tcac", tcac);
    a.visit("ac", ac);
    a.visit("gain_sets", gain_sets);
    a.visit("gain_set_overrides", gain_set_overrides);
    a.visit("recovery_band", recovery_band);
    a.visit("model_check", model_check);
    a.visitEnum("fault", fault, [](StewartFault f) { return toString(f); },
                [](const std::string& s) { return parseStewartFault(s); });
    visitClosedChainSolver(a, *this);
    a.visitEnum("solver_rows", solver_rows, [](engine::SolverRowAlgebra r) { return engine::toString(r); },
                [](const std::string& s) { return engine::parseSolverRowAlgebra(s); });
    a.visit("loop_error_limit", loop_error_limit, sp::positive());
    a.visit("divergence_limit", divergence_limit, sp::positive());
    a.visit("condition_warning", condition_warning, sp::atLeast(1.0, "be >= 1 and finite"));
    a.visit("enforce_leg_limits", enforce_leg_limits);
    a.visit("leg_stroke_limits", leg_stroke_limits);
    a.visit("csv_stride", csv_stride, sp::atLeast(1, "be >= 1"));
    a.visit("camera", camera);
  }
  /// Checks every number for range and finiteness (naming its key), the names, and the
  /// memory the runs would keep (estimatedMemoryBytes() <= kRunMemoryLimitBytes,
  /// scenarios/common/memory_limit.hpp). @throws ConfigError naming the field.
  void validate() const;
  /// [bytes] what runStewartScenario keeps in memory: every run's error series (t and
  /// e = q - qd at every step, kStewartBytesPerSampleKept) until comparison.json is written,
  /// plus the running run's metrics temporaries (the error matrix and a column,
  /// kStewartBytesPerSampleRunning); the model check's run on its own horizon. In double:
  /// inf for an absurd t_end / dt.
  [[nodiscard]] double estimatedMemoryBytes() const;

  /// The gain set called `name`. @throws ConfigError if there is none.
  [[nodiscard]] const StewartGainSet& gainSet(const std::string& name) const;
  /// The base tcac / ac parameters with the set's override applied (validated).
  /// @throws ConfigError naming "gain_set_overrides.<name>.tcac" (or .ac) and the bad key.
  [[nodiscard]] control::TcacParams tcacParams(const std::string& gain_set) const;
  [[nodiscard]] control::AcParams acParams(const std::string& gain_set) const;
};

Json toJson(const StewartScenarioConfig& config);
/// @throws ConfigError naming the field.
StewartScenarioConfig stewartConfigFromJson(const Json& j);

/// The defaults, then `file` (if not empty), then the `settings` ("a.b=VALUE"), as
/// resolveConfig (scenarios/common/config.hpp) with one difference: under
/// "gain_set_overrides" the keys are free (a new set, a new key in a set's override), objects
/// merge key by key and a null removes a key; what is there is checked when the config is
/// converted (stewartConfigFromJson), with the key named. Every other key must exist in the
/// defaults and keep its type. @throws ConfigError.
Json resolveStewartConfig(const std::filesystem::path& file, const std::vector<std::string>& settings);

}  // namespace fbsim::scenario
