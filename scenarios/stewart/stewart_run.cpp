#include "scenarios/stewart/stewart_run.hpp"

#include "control/stewart_gravity.hpp"
#include "control/stewart_kinematics.hpp"
#include "engine/errors.hpp"
#include "engine/stewart_model.hpp"
#include "scenarios/common/metrics.hpp"
#include "scenarios/common/output.hpp"
#include "scenarios/common/progress.hpp"

#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>
#include <variant>

namespace fbsim::scenario {
namespace {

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

// Both controllers share one step signature; this picks one by run name.
class AnyController {
 public:
  AnyController(const StewartScenarioConfig& c, bool tcac) : impl_(make(c, tcac)) {}
  control::StewartControllerOutput step(double t, double dt, const control::StewartControllerInput& in) {
    return std::visit([&](auto& c) { return c.step(t, dt, in); }, impl_);
  }
  const control::StewartControllerState& state() const {
    return std::visit([](const auto& c) -> const control::StewartControllerState& { return c.state(); }, impl_);
  }
  double tauMax() const {
    return std::visit([](const auto& c) { return c.params().actuator.tau_max; }, impl_);
  }
  double bound39(double zeta_J, double zeta_Y) const {
    return std::visit([&](const auto& c) { return control::computeTauBound39(c.params(), zeta_J, zeta_Y); }, impl_);
  }
  const control::StewartAdaptiveLawParams& adaptation() const {
    return std::visit([](const auto& c) -> const control::StewartAdaptiveLawParams& { return c.params().adaptation; },
                      impl_);
  }

 private:
  using Impl = std::variant<control::TcacController, control::AcController>;
  static Impl make(const StewartScenarioConfig& c, bool tcac) {
    if (tcac) return Impl(std::in_place_type<control::TcacController>, c.tcac);
    return Impl(std::in_place_type<control::AcController>, c.ac);
  }
  Impl impl_;
};

}  // namespace

StewartRunResult runStewart(const StewartScenarioConfig& config, const std::string& run_name,
                            const std::filesystem::path& out_dir, engine::FrameRecorder* recorder, bool show_progress) {
  config.validate();
  const bool tcac = run_name.rfind("tcac", 0) == 0;
  const bool with_impulse = run_name.find("_impulse") != std::string::npos;
  const auto geometry =
      control::loadStewartGeometry(control::stewartPresetPath(FBSIM_ASSETS_DIR, config.geometry));

  engine::WorldConfig wc;
  wc.dt = config.dt;
  wc.gravity = Eigen::Vector3d(0, 0, -config.gravity);
  wc.solver = config.solver;
  wc.solver_iterations = config.solver_iterations;
  wc.erp = config.erp;
  wc.max_applied_impulse = config.max_applied_impulse;
  engine::World world(wc);
  engine::StewartModelOptions mo;
  mo.q_initial = toVector6(config.q0);
  mo.enforce_leg_limits = config.enforce_leg_limits;
  engine::StewartModel model(geometry, world, mo);
  AnyController controller(config, tcac);

  const StewartVector6 qd = toVector6(config.qd);
  const long n_steps = std::lround(config.t_end / config.dt);
  std::filesystem::create_directories(out_dir);
  std::vector<std::string> columns{"t"};
  for (const char* a : kAxes) columns.push_back(a);
  for (const char* a : kAxes) columns.push_back(std::string(a) + "_d");
  for (int i = 1; i <= 6; ++i) columns.push_back("L" + std::to_string(i));
  for (int i = 1; i <= 6; ++i) columns.push_back("tau" + std::to_string(i));
  for (int i = 1; i <= 6; ++i) columns.push_back("tau_cmd" + std::to_string(i));
  for (const char* p : {"phihat_platform", "phihat_upper", "phihat_lower"}) columns.push_back(p);
  columns.push_back("loop_error");
  columns.push_back("cond_J");
  CsvWriter csv(out_dir / "data.csv", columns);

  // Samples kept for the metrics (every step).
  std::vector<double> ts;
  std::vector<StewartVector6> errors;
  ts.reserve(static_cast<std::size_t>(n_steps + 1));
  errors.reserve(static_cast<std::size_t>(n_steps + 1));
  double max_drift = 0.0;  // loop-closure error right after each Bullet step, before any projection
  double max_loop = 0.0, max_abs_tau = 0.0, max_abs_tau_cmd = 0.0;
  double cond_min = INFINITY, cond_max = 0.0, cond_max_t = 0.0;
  double zeta_J = 0.0, zeta_Y = 0.0;
  double leg_min = INFINITY, leg_max = 0.0;
  Eigen::Vector3d phihat_min = Eigen::Vector3d::Constant(INFINITY), phihat_max = Eigen::Vector3d::Constant(-INFINITY);
  long steps_near_singular = 0;
  std::optional<double> first_near_singular;

  std::string stop_reason;  // empty: the run reached t_end
  double stopped_at = 0.0;
  Progress progress(run_name, config.t_end);
  control::StewartKinematicsData kin;
  StewartVector6 q_prev = mo.q_initial;
  std::vector<engine::PlacedGeometry> scene;
  const auto wall_start = std::chrono::steady_clock::now();
  long k = 0;
  for (;; ++k) {
    const double t = world.time();
    const engine::StewartTaskState s = model.measureTask(&q_prev);
    q_prev = s.q;
    const StewartVector6 e = s.q - qd;
    const double loop = model.loopClosureError();
    max_loop = std::max(max_loop, loop);
    // A run that leaves the valid range is stopped here and reported as such: the data
    // up to this sample are kept, the summary says why and when.
    {
      std::ostringstream why;
      if (!s.q.allFinite() || !s.qd.allFinite()) {
        why << "the state became non-finite";
      } else if (e.cwiseAbs().maxCoeff() > config.divergence_limit) {
        why << "diverged: |q - qd| = " << e.cwiseAbs().maxCoeff() << " exceeds divergence_limit " << config.divergence_limit;
      } else if (s.q(2) + geometry.neutral_height < 0.0) {
        why << "left the workspace: the platform centre went below the base plane (z = "
            << s.q(2) + geometry.neutral_height << " m)";
      } else if (loop > config.loop_error_limit) {
        why << "the closed chain came apart: loop-closure error " << loop << " m exceeds loop_error_limit "
            << config.loop_error_limit << " m";
      }
      if (!why.str().empty()) {
        stop_reason = why.str();
        stopped_at = t;
        if (k == 0) throw engine::SimulationError(run_name + ": " + stop_reason + " at t = 0");
        break;
      }
    }
    ts.push_back(t);
    errors.push_back(e);
    if (recorder) {
      scene.clear();
      model.appendPlacedVisuals(scene);
      recorder->maybeCapture(t, scene);
    }
    if (k == n_steps) break;

    control::computeStewartLegJacobian(geometry, s.q, kin);
    const auto Y = control::computeStewartGravityRegressor(geometry, s.q, kin, config.gravity);
    control::StewartControllerInput in{s.q, s.qd, qd, kin.J_L_q, Y};
    control::StewartControllerOutput out;
    try {
      out = controller.step(t, config.dt, in);
    } catch (const std::domain_error& err) {
      stop_reason = std::string("the leg Jacobian became singular: ") + err.what();
      stopped_at = t;
      break;
    }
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
    zeta_J = std::max(zeta_J, control::computeInverseJacobianInfNorm(kin.J_L_q));
    zeta_Y = std::max(zeta_Y, control::computeRegressorInfNorm(Y));
    for (int i = 0; i < 6; ++i) {
      leg_min = std::min(leg_min, kin.L(i));
      leg_max = std::max(leg_max, kin.L(i));
    }
    phihat_min = phihat_min.cwiseMin(out.phihat);
    phihat_max = phihat_max.cwiseMax(out.phihat);
    max_abs_tau = std::max(max_abs_tau, out.tau.cwiseAbs().maxCoeff());
    max_abs_tau_cmd = std::max(max_abs_tau_cmd, out.tau_unsaturated.cwiseAbs().maxCoeff());

    StewartVector6 tau_applied = out.tau;
    if (with_impulse && t >= config.impulse.t_on - 1e-12 && t < config.impulse.t_off - 1e-12)
      tau_applied.array() += config.impulse.amplitude;
    model.addLegForces(tau_applied);

    if (k % config.csv_stride == 0) {
      std::vector<double> row{t};
      for (int a = 0; a < 6; ++a) row.push_back(s.q(a));
      for (int a = 0; a < 6; ++a) row.push_back(qd(a));
      for (int i = 0; i < 6; ++i) row.push_back(kin.L(i));
      for (int i = 0; i < 6; ++i) row.push_back(tau_applied(i));
      for (int i = 0; i < 6; ++i) row.push_back(out.tau_unsaturated(i));
      for (int p = 0; p < 3; ++p) row.push_back(out.phihat(p));
      row.push_back(loop);
      row.push_back(cond);
      csv.row(row);
    }
    world.step();
    double drift = 0.0;
    try {
      drift = model.projectLoops(config.loop_projection).position_error_before;
    } catch (const engine::LoopClosureError& err) {
      stop_reason = std::string("the closed chain came apart: ") + err.what();
      stopped_at = world.time();
      break;
    }
    max_drift = std::max(max_drift, drift);
    if (show_progress) progress.update(world.time(), k + 1);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  progress.finish();
  csv.close();

  Eigen::MatrixXd E(static_cast<Eigen::Index>(errors.size()), 6);
  for (std::size_t r = 0; r < errors.size(); ++r) E.row(static_cast<Eigen::Index>(r)) = errors[r].transpose();
  const auto conv1 = computeConvergenceTimes(ts, E, 0.01);
  std::vector<std::optional<double>> conv_tight;
  // 1 mm on the positions, 1 mrad on the angles: the same number in SI units.
  for (int a = 0; a < 6; ++a) conv_tight.push_back(computeSettlingTime(ts, E.col(a), 1e-3));
  const Eigen::VectorXd iae = computeIae(ts, E);
  const auto& st = controller.state();
  const auto& adapt = controller.adaptation();
  const double tau_max = controller.tauMax();
  const double bound = controller.bound39(zeta_J, zeta_Y);

  Json summary;
  summary["run"] = run_name;
  summary["controller"] = tcac ? "TCAC (17), (19)-(21)" : "AC (22), (19)-(21)";
  summary["impulse"] = with_impulse;
  summary["geometry"] = config.geometry;
  summary["t_end_s"] = roundForOutput(config.t_end);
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
  forces["max_abs_tau_N"] = roundForOutput(max_abs_tau);
  forces["max_abs_tau_unsaturated_N"] = roundForOutput(max_abs_tau_cmd);
  forces["actuator_limit_N"] = roundForOutput(tau_max);
  forces["within_actuator_limit"] = max_abs_tau <= tau_max * (1 + 1e-12);
  forces["steps_with_saturation"] = st.steps_with_saturation;
  Json sat = Json::array();
  for (auto c : st.saturation_count) sat.push_back(c);
  forces["saturation_steps_per_leg"] = sat;
  forces["bound39_N"] = roundForOutput(bound);
  forces["bound39_zeta_J"] = roundForOutput(zeta_J);
  forces["bound39_zeta_Y"] = roundForOutput(zeta_Y);
  forces["bound39_note"] =
      "zeta_J = max ||J^-1||_inf and zeta_Y = max ||Y||_inf taken along this run's path, not over the workspace";
  forces["max_abs_tau_within_bound39"] = max_abs_tau_cmd <= bound * (1 + 1e-12);
  forces["impulse_added_after_saturation"] = with_impulse;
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
  // The one entry that differs between two runs of the same config (wall-clock speed).
  summary["steps_per_second"] = wall > 0 ? std::round(static_cast<double>(k) / wall) : 0.0;
  writeJson(out_dir / "summary.json", summary);

  StewartRunResult result;
  result.name = run_name;
  result.summary = summary;
  result.steps = k;
  result.wall_seconds = wall;
  result.steps_per_second = wall > 0 ? static_cast<double>(k) / wall : 0.0;
  return result;
}

Json compareStewartRuns(const std::vector<StewartRunResult>& runs) {
  auto find = [&](const std::string& name) -> const Json* {
    for (const auto& r : runs)
      if (r.name == name) return &r.summary;
    return nullptr;
  };
  auto convTime = [](const Json& s) -> std::optional<double> {
    const auto& v = s["convergence"]["to_1_percent_of_initial_error_s"]["overall"];
    return v.is_null() ? std::nullopt : std::optional<double>(v.get<double>());
  };
  auto iaeSum = [](const Json& s) {
    double sum = 0;
    for (const auto& [k, v] : s["iae"].items()) sum += v.get<double>();
    return sum;
  };
  Json cmp;
  Json table = Json::array();
  for (const auto& r : runs) {
    Json row;
    row["run"] = r.name;
    row["outcome"] = r.summary["outcome"];
    row["stop_reason"] = r.summary["stop_reason"];
    row["convergence_1pct_s"] = r.summary["convergence"]["to_1_percent_of_initial_error_s"]["overall"];
    row["convergence_1mm_1mrad_s"] = r.summary["convergence"]["to_1mm_1mrad_s"]["overall"];
    row["iae_sum"] = roundForOutput(iaeSum(r.summary));
    row["final_error_norm"] = r.summary["final_error_norm"];
    row["max_abs_tau_N"] = r.summary["forces"]["max_abs_tau_N"];
    row["loop_error_max_m"] = r.summary["loop_closure"]["max_m"];
    row["loop_error_bullet_step_max_m"] = r.summary["loop_closure"]["bullet_step_max_m"];
    row["cond_J_max"] = r.summary["condition_number_J_L"]["max"];
    table.push_back(row);
  }
  cmp["runs"] = table;
  Json claims = Json::array();
  auto claim = [&](const std::string& text, std::optional<bool> holds, const std::string& evidence) {
    Json c;
    c["claim"] = text;
    c["holds"] = holds ? Json(*holds) : Json("not measured");
    c["evidence"] = evidence;
    claims.push_back(c);
  };
  const Json* tc = find("tcac");
  const Json* ac = find("ac");
  if (tc && ac) {
    const auto a = convTime(*tc), b = convTime(*ac);
    std::ostringstream ev;
    ev << "1% convergence: TCAC " << (a ? std::to_string(*a) : "never") << " s, AC " << (b ? std::to_string(*b) : "never")
       << " s; IAE sum TCAC " << iaeSum(*tc) << ", AC " << iaeSum(*ac);
    if ((*tc)["outcome"] != "completed") ev << "; TCAC stopped: " << (*tc)["stop_reason"].get<std::string>();
    if ((*ac)["outcome"] != "completed") ev << "; AC stopped: " << (*ac)["stop_reason"].get<std::string>();
    claim("TCAC converges faster than AC", a && (!b || *a < *b), ev.str());
  } else {
    claim("TCAC converges faster than AC", std::nullopt, "needs runs tcac and ac");
  }
  bool all_within = true, all_bounded = true;
  for (const auto& r : runs) {
    all_within = all_within && r.summary["forces"]["within_actuator_limit"].get<bool>();
    all_bounded = all_bounded && r.summary["estimates"]["within_bounds"].get<bool>();
  }
  claim("neither controller exceeds the actuator bound 5e5 N", all_within,
        "max |tau| per run in runs[].max_abs_tau_N (the impulse is added after saturation and counted)");
  claim("the estimates stay within their bounds", all_bounded, "estimates.min/max in each summary.json");
  const Json* ti = find("tcac_impulse");
  const Json* ai = find("ac_impulse");
  if (ti && ai) {
    const double a = iaeSum(*ti), b = iaeSum(*ai);
    std::ostringstream ev;
    ev << "IAE sum with the impulse: TCAC " << a << ", AC " << b;
    const bool both = (*ti)["outcome"] == "completed" && (*ai)["outcome"] == "completed";
    if (!both) ev << " (a run stopped early: IAE over unequal horizons is not comparable)";
    claim("TCAC recovers better from the impulse than AC", both ? std::optional<bool>(a < b) : std::optional<bool>(false),
          ev.str());
  } else {
    claim("TCAC recovers better from the impulse than AC", std::nullopt, "needs runs tcac_impulse and ac_impulse");
  }
  cmp["claims"] = claims;
  return cmp;
}

}  // namespace fbsim::scenario
