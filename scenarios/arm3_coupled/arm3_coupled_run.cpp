#include "scenarios/arm3_coupled/arm3_coupled_run.hpp"

#include "control/model/coupling_uncertainty.hpp"
#include "control/prefilter.hpp"
#include "engine/errors.hpp"
#include "engine/lockstep.hpp"
#include "engine/multibody.hpp"
#include "engine/urdf_model.hpp"
#include "engine/world.hpp"
#include "scenarios/common/metrics.hpp"
#include "scenarios/common/output.hpp"
#include "scenarios/common/progress.hpp"
#include "scenarios/common/run_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

namespace fbsim::scenario {

namespace {

Json vecJson(const Eigen::VectorXd& v) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(roundForOutput(v(i)));
  return a;
}

std::string describeKind(control::Arm3ControllerKind kind) {
  switch (kind) {
    case control::Arm3ControllerKind::kNnacCuc:
      return "NNAC with coupling-uncertainty compensation: (16), (24)-(27), (36), network Phi(e2, x, r)";
    case control::Arm3ControllerKind::kNnacNoCuc:
      return "NNAC without CUC: no r in the network, no phi_rho, no -g e2/4, u = u_c (no (26))";
    case control::Arm3ControllerKind::kAdaptive:
      return "AC without CUC: as NNAC without CUC and no network; adaptive bound Dhat only";
  }
  return "";
}

std::vector<std::string> csvColumns() {
  std::vector<std::string> c{"t"};
  for (const char* group : {"yd", "q", "qd", "tau", "e1", "e2"}) {
    for (int i = 1; i <= 3; ++i) c.push_back(std::string(group) + "_" + std::to_string(i));
  }
  for (const char* s : {"eta", "r", "D_hat", "vartheta_hat", "Theta_hat_norm", "s"}) c.emplace_back(s);
  for (const char* group : {"d", "chi"}) {
    for (int i = 1; i <= 3; ++i) c.push_back(std::string(group) + "_" + std::to_string(i));
  }
  return c;
}

// One arm3_coupled run on the common lockstep loop (scenarios/common/run_loop.hpp): the
// plant is the Bullet arm behind a JointLockstep (saturation, d + chi added after it), the
// reference goes through the pre-filter, eta of (54) is integrated alongside; every sample
// is recorded (e1, e2, tau, chi, d for the metrics; every csv_every-th in data.csv). A
// diverging controller is an error (nothing is written).
struct Arm3Run {
  const Arm3CoupledConfig& config;
  const std::string& name;
  double dt;
  long n_steps;
  engine::JointLockstep& lockstep;
  engine::MultiBody& body;
  const control::CouplingUncertaintyModel& unc;
  const control::DisturbanceModel& dist;
  double& eta;
  const control::PrefilterModel& pf;
  control::PrefilterState& pf_state;
  control::Arm3Controller& controller;
  CsvWriter* csv;
  Arm3RunResult& result;
  Eigen::MatrixXd& e2_all;
  Eigen::MatrixXd& chi_all;
  Eigen::MatrixXd& d_all;
  double& eta_max;
  Eigen::Vector3d& tau_max_abs;
  long& saturated_steps;
  // Sample k's measurement and reference.
  Eigen::Vector3d q = Eigen::Vector3d::Zero(), qd = Eigen::Vector3d::Zero(), y_r = Eigen::Vector3d::Zero();
  control::PrefilterOutput ref{};
  control::NnacInput in{};

  double time(std::int64_t k) const { return static_cast<double>(k) * dt; }  // = world time, no round-off
  // The lockstep's records and the command, reused every step (no allocation on the step path).
  engine::JointMeasurement measured{0.0, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)};
  engine::LockstepStep applied{0.0, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3), 0};
  Eigen::VectorXd tau_cmd = Eigen::VectorXd::Zero(3);

  bool measure(std::int64_t, double) {
    lockstep.measure(measured);
    q = measured.q;
    qd = measured.qdot;
    return true;
  }
  void appendVisuals(std::vector<engine::PlacedGeometry>& scene) const { body.appendPlacedVisuals(scene); }
  const control::NnacInput& input(std::int64_t, double t) {
    y_r = config.rawReference(t);
    control::computePrefilterOutput(pf, pf_state, y_r, ref);
    in.t = t;
    in.q = q;
    in.qdot = qd;
    in.yd = ref.y;
    in.yd_dot = ref.y_dot;
    in.yd_ddot = ref.y_ddot;
    return in;
  }
  bool controllerFailed(const std::exception&, double) { return false; }
  bool act(std::int64_t k, double t, const control::NnacOutput& out) {
    record(k, t, out, true);
    return true;
  }
  // The last sample: the law is evaluated and recorded, nothing is applied.
  void finish(std::int64_t k, double t) { record(k, t, controller.computeOutput(input(k, t)), false); }
  // Advance what is integrated alongside the arm, from start-of-step values.
  void advance(std::int64_t, double) {
    eta = control::stepEta(unc, eta, q, qd, dt);
    control::stepPrefilter(pf, pf_state, y_r);
  }

  void record(std::int64_t k, double t, const control::NnacOutput& out, bool apply) {
    const double e_norm = out.e1.norm();
    if (!std::isfinite(e_norm) || !out.u.allFinite() || e_norm > config.evaluation.max_error_norm) {
      std::ostringstream os;
      os << "controller " << name << " diverged at t = " << t << " s: tracking-error norm " << e_norm
         << " rad exceeds evaluation.max_error_norm = " << config.evaluation.max_error_norm << " rad";
      throw engine::SimulationError(os.str());
    }
    const double tau_inf = out.u.cwiseAbs().maxCoeff();
    if (tau_inf > config.evaluation.max_abs_torque || !std::isfinite(eta)) {
      std::ostringstream os;
      os << "controller " << name << " diverged at t = " << t << " s: control torque max |tau_i| = " << tau_inf
         << " N m exceeds evaluation.max_abs_torque = " << config.evaluation.max_abs_torque << " N m (eta = " << eta
         << ")";
      throw engine::SimulationError(os.str());
    }

    // The uncertainty the plant adds this step (chi from the torque actually applied).
    const Eigen::Vector3d d = control::computeDisturbance(dist, t);
    Eigen::Vector3d chi = Eigen::Vector3d::Zero();
    auto additive = [&](const Eigen::VectorXd& tau_actuator, Eigen::VectorXd& w) {
      if (config.uncertainty.apply_chi) chi = control::computeCouplingUncertainty(unc, t, eta, q, qd, tau_actuator);
      w = d + chi;
    };
    if (!apply && config.uncertainty.apply_chi) {
      chi = control::computeCouplingUncertainty(unc, t, eta, q, qd, out.u);  // recorded, not applied
    }

    const auto row = static_cast<Eigen::Index>(k);
    if (apply) {
      tau_cmd = out.u;
      lockstep.advanceWithFunctionInto(tau_cmd, additive, applied);
      if (applied.saturated_count > 0) ++saturated_steps;
      result.tau.row(row) = applied.tau_actuator.transpose();
    } else {
      result.tau.row(row) = out.u.transpose();
    }
    result.t.push_back(t);
    result.e1.row(row) = out.e1.transpose();
    e2_all.row(row) = out.e2.transpose();
    chi_all.row(row) = chi.transpose();
    d_all.row(row) = d.transpose();
    tau_max_abs = tau_max_abs.cwiseMax(result.tau.row(row).transpose().cwiseAbs());
    eta_max = std::max(eta_max, std::abs(eta));

    const control::NnacState& st = controller.state();
    if (csv && (k % config.simulation.csv_every == 0 || k == n_steps)) {
      std::vector<double> v{t};
      for (const Eigen::Vector3d* x : {&in.yd, &in.q, &in.qdot}) v.insert(v.end(), x->data(), x->data() + 3);
      const Eigen::Vector3d tau_row = result.tau.row(row).transpose();
      v.insert(v.end(), tau_row.data(), tau_row.data() + 3);
      v.insert(v.end(), out.e1.data(), out.e1.data() + 3);
      v.insert(v.end(), out.e2.data(), out.e2.data() + 3);
      v.push_back(eta);
      v.push_back(st.r);
      v.push_back(st.D_hat);
      v.push_back(st.vartheta_hat);
      v.push_back(st.Theta_hat.size() > 0 ? st.Theta_hat.norm() : 0.0);
      v.push_back(out.s);
      v.insert(v.end(), d.data(), d.data() + 3);
      v.insert(v.end(), chi.data(), chi.data() + 3);
      csv->row(v);
    }
  }
};
static_assert(LockstepRun<Arm3Run, control::Arm3Controller>);

/// The summary.json of one run from what it recorded: pure (reads the run's records and
/// the controller's final state, writes nothing).
Json summarizeArm3Run(const Arm3Run& run, control::Arm3ControllerKind kind, const control::Vector6d& p_plant,
                      const control::Vector6d& p_model, double p_mismatch) {
  const Arm3CoupledConfig& config = run.config;
  const std::string& name = run.name;
  const double dt = run.dt;
  const long n_steps = run.n_steps;
  const Arm3RunResult& result = run.result;
  const Eigen::MatrixXd& e2_all = run.e2_all;
  const Eigen::MatrixXd& chi_all = run.chi_all;
  const Eigen::MatrixXd& d_all = run.d_all;
  const Eigen::Vector3d& tau_max_abs = run.tau_max_abs;
  const long saturated_steps = run.saturated_steps;
  const double eta = run.eta, eta_max = run.eta_max;
  const control::Arm3Controller& controller = run.controller;
  // Metrics.
  const double t0 = config.evaluation.t_start;
  const Eigen::VectorXd e_norm = computeRowNorms(result.e1);
  const Eigen::VectorXd e2_norm = computeRowNorms(e2_all);
  const control::NnacState& st = controller.state();
  Json s;
  s["controller"] = name;
  s["description"] = describeKind(kind);
  s["t_end_s"] = roundForOutput(config.simulation.t_end);
  s["dt_s"] = roundForOutput(dt);
  s["steps"] = n_steps;
  s["plant"] = {{"p_from_urdf", vecJson(p_plant)},
                {"p_controller_model", vecJson(p_model)},
                {"max_relative_difference", roundForOutput(p_mismatch)}};
  Json tr;
  tr["t_start_s"] = roundForOutput(t0);
  tr["rms_norm_after_t_start_rad"] = roundForOutput(computeRmsAfter(result.t, e_norm, t0)(0));
  tr["max_norm_after_t_start_rad"] = roundForOutput(computeMaxAbsAfter(result.t, e_norm, t0)(0));
  tr["rms_after_t_start_rad"] = vecJson(computeRmsAfter(result.t, result.e1, t0));
  tr["max_abs_after_t_start_rad"] = vecJson(computeMaxAbsAfter(result.t, result.e1, t0));
  // Second half of the run: the transient from e1(0) has decayed (e^{-0.55 t}), what is
  // left is how well each law holds the moving reference against d and chi.
  tr["rms_norm_second_half_rad"] =
      roundForOutput(computeRmsAfter(result.t, e_norm, 0.5 * config.simulation.t_end)(0));
  tr["final_error_norm_rad"] = roundForOutput(e_norm(e_norm.size() - 1));
  tr["final_error_rad"] = vecJson(result.e1.row(result.e1.rows() - 1).transpose());
  tr["initial_error_norm_rad"] = roundForOutput(e_norm(0));
  tr["rms_e2_norm_after_t_start_rad_per_s"] = roundForOutput(computeRmsAfter(result.t, e2_norm, t0)(0));
  s["tracking"] = tr;
  Json ef;
  ef["integral_tau_squared_N2m2s"] = roundForOutput(integrateSquaredNorm(result.t, result.tau));
  ef["integral_tau_squared_after_t_start_N2m2s"] = roundForOutput([&] {
    std::vector<double> t_after;
    std::vector<Eigen::Index> rows;
    for (std::size_t i = 0; i < result.t.size(); ++i) {
      if (result.t[i] >= t0) {
        t_after.push_back(result.t[i]);
        rows.push_back(static_cast<Eigen::Index>(i));
      }
    }
    Eigen::MatrixXd tau_after(static_cast<Eigen::Index>(rows.size()), 3);
    for (std::size_t i = 0; i < rows.size(); ++i) tau_after.row(static_cast<Eigen::Index>(i)) = result.tau.row(rows[i]);
    return t_after.size() >= 2 ? integrateSquaredNorm(t_after, tau_after) : 0.0;
  }());
  ef["max_abs_tau_Nm"] = vecJson(tau_max_abs);
  ef["saturated_steps"] = saturated_steps;
  s["effort"] = ef;
  Json es;
  es["D_hat"] = roundForOutput(st.D_hat);
  es["vartheta_hat"] = roundForOutput(st.vartheta_hat);
  es["vartheta_hat_adapted"] = controller.model().structure.indirect_law;
  es["Theta_hat_frobenius_norm"] = roundForOutput(st.Theta_hat.size() > 0 ? st.Theta_hat.norm() : 0.0);
  es["Theta_hat_max_abs"] = roundForOutput(st.Theta_hat.size() > 0 ? st.Theta_hat.cwiseAbs().maxCoeff() : 0.0);
  es["Theta_hat_nodes"] = st.Theta_hat.rows();
  Json theta_rows = Json::array();  // N rows (nodes) x 3 columns (joints)
  for (Eigen::Index i = 0; i < st.Theta_hat.rows(); ++i) theta_rows.push_back(vecJson(st.Theta_hat.row(i).transpose()));
  es["Theta_hat"] = theta_rows;
  es["r"] = roundForOutput(st.r);
  es["e1_integral"] = vecJson(st.e1_integral);
  s["estimates_final"] = es;
  Json un;
  un["eta_final"] = roundForOutput(eta);
  un["eta_max_abs"] = roundForOutput(eta_max);
  un["chi_rms_norm_Nm"] = roundForOutput(computeRmsAfter(result.t, computeRowNorms(chi_all), 0.0)(0));
  un["d_rms_norm_Nm"] = roundForOutput(computeRmsAfter(result.t, computeRowNorms(d_all), 0.0)(0));
  s["uncertainty"] = un;
  return s;
}


}  // namespace

std::array<control::Arm3Link, 3> readArm3Links(const engine::UrdfModel& urdf) {
  const std::string& src = urdf.source;
  const std::string expected =
      " (arm3_coupled simulates the planar arm of (51): three revolute joints in a chain, each about the vertical z "
      "axis)";
  std::vector<int> movable;
  std::string names;
  for (std::size_t j = 0; j < urdf.joints.size(); ++j) {
    if (urdf.joints[j].movable()) {
      movable.push_back(static_cast<int>(j));
      names += (names.empty() ? "" : ", ") + urdf.joints[j].name;
    }
  }
  if (movable.size() != 3) {
    throw engine::ModelError(src + ": expected 3 movable joints, got " + std::to_string(movable.size()) +
                             (names.empty() ? "" : " (" + names + ")") + expected);
  }
  constexpr double kTol = 1e-12;  // the form is exact in the file; round-off only
  for (const int j : movable) {
    const engine::UrdfJoint& jt = urdf.joints[static_cast<std::size_t>(j)];
    if (jt.type != engine::JointType::kRevolute && jt.type != engine::JointType::kContinuous) {
      throw engine::ModelError(src + ": joint '" + jt.name + "' is prismatic, not revolute" + expected);
    }
  }
  // The first joint's axis is vertical in the world only if every fixed joint between the
  // root link (placed unrotated in the world) and the joint keeps its frame unrotated.
  {
    int link = urdf.joints[static_cast<std::size_t>(movable[0])].parent;
    for (std::size_t guard = 0; guard <= urdf.joints.size(); ++guard) {
      const auto up = std::find_if(urdf.joints.begin(), urdf.joints.end(),
                                   [&](const engine::UrdfJoint& jt) { return jt.child == link; });
      if (up == urdf.joints.end()) break;  // the root
      if (!up->X_PJ.linear().isIdentity(kTol)) {
        throw engine::ModelError(src + ": joint '" + up->name + "' rotates the frame of joint '" +
                                 urdf.joints[static_cast<std::size_t>(movable[0])].name +
                                 "' away from the world's (rpy must be 0 between the base and the first joint)" +
                                 expected);
      }
      link = up->parent;
    }
  }
  std::array<control::Arm3Link, 3> links;
  for (int i = 0; i < 3; ++i) {
    const engine::UrdfJoint& jt = urdf.joints[static_cast<std::size_t>(movable[static_cast<std::size_t>(i)])];
    if (i > 0 && jt.parent != urdf.joints[static_cast<std::size_t>(movable[static_cast<std::size_t>(i - 1)])].child) {
      throw engine::ModelError(src + ": joint '" + jt.name + "' does not follow the previous movable joint");
    }
    if ((jt.axis_J - Eigen::Vector3d::UnitZ()).norm() > kTol || !jt.X_PJ.linear().isIdentity(kTol)) {
      throw engine::ModelError(src + ": joint '" + jt.name + "' must turn about its parent's z axis (axis 0 0 1, rpy 0)" +
                               expected);
    }
    if (i > 0) {
      const Eigen::Vector3d p = jt.X_PJ.translation();
      if (std::abs(p.y()) > kTol || std::abs(p.z()) > kTol || p.x() <= 0.0) {
        throw engine::ModelError(src + ": joint '" + jt.name + "' must sit on the parent link's +x axis");
      }
      links[static_cast<std::size_t>(i - 1)].l = p.x();
    }
    const engine::UrdfLink& ln = urdf.links[static_cast<std::size_t>(jt.child)];
    if (!ln.inertial) throw engine::ModelError(src + ": link '" + ln.name + "' has no inertial");
    const engine::UrdfInertial& in = *ln.inertial;
    const Eigen::Vector3d c = in.X_LI.translation();
    const Eigen::Matrix3d I_L = in.X_LI.linear() * in.I_I * in.X_LI.linear().transpose();
    if (std::abs(c.y()) > kTol || std::abs(c.z()) > kTol || std::abs(I_L(0, 2)) > kTol * I_L(2, 2) ||
        std::abs(I_L(1, 2)) > kTol * I_L(2, 2)) {
      throw engine::ModelError(src + ": link '" + ln.name +
                               "' must have its centre of mass on its x axis and z as a principal axis");
    }
    control::Arm3Link& k = links[static_cast<std::size_t>(i)];
    k.m = in.mass;
    k.lc = c.x();
    k.Izz = I_L(2, 2);
  }
  links[2].l = 2.0 * links[2].lc;
  return links;
}

Arm3RunResult runArm3Coupled(const Arm3CoupledConfig& config, control::Arm3ControllerKind kind,
                             const std::optional<std::filesystem::path>& out_dir, bool show_progress,
                             engine::FrameRecorder* recorder) {
  config.validate();
  const auto wall_start = std::chrono::steady_clock::now();
  const std::string name = control::toString(kind);
  const double dt = config.simulation.dt;
  const long n_steps = std::lround(config.simulation.t_end / dt);

  // Plant: the Bullet arm.
  engine::WorldConfig wc;
  wc.dt = dt;
  wc.gravity = config.simulation.gravity;
  engine::World world(wc);
  const engine::UrdfModel urdf =
      engine::parseUrdfFile(std::filesystem::path(FBSIM_ASSETS_DIR) / config.simulation.urdf);
  // The plant's (51) parameters, from the URDF, which must be the arm (51) describes
  // (checked before Bullet builds it); the controller uses config arm.p.
  const control::Vector6d p_plant = [&] {
    const std::array<control::Arm3Link, 3> links = readArm3Links(urdf);
    try {
      return control::computeArm3LumpedParameters(links);
    } catch (const std::invalid_argument& e) {
      throw engine::ModelError(urdf.source + ": " + e.what());
    }
  }();
  engine::MultiBody body = engine::buildMultiBody(urdf, world);
  // Nothing reads the links' cached world transforms (no constraint; poses are read
  // through MultiBody): the step leaves them and its empty solver out.
  world.setStepKinematicsOnDemand(true);
  const control::Vector6d p_model = config.armModel().p;
  const double p_mismatch = ((p_model - p_plant).cwiseQuotient(p_plant)).cwiseAbs().maxCoeff();
  if (body.numDofs() != 3) {
    throw engine::ModelError(config.simulation.urdf + ": expected 3 movable joints, got " +
                             std::to_string(body.numDofs()));
  }
  body.setState(config.initial.q, config.initial.qd);
  const double limit = config.simulation.effort_limit > 0.0 ? config.simulation.effort_limit
                                                            : std::numeric_limits<double>::infinity();
  engine::JointLockstep lockstep(world, body, Eigen::VectorXd::Constant(3, limit));

  // What the controller does not know.
  const control::CouplingUncertaintyModel unc = config.uncertaintyModel();
  const control::DisturbanceModel dist = config.disturbanceModel();
  double eta = config.uncertainty.eta0;

  // Reference: raw signal through the pre-filter, starting at rest at y_r(0).
  const control::PrefilterModel pf = control::makePrefilterModel(config.reference.xi, config.reference.omega_n, dt);
  control::PrefilterState pf_state{config.rawReference(0.0), Eigen::VectorXd::Zero(3)};

  control::Arm3Controller controller(
      control::makeNnacModel(kind, config.armModel(), config.controllerParameters(), config.rbfSpec()));

  std::optional<CsvWriter> csv;
  if (out_dir) {
    std::filesystem::create_directories(*out_dir);
    csv.emplace(*out_dir / "data.csv", csvColumns());
  }

  Arm3RunResult result;
  result.kind = kind;
  result.t.reserve(static_cast<std::size_t>(n_steps + 1));
  result.e1.resize(n_steps + 1, 3);
  result.tau.resize(n_steps + 1, 3);
  Eigen::MatrixXd e2_all(n_steps + 1, 3), chi_all(n_steps + 1, 3), d_all(n_steps + 1, 3);
  double eta_max = std::abs(eta);
  Eigen::Vector3d tau_max_abs = Eigen::Vector3d::Zero();
  long saturated_steps = 0;

  Progress progress("arm3_coupled " + name, config.simulation.t_end);
  Arm3Run run{config, name, dt, n_steps, lockstep, body, unc, dist, eta, pf, pf_state, controller,
              csv ? &*csv : nullptr, result, e2_all, chi_all, d_all, eta_max, tau_max_abs, saturated_steps};
  const auto loop_start = std::chrono::steady_clock::now();
  (void)runLockstep(controller, run, {n_steps, dt, recorder, show_progress ? &progress : nullptr});
  result.loop_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start).count();
  progress.finish();
  if (csv) csv->close();
  result.steps = n_steps;

  result.summary = summarizeArm3Run(run, kind, p_plant, p_model, p_mismatch);

  if (out_dir) writeJson(*out_dir / "summary.json", result.summary);
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

Json compareArm3Runs(const Arm3CoupledConfig& config, const std::vector<Arm3RunResult>& runs) {
  Json c;
  c["claim"] =
      "NNAC with coupling-uncertainty compensation (nnac_cuc) tracks better than NNAC without CUC (nnac) and "
      "than conventional adaptive control without CUC (ac)";
  c["criterion"] =
      "nnac_cuc has a smaller RMS of ||e1|| after t_start AND a smaller max ||e1|| after t_start than each baseline";
  c["t_start_s"] = roundForOutput(config.evaluation.t_start);
  Json table = Json::object();
  for (const Arm3RunResult& r : runs) {
    const Json& s = r.summary;
    table[s["controller"].get<std::string>()] = {
        {"rms_norm_after_t_start_rad", s["tracking"]["rms_norm_after_t_start_rad"]},
        {"max_norm_after_t_start_rad", s["tracking"]["max_norm_after_t_start_rad"]},
        {"rms_norm_second_half_rad", s["tracking"]["rms_norm_second_half_rad"]},
        {"final_error_norm_rad", s["tracking"]["final_error_norm_rad"]},
        {"integral_tau_squared_N2m2s", s["effort"]["integral_tau_squared_N2m2s"]},
        {"integral_tau_squared_after_t_start_N2m2s", s["effort"]["integral_tau_squared_after_t_start_N2m2s"]}};
  }
  c["controllers"] = table;
  const bool have_all = table.contains("nnac_cuc") && table.contains("nnac") && table.contains("ac");
  if (!have_all) {
    c["claim_holds"] = nullptr;
    c["note"] = "the claim needs all three controllers (nnac_cuc, nnac, ac) in one run";
    return c;
  }
  const Json& full = table["nnac_cuc"];
  Json checks = Json::object();
  bool holds = true;
  for (const char* base : {"nnac", "ac"}) {
    const Json& b = table[base];
    const double rms_f = full["rms_norm_after_t_start_rad"].get<double>();
    const double rms_b = b["rms_norm_after_t_start_rad"].get<double>();
    const double max_f = full["max_norm_after_t_start_rad"].get<double>();
    const double max_b = b["max_norm_after_t_start_rad"].get<double>();
    const double eff_f = full["integral_tau_squared_N2m2s"].get<double>();
    const double eff_b = b["integral_tau_squared_N2m2s"].get<double>();
    const double half_f = full["rms_norm_second_half_rad"].get<double>();
    const double half_b = b["rms_norm_second_half_rad"].get<double>();
    const bool rms_better = rms_f < rms_b, max_better = max_f < max_b;
    holds = holds && rms_better && max_better;
    checks[std::string("nnac_cuc_vs_") + base] = {
        {"rms_smaller", rms_better},
        {"max_smaller", max_better},
        {"rms_ratio_nnac_cuc_over_baseline", roundForOutput(rms_f / rms_b)},
        {"max_ratio_nnac_cuc_over_baseline", roundForOutput(max_f / max_b)},
        {"effort_ratio_nnac_cuc_over_baseline", roundForOutput(eff_f / eff_b)},
        {"second_half_rms_smaller_not_part_of_criterion", half_f < half_b},
        {"second_half_rms_ratio_nnac_cuc_over_baseline", roundForOutput(half_f / half_b)}};
  }
  c["checks"] = checks;
  c["claim_holds"] = holds;
  return c;
}

std::string describeArm3Comparison(const Json& comparison) {
  std::ostringstream os;
  for (const auto& [name, row] : comparison["controllers"].items()) {
    os << name << ": RMS ||e1|| after " << comparison["t_start_s"].dump() << " s = "
       << row["rms_norm_after_t_start_rad"].dump() << " rad, max = " << row["max_norm_after_t_start_rad"].dump()
       << " rad, RMS 2nd half = " << row["rms_norm_second_half_rad"].dump()
       << " rad, final = " << row["final_error_norm_rad"].dump()
       << " rad, int |tau|^2 = " << row["integral_tau_squared_N2m2s"].dump() << " N^2 m^2 s\n";
  }
  if (comparison["claim_holds"].is_null()) {
    os << "claim not evaluated: " << comparison["note"].get<std::string>() << "\n";
  } else {
    os << "claim (nnac_cuc tracks better than nnac and ac): "
       << (comparison["claim_holds"].get<bool>() ? "holds" : "does NOT hold") << " in this measurement\n";
  }
  return os.str();
}

}  // namespace fbsim::scenario
