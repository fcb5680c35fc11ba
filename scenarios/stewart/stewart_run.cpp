#include "scenarios/stewart/stewart_run.hpp"

#include "control/stewart_computed_torque.hpp"
#include "control/model/stewart_gravity.hpp"
#include "control/model/stewart_kinematics.hpp"
#include "control/parsers/stewart_geometry_file.hpp"
#include "engine/errors.hpp"
#include "engine/stewart_model.hpp"
#include "scenarios/common/metrics.hpp"
#include "scenarios/common/output.hpp"
#include "scenarios/common/progress.hpp"
#include "scenarios/common/run_loop.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <sstream>

namespace fbsim::scenario {
namespace {

using control::StewartMatrix6;
using control::StewartVector6;

StewartVector6 toVector6(const std::vector<double>& v) { return Eigen::Map<const StewartVector6>(v.data()); }

Json optionalTime(const std::optional<double>& t) { return t ? Json(roundForOutput(*t)) : Json(nullptr); }

Json vectorJson(const Eigen::VectorXd& v) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(roundForOutput(v(i)));
  return a;
}

const char* const kAxes[6] = {"X", "Y", "Z", "beta", "gamma", "delta"};

// Largest settling time over the axes, or nullopt if any axis never settles.
std::optional<double> worstOf(const std::vector<std::optional<double>>& times) {
  double worst = 0.0;
  for (const auto& t : times) {
    if (!t) return std::nullopt;
    worst = std::max(worst, *t);
  }
  return worst;
}

// The model check's reference, q_des = a (1 - cos(w t)) per axis, with its derivatives.
control::StewartDesiredMotion modelCheckDesired(const StewartModelCheck& m, double t) {
  const double w = 2.0 * M_PI * m.frequency;
  control::StewartDesiredMotion d;
  for (int a = 0; a < 6; ++a) {
    const double amp = m.amplitude[static_cast<std::size_t>(a)];
    d.q(a) = amp * (1.0 - std::cos(w * t));
    d.qdot(a) = amp * w * std::sin(w * t);
    d.qddot(a) = amp * w * w * std::cos(w * t);
  }
  return d;
}

// What the run reports of its controller, per controller type (both satisfy
// control::Controller and share StewartControllerInput / Output / State).
double tauLimitOf(const control::StewartAdaptiveController& c) { return c.gains().actuator.tau_max; }
double tauLimitOf(const control::StewartComputedTorqueController& c) { return c.params().actuator.tau_max; }
/// Bound (39); NaN for the computed-torque law, which has none.
double bound39Of(const control::StewartAdaptiveController& c, double zeta_J, double zeta_Y) {
  return control::computeTauBound39(c.gains(), zeta_J, zeta_Y);
}
double bound39Of(const control::StewartComputedTorqueController&, double, double) {
  return std::numeric_limits<double>::quiet_NaN();
}
/// The adaptive law's bounds; for the computed-torque law (no adaptation) the bounds are
/// its model's own masses.
control::StewartAdaptiveLawParams adaptationOf(const control::StewartAdaptiveController& c) {
  return c.gains().adaptation;
}
control::StewartAdaptiveLawParams adaptationOf(const control::StewartComputedTorqueController& c) {
  control::StewartAdaptiveLawParams a;
  a.phi_lo = a.phi_hi = a.phihat0 = control::stewartMassParameters(c.model());
  return a;
}
/// The computed-torque controller's model terms, or nullptr.
const control::StewartComputedTorqueTerms* modelTermsOf(const control::StewartAdaptiveController&) { return nullptr; }
const control::StewartComputedTorqueTerms* modelTermsOf(const control::StewartComputedTorqueController& c) {
  return &c.lastTerms();
}

/// What one run is, built by runStewart before the loop.
struct StewartRunSetup {
  const StewartScenarioConfig& config;
  std::string gain_set, run_name, full_name;
  bool model_check = false, tcac = false, with_impulse = false;
  const control::StewartGeometry& geometry;  ///< what the controller and the model believe
  double t_end = 0.0;
  engine::World& world;
  engine::StewartModel& model;
  StewartVector6 q_initial;
  std::filesystem::path out_dir;
  engine::FrameRecorder* recorder = nullptr;
  bool show_progress = false;
};

template <control::Controller C>
StewartRunResult runStewartWith(C& controller, const StewartRunSetup& setup);

}  // namespace

StewartRunResult runStewart(const StewartScenarioConfig& config, const std::string& gain_set,
                            const std::string& run_name, const std::filesystem::path& out_dir,
                            engine::FrameRecorder* recorder, bool show_progress) {
  config.validate();
  const bool model_check = gain_set == kStewartModelCheckSet;
  if (model_check ? run_name != "ct"
                  : run_name != "tcac" && run_name != "ac" && run_name != "tcac_impulse" && run_name != "ac_impulse")
    throw ConfigError("runStewart: unknown run '" + gain_set + "/" + run_name +
                      "' (<gain set>/{tcac, ac, tcac_impulse, ac_impulse} or model_check/ct)");
  if (!model_check) (void)config.gainSet(gain_set);
  const std::string full_name = gain_set + "/" + run_name;
  const bool tcac = run_name.rfind("tcac", 0) == 0;
  const bool with_impulse = run_name.find("_impulse") != std::string::npos;
  // `geometry` is what the controllers and the analytic model believe; `plant` is what
  // Bullet simulates (the same, unless a fault says otherwise).
  const auto geometry =
      control::loadStewartGeometry(control::stewartPresetPath(FBSIM_ASSETS_DIR, config.geometry));
  control::StewartGeometry plant = geometry;
  if (config.fault == StewartFault::kPlatformInertia) plant.platform_inertia_principal *= 10.0;
  const double t_end = model_check ? config.model_check.t_end : config.t_end;
  const StewartVector6 q_start = model_check ? StewartVector6::Zero() : toVector6(config.q0);

  engine::World world(closedChainWorldConfig(config));
  engine::StewartModelOptions mo;
  mo.q_initial = q_start;
  // With the stroke enforced by the physics, a start outside it is refused up front (a
  // joint limit violated at t = 0 would yank the legs and tear the chain apart).
  mo.enforce_leg_limits = config.enforce_leg_limits || config.leg_stroke_limits;
  mo.leg_stroke_limits = config.leg_stroke_limits;
  // (An SDF model's joints are its mechanism's own constraints: the key applies to the
  // hand-built chain only, as its documentation says.)
  mo.solver_rows = config.model_file.empty() ? config.solver_rows : engine::SolverRowAlgebra::kBullet;
  if (!config.model_file.empty() && config.fault == StewartFault::kPlatformInertia)
    throw ConfigError("config: 'fault': platform_inertia changes the hand-built plant; it cannot be combined with "
                      "'model_file'");
  const std::filesystem::path model_file =
      std::filesystem::path(config.model_file).is_absolute() ? std::filesystem::path(config.model_file)
                                                              : std::filesystem::path(FBSIM_ASSETS_DIR) / config.model_file;
  engine::StewartModel model = config.model_file.empty() ? engine::StewartModel(plant, world, mo)
                                                          : engine::StewartModel(plant, model_file, world, mo);
  const StewartRunSetup setup{config, gain_set, run_name, full_name, model_check, tcac, with_impulse, geometry,
                              t_end, world, model, mo.q_initial, out_dir, recorder, show_progress};
  if (model_check) {
    control::StewartComputedTorqueParams p = config.model_check.computed_torque;
    p.gravity = config.gravity;
    control::StewartDynamicsOptions o;
    o.gravity = config.gravity;
    control::StewartComputedTorqueController controller(p, geometry, o);
    controller.setDesiredTrajectory([m = config.model_check](double t) { return modelCheckDesired(m, t); });
    return runStewartWith(controller, setup);
  }
  if (tcac) {
    control::StewartAdaptiveController controller(config.tcacParams(gain_set));
    return runStewartWith(controller, setup);
  }
  control::StewartAdaptiveController controller(config.acParams(gain_set));
  return runStewartWith(controller, setup);
}

namespace {

/// What a Stewart run records over its samples (read by the summary after the loop).
struct StewartRunStats {
  // Samples kept for the metrics (every step): t and e = q - q_des.
  // max_drift: loop-closure error right after each Bullet step, before any projection.
  // Leg forces [N]: commanded (J_L^-T F, before saturation), the controller's clamped output,
  // and applied (clamped output + impulse: what Bullet receives).
  // stop_reason: empty when the run reached t_end.
  // Model consistency (every run): Bullet's leg rates against J_L q' with the Jacobian the
  // controller was given; for the computed-torque run also Bullet's one-step task-space
  // acceleration against the analytic model's M^-1 (J_L^T tau - C q' - G).
  std::vector<double> ts{};
  std::vector<StewartVector6> errors{};
  double max_drift = 0.0;
  double max_loop = 0.0;
  double max_abs_tau_cmd = 0.0;
  double max_abs_tau = 0.0;
  double max_abs_tau_applied = 0.0;
  double max_abs_tau_impulse = 0.0;
  std::optional<double> first_cmd_above_limit{};
  std::array<std::optional<double>, 6> first_saturation{};
  double cond_min = INFINITY;
  double cond_max = 0.0;
  double cond_max_t = 0.0;
  double zeta_J = 0.0;
  double zeta_Y = 0.0;
  double leg_min = INFINITY;
  double leg_max = 0.0;
  Eigen::Vector3d phihat_min = Eigen::Vector3d::Constant(INFINITY);
  Eigen::Vector3d phihat_max = Eigen::Vector3d::Constant(-INFINITY);
  long steps_near_singular = 0;
  std::optional<double> first_near_singular{};
  std::string stop_reason{};
  double stopped_at = 0.0;
  double jac_mismatch_max = 0.0;
  double leg_rate_max = 0.0;
  double residual_sq = 0.0;
  double accel_sq = 0.0;
  double residual_max_rel = 0.0;
  long residual_samples = 0;
  double tracking_after_settle = 0.0;
};

/// One Stewart run on the common lockstep loop (scenarios/common/run_loop.hpp): the plant is
/// the six-leg closed chain in Bullet with the loop closure after every step, the
/// measurement the platform pose and Euler rates, the controller gets the analytic J_L and
/// Y(q) (wrong on purpose under a fault); a run that leaves the valid range stops and is
/// reported as stopped (the samples up to the stop are kept).
template <control::Controller C>
struct StewartRun : StewartRunStats {
  StewartRun(const StewartRunSetup& setup_in, C& controller_in, CsvWriter* csv_in, long n_steps_in)
      : setup(setup_in), config(setup_in.config), geometry(setup_in.geometry), world(setup_in.world),
        model(setup_in.model), controller(controller_in), csv(csv_in), n_steps(n_steps_in),
        model_check(setup_in.model_check), with_impulse(setup_in.with_impulse), full_name(setup_in.full_name),
        tau_limit(tauLimitOf(controller_in)), q_des_fixed(toVector6(setup_in.config.qd)), q_prev(setup_in.q_initial) {
    ts.reserve(static_cast<std::size_t>(n_steps + 1));
    errors.reserve(static_cast<std::size_t>(n_steps + 1));
  }

  const StewartRunSetup& setup;
  const StewartScenarioConfig& config;
  const control::StewartGeometry& geometry;
  engine::World& world;
  engine::StewartModel& model;
  C& controller;
  CsvWriter* csv;  ///< nullptr: no data.csv (an empty out_dir: the sweep runner's points)
  long n_steps;
  bool model_check, with_impulse;
  const std::string& full_name;
  double tau_limit;
  StewartVector6 q_des_fixed;
  // The latest sample and what the controller is given.
  StewartVector6 q_prev;
  engine::StewartTaskState s;
  StewartVector6 q_des = StewartVector6::Zero(), e = StewartVector6::Zero();
  double loop = 0.0;
  control::StewartKinematicsData kin;
  StewartMatrix6 J_given = StewartMatrix6::Identity();
  control::StewartRegressor Y = control::StewartRegressor::Zero();
  // The model's q'' of the previous step and the q' it started from (has_pending: set).
  std::vector<double> csv_row;  // the CSV row being written
  bool has_pending = false;
  StewartVector6 pending_accel = StewartVector6::Zero(), pending_qdot = StewartVector6::Zero();

  // The pose the error is measured against: the set point, or the model check's reference.
  StewartVector6 desiredAt(double t) const {
    return model_check ? StewartVector6(modelCheckDesired(config.model_check, t).q) : q_des_fixed;
  }
  double time(std::int64_t) const { return world.time(); }
  bool measure(std::int64_t k, double t) {
    s = model.measureTask(&q_prev);
    q_prev = s.q;
    q_des = desiredAt(t);
    e = s.q - q_des;
    if (k > 0 && s.qdot.allFinite()) {
      if (has_pending) {
        const StewartVector6 a_bullet = (s.qdot - pending_qdot) / config.dt;
        const double r = (a_bullet - pending_accel).norm();
        residual_sq += r * r;
        accel_sq += pending_accel.squaredNorm();
        residual_max_rel = std::max(residual_max_rel, r / std::max(pending_accel.norm(), 1e-12));
        ++residual_samples;
        has_pending = false;
      }
      if (model_check && t >= config.model_check.settle_time - 1e-12)
        tracking_after_settle = std::max(tracking_after_settle, e.cwiseAbs().maxCoeff());
    }
    loop = model.loopClosureError();
    max_loop = std::max(max_loop, loop);
    // A run that leaves the valid range is stopped here and reported as such: the data
    // up to this sample are kept, the summary says why and when. Each rule is evaluated
    // once; the message is only formatted when one fires (no stream on the step path).
    const bool non_finite = !s.q.allFinite() || !s.qdot.allFinite();
    const double error_max = e.cwiseAbs().maxCoeff();
    const double centre_height = s.q(2) + geometry.neutral_height;
    const bool diverged = error_max > config.divergence_limit;
    const bool below_base = centre_height < 0.0;
    const bool came_apart = loop > config.loop_error_limit;
    if (non_finite || diverged || below_base || came_apart) {
      std::ostringstream why;
      if (non_finite) {
        why << "the state became non-finite";
      } else if (diverged) {
        why << "diverged: |q - qd| = " << error_max << " exceeds divergence_limit " << config.divergence_limit;
      } else if (below_base) {
        why << "left the workspace: the platform centre went below the base plane (z = " << centre_height << " m)";
      } else {
        why << "the closed chain came apart: loop-closure error " << loop << " m exceeds loop_error_limit "
            << config.loop_error_limit << " m";
      }
      stop_reason = why.str();
      stopped_at = t;
      if (k == 0) throw engine::SimulationError(full_name + ": " + stop_reason + " at t = 0");
    return false;
  }
  ts.push_back(t);
  errors.push_back(e);
    return true;
  }
  void appendVisuals(std::vector<engine::PlacedGeometry>& scene) const { model.appendPlacedVisuals(scene); }
  void finish(std::int64_t, double) {}
  control::StewartControllerInput input(std::int64_t, double t) {
    control::computeStewartLegJacobian(geometry, s.q, kin);
    Y = control::computeStewartGravityRegressor(geometry, s.q, kin, config.gravity);
    // What the controller is given (a fault makes it wrong on purpose).
    J_given = kin.J_L_q;
    if (config.fault == StewartFault::kJacobian) J_given.rightCols<3>() *= 1.1;
    if (config.fault == StewartFault::kRegressorSign) Y = -Y;
    {
      // Bullet's leg rates against the given Jacobian times Bullet's task rates.
      const StewartVector6 Ld = model.legRates();
      leg_rate_max = std::max(leg_rate_max, Ld.cwiseAbs().maxCoeff());
      jac_mismatch_max = std::max(jac_mismatch_max, (Ld - J_given * s.qdot).cwiseAbs().maxCoeff());
    }
    return {t, s.q, s.qdot, q_des, J_given, Y};
  }
  bool controllerFailed(const std::exception& err, double t) {
    if (dynamic_cast<const std::domain_error*>(&err) == nullptr &&
        dynamic_cast<const control::StewartSingularityError*>(&err) == nullptr)
      return false;
    stop_reason = std::string("the leg Jacobian became singular: ") + err.what();
    stopped_at = t;
    return true;
  }
  bool act(std::int64_t k, double t, const control::StewartControllerOutput& out) {
    const double cond = out.condition_number_J_L;
    if (cond < cond_min) cond_min = cond;
    if (cond > cond_max) {
      cond_max = cond;
      cond_max_t = t;
    }
    if (cond > config.condition_warning) {
      ++steps_near_singular;
      if (!first_near_singular) first_near_singular = t;
    }
    // cond(J_L) is the controller's, of J_given: the same matrix unless a fault changed it,
    // then the same SVD is not computed twice.
    zeta_J = std::max(zeta_J, J_given == kin.J_L_q ? control::computeInverseJacobianInfNorm(kin.J_L_q, cond)
                                                   : control::computeInverseJacobianInfNorm(kin.J_L_q));
    zeta_Y = std::max(zeta_Y, control::computeRegressorInfNorm(Y));
    for (int i = 0; i < 6; ++i) {
      leg_min = std::min(leg_min, kin.L(i));
      leg_max = std::max(leg_max, kin.L(i));
    }
    phihat_min = phihat_min.cwiseMin(out.phihat);
    phihat_max = phihat_max.cwiseMax(out.phihat);
    max_abs_tau = std::max(max_abs_tau, out.tau.cwiseAbs().maxCoeff());
    const double cmd = out.tau_unsaturated.cwiseAbs().maxCoeff();
    max_abs_tau_cmd = std::max(max_abs_tau_cmd, cmd);
    if (!first_cmd_above_limit && cmd > tau_limit * (1 + 1e-12)) first_cmd_above_limit = t;
    for (std::size_t i = 0; i < 6; ++i)
      if (out.saturated[i] && !first_saturation[i]) first_saturation[i] = t;

    StewartVector6 tau_applied = out.tau;
    if (with_impulse && t >= config.impulse.t_on - 1e-12 && t < config.impulse.t_off - 1e-12) {
      tau_applied.array() += config.impulse.amplitude;
      max_abs_tau_impulse = std::max(max_abs_tau_impulse, tau_applied.cwiseAbs().maxCoeff());
    }
    max_abs_tau_applied = std::max(max_abs_tau_applied, tau_applied.cwiseAbs().maxCoeff());
    model.addLegForces(tau_applied);
    if (const auto* terms = modelTermsOf(controller)) {
      // The analytic model's acceleration under the force Bullet receives, with the model's
      // own (correct) J_L: compared with Bullet's at the next sample.
      const auto& m = terms->model;
      pending_accel = m.M.ldlt().solve(m.J_L.transpose() * tau_applied - m.C * s.qdot - m.G);
      pending_qdot = s.qdot;
      has_pending = true;
    }

    if (csv && k % config.csv_stride == 0) {
      std::vector<double>& row = csv_row;  // reused: no allocation per row
      row.clear();
      row.push_back(t);
      for (int a = 0; a < 6; ++a) row.push_back(s.q(a));
      for (int a = 0; a < 6; ++a) row.push_back(q_des(a));
      for (int i = 0; i < 6; ++i) row.push_back(kin.L(i));
      for (int i = 0; i < 6; ++i) row.push_back(tau_applied(i));
      for (int i = 0; i < 6; ++i) row.push_back(out.tau_unsaturated(i));
      for (int p = 0; p < 3; ++p) row.push_back(out.phihat(p));
      row.push_back(loop);
      row.push_back(cond);
      csv->row(row);
    }
    world.step();
    double drift = 0.0;
    try {
      drift = model.projectLoops(config.loop_projection).position_error_before;
    } catch (const engine::LoopClosureError& err) {
      stop_reason = std::string("the closed chain came apart: ") + err.what();
      stopped_at = world.time();
    return false;
  }
  max_drift = std::max(max_drift, drift);
    return true;
  }
  void advance(std::int64_t, double) {}
};

/// The summary.json of one run from what it recorded: pure (no plant, no controller, no
/// clock), so the same config gives the same bytes. `st`,
/// `adapt`, `tau_limit`, `bound39`: the controller's final state, its adaptive law's
/// bounds, its force bound and the bound (39) along the run's path (NaN: none).
Json summarizeStewartRun(const StewartRunSetup& setup, const StewartRunStats& stats,
                         const control::StewartControllerState& st, const control::StewartAdaptiveLawParams& adapt,
                         double tau_limit, double bound39) {
  const StewartScenarioConfig& config = setup.config;
  const std::string& gain_set = setup.gain_set;
  const std::string& full_name = setup.full_name;
  const bool model_check = setup.model_check;
  const bool tcac = setup.tcac;
  const bool with_impulse = setup.with_impulse;
  const control::StewartGeometry& geometry = setup.geometry;
  const double t_end = setup.t_end;
  const auto& [ts, errors, max_drift, max_loop, max_abs_tau_cmd, max_abs_tau, max_abs_tau_applied, max_abs_tau_impulse, first_cmd_above_limit, first_saturation, cond_min, cond_max, cond_max_t, zeta_J, zeta_Y, leg_min, leg_max, phihat_min, phihat_max, steps_near_singular, first_near_singular, stop_reason, stopped_at, jac_mismatch_max, leg_rate_max, residual_sq, accel_sq, residual_max_rel, residual_samples, tracking_after_settle] = stats;

  Eigen::MatrixXd E(static_cast<Eigen::Index>(errors.size()), 6);
  for (std::size_t r = 0; r < errors.size(); ++r) E.row(static_cast<Eigen::Index>(r)) = errors[r].transpose();
  const auto conv1 = computeConvergenceTimes(ts, E, 0.01);
  std::vector<std::optional<double>> conv_tight;
  // 1 mm on the positions, 1 mrad on the angles: the same number in SI units.
  for (int a = 0; a < 6; ++a) conv_tight.push_back(computeSettlingTime(ts, E.col(a), 1e-3));
  const Eigen::VectorXd iae = computeIae(ts, E);
  const double tau_max = tau_limit;
  const double bound = bound39;

  Json summary;
  summary["run"] = full_name;
  summary["gain_set"] = gain_set;
  summary["controller"] = model_check ? "computed torque with the exact analytic model (not in the paper)"
                                      : (tcac ? "TCAC (17), (19)-(21)" : "AC (22), (19)-(21)");
  summary["fault"] = toString(config.fault);
  summary["impulse"] = with_impulse;
  summary["geometry"] = config.geometry;
  summary["t_end_s"] = roundForOutput(t_end);
  summary["dt_s"] = roundForOutput(config.dt);
  summary["outcome"] = stop_reason.empty() ? "completed" : "stopped";
  summary["stop_reason"] = stop_reason.empty() ? Json(nullptr) : Json(stop_reason);
  summary["stopped_at_s"] = stop_reason.empty() ? Json(nullptr) : Json(roundForOutput(stopped_at));
  Json conv;
  conv["definition"] =
      "per axis: earliest time after which |q_i - qd_i| stays within the band until t_end (linear interpolation "
      "between samples); overall = latest axis; null = not settled by t_end";
  Json c1, c2;
  for (int a = 0; a < 6; ++a) {
    c1[kAxes[a]] = optionalTime(conv1[static_cast<std::size_t>(a)]);
    c2[kAxes[a]] = optionalTime(conv_tight[static_cast<std::size_t>(a)]);
  }
  c1["overall"] = optionalTime(worstOf(conv1));
  c2["overall"] = optionalTime(worstOf(conv_tight));
  conv["to_1_percent_of_initial_error_s"] = c1;
  conv["to_1mm_1mrad_s"] = c2;
  summary["convergence"] = conv;
  summary["final_error"] = vectorJson(errors.back());
  summary["final_error_norm"] = roundForOutput(errors.back().norm());
  Json iae_j;
  for (int a = 0; a < 6; ++a) iae_j[kAxes[a]] = roundForOutput(iae(a));
  summary["iae"] = iae_j;
  Json forces;
  forces["definition"] =
      "per leg force [N]: commanded = J_L^-T F before saturation (what the control law asks for, and what the "
      "claim |tau| <= tau_max is judged on); controller_output = after the clamp to +-tau_max (within the limit by "
      "construction); applied = controller_output + the impulse (what Bullet receives)";
  forces["actuator_limit_N"] = roundForOutput(tau_max);
  forces["commanded_max_abs_N"] = roundForOutput(max_abs_tau_cmd);
  forces["commanded_within_actuator_limit"] = max_abs_tau_cmd <= tau_max * (1 + 1e-12);
  forces["commanded_first_above_limit_s"] = optionalTime(first_cmd_above_limit);
  forces["controller_output_max_abs_N"] = roundForOutput(max_abs_tau);
  forces["applied_max_abs_N"] = roundForOutput(max_abs_tau_applied);
  forces["applied_includes_impulse"] = with_impulse;
  forces["applied_max_abs_during_impulse_N"] = with_impulse ? Json(roundForOutput(max_abs_tau_impulse)) : Json(nullptr);
  Json sat;
  sat["steps_any_leg"] = st.steps_with_saturation;
  sat["steps_per_leg"] = st.saturation_count;
  Json first_sat = Json::array();
  for (const auto& f : first_saturation) first_sat.push_back(optionalTime(f));
  sat["first_s_per_leg"] = first_sat;
  sat["control_steps"] = st.steps;
  forces["saturation"] = sat;
  forces["bound39_N"] = roundForOutput(bound);
  forces["bound39_zeta_J"] = roundForOutput(zeta_J);
  forces["bound39_zeta_Y"] = roundForOutput(zeta_Y);
  forces["bound39_note"] =
      "zeta_J = max ||J^-1||_inf and zeta_Y = max ||Y||_inf taken along this run's path, not over the workspace";
  forces["commanded_within_bound39"] = max_abs_tau_cmd <= bound * (1 + 1e-12);
  summary["forces"] = forces;
  Json est;
  est["final"] = vectorJson(st.phihat);
  est["min"] = vectorJson(phihat_min);
  est["max"] = vectorJson(phihat_max);
  est["lower_bound"] = vectorJson(adapt.phi_lo);
  est["upper_bound"] = vectorJson(adapt.phi_hi);
  const Eigen::Vector3d phi_true = control::stewartMassParameters(geometry);
  est["true"] = vectorJson(phi_true);
  // With phi = [platform, upper leg, lower leg] the paper's true leg masses (51.81, 92.11)
  // lie outside its bounds [62, 108], [31, 72] (they fit swapped): then the projection
  // cannot let the estimate reach the truth (docs/stewart.md).
  est["true_within_bounds"] = (phi_true.array() >= adapt.phi_lo.array()).all() &&
                              (phi_true.array() <= adapt.phi_hi.array()).all();
  est["within_bounds"] = (phihat_min.array() >= adapt.phi_lo.array() - 1e-9).all() &&
                         (phihat_max.array() <= adapt.phi_hi.array() + 1e-9).all();
  // How the bounds were kept: projection (21) and the clamp of the Euler step
  // (control/projection.hpp), per parameter [platform, upper leg, lower leg].
  Json proj;
  proj["definition"] =
      "per parameter [platform, upper leg, lower leg]: steps in which (21) froze the estimate at a bound (Omega "
      "outward) or the Euler step was clamped onto a bound; raw = phihat0 + sum dt Omega, the unprojected law (20) "
      "integrated along this run's trajectory; excursion = how far raw went beyond [lower_bound, upper_bound] [kg]";
  proj["steps"] = st.projection_count;
  proj["freeze_steps"] = st.projection_freeze_count;
  proj["clamp_steps"] = st.projection_clamp_count;
  proj["control_steps"] = st.steps;
  Json first_proj = Json::array();
  for (double f : st.first_projection_t) first_proj.push_back(std::isnan(f) ? Json(nullptr) : Json(roundForOutput(f)));
  proj["first_s"] = first_proj;
  proj["max_abs_omega_when_acting_kg_per_s"] = vectorJson(st.max_abs_omega_projected);
  proj["raw_final"] = vectorJson(st.phihat_raw);
  proj["raw_min"] = vectorJson(st.phihat_raw_min);
  proj["raw_max"] = vectorJson(st.phihat_raw_max);
  const Eigen::Vector3d below = (adapt.phi_lo - st.phihat_raw_min).cwiseMax(0.0);
  const Eigen::Vector3d above = (st.phihat_raw_max - adapt.phi_hi).cwiseMax(0.0);
  proj["raw_excursion_below_lower_kg"] = vectorJson(below);
  proj["raw_excursion_above_upper_kg"] = vectorJson(above);
  proj["raw_within_bounds"] = below.maxCoeff() == 0.0 && above.maxCoeff() == 0.0;
  est["projection"] = proj;
  summary["estimates"] = est;
  Json loop_j;
  loop_j["definition"] =
      "largest distance between an upper-leg tip and its platform attachment point; max_m: in the state the "
      "controller reads (after projection when it is on); bullet_step_max_m: right after each Bullet step, before "
      "projection";
  loop_j["max_m"] = roundForOutput(max_loop);
  loop_j["bullet_step_max_m"] = roundForOutput(max_drift);
  loop_j["projection"] = engine::toString(config.loop_projection);
  loop_j["target_m"] = 1e-6;
  loop_j["below_target"] = max_loop < 1e-6;
  loop_j["bullet_step_below_target"] = max_drift < 1e-6;
  loop_j["solver"] = engine::toString(config.solver);
  loop_j["solver_iterations"] = config.solver_iterations;
  loop_j["erp"] = roundForOutput(config.erp);
  summary["loop_closure"] = loop_j;
  Json cond_j;
  cond_j["min"] = roundForOutput(cond_min);
  cond_j["max"] = roundForOutput(cond_max);
  cond_j["t_of_max_s"] = roundForOutput(cond_max_t);
  cond_j["warning_threshold"] = roundForOutput(config.condition_warning);
  cond_j["steps_above_warning"] = steps_near_singular;
  cond_j["first_above_warning_s"] = optionalTime(first_near_singular);
  cond_j["near_singularity"] = steps_near_singular > 0;
  summary["condition_number_J_L"] = cond_j;
  Json legs;
  legs["min_m"] = roundForOutput(leg_min);
  legs["max_m"] = roundForOutput(leg_max);
  legs["preset_range_m"] = {roundForOutput(geometry.leg_length_min), roundForOutput(geometry.leg_length_max)};
  legs["left_preset_range"] = leg_min < geometry.leg_length_min || leg_max > geometry.leg_length_max;
  summary["leg_lengths"] = legs;
  {
    // Does the Bullet plant behave as the analytic model and the given Jacobian say?
    Json mc;
    const double jac_rel = leg_rate_max > 0.0 ? jac_mismatch_max / leg_rate_max : 0.0;
    mc["definition"] =
        "jacobian: max_t |L'_bullet - J_L q'|_inf / max_t |L'_bullet|_inf with the J_L the controller was given; "
        "residual (computed-torque run): RMS over the steps of |q''_bullet - q''_model| over RMS |q''_model|, "
        "q''_bullet = (q'(t + dt) - q'(t)) / dt, q''_model = M^-1 (J_L^T tau - C q' - G) of the analytic model at "
        "the measured state under the applied force; tracking (computed-torque run): max |q - q_des| after "
        "settle_time";
    mc["jacobian_relative_mismatch"] = roundForOutput(jac_rel);
    mc["jacobian_tolerance"] = roundForOutput(config.model_check.jacobian_tolerance);
    bool holds = jac_rel <= config.model_check.jacobian_tolerance;
    mc["jacobian_agrees"] = holds;
    if (model_check) {
      const double rms = accel_sq > 0.0 ? std::sqrt(residual_sq / accel_sq) : 0.0;
      mc["residual_relative_rms"] = roundForOutput(rms);
      mc["residual_relative_max"] = roundForOutput(residual_max_rel);
      mc["residual_samples"] = residual_samples;
      mc["residual_tolerance"] = roundForOutput(config.model_check.residual_tolerance);
      mc["residual_agrees"] = rms <= config.model_check.residual_tolerance;
      mc["tracking_max_after_settle"] = roundForOutput(tracking_after_settle);
      mc["settle_time_s"] = roundForOutput(config.model_check.settle_time);
      mc["tracking_tolerance"] = roundForOutput(config.model_check.tracking_tolerance);
      mc["tracking_agrees"] = tracking_after_settle <= config.model_check.tracking_tolerance;
      holds = holds && mc["residual_agrees"].get<bool>() && mc["tracking_agrees"].get<bool>() && stop_reason.empty();
    }
    mc["holds"] = holds;
    summary["model_consistency"] = mc;
  }
  return summary;
}

template <control::Controller C>
StewartRunResult runStewartWith(C& controller, const StewartRunSetup& setup) {
  const StewartScenarioConfig& config = setup.config;
  const std::string& gain_set = setup.gain_set;
  const std::string& run_name = setup.run_name;
  const std::string& full_name = setup.full_name;
  const bool tcac = setup.tcac;
  const bool with_impulse = setup.with_impulse;
  const double t_end = setup.t_end;
  const std::filesystem::path& out_dir = setup.out_dir;
  engine::FrameRecorder* recorder = setup.recorder;
  const bool show_progress = setup.show_progress;

  const long n_steps = std::lround(t_end / config.dt);
  if (!out_dir.empty()) std::filesystem::create_directories(out_dir);
  std::vector<std::string> columns{"t"};
  for (const char* a : kAxes) columns.push_back(a);
  for (const char* a : kAxes) columns.push_back(std::string(a) + "_d");
  for (int i = 1; i <= 6; ++i) columns.push_back("L" + std::to_string(i));
  for (int i = 1; i <= 6; ++i) columns.push_back("tau" + std::to_string(i));
  for (int i = 1; i <= 6; ++i) columns.push_back("tau_cmd" + std::to_string(i));
  for (const char* p : {"phihat_platform", "phihat_upper", "phihat_lower"}) columns.push_back(p);
  columns.push_back("loop_error");
  columns.push_back("cond_J");
  std::optional<CsvWriter> csv;
  if (!out_dir.empty()) csv.emplace(out_dir / "data.csv", columns);

  Progress progress(full_name, t_end);
  StewartRun<C> run(setup, controller, csv ? &*csv : nullptr, n_steps);
  const auto wall_start = std::chrono::steady_clock::now();
  const long k = static_cast<long>(
      runLockstep(controller, run, {n_steps, config.dt, recorder, show_progress ? &progress : nullptr}));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  progress.finish();
  if (csv) csv->close();
  auto& ts = run.ts;
  auto& errors = run.errors;
  const std::string& stop_reason = run.stop_reason;
  const double stopped_at = run.stopped_at;
  const Json summary = summarizeStewartRun(setup, run, controller.state(), adaptationOf(controller), run.tau_limit,
                                           bound39Of(controller, run.zeta_J, run.zeta_Y));
  // No wall-clock numbers here (they go to timing.json): summary.json is the same bytes
  // for the same config.
  if (!out_dir.empty()) writeJson(out_dir / "summary.json", summary);

  StewartRunResult result;
  result.gain_set = gain_set;
  result.run = run_name;
  result.name = full_name;
  result.tcac = tcac;
  result.impulse = with_impulse;
  result.summary = summary;
  result.series.t = std::move(ts);
  result.series.e = std::move(errors);
  result.series.completed = stop_reason.empty();
  result.series.stopped_at_s = stopped_at;
  result.series.stop_reason = stop_reason;
  result.steps = k;
  result.wall_seconds = wall;
  result.steps_per_second = wall > 0 ? static_cast<double>(k) / wall : 0.0;
  return result;
}

const char* const kClaimConvergence = "TCAC converges faster than AC";
const char* const kClaimRecovery = "TCAC recovers from the impulse better than AC";
const char* const kClaimForce = "no commanded leg force exceeds the actuator bound (before saturation)";
const char* const kClaimEstimates = "the estimates stay within their bounds";

const char* claimDefinition(const std::string& claim) {
  if (claim == kClaimConvergence)
    return "tcac's time to 1 % of the initial error (every axis, convergence.to_1_percent_of_initial_error_s) is "
           "shorter than ac's; a run that never gets there (or stopped) has no time";
  if (claim == kClaimRecovery)
    return "each controller's run with the impulse against its own run without, from t_on on: d = e_imp - e_noimp; "
           "TCAC must be better on all three of: largest |d| (max over axes), IAE of d (sum over axes), time after "
           "t_on until |d| is back within recovery_band for good (latest axis); a run with the impulse that stopped "
           "did not recover; not measured when a run without the impulse stopped (no reference)";
  if (claim == kClaimForce)
    return "max over every run of the set, every step and leg of |tau_i| as COMMANDED (J_L^-T F, before the clamp) "
           "<= tau_max; the clamped output is within the bound by construction and is not evidence";
  if (claim == kClaimEstimates)
    return "phihat within [phi_lo, phi_hi] at every step of every run of the set; this holds by construction of the "
           "projection (21) and the clamp, so the evidence says how often they acted and how far the unprojected "
           "law (20) went";
  return "";
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string num(const Json& v) { return v.is_null() ? std::string("never") : num(v.get<double>()); }

std::string triple(const Json& a) {
  std::string s = "[";
  for (std::size_t i = 0; i < a.size(); ++i) s += (i ? ", " : "") + num(a[i]);
  return s + "]";
}

double iaeSum(const Json& s) {
  double sum = 0;
  for (const auto& [k, v] : s["iae"].items()) sum += v.get<double>();
  return sum;
}

std::optional<double> convTime(const Json& s) {
  const auto& v = s["convergence"]["to_1_percent_of_initial_error_s"]["overall"];
  return v.is_null() ? std::nullopt : std::optional<double>(v.get<double>());
}

Json runRow(const StewartRunResult& r) {
  const Json& s = r.summary;
  Json row;
  row["run"] = r.name;
  row["outcome"] = s["outcome"];
  row["stopped_at_s"] = s["stopped_at_s"];
  row["stop_reason"] = s["stop_reason"];
  row["convergence_1pct_s"] = s["convergence"]["to_1_percent_of_initial_error_s"]["overall"];
  row["convergence_1mm_1mrad_s"] = s["convergence"]["to_1mm_1mrad_s"]["overall"];
  row["iae_sum"] = roundForOutput(iaeSum(s));
  row["final_error_norm"] = s["final_error_norm"];
  row["commanded_max_abs_tau_N"] = s["forces"]["commanded_max_abs_N"];
  row["applied_max_abs_tau_N"] = s["forces"]["applied_max_abs_N"];
  row["saturation_steps_any_leg"] = s["forces"]["saturation"]["steps_any_leg"];
  row["projection_steps"] = s["estimates"]["projection"]["steps"];
  row["loop_error_max_m"] = s["loop_closure"]["max_m"];
  row["loop_error_bullet_step_max_m"] = s["loop_closure"]["bullet_step_max_m"];
  row["cond_J_max"] = s["condition_number_J_L"]["max"];
  return row;
}

Json claimJson(const std::string& text, const std::optional<bool>& holds, const std::string& evidence,
               const Json& details = Json()) {
  Json c;
  c["claim"] = text;
  c["holds"] = holds ? Json(*holds) : Json("not measured");
  c["definition"] = claimDefinition(text);
  c["evidence"] = evidence;
  if (!details.is_null()) c["details"] = details;
  return c;
}

// The claims of one gain set from its runs.
Json compareGainSet(const StewartGainSet& set, const std::vector<const StewartRunResult*>& runs,
                    const StewartScenarioConfig& config) {
  auto find = [&](const std::string& run) -> const StewartRunResult* {
    for (const auto* r : runs)
      if (r->run == run) return r;
    return nullptr;
  };
  Json out;
  out["note"] = set.note;
  out["tcac_override"] = set.tcac;
  out["ac_override"] = set.ac;
  Json rows = Json::array();
  for (const auto* r : runs) rows.push_back(runRow(*r));
  out["runs"] = rows;
  Json claims = Json::array();

  // Convergence: 1 % of the initial error, tcac against ac.
  const auto* tc = find("tcac");
  const auto* ac = find("ac");
  if (tc && ac) {
    const auto a = convTime(tc->summary), b = convTime(ac->summary);
    std::ostringstream ev;
    ev << "1% convergence: TCAC " << (a ? num(*a) + " s" : "never") << ", AC " << (b ? num(*b) + " s" : "never")
       << "; IAE sum TCAC " << num(iaeSum(tc->summary)) << ", AC " << num(iaeSum(ac->summary));
    for (const auto* r : {tc, ac})
      if (!r->series.completed)
        ev << "; " << r->name << " stopped at " << num(r->series.stopped_at_s) << " s: " << r->series.stop_reason;
    claims.push_back(claimJson(kClaimConvergence, a && (!b || *a < *b), ev.str()));
  } else {
    claims.push_back(claimJson(kClaimConvergence, std::nullopt, "not measured: needs runs tcac and ac"));
  }

  // Impulse recovery: each controller against its own run without the impulse.
  Json recovery = Json::object();
  std::optional<ImpulseRecovery> rec[2];
  const char* const names[2] = {"tcac", "ac"};
  for (int c = 0; c < 2; ++c) {
    const auto* base = find(names[c]);
    const auto* imp = find(std::string(names[c]) + "_impulse");
    if (base && imp) {
      rec[c] = computeImpulseRecovery(base->series, imp->series, config.impulse.t_on, config.recovery_band);
      recovery[names[c]] = toJson(*rec[c]);
    } else {
      recovery[names[c]] = {{"status", "not measured"},
                             {"reason", std::string("needs runs ") + names[c] + " and " + names[c] + "_impulse"}};
    }
  }
  out["impulse_recovery"] = recovery;
  if (rec[0] && rec[1]) {
    const RecoveryVerdict v = judgeRecoveryClaim(*rec[0], *rec[1]);
    claims.push_back(claimJson(kClaimRecovery, v.holds, v.evidence, v.details.is_null() ? Json() : v.details));
  } else {
    claims.push_back(claimJson(kClaimRecovery, std::nullopt,
                               "not measured: needs runs tcac, tcac_impulse, ac and ac_impulse"));
  }

  // Force bound, on the commanded force; saturation and the applied force reported.
  {
    bool within = true;
    std::ostringstream ev;
    for (const auto* r : runs) {
      const Json& f = r->summary["forces"];
      within = within && f["commanded_within_actuator_limit"].get<bool>();
      ev << (ev.tellp() > 0 ? "; " : "") << r->name << ": commanded max " << num(f["commanded_max_abs_N"])
         << " N against " << num(f["actuator_limit_N"]) << " N";
      if (!f["commanded_first_above_limit_s"].is_null())
        ev << " (first above at " << num(f["commanded_first_above_limit_s"]) << " s)";
      ev << ", saturated in " << f["saturation"]["steps_any_leg"].get<long>() << " of "
         << f["saturation"]["control_steps"].get<long>() << " steps (per leg "
         << f["saturation"]["steps_per_leg"].dump() << "), applied max " << num(f["applied_max_abs_N"]) << " N"
         << (f["applied_includes_impulse"].get<bool>()
                 ? " including the impulse (" + num(f["applied_max_abs_during_impulse_N"]) + " N while it acts)"
                 : "");
    }
    if (runs.empty()) claims.push_back(claimJson(kClaimForce, std::nullopt, "not measured: no runs"));
    else claims.push_back(claimJson(kClaimForce, within, ev.str()));
  }

  // Estimates in their bounds, with how the projection kept them there.
  {
    bool bounded = true;
    std::ostringstream ev;
    for (const auto* r : runs) {
      const Json& e = r->summary["estimates"];
      const Json& p = e["projection"];
      bounded = bounded && e["within_bounds"].get<bool>();
      ev << (ev.tellp() > 0 ? "; " : "") << r->name << ": phihat in " << triple(e["min"]) << ".." << triple(e["max"])
         << ", projection acted in " << p["steps"].dump() << " of " << p["control_steps"].get<long>()
         << " steps, raw law (20) beyond the bounds by " << triple(p["raw_excursion_below_lower_kg"]) << " kg below, "
         << triple(p["raw_excursion_above_upper_kg"]) << " kg above";
    }
    if (runs.empty()) claims.push_back(claimJson(kClaimEstimates, std::nullopt, "not measured: no runs"));
    else claims.push_back(claimJson(kClaimEstimates, bounded, ev.str()));
  }
  out["claims"] = claims;
  return out;
}

}  // namespace

Json compareStewartRuns(const std::vector<StewartRunResult>& runs, const StewartScenarioConfig& config) {
  Json cmp;
  cmp["definition"] =
      "per gain set: the runs side by side and the paper's claims as measured; claims: every claim with its "
      "verdict per gain set (true, false, or \"not measured\" with the reason in gain_sets.<set>.claims)";
  cmp["impulse"] = {{"amplitude_N", roundForOutput(config.impulse.amplitude)},
                    {"t_on_s", roundForOutput(config.impulse.t_on)},
                    {"t_off_s", roundForOutput(config.impulse.t_off)}};
  cmp["recovery_band"] = {{"position_m", roundForOutput(config.recovery_band.position_m)},
                          {"angle_rad", roundForOutput(config.recovery_band.angle_rad)}};
  cmp["fault"] = toString(config.fault);
  // Gain sets in the order of their first run (the model check is not one).
  std::vector<std::string> order;
  for (const auto& r : runs)
    if (r.gain_set != kStewartModelCheckSet && std::find(order.begin(), order.end(), r.gain_set) == order.end())
      order.push_back(r.gain_set);
  Json sets = Json::object();
  for (const auto& name : order) {
    std::vector<const StewartRunResult*> of_set;
    for (const auto& r : runs)
      if (r.gain_set == name) of_set.push_back(&r);
    sets[name] = compareGainSet(config.gainSet(name), of_set, config);
  }
  cmp["gain_sets"] = sets;
  Json side = Json::array();
  for (const char* text : {kClaimConvergence, kClaimRecovery, kClaimForce, kClaimEstimates}) {
    Json row;
    row["claim"] = text;
    Json holds = Json::object();
    for (const auto& name : order)
      for (const auto& c : sets[name]["claims"])
        if (c["claim"] == text) holds[name] = c["holds"];
    row["holds"] = holds;
    side.push_back(row);
  }
  cmp["claims"] = side;
  // Model consistency: does the plant behave as the model and the Jacobians say? The
  // computed-torque run decides it; every run's Jacobian check counts too.
  {
    Json mc;
    mc["definition"] =
        "the Bullet plant agrees with the analytic model (control/stewart_dynamics) and the leg Jacobian the "
        "controllers are given: computed torque with the exact model tracks model_check's trajectory within "
        "tracking_tolerance after settle_time, its one-step task accelerations equal the model's within "
        "residual_tolerance (RMS, relative), and in every run Bullet's leg rates equal J_L q' within "
        "jacobian_tolerance";
    const StewartRunResult* ct = nullptr;
    bool jac_ok = true;
    std::ostringstream ev;
    for (const auto& r : runs) {
      if (r.gain_set == kStewartModelCheckSet) ct = &r;
      const Json& m = r.summary["model_consistency"];
      if (!m["jacobian_agrees"].get<bool>()) {
        jac_ok = false;
        ev << (ev.tellp() > 0 ? "; " : "") << r.name << ": leg rates differ from J_L q' by "
           << num(m["jacobian_relative_mismatch"]) << " (relative)";
      }
    }
    if (ct) {
      const Json& m = ct->summary["model_consistency"];
      ev << (ev.tellp() > 0 ? "; " : "") << "computed torque: tracking error after " << num(m["settle_time_s"])
         << " s " << num(m["tracking_max_after_settle"]) << " (tolerance " << num(m["tracking_tolerance"])
         << "), acceleration residual RMS " << num(m["residual_relative_rms"]) << " (tolerance "
         << num(m["residual_tolerance"]) << ")";
      if (!ct->series.completed) ev << ", stopped at " << num(ct->series.stopped_at_s) << " s: " << ct->series.stop_reason;
      mc["holds"] = jac_ok && m["holds"].get<bool>();
    } else {
      ev << (ev.tellp() > 0 ? "; " : "") << "no computed-torque run (model_check.enabled = false)";
      mc["holds"] = jac_ok ? Json("not measured") : Json(false);
    }
    mc["evidence"] = ev.str();
    cmp["model_consistency"] = mc;
  }
  return cmp;
}

StewartScenarioResult runStewartScenario(const StewartScenarioConfig& config, const std::filesystem::path& out_dir,
                                         const StewartRecorderFactory& recorders, bool show_progress) {
  config.validate();
  StewartScenarioResult result;
  writeJson(out_dir / "config.json", toJson(config));
  Json timing = Json::object();
  for (const auto& set : config.gain_sets) {
    for (const auto& run : config.runs) {
      const std::string name = set + "/" + run;
      std::unique_ptr<engine::FrameRecorder> recorder = recorders ? recorders(name) : nullptr;
      auto r = runStewart(config, set, run, out_dir / set / run, recorder.get(), show_progress);
      if (recorder) recorder->finish();
      timing[name] = {{"steps", r.steps}, {"wall_s", r.wall_seconds}, {"steps_per_second", r.steps_per_second}};
      result.runs.push_back(std::move(r));
    }
  }
  if (config.model_check.enabled) {
    const std::string name = std::string(kStewartModelCheckSet) + "/ct";
    std::unique_ptr<engine::FrameRecorder> recorder = recorders ? recorders(name) : nullptr;
    auto r = runStewart(config, kStewartModelCheckSet, "ct", out_dir / kStewartModelCheckSet / "ct", recorder.get(),
                        show_progress);
    if (recorder) recorder->finish();
    timing[name] = {{"steps", r.steps}, {"wall_s", r.wall_seconds}, {"steps_per_second", r.steps_per_second}};
    result.runs.push_back(std::move(r));
  }
  result.comparison = compareStewartRuns(result.runs, config);
  result.timing = timing;
  writeJson(out_dir / "comparison.json", result.comparison);
  writeJson(out_dir / "timing.json", result.timing);
  return result;
}

std::string formatStewartReport(const StewartScenarioResult& result) {
  std::ostringstream os;
  char line[512];
  std::snprintf(line, sizeof line, "%-20s %-9s %8s %8s %9s %11s %11s %9s %17s %9s %7s\n", "run", "outcome", "stop[s]",
                "1%conv[s]", "IAE sum", "max|cmd|[N]", "max|app|[N]", "sat.steps", "proj.steps[p,u,l]",
                "loop[m]", "condJ");
  os << line;
  for (const auto& r : result.runs) {
    const Json& s = r.summary;
    const Json& f = s["forces"];
    std::snprintf(line, sizeof line, "%-20s %-9s %8s %8s %9s %11s %11s %9ld %17s %9s %7s\n", r.name.c_str(),
                  s["outcome"].get<std::string>().c_str(), s["stopped_at_s"].is_null() ? "-" : num(s["stopped_at_s"]).c_str(),
                  num(s["convergence"]["to_1_percent_of_initial_error_s"]["overall"]).c_str(), num(iaeSum(s)).c_str(),
                  num(f["commanded_max_abs_N"]).c_str(), num(f["applied_max_abs_N"]).c_str(),
                  f["saturation"]["steps_any_leg"].get<long>(), s["estimates"]["projection"]["steps"].dump().c_str(),
                  num(s["loop_closure"]["max_m"]).c_str(), num(s["condition_number_J_L"]["max"]).c_str());
    os << line;
  }
  for (const auto& r : result.runs)
    if (!r.series.completed)
      os << "  " << r.name << " STOPPED at t = " << num(r.series.stopped_at_s) << " s: " << r.series.stop_reason << "\n";
  const Json& cmp = result.comparison;
  os << "impulse recovery (each controller's run with the impulse minus its own run without, from t_on = "
     << num(cmp["impulse"]["t_on_s"]) << " s; band " << num(cmp["recovery_band"]["position_m"]) << " m / "
     << num(cmp["recovery_band"]["angle_rad"]) << " rad):\n";
  std::snprintf(line, sizeof line, "  %-14s %-24s %12s %12s %16s\n", "gain set/ctrl", "status", "max|d|", "IAE(d)",
                "back in band [s]");
  os << line;
  for (const auto& [set, g] : cmp["gain_sets"].items()) {
    for (const char* c : {"tcac", "ac"}) {
      const Json& r = g["impulse_recovery"][c];
      const std::string who = set + "/" + c;
      if (!r.contains("max_deviation")) {
        os << "  " << who << ": " << r["status"].get<std::string>() << " (" << r["reason"].get<std::string>() << ")\n";
        continue;
      }
      std::snprintf(line, sizeof line, "  %-14s %-24s %12s %12s %16s\n", who.c_str(),
                    r["status"].get<std::string>().c_str(), num(r["max_deviation"]["overall"]).c_str(),
                    num(r["iae_deviation"]["overall"]).c_str(),
                    num(r["recovery_time_after_t_on_s"]["overall"]).c_str());
      os << line;
      if (!r["reason"].is_null()) os << "    " << r["reason"].get<std::string>() << "\n";
    }
  }
  std::vector<std::string> sets;
  for (const auto& [set, g] : cmp["gain_sets"].items()) sets.push_back(set);
  std::snprintf(line, sizeof line, "%-80s", "claims (per gain set)");
  os << line;
  for (const auto& set : sets) {
    std::snprintf(line, sizeof line, " %-14s", set.c_str());
    os << line;
  }
  os << "\n";
  for (const auto& c : cmp["claims"]) {
    std::snprintf(line, sizeof line, "  %-78s", c["claim"].get<std::string>().c_str());
    os << line;
    for (const auto& set : sets) {
      const Json& h = c["holds"].contains(set) ? c["holds"][set] : Json("-");
      std::snprintf(line, sizeof line, " %-14s", h.is_string() ? h.get<std::string>().c_str() : h.dump().c_str());
      os << line;
    }
    os << "\n";
  }
  const Json& mc = cmp["model_consistency"];
  os << "model consistency (Bullet plant vs analytic model and Jacobian): "
     << (mc["holds"].is_string() ? mc["holds"].get<std::string>() : mc["holds"].dump()) << "\n  "
     << mc["evidence"].get<std::string>() << "\n";
  return os.str();
}

}  // namespace fbsim::scenario
