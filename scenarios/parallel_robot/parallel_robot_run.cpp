#include "scenarios/parallel_robot/parallel_robot_run.hpp"

#include "control/task_space_pd.hpp"
#include "engine/bullet_conversions.hpp"
#include "engine/errors.hpp"
#include "engine/sdf_model.hpp"
#include "engine/world.hpp"
#include "scenarios/common/output.hpp"
#include "scenarios/common/progress.hpp"
#include "scenarios/common/run_loop.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace fbsim::scenario {

ParallelRobotFault parseParallelRobotFault(const std::string& name) {
  if (name == "none") return ParallelRobotFault::kNone;
  if (name == "jacobian_not_transposed") return ParallelRobotFault::kJacobianNotTransposed;
  if (name == "gravity_sign") return ParallelRobotFault::kGravitySign;
  if (name == "no_gravity") return ParallelRobotFault::kNoGravity;
  throw std::invalid_argument("unknown fault '" + name + "' (expected none, jacobian_not_transposed, gravity_sign or no_gravity)");
}

std::string toString(ParallelRobotFault fault) {
  switch (fault) {
    case ParallelRobotFault::kNone: return "none";
    case ParallelRobotFault::kJacobianNotTransposed: return "jacobian_not_transposed";
    case ParallelRobotFault::kGravitySign: return "gravity_sign";
    case ParallelRobotFault::kNoGravity: return "no_gravity";
  }
  return "none";
}

namespace {

constexpr const char* kCoordinateNames[6] = {"x", "y", "z", "roll", "pitch", "yaw"};

std::filesystem::path assetsDir() { return std::filesystem::path(FBSIM_ASSETS_DIR); }

bool namesTaskFrame(const std::filesystem::path& sdf) {
  std::ifstream in(sdf);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str().find("fbsim:task_frame") != std::string::npos;
}

Json vecJson(const Eigen::VectorXd& v) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(roundForOutput(v(i)));
  return a;
}

Json keyed(const std::vector<std::string>& names, const Eigen::VectorXd& v) {
  Json o = Json::object();
  for (std::size_t i = 0; i < names.size(); ++i) o[names[i]] = roundForOutput(v(static_cast<Eigen::Index>(i)) + 0.0);  // + 0.0: no "-0.0"
  return o;
}

/// A config vector of length 0 (automatic / none), 1 (every entry) or n.
Eigen::VectorXd expand(const std::vector<double>& v, Eigen::Index n, const std::string& key, const std::string& what,
                       const std::string& robot, double fill) {
  if (v.empty()) return Eigen::VectorXd::Constant(n, fill);
  if (v.size() == 1) return Eigen::VectorXd::Constant(n, v[0]);
  if (static_cast<Eigen::Index>(v.size()) != n) {
    std::ostringstream os;
    os << "config: '" << key << "' has " << v.size() << " entries, but robot '" << robot << "' has " << n << " "
       << what << ": give " << n << ", one for all, or none ([])";
    throw ConfigError(os.str());
  }
  Eigen::VectorXd out(n);
  for (Eigen::Index i = 0; i < n; ++i) out(i) = v[static_cast<std::size_t>(i)];
  return out;
}

struct RunStats {
  Eigen::VectorXd sum_sq, max_abs, tau_max_abs;
  double max_before = 0.0, max_after = 0.0;
  double type1_min = std::numeric_limits<double>::infinity(), type1_max = 0.0;
  double type2_min = std::numeric_limits<double>::infinity(), type2_max = 0.0;
  long samples = 0;
  long saturated_steps = 0;
  double t_last = 0.0;
};

// The scenario's side of the lockstep loop (scenarios/common/run_loop.hpp).
struct ParallelRun {
  const ParallelRobotConfig& config;
  engine::World& world;
  engine::Mechanism& mech;
  control::TaskSpacePdController& controller;
  const Eigen::VectorXd& x0;
  const Eigen::VectorXd& amplitude;
  const std::vector<bool>& angular;
  const Eigen::VectorXd& limit;
  double size;
  double dt;
  std::int64_t n_steps;
  CsvWriter* csv;
  RunStats& stats;
  std::string stop_reason{};
  double t_stop = 0.0;
  // Sample k.
  Eigen::VectorXd x{}, twist{}, x_des{}, xdot_des{}, e{}, tau_g{};
  engine::MechanismVelocityJacobians J{};
  control::TaskSpacePdInput in{};
  double loop_before = 0.0, loop_after = 0.0;  // of the step that led to this sample

  double time(std::int64_t k) const { return static_cast<double>(k) * dt; }

  void reference(double t) {
    const double w = 2.0 * std::numbers::pi * config.reference.frequency;
    x_des = x0 + amplitude * (0.5 * (1.0 - std::cos(w * t)));
    xdot_des = amplitude * (0.5 * w * std::sin(w * t));
  }

  bool stop(std::int64_t k, double t, const std::string& why) {
    std::ostringstream os;
    os << "t = " << formatNumber(t) << " s: " << why;
    stop_reason = os.str();
    t_stop = t;
    record(k, t, Eigen::VectorXd::Constant(mech.numActuated(), std::numeric_limits<double>::quiet_NaN()), true);
    return false;
  }

  bool measure(std::int64_t k, double t) {
    x = mech.taskCoordinates();
    twist = mech.taskTwist();
    reference(t);
    e.resize(x.size());
    for (Eigen::Index i = 0; i < x.size(); ++i)
      e(i) = angular[static_cast<std::size_t>(i)] ? control::wrapAngleDifference(x_des(i), x(i)) : x_des(i) - x(i);
    if (!x.allFinite() || !twist.allFinite()) return stop(k, t, "the task frame's pose or twist is not finite");
    if (!(loop_after <= config.stops.loop_error_limit)) {
      std::ostringstream os;
      os << "loop-closure error after the projection " << formatNumber(loop_after)
         << " exceeds stops.loop_error_limit = " << formatNumber(config.stops.loop_error_limit)
         << " (the chain has come apart)";
      return stop(k, t, os.str());
    }
    J = mech.velocityJacobians();
    if (!(J.type2 >= config.stops.type2_limit)) {
      std::ostringstream os;
      os << "Type II measure " << formatNumber(J.type2) << " below stops.type2_limit = "
         << formatNumber(config.stops.type2_limit) << " (parallel singularity)";
      return stop(k, t, os.str());
    }
    for (Eigen::Index i = 0; i < e.size(); ++i) {
      const bool ang = angular[static_cast<std::size_t>(i)];
      const double bound = ang ? config.stops.divergence_angle : config.stops.divergence_fraction * size;
      if (std::abs(e(i)) > bound) {
        std::ostringstream os;
        os << "tracking error of " << kCoordinateNames[mech.model().task.coordinates[static_cast<std::size_t>(i)]]
           << " |e| = " << formatNumber(std::abs(e(i))) << (ang ? " rad" : " m") << " exceeds "
           << (ang ? "stops.divergence_angle = " : "stops.divergence_fraction x size = ") << formatNumber(bound)
           << (ang ? " rad" : " m") << " (diverged or left the workspace)";
        return stop(k, t, os.str());
      }
    }
    tau_g = gravityHoldingEfforts(mech, J);
    return true;
  }

  void appendVisuals(std::vector<engine::PlacedGeometry>& scene) const { mech.appendPlacedVisuals(scene); }

  const control::TaskSpacePdInput& input(std::int64_t, double t) {
    in.t = t;
    in.x = x;
    in.twist = twist;
    in.x_des = x_des;
    in.xdot_des = xdot_des;
    in.J_forward = config.fault == ParallelRobotFault::kJacobianNotTransposed ? Eigen::MatrixXd(J.forward.transpose())
                                                                              : J.forward;
    switch (config.fault) {
      case ParallelRobotFault::kGravitySign: in.tau_g = -tau_g; break;
      case ParallelRobotFault::kNoGravity: in.tau_g = Eigen::VectorXd::Zero(tau_g.size()); break;
      default: in.tau_g = tau_g; break;
    }
    return in;
  }

  bool controllerFailed(const std::exception&, double) { return false; }

  bool act(std::int64_t k, double t, const control::TaskSpacePdOutput& out) {
    const Eigen::VectorXd tau = out.tau.cwiseMax(-limit).cwiseMin(limit);
    if ((tau - out.tau).cwiseAbs().maxCoeff() > 0.0) ++stats.saturated_steps;
    record(k, t, tau, false);
    mech.addActuatorEfforts(tau);
    world.step();
    const engine::LoopProjectionReport rep = mech.projectLoops(config.loop_projection);
    loop_before = rep.position_error_before;
    loop_after = rep.position_error_after;
    return true;
  }

  void finish(std::int64_t k, double t) {
    const Eigen::VectorXd tau = controller.computeOutput(input(k, t)).tau.cwiseMax(-limit).cwiseMin(limit);
    record(k, t, tau, true);
  }

  void advance(std::int64_t, double) {}

  void record(std::int64_t k, double t, const Eigen::VectorXd& tau, bool last) {
    if (e.allFinite()) {
      stats.sum_sq += e.cwiseAbs2();
      stats.max_abs = stats.max_abs.cwiseMax(e.cwiseAbs());
    }
    if (tau.allFinite()) stats.tau_max_abs = stats.tau_max_abs.cwiseMax(tau.cwiseAbs());
    stats.max_before = std::max(stats.max_before, loop_before);
    stats.max_after = std::max(stats.max_after, loop_after);
    if (J.forward.size() > 0) {  // (a stop before the first Jacobian has none)
      stats.type1_min = std::min(stats.type1_min, J.type1);
      stats.type1_max = std::max(stats.type1_max, J.type1);
      stats.type2_min = std::min(stats.type2_min, J.type2);
      stats.type2_max = std::max(stats.type2_max, J.type2);
    }
    ++stats.samples;
    stats.t_last = t;
    if (csv && (k % config.csv_stride == 0 || last)) {
      std::vector<double> v{t};
      v.insert(v.end(), x.data(), x.data() + x.size());
      v.insert(v.end(), x_des.data(), x_des.data() + x_des.size());
      v.insert(v.end(), e.data(), e.data() + e.size());
      v.insert(v.end(), tau.data(), tau.data() + tau.size());
      v.push_back(loop_before);
      v.push_back(loop_after);
      v.push_back(J.type1);
      v.push_back(J.type2);
      csv->row(v);
    }
  }
};
static_assert(LockstepRun<ParallelRun, control::TaskSpacePdController>);

}  // namespace

std::filesystem::path parallelRobotModelPath(const std::string& model) {
  const std::filesystem::path p(model);
  return p.is_absolute() ? p : assetsDir() / p;
}

std::vector<std::pair<std::string, std::string>> shippedParallelRobots() {
  std::vector<std::pair<std::string, std::string>> out;
  std::error_code ec;
  for (const auto& dir : std::filesystem::directory_iterator(assetsDir(), ec)) {
    if (!dir.is_directory()) continue;
    for (const auto& f : std::filesystem::directory_iterator(dir.path(), ec)) {
      if (f.path().extension() != ".sdf" || !namesTaskFrame(f.path())) continue;
      const std::string d = dir.path().filename().string(), s = f.path().stem().string();
      out.emplace_back(d == s ? d : d + "_" + s, d + "/" + s + ".sdf");
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string resolveRobotName(const std::string& name) {
  namespace fs = std::filesystem;
  if (!name.empty() && name.find('/') == std::string::npos && name.find('.') == std::string::npos) {
    if (fs::is_regular_file(assetsDir() / name / (name + ".sdf"))) return name + "/" + name + ".sdf";
    for (std::size_t pos = name.find('_'); pos != std::string::npos; pos = name.find('_', pos + 1)) {
      const std::string a = name.substr(0, pos), b = name.substr(pos + 1);
      if (fs::is_regular_file(assetsDir() / a / (b + ".sdf"))) return a + "/" + b + ".sdf";
    }
  }
  std::string known;
  for (const auto& [n, m] : shippedParallelRobots()) known += (known.empty() ? "" : ", ") + n;
  throw ConfigError("--robot '" + name + "': no assets/" + name + "/" + name + ".sdf (robots with a task frame: " +
                    (known.empty() ? "none" : known) + ")");
}

Eigen::MatrixXd stackedMassMatrix(engine::Mechanism& mech) {
  const int n = mech.numVelocities();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  btAlignedObjectArray<btScalar> sr;
  btAlignedObjectArray<btVector3> sv;
  btAlignedObjectArray<btMatrix3x3> sm;
  int offset = 0;
  for (engine::MultiBody& mb : mech.bodies()) {
    const btMultiBody& b = mb.bullet();
    const int first = b.hasFixedBase() ? 6 : 0;
    const int nb = 6 + b.getNumDofs() - first;
    if (offset + nb > n) throw std::logic_error("stackedMassMatrix: the bodies hold more coordinates than the mechanism");
    std::vector<btScalar> row(static_cast<std::size_t>(6 + b.getNumDofs()));
    Eigen::MatrixXd Jv(3, nb), Jw(3, nb);
    for (int l = -1; l < b.getNumLinks(); ++l) {
      if (l < 0 && b.hasFixedBase()) continue;
      const double m = l < 0 ? b.getBaseMass() : b.getLinkMass(l);
      const Eigen::Vector3d I = engine::toEigen(l < 0 ? b.getBaseInertia() : b.getLinkInertia(l));
      const Eigen::Isometry3d X = mb.comPose(l);
      const btVector3 p = engine::toBt(Eigen::Vector3d(X.translation()));
      for (int c = 0; c < 3; ++c) {
        btVector3 u(0, 0, 0);
        u[c] = 1.0;
        std::fill(row.begin(), row.end(), 0.0);
        b.fillConstraintJacobianMultiDof(l, p, btVector3(0, 0, 0), u, row.data(), sr, sv, sm);
        for (int d = first; d < 6 + b.getNumDofs(); ++d) Jv(c, d - first) = row[static_cast<std::size_t>(d)];
        std::fill(row.begin(), row.end(), 0.0);
        b.fillConstraintJacobianMultiDof(l, p, u, btVector3(0, 0, 0), row.data(), sr, sv, sm);
        for (int d = first; d < 6 + b.getNumDofs(); ++d) Jw(c, d - first) = row[static_cast<std::size_t>(d)];
      }
      const Eigen::Matrix3d R = X.linear();
      const Eigen::Matrix3d I_W = R * I.asDiagonal() * R.transpose();
      M.block(offset, offset, nb, nb) += m * Jv.transpose() * Jv + Jw.transpose() * I_W * Jw;
    }
    offset += nb;
  }
  if (offset != n) throw std::logic_error("stackedMassMatrix: the bodies hold fewer coordinates than the mechanism");
  return M;
}

Eigen::VectorXd gravityHoldingEfforts(const engine::Mechanism& mech, const engine::MechanismVelocityJacobians& J) {
  const Eigen::VectorXd Q_g = mech.generalizedGravity();
  return -(J.passive.transpose() * Q_g);
}

ParallelRobotResult runParallelRobot(const ParallelRobotConfig& config,
                                     const std::optional<std::filesystem::path>& out_dir,
                                     const ParallelRobotRecorderFactory& recorders, bool show_progress) {
  config.validate();
  const auto wall_start = std::chrono::steady_clock::now();
  const std::filesystem::path path = parallelRobotModelPath(config.model);
  if (!std::filesystem::is_regular_file(path))
    throw engine::ModelError("model '" + config.model + "': no such SDFormat file " + path.string());
  engine::MechanismModel model = engine::parseSdfFile(path);
  if (!model.task.present)
    throw engine::ModelError(path.string() + ": model '" + model.name +
                             "' names no <fbsim:task_frame> (parallel_robot tracks the task frame; docs/sdf_models.md)");

  engine::World world(closedChainWorldConfig(config));
  engine::Mechanism mech(std::move(model), world);

  const std::vector<int>& coords = mech.model().task.coordinates;
  const auto m = static_cast<Eigen::Index>(coords.size());
  const Eigen::Index na = mech.numActuated();
  std::vector<std::string> names;
  std::vector<bool> angular;
  std::string names_text;
  for (const int c : coords) {
    names.emplace_back(kCoordinateNames[c]);
    angular.push_back(c >= 3);
    names_text += (names_text.empty() ? "" : " ") + names.back();
  }
  const std::string what = "task coordinates (" + names_text + ")";

  // Home: the assembled pose at actuated joints 0 (the constructor assembles there).
  const Eigen::VectorXd x0 = mech.taskCoordinates();
  const Eigen::Vector3d p_home = mech.taskFramePose().translation();
  double size = 0.0;
  for (int l = 0; l < static_cast<int>(mech.model().links.size()); ++l)
    size = std::max(size, (mech.linkPose(l).translation() - p_home).norm());
  if (!(size > 1e-6)) size = 1.0;  // a robot of one link at its task frame: lengths in metres

  // Reference amplitude.
  Eigen::VectorXd amplitude = expand(config.reference.amplitude, m, "reference.amplitude", what, config.model, 0.0);
  if (config.reference.amplitude.empty())
    for (Eigen::Index i = 0; i < m; ++i)
      amplitude(i) = angular[static_cast<std::size_t>(i)] ? config.reference.angle_amplitude
                                                          : config.reference.length_fraction * size;

  // Gains: explicit, or from the task-space inertia at home.
  const engine::MechanismVelocityJacobians J0 = mech.velocityJacobians();
  Eigen::VectorXd lambda_diag = Eigen::VectorXd::Zero(m);
  const bool automatic = config.gains.K_P.empty() || config.gains.K_D.empty();
  if (automatic) {
    const Eigen::MatrixXd M = stackedMassMatrix(mech);
    const Eigen::MatrixXd Ma = J0.passive.transpose() * M * J0.passive;
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(Ma);
    const Eigen::MatrixXd MinvJt = ldlt.solve(J0.forward.transpose());
    const Eigen::MatrixXd Lambda_inv = J0.forward * MinvJt;
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(Lambda_inv);
    if (!lu.isInvertible())
      throw engine::ModelError(path.string() + ": the task coordinates (" + names_text +
                               ") cannot all move at home (J_fwd M^-1 J_fwd^T is singular: a Type I singularity there, e.g. an "
                               "outstretched arm, or a coordinate the robot cannot move); automatic gains need them to, "
                               "choose other coordinates or give gains.K_P and gains.K_D");
    const Eigen::MatrixXd Lambda = lu.inverse();
    lambda_diag = Lambda.diagonal();
  }
  const double wn = config.gains.omega_n, zeta = config.gains.zeta;
  const Eigen::VectorXd K_P = config.gains.K_P.empty() ? Eigen::VectorXd(lambda_diag * (wn * wn))
                                                       : expand(config.gains.K_P, m, "gains.K_P", what, config.model, 0.0);
  const Eigen::VectorXd K_D = config.gains.K_D.empty() ? Eigen::VectorXd(lambda_diag * (2.0 * zeta * wn))
                                                       : expand(config.gains.K_D, m, "gains.K_D", what, config.model, 0.0);
  const Eigen::VectorXd limit =
      expand(config.effort_limit, na, "effort_limit", "actuated joints", config.model, std::numeric_limits<double>::infinity());
  if (config.fault == ParallelRobotFault::kJacobianNotTransposed && m != na)
    throw ConfigError("config: 'fault' = jacobian_not_transposed needs as many task coordinates as actuators");

  control::TaskSpacePdParams params;
  params.K_P = K_P;
  params.K_D = K_D;
  params.angular = angular;
  control::TaskSpacePdController controller(params);

  engine::Camera camera;
  camera.p_WT = p_home;
  camera.p_WC = p_home + size * Eigen::Vector3d(1.0, -1.6, 0.8);
  camera.z_near = std::min(0.05, 0.05 * size);
  camera.z_far = std::max(200.0, 50.0 * size);
  std::unique_ptr<engine::FrameRecorder> recorder = recorders ? recorders(camera) : nullptr;

  std::optional<CsvWriter> csv;
  if (out_dir) {
    std::vector<std::string> cols{"t"};
    for (const char* group : {"x_", "x_des_", "e_"})
      for (const std::string& n : names) cols.push_back(group + n);
    for (Eigen::Index i = 0; i < na; ++i) cols.push_back("tau_" + std::to_string(i + 1));
    for (const char* c : {"loop_error_before", "loop_error_after", "type1", "type2"}) cols.emplace_back(c);
    std::filesystem::create_directories(*out_dir);
    csv.emplace(*out_dir / "data.csv", cols);
  }

  const double dt = config.dt;
  const std::int64_t n_steps = std::llround(config.t_end / dt);
  RunStats stats;
  stats.sum_sq = Eigen::VectorXd::Zero(m);
  stats.max_abs = Eigen::VectorXd::Zero(m);
  stats.tau_max_abs = Eigen::VectorXd::Zero(na);
  ParallelRun run{config, world, mech, controller, x0, amplitude, angular, limit, size, dt, n_steps,
                  csv ? &*csv : nullptr, stats};
  run.loop_before = run.loop_after = mech.loopClosureError();
  Progress progress("parallel_robot " + config.model, config.t_end);
  const std::int64_t k_last =
      runLockstep(controller, run, {n_steps, dt, recorder.get(), show_progress ? &progress : nullptr});
  progress.finish();
  if (csv) csv->close();
  if (recorder) recorder->finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  ParallelRobotResult result;
  result.completed = run.stop_reason.empty();
  result.stop_reason = run.stop_reason;
  result.steps = static_cast<long>(k_last);
  result.rms_error = (stats.sum_sq / static_cast<double>(std::max<long>(1, stats.samples))).cwiseSqrt();
  result.max_abs_error = stats.max_abs;
  result.amplitude = amplitude;
  result.max_loop_error_after = stats.max_after;
  result.max_loop_error_before = stats.max_before;
  result.wall_seconds = wall;
  result.steps_per_second = wall > 0.0 ? static_cast<double>(k_last) / wall : 0.0;

  // summary.json: pure function of what the run recorded (no wall clock).
  Json s;
  Json robot;
  robot["model"] = config.model;
  robot["name"] = mech.model().name;
  robot["task_coordinates"] = names;
  robot["actuated_joints"] = mech.actuatedNames();
  robot["num_velocities"] = mech.numVelocities();
  robot["cut_joints"] = mech.plan().cut_joints.size();
  robot["dropped_constraint_rows"] = mech.droppedRows();
  robot["size_m"] = roundForOutput(size);
  robot["home_task_coordinates"] = keyed(names, x0);
  s["robot"] = robot;
  s["outcome"] = result.completed ? "completed" : "stopped";
  s["stop_reason"] = run.stop_reason;
  s["t_end_s"] = roundForOutput(config.t_end);
  s["t_last_sample_s"] = roundForOutput(stats.t_last);
  s["dt_s"] = roundForOutput(dt);
  s["steps"] = k_last;
  Json ref;
  ref["amplitude"] = keyed(names, amplitude);
  ref["automatic_amplitude"] = config.reference.amplitude.empty();
  ref["frequency_hz"] = roundForOutput(config.reference.frequency);
  s["reference"] = ref;
  Json gains;
  gains["automatic"] = automatic;
  gains["K_P"] = keyed(names, K_P);
  gains["K_D"] = keyed(names, K_D);
  if (automatic) gains["task_inertia_diagonal_at_home"] = keyed(names, lambda_diag);
  s["gains"] = gains;
  Json tr;
  tr["rms_error"] = keyed(names, result.rms_error);
  tr["max_abs_error"] = keyed(names, result.max_abs_error);
  double ratio = 0.0;
  for (Eigen::Index i = 0; i < m; ++i)
    if (amplitude(i) != 0.0) ratio = std::max(ratio, result.rms_error(i) / std::abs(amplitude(i)));
  tr["max_rms_error_over_amplitude"] = roundForOutput(ratio);
  s["tracking"] = tr;
  Json loop;
  loop["projection"] = engine::toString(config.loop_projection);
  loop["max_error_after_projection"] = roundForOutput(stats.max_after);
  loop["max_drift_before_projection"] = roundForOutput(stats.max_before);
  s["loop_error"] = loop;
  Json sing;
  const bool any_j = stats.type1_min <= stats.type1_max;
  sing["type1_min"] = any_j ? roundForOutput(stats.type1_min) : 0.0;
  sing["type1_max"] = any_j ? roundForOutput(stats.type1_max) : 0.0;
  sing["type2_min"] = any_j ? roundForOutput(stats.type2_min) : 0.0;
  sing["type2_max"] = any_j ? roundForOutput(stats.type2_max) : 0.0;
  s["singularity"] = sing;
  Json eff;
  eff["max_abs_tau"] = vecJson(stats.tau_max_abs);
  eff["effort_limit"] = config.effort_limit.empty() ? Json(nullptr) : vecJson(limit);
  eff["saturated_steps"] = stats.saturated_steps;
  s["effort"] = eff;
  result.summary = s;
  if (out_dir) {
    writeJson(*out_dir / "summary.json", s);
    Json timing;
    timing["steps"] = k_last;
    timing["wall_s"] = wall;
    timing["steps_per_second"] = result.steps_per_second;
    writeJson(*out_dir / "timing.json", timing);
  }
  return result;
}

}  // namespace fbsim::scenario
