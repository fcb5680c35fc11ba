#pragma once
// The arm2_delay scenario's wiring, shared by its binary (main.cpp) and by the tests:
// the Bullet arm from the URDF (checked against the analytic model's parameters), the
// controller of control/arm2_l2_controller, the square disturbance, the lockstep loop, the
// measured metrics (including the dissipation inequality (4.11)) and the outputs.
//
// One step k (t_k = k dt), in this order:
//   measure q, q' from Bullet -> divergence check -> controller.computeOutput({t_k, q, q'}), advance(dt) -> tau_k
//   -> metrics and CSV row for sample k -> apply sat(tau_k) + w_k for [t_k, t_k + dt) -> Bullet step.
// The controller delays q' and thetahat itself (delay lines); tau_k reaches the joints at the
// same step (see control/arm2_l2_controller.hpp, "Input delay").
//
// Measured dissipation (4.11). With the TRUE payload theta (the simulation knows it; the
// controller does not), x(t) = dH/dX(t) of (5.5), c(t) = x' Q x and
//   V(t) = H(t) + 1/2 int_{t-h}^{t} c(s) ds                                      (4.8),
// where on [-h, 0) the state is the initial function (at rest at X0, thetahat = phi), the
// scenario checks, at every sample t_k,
//   weak:  int_0^t |z|^2 <= gamma^2 int_0^t |w|^2 + 2 V(0)                          (the form)
//   sharp: int_0^t |z|^2 + 2 V(t) - 2 V(0) + 2 int_0^t x'(R - gd gd'/(2 gamma^2)) x <= gamma^2 int_0^t |w|^2
// (the sharp form is (4.11) integrated; the weak one follows from it as V >= 0 and
// R - gd gd'/(2 gamma^2) >= 0). w is held over each step, so int |w|^2 = sum dt |w_k|^2 is
// exact; the other integrals are trapezoidal over the samples.

#include "control/arm2_l2_controller.hpp"
#include "control/model/arm2_model.hpp"
#include "control/model/delay_line.hpp"
#include "engine/errors.hpp"
#include "engine/render/frame_recorder.hpp"
#include "engine/lockstep.hpp"
#include "engine/multibody.hpp"
#include "engine/urdf_model.hpp"
#include "engine/world.hpp"
#include "scenarios/arm2_delay/arm2_delay_config.hpp"
#include "scenarios/common/config.hpp"
#include "scenarios/common/metrics.hpp"
#include "scenarios/common/output.hpp"
#include "scenarios/common/progress.hpp"
#include "scenarios/common/run_loop.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace fbsim::scenario::arm2 {

/// Names of the URDF's links and joints the scenario relies on.
inline constexpr const char* kLink1 = "link1";
inline constexpr const char* kLink2 = "link2";
inline constexpr const char* kPayloadLink = "payload";
inline constexpr const char* kJoint1 = "joint1";
inline constexpr const char* kJoint2 = "joint2";
inline constexpr const char* kPayloadJoint = "payload_joint";

/// `path` as given if absolute, else relative to the project's assets folder.
inline std::filesystem::path resolveAssetPath(const std::string& path) {
  const std::filesystem::path p(path);
  return p.is_absolute() ? p : std::filesystem::path(FBSIM_ASSETS_DIR) / p;
}

/// The arm parameters and payload mass as the URDF states them (planar reading: joint
/// origins along the parent's x axis, centres of mass on the link's x axis, inertia iyy
/// about the joint axis -y).
struct Arm2UrdfParameters {
  control::Arm2Model arm;    ///< g is not in a URDF: left unset (NaN)
  double payload_mass = 0.0;
  double payload_inertia = 0.0;  ///< largest principal moment of the payload link [kg m^2]
};

/// Reads Arm2UrdfParameters from a parsed URDF.
/// @throws engine::ModelError when the model is not the planar arm this scenario expects
///         (missing links/joints, joint axes other than -y, offsets off the link's x axis,
///         rotated frames, a movable payload joint).
inline Arm2UrdfParameters readArm2UrdfParameters(const engine::UrdfModel& m) {
  const double tol = 1e-12;
  auto fail = [&](const std::string& what) { throw engine::ModelError(m.source + ": arm2 scenario: " + what); };
  auto joint = [&](const char* name, bool movable) -> const engine::UrdfJoint& {
    const engine::UrdfJoint& j = m.joints.at(static_cast<std::size_t>(m.jointIndex(name)));
    if (j.movable() != movable) fail(std::string("joint '") + name + (movable ? "' must be revolute" : "' must be fixed"));
    if (!j.X_PJ.linear().isIdentity(tol)) fail(std::string("joint '") + name + "' must not rotate its frame (rpy = 0)");
    if (std::abs(j.X_PJ.translation().y()) > tol || std::abs(j.X_PJ.translation().z()) > tol)
      fail(std::string("joint '") + name + "' must sit on the parent's x axis");
    if (movable && (j.type == engine::JointType::kPrismatic || !(j.axis_J - Eigen::Vector3d(0, -1, 0)).isZero(tol)))
      fail(std::string("joint '") + name + "' must be revolute about -y (axis 0 -1 0)");
    return j;
  };
  auto inertial = [&](const char* name) -> const engine::UrdfInertial& {
    const engine::UrdfLink& l = m.links.at(static_cast<std::size_t>(m.linkIndex(name)));
    if (!l.inertial) fail(std::string("link '") + name + "' needs an <inertial>");
    const engine::UrdfInertial& in = *l.inertial;
    if (!in.X_LI.linear().isIdentity(tol) || std::abs(in.X_LI.translation().y()) > tol ||
        std::abs(in.X_LI.translation().z()) > tol)
      fail(std::string("link '") + name + "': centre of mass must be on the link's x axis, frame unrotated");
    return in;
  };
  const engine::UrdfJoint& j1 = joint(kJoint1, true);
  const engine::UrdfJoint& j2 = joint(kJoint2, true);
  const engine::UrdfJoint& jp = joint(kPayloadJoint, false);
  if (!j1.X_PJ.translation().isZero(tol)) fail("joint1 must be at the base origin");
  if (m.links.at(static_cast<std::size_t>(j2.parent)).name != kLink1 ||
      m.links.at(static_cast<std::size_t>(j2.child)).name != kLink2 ||
      m.links.at(static_cast<std::size_t>(jp.parent)).name != kLink2 ||
      m.links.at(static_cast<std::size_t>(jp.child)).name != kPayloadLink)
    fail("expected the chain base -joint1-> link1 -joint2-> link2 -payload_joint-> payload");
  if (m.movableJointNames() != std::vector<std::string>{kJoint1, kJoint2}) fail("expected exactly joint1, joint2 movable");
  const engine::UrdfInertial& in1 = inertial(kLink1);
  const engine::UrdfInertial& in2 = inertial(kLink2);
  const engine::UrdfInertial& inp = inertial(kPayloadLink);
  if (!inp.X_LI.translation().isZero(tol)) fail("the payload's mass must sit at the payload link's origin (the tip)");
  Arm2UrdfParameters r;
  r.arm.m1 = in1.mass;
  r.arm.m2 = in2.mass;
  r.arm.l1 = j2.X_PJ.translation().x();
  r.arm.l2 = jp.X_PJ.translation().x();
  r.arm.lc1 = in1.X_LI.translation().x();
  r.arm.lc2 = in2.X_LI.translation().x();
  r.arm.I1 = in1.I_I(1, 1);
  r.arm.I2 = in2.I_I(1, 1);
  r.payload_mass = inp.mass;
  r.payload_inertia = inp.I_I.diagonal().maxCoeff();
  return r;
}

/// Compares the URDF's arm with the config's (the analytic model the controller uses).
/// Relative tolerance 1e-12: both are decimal literals of the same numbers.
/// @throws ConfigError listing every parameter that differs.
inline void checkUrdfMatchesArm(const engine::UrdfModel& m, const control::Arm2Model& arm) {
  const Arm2UrdfParameters u = readArm2UrdfParameters(m);
  std::ostringstream os;
  os.precision(15);
  auto cmp = [&](const char* name, double urdf, double cfg) {
    if (std::abs(urdf - cfg) > 1e-12 * std::max(std::abs(urdf), std::abs(cfg))) {
      os << " arm." << name << " = " << cfg << " but the URDF has " << urdf << ";";
    }
  };
  cmp("m1", u.arm.m1, arm.m1);
  cmp("m2", u.arm.m2, arm.m2);
  cmp("l1", u.arm.l1, arm.l1);
  cmp("l2", u.arm.l2, arm.l2);
  cmp("lc1", u.arm.lc1, arm.lc1);
  cmp("lc2", u.arm.lc2, arm.lc2);
  cmp("I1", u.arm.I1, arm.I1);
  cmp("I2", u.arm.I2, arm.I2);
  if (!os.str().empty()) {
    throw ConfigError("config: the analytic arm and the URDF " + m.source + " disagree:" + os.str() +
                      " (the controller's model must be the simulated arm; edit both)");
  }
}

/// The simulated arm: a Bullet world with the URDF arm, its true payload applied.
struct Arm2Plant {
  std::unique_ptr<engine::World> world;
  std::unique_ptr<engine::MultiBody> body;
  int payload_link = -1;  ///< Bullet link index of the payload (tip)
};

/// Parses the URDF, checks it against cfg.arm, sets the payload mass to
/// cfg.plant.payload_mass and builds it in a world with dt and gravity (0, 0, -g).
/// @throws engine::ModelError (URDF), ConfigError (mismatch).
inline Arm2Plant buildArm2Plant(const Arm2DelayConfig& cfg) {
  engine::UrdfModel urdf = engine::parseUrdfFile(resolveAssetPath(cfg.plant.urdf));
  checkUrdfMatchesArm(urdf, cfg.arm);
  urdf.links.at(static_cast<std::size_t>(urdf.linkIndex(kPayloadLink))).inertial->mass = cfg.plant.payload_mass;
  engine::WorldConfig wc;
  wc.dt = cfg.dt;
  wc.gravity = Eigen::Vector3d(0.0, 0.0, -cfg.arm.g);
  Arm2Plant plant;
  plant.world = std::make_unique<engine::World>(wc);
  plant.body = std::make_unique<engine::MultiBody>(engine::buildMultiBody(urdf, *plant.world));
  plant.payload_link = plant.body->btLinkOf(kPayloadLink);
  // Nothing reads the links' cached world transforms (the arm has no constraint; poses
  // are read through MultiBody): the step leaves them and its empty solver out.
  plant.world->setStepKinematicsOnDemand(true);
  return plant;
}

/// Square disturbance w_k for step k (held over [t_k, t_k + dt)): on for
/// round(t_on/dt) <= k < round(t_off/dt), so [1.0, 1.5) s is exactly 500 steps at 1 ms.
/// The step bounds are kept in double (exact for k < 2^53), so a t_off far beyond the
/// horizon (1e300 s) means "until the end" instead of overflowing an integer. The bounds
/// are computed once; a run asks at() every step.
struct Arm2SquareDisturbance {
  explicit Arm2SquareDisturbance(const Arm2DelayConfig& cfg)
      : k_on(std::round(cfg.disturbance.t_on / cfg.dt)),
        k_off(std::round(cfg.disturbance.t_off / cfg.dt)),
        amplitude(cfg.disturbance.amplitude[0], cfg.disturbance.amplitude[1]) {}
  Eigen::Vector2d at(std::int64_t k) const {
    const auto kd = static_cast<double>(k);
    if (kd >= k_on && kd < k_off) return amplitude;
    return Eigen::Vector2d::Zero();
  }
  double k_on, k_off;
  Eigen::Vector2d amplitude;
};

/// w_k of the config's square disturbance (Arm2SquareDisturbance::at).
inline Eigen::Vector2d disturbanceAtStep(const Arm2DelayConfig& cfg, std::int64_t k) {
  return Arm2SquareDisturbance(cfg).at(k);
}

/// What one run measured, beyond the JSON summary (for tests and the binary's stdout).
struct Arm2CaseResult {
  Json summary;                    ///< the case's summary.json
  std::int64_t steps = 0;          ///< simulated steps
  double loop_seconds = 0.0;       ///< wall time of the lockstep loop (physics, controller, metrics, CSV)
  double loop_cpu_seconds = 0.0;   ///< process CPU time of the same loop (what one core spends)
  std::vector<double> t;           ///< every sample time t_0..t_N
  std::vector<double> error_inf;   ///< max_i |q_i - q0_i| at every sample
  std::vector<double> thetahat;    ///< thetahat at every sample
  double settling_time = std::numeric_limits<double>::quiet_NaN();  ///< NaN if not settled
  double max_weak_residual = 0.0;  ///< max_t [int |z|^2 - gamma^2 int |w|^2 - 2 V(0)]
  double max_sharp_residual = 0.0; ///< max_t of the sharp form's left minus right side
};

namespace detail {
inline Json vec2(const Eigen::Vector2d& v) { return Json::array({roundForOutput(v(0)), roundForOutput(v(1))}); }
inline Json optionalNumber(double v) { return std::isfinite(v) ? Json(roundForOutput(v)) : Json(nullptr); }
}  // namespace detail

namespace detail {

/// One arm2_delay case on the common lockstep loop (scenarios/common/run_loop.hpp): the
/// Bullet arm behind a JointLockstep (effort bound, the square disturbance w added), the
/// controller of control/arm2_l2_controller, and the case's recorder: every sample's
/// dissipation bookkeeping of (4.8)-(4.11) at the true payload, the error and thetahat
/// series, every csv_every-th CSV row. A diverging state is an error (nothing is written).
struct Arm2CaseRun {
  Arm2CaseRun(const Arm2DelayConfig& cfg_in, const CaseConfig& run_in, const control::Arm2Model& model_in,
              const control::Arm2L2Params& params_in, double theta_in, control::Arm2L2Controller& controller_in,
              Arm2Plant& plant_in, engine::JointLockstep& lockstep_in, const Eigen::Vector2d& q_init,
              const Eigen::Vector2d& qd_init, CsvWriter* csv_in, Arm2CaseResult& res_in)
      : cfg(cfg_in), run(run_in), model(model_in), params(params_in), theta(theta_in), controller(controller_in),
        plant(plant_in), lockstep(lockstep_in), csv(csv_in), res(res_in), dt(cfg_in.dt),
        gamma2(params_in.gamma * params_in.gamma),
        r_weight(params_in.k_d1.array() - 1.0 / (2.0 * gamma2)),
        // V(t): history integral through a delay line on the cumulative integral
        // C(s) = int_{-h}^{s} c, which is c0 (s + h) on the initial function (at rest at X0's
        // position, thetahat = phi).
        disturbance(cfg_in),
        hamiltonian_at_truth(model_in, params_in, theta_in),
        c0([&] {
          const control::Vector5d x_phi = control::computeArm2HamiltonianGradient(
              model_in, params_in, theta_in, q_init, params_in.qdot_initial, params_in.thetahat_initial);
          return x_phi.dot(params_in.Q * x_phi);
        }()),
        cumulative(control::DelayLine::withInitialFunctionInto(
            1, cfg_in.dt, run_in.delay,
            [c = c0, h = run_in.delay](double s, Eigen::Ref<Eigen::VectorXd> out) { out(0) = c * (s + h); })),
        q(q_init),
        qd(qd_init) {
    res.max_weak_residual = -std::numeric_limits<double>::infinity();
    res.max_sharp_residual = -std::numeric_limits<double>::infinity();
  }

  const Arm2DelayConfig& cfg;
  const CaseConfig& run;
  const control::Arm2Model& model;
  const control::Arm2L2Params& params;
  double theta;  ///< the true payload: metrics only, never the controller
  control::Arm2L2Controller& controller;
  Arm2Plant& plant;
  engine::JointLockstep& lockstep;
  CsvWriter* csv;
  Arm2CaseResult& res;
  double dt;
  double gamma2;
  Eigen::Vector2d r_weight;  ///< R - gd gd'/(2 gamma^2), momentum block
  Arm2SquareDisturbance disturbance;
  control::Arm2HamiltonianAtPayload hamiltonian_at_truth;  ///< H, dH/dX at theta
  double c0;
  control::DelayLine cumulative;
  Eigen::VectorXd scratch = Eigen::VectorXd::Zero(1);
  // Running integrals and extremes.
  double int_z2 = 0.0, int_w2 = 0.0, int_r = 0.0, cum = 0.0;
  double prev_z2 = 0.0, prev_r = 0.0, prev_c = 0.0;
  double V0 = 0.0, V = 0.0;
  double t_weak = 0.0, t_sharp = 0.0;
  Eigen::Vector2d max_tau = Eigen::Vector2d::Zero(), max_tau_t = Eigen::Vector2d::Zero();
  Eigen::Vector2d max_u = Eigen::Vector2d::Zero();
  int saturated_steps = 0;
  std::vector<double> row = std::vector<double>(19);
  Eigen::VectorXd tau_cmd = Eigen::VectorXd::Zero(2), w_cmd = Eigen::VectorXd::Zero(2);
  // The lockstep's records, reused every step (no allocation on the step path).
  engine::JointMeasurement measured{0.0, Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2)};
  engine::LockstepStep applied{0.0, Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2), 0};
  // The latest sample.
  Eigen::Vector2d q, qd, last_tau = Eigen::Vector2d::Zero(), last_u = Eigen::Vector2d::Zero();

  double time(std::int64_t k) const { return static_cast<double>(k) * dt; }
  bool measure(std::int64_t, double t) {
    lockstep.measure(measured);
    q = measured.q;
    qd = measured.qdot;
    checkDivergence(t);
    return true;
  }
  void appendVisuals(std::vector<engine::PlacedGeometry>& scene) const { plant.body->appendPlacedVisuals(scene); }
  control::Arm2L2Input input(std::int64_t, double t) const { return {t, q, qd}; }
  bool controllerFailed(const std::exception&, double) { return false; }
  bool act(std::int64_t k, double t, const control::Arm2L2Output& out) {
    const Eigen::Vector2d w = disturbance.at(k);
    last_tau = out.tau;
    last_u = out.u;
    sample(k, t, out.z, w, out.thetahat);
    for (int i = 0; i < 2; ++i) {
      if (std::abs(out.tau(i)) > max_tau(i)) {
        max_tau(i) = std::abs(out.tau(i));
        max_tau_t(i) = t;
      }
      max_u(i) = std::max(max_u(i), std::abs(out.u(i)));
    }
    tau_cmd = out.tau;
    w_cmd = w;
    try {
      lockstep.advanceInto(tau_cmd, w_cmd, applied);
    } catch (const engine::SimulationError& e) {
      throw engine::SimulationError("case '" + run.name + "': " + e.what() + "; no outputs were written");
    }
    if (applied.saturated_count > 0) ++saturated_steps;
    int_w2 += dt * w.squaredNorm();  // w held over [t_k, t_k + dt): exact
    return true;
  }
  void advance(std::int64_t, double) {}
  // Final sample at t_N (no control step: tau and u columns repeat the last applied values).
  void finish(std::int64_t k, double t) {
    const control::Vector5d x_ce =
        control::computeArm2HamiltonianGradient(model, params, controller.thetahat(), q, qd, controller.thetahat());
    sample(k, t, control::computeArm2PenaltyOutput(params, x_ce), disturbance.at(k), controller.thetahat());
  }

  // Sample k's record: the dissipation bookkeeping, the series, the CSV row.
  void sample(std::int64_t k, double t, const Eigen::Vector2d& z, const Eigen::Vector2d& w_k, double thetahat_k) {
    const control::Arm2HamiltonianAtPayload::Value at_truth = hamiltonian_at_truth(q, qd, thetahat_k);
    const control::Vector5d& x = at_truth.dHdX;
    const double c = x.dot(params.Q * x);
    const double H = at_truth.H;
    const double z2 = z.squaredNorm();
    const double r = r_weight.dot(qd.cwiseAbs2());
    if (k == 0) {
      cum = c0 * run.delay;
    } else {
      cum += 0.5 * dt * (prev_c + c);
      int_z2 += 0.5 * dt * (prev_z2 + z2);
      int_r += 0.5 * dt * (prev_r + r);
    }
    scratch(0) = cum;
    cumulative.push(scratch);
    cumulative.delayed(scratch);
    V = H + 0.5 * (cum - scratch(0));
    if (k == 0) V0 = V;
    prev_c = c;
    prev_z2 = z2;
    prev_r = r;
    const double weak = int_z2 - gamma2 * int_w2 - 2.0 * V0;
    const double sharp = int_z2 + 2.0 * (V - V0) + 2.0 * int_r - gamma2 * int_w2;
    if (weak > res.max_weak_residual) {
      res.max_weak_residual = weak;
      t_weak = t;
    }
    if (sharp > res.max_sharp_residual) {
      res.max_sharp_residual = sharp;
      t_sharp = t;
    }
    res.t.push_back(t);
    res.error_inf.push_back((q - params.q0).cwiseAbs().maxCoeff());
    res.thetahat.push_back(thetahat_k);
    if (csv && k % cfg.output.csv_every == 0) {
      row = {t,         q(0),        q(1),  params.q0(0), params.q0(1), qd(0), qd(1), last_tau(0), last_tau(1),
             last_u(0), last_u(1),   thetahat_k, theta, w_k(0), w_k(1), z(0), z(1), H, V};
      csv->row(row);
    }
  }
  void checkDivergence(double t) const {
    const double e = (q - params.q0).cwiseAbs().maxCoeff();
    if (!q.allFinite() || !qd.allFinite() || e > cfg.metrics.divergence_bound) {
      std::ostringstream os;
      os << "case '" << run.name << "' diverged at t = " << t << " s: max|q - q0| = " << e << " rad exceeds "
         << "metrics.divergence_bound = " << cfg.metrics.divergence_bound << " rad (q = [" << q.transpose()
         << "], q' = [" << qd.transpose() << "]); no outputs were written";
      throw engine::SimulationError(os.str());
    }
  }
};
static_assert(LockstepRun<Arm2CaseRun, control::Arm2L2Controller>);

}  // namespace detail

/// The case's summary.json from what the run recorded (`loop`, its result series with the
/// settling time already measured): pure, writes nothing.
inline Json summarizeArm2Case(const detail::Arm2CaseRun& loop) {
  const Arm2DelayConfig& cfg = loop.cfg;
  const CaseConfig& run = loop.run;
  const control::Arm2L2Params& params = loop.params;
  const double theta = loop.theta;
  const control::Arm2L2Controller& controller = loop.controller;
  const Arm2CaseResult& res = loop.res;
  const double dt = loop.dt;
  const auto steps = static_cast<std::int64_t>(res.steps);
  const Eigen::Vector2d& q = loop.q;
  const Eigen::Vector2d& qd = loop.qd;
  const double gamma2 = loop.gamma2;
  const double int_z2 = loop.int_z2, int_w2 = loop.int_w2, int_r = loop.int_r;
  const double V0 = loop.V0, V = loop.V, t_weak = loop.t_weak, t_sharp = loop.t_sharp;
  const Eigen::Vector2d max_tau = loop.max_tau, max_tau_t = loop.max_tau_t, max_u = loop.max_u;
  const int saturated_steps = loop.saturated_steps;

  // ---- metrics ----
  const Eigen::Vector2d e_final = q - params.q0;
  const double thetahat_final = controller.thetahat();
  // The window in steps, in double: a window longer than the run (1e300 s) starts at t = 0.
  const double window_steps = std::round(cfg.metrics.thetahat_window / dt);
  const double thetahat_window_start =
      res.thetahat[window_steps >= static_cast<double>(steps)
                       ? 0
                       : static_cast<std::size_t>(steps - static_cast<std::int64_t>(window_steps))];
  const double thetahat_change = std::abs(thetahat_final - thetahat_window_start);
  const double ratio = int_w2 > 0.0 ? std::sqrt(int_z2 / int_w2) : std::numeric_limits<double>::quiet_NaN();

  Json s;
  s["case"] = run.name;
  s["delay_s"] = run.delay;
  s["x0"] = run.x0;
  s["law"] = control::toString(cfg.controller.law);
  s["gradient_theta"] = control::toString(cfg.controller.gradient_theta);
  s["dt_s"] = dt;
  s["t_end_s"] = cfg.t_end;
  s["steps"] = steps;
  s["final_position_error_rad"] = {{"q1", roundForOutput(e_final(0))},
                                   {"q2", roundForOutput(e_final(1))},
                                   {"max_abs", roundForOutput(e_final.cwiseAbs().maxCoeff())}};
  s["final_rate_rad_s"] = detail::vec2(qd);
  s["settling_time_s"] = {
      {"value", detail::optionalNumber(res.settling_time)},
      {"band_rad", cfg.metrics.settling_band},
      {"definition",
       "earliest t_s such that max_i |q_i(t) - q0_i| <= band for every sample t_s <= t <= t_end (linear interpolation "
       "between the last sample outside and the next); measured over the whole run, so it includes the recovery from "
       "the disturbance; null if the run ends outside the band"}};
  s["max_abs_tau_Nm"] = {{"joint", detail::vec2(max_tau)}, {"at_s", detail::vec2(max_tau_t)},
                         {"max_abs_u", detail::vec2(max_u)}, {"saturated_steps", saturated_steps}};
  s["thetahat_kg"] = {{"initial", params.thetahat_initial},
                      {"final", roundForOutput(thetahat_final)},
                      {"true_payload", theta},
                      {"final_minus_true", roundForOutput(thetahat_final - theta)},
                      {"change_over_last_window", roundForOutput(thetahat_change)},
                      {"window_s", cfg.metrics.thetahat_window},
                      {"converged", thetahat_change <= cfg.metrics.thetahat_tolerance}};
  s["l2_gain"] = {{"int_z2", roundForOutput(int_z2)},
                  {"int_w2", roundForOutput(int_w2)},
                  {"ratio_sqrt_int_z2_over_int_w2", detail::optionalNumber(ratio)},
                  {"gamma", params.gamma},
                  {"ratio_below_gamma", std::isfinite(ratio) ? Json(ratio <= params.gamma) : Json(nullptr)}};
  s["dissipation_4_11"] = {
      {"int_z2", roundForOutput(int_z2)},
      {"gamma2_int_w2", roundForOutput(gamma2 * int_w2)},
      {"two_V0", roundForOutput(2.0 * V0)},
      {"two_V_end", roundForOutput(2.0 * V)},
      {"two_int_dissipation", roundForOutput(2.0 * int_r)},
      {"weak_holds_at_end", int_z2 <= gamma2 * int_w2 + 2.0 * V0},
      {"weak_margin_at_end", roundForOutput(gamma2 * int_w2 + 2.0 * V0 - int_z2)},
      {"weak_max_residual", roundForOutput(res.max_weak_residual)},
      {"weak_max_residual_at_s", roundForOutput(t_weak)},
      {"weak_holds_at_every_sample", res.max_weak_residual <= 0.0},
      {"sharp_max_residual", roundForOutput(res.max_sharp_residual)},
      {"sharp_max_residual_at_s", roundForOutput(t_sharp)},
      {"sharp_holds_at_every_sample", res.max_sharp_residual <= 0.0},
      {"definition",
       "V(t) = H(t) + 1/2 int_{t-h}^t x'Qx ds with x = dH/dX at the true payload; weak: int_0^t |z|^2 <= gamma^2 "
       "int_0^t |w|^2 + 2 V(0); sharp: int_0^t |z|^2 + 2 V(t) - 2 V(0) + 2 int_0^t x'(R - gd gd'/(2 gamma^2)) x <= "
       "gamma^2 int_0^t |w|^2; residual = left minus right side, checked at every step"}};
  return s;
}

/// Runs one case. Writes case_dir/data.csv and case_dir/summary.json when case_dir is not
/// empty (the caller stages the folder). Shows progress on a terminal when `progress`.
/// data.csv columns: t, q1, q2, q0_1, q0_2 (target), qd1, qd2, tau1, tau2 (applied over the
/// step from t; the last row repeats the last step's), u1, u2 (the L2 part of tau),
/// thetahat, theta (true payload), w1, w2, z1, z2, H and V (at the true payload).
/// @throws engine::SimulationError with the case name and time when the state becomes
///         non-finite or max_i |q_i - q0_i| exceeds metrics.divergence_bound;
///         ConfigError / engine::ModelError from the plant.
inline Arm2CaseResult runArm2Case(const Arm2DelayConfig& cfg, const CaseConfig& run,
                                  const std::filesystem::path& case_dir, bool progress,
                                  engine::FrameRecorder* recorder = nullptr) {
  validateArm2DelayConfig(cfg);
  const control::Arm2Model& model = cfg.arm;
  const control::Arm2L2Params params = toArm2L2Params(cfg, run.delay);
  const double theta = cfg.plant.payload_mass;  // the truth: metrics only, never the controller
  control::Arm2L2Controller controller(model, params);

  Arm2Plant plant = buildArm2Plant(cfg);
  const Eigen::Vector2d q_init(run.x0[0], run.x0[1]);
  const Eigen::Vector2d qd_init(run.x0[2], run.x0[3]);
  plant.body->setState(q_init, qd_init);
  const double limit = cfg.plant.effort_limit > 0.0 ? cfg.plant.effort_limit : std::numeric_limits<double>::infinity();
  engine::JointLockstep lockstep(*plant.world, *plant.body, Eigen::VectorXd::Constant(2, limit));

  const auto steps = static_cast<std::int64_t>(std::llround(cfg.t_end / cfg.dt));
  const double dt = cfg.dt;

  std::unique_ptr<CsvWriter> csv;
  if (!case_dir.empty()) {
    std::filesystem::create_directories(case_dir);
    csv = std::make_unique<CsvWriter>(case_dir / "data.csv",
                                      std::vector<std::string>{"t", "q1", "q2", "q0_1", "q0_2", "qd1", "qd2", "tau1", "tau2",
                                                               "u1", "u2", "thetahat", "theta", "w1", "w2", "z1", "z2",
                                                               "H", "V"});
  }
  std::unique_ptr<Progress> bar;
  if (progress) bar = std::make_unique<Progress>("arm2_delay " + run.name, cfg.t_end);

  Arm2CaseResult res;
  res.t.reserve(static_cast<std::size_t>(steps + 1));
  res.error_inf.reserve(static_cast<std::size_t>(steps + 1));
  res.thetahat.reserve(static_cast<std::size_t>(steps + 1));
  detail::Arm2CaseRun loop(cfg, run, model, params, theta, controller, plant, lockstep, q_init, qd_init, csv.get(), res);

  const auto wall_start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  (void)runLockstep(controller, loop, {steps, dt, recorder, bar.get()});
  res.loop_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  res.loop_cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  res.steps = steps;
  if (csv) csv->close();
  // ---- metrics ----
  const Eigen::Map<const Eigen::VectorXd> e_inf(res.error_inf.data(), static_cast<Eigen::Index>(res.error_inf.size()));
  const std::optional<double> t_settle = computeSettlingTime(res.t, e_inf, cfg.metrics.settling_band);
  res.settling_time = t_settle ? *t_settle : std::numeric_limits<double>::quiet_NaN();
  res.summary = summarizeArm2Case(loop);
  if (!case_dir.empty()) writeJson(case_dir / "summary.json", res.summary);
  return res;
}

/// The paper's claims over a set of finished runs, for the top-level summary.json.
inline Json evaluateArm2Claims(const Arm2DelayConfig& cfg, const std::vector<CaseConfig>& cases,
                               const std::vector<Arm2CaseResult>& results) {
  Json claims;
  bool all_converge = true, all_theta_converge = true, all_theta_true = true, all_weak = true, all_sharp = true,
       all_ratio = true;
  Json per_case = Json::object();
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Json& s = results[i].summary;
    const bool converged = std::isfinite(results[i].settling_time);
    all_converge = all_converge && converged;
    all_theta_converge = all_theta_converge && s["thetahat_kg"]["converged"].get<bool>();
    all_theta_true = all_theta_true && std::abs(s["thetahat_kg"]["final_minus_true"].get<double>()) <= 0.05;
    all_weak = all_weak && results[i].max_weak_residual <= 0.0;
    all_sharp = all_sharp && results[i].max_sharp_residual <= 0.0;
    all_ratio = all_ratio && s["l2_gain"]["ratio_below_gamma"] != Json(false);
    per_case[cases[i].name] = {{"settling_time_s", s["settling_time_s"]["value"]},
                               {"final_error_rad", s["final_position_error_rad"]["max_abs"]},
                               {"thetahat_final_kg", s["thetahat_kg"]["final"]}};
  }
  claims["q_converges_to_q0"] = {{"holds", all_converge},
                                 {"test", "every run ends inside the settling band and stays there"}};
  claims["thetahat_converges"] = {{"holds", all_theta_converge},
                                  {"test", "thetahat changes by at most metrics.thetahat_tolerance over the last window"}};
  claims["thetahat_converges_to_true_payload"] = {
      {"holds", all_theta_true},
      {"test", "|thetahat(t_end) - m_p| <= 0.05 kg in every run"},
      {"note",
       "not claimed by the paper in these words, reported because the paper calls thetahat the estimate of m_p: the "
       "law (5.6) moves thetahat only while the tip changes height (Phi = g grad y_tip), and Phi(q0) ~ 0 at the upright "
       "target, so the estimate settles wherever the transient leaves it"}};
  // Larger delay settles more slowly: every pair of runs from the same X0 with different delays.
  Json pairs = Json::array();
  bool slower = true;
  for (std::size_t i = 0; i < cases.size(); ++i)
    for (std::size_t j = 0; j < cases.size(); ++j)
      if (cases[i].x0 == cases[j].x0 && cases[i].delay < cases[j].delay) {
        const double a = results[i].settling_time, b = results[j].settling_time;
        const bool ok = std::isfinite(a) && std::isfinite(b) && b > a;
        slower = slower && ok;
        pairs.push_back({{"shorter_delay_case", cases[i].name},
                         {"longer_delay_case", cases[j].name},
                         {"settling_s", Json::array({detail::optionalNumber(a), detail::optionalNumber(b)})},
                         {"longer_settles_later", ok}});
      }
  claims["larger_delay_settles_more_slowly"] = {{"holds", pairs.empty() ? Json(nullptr) : Json(slower)}, {"pairs", pairs}};
  claims["dissipation_inequality_4_11"] = {{"weak_holds", all_weak}, {"sharp_holds", all_sharp}};
  claims["l2_ratio_below_gamma"] = {{"holds", all_ratio}, {"gamma", cfg.controller.gamma}};
  Json top;
  top["scenario"] = "arm2_delay";
  top["paper"] = "Ren, Sun, Fu (2014), section 5";
  top["true_payload_kg"] = cfg.plant.payload_mass;
  top["law"] = control::toString(cfg.controller.law);
  top["cases"] = per_case;
  top["claims"] = claims;
  return top;
}

}  // namespace fbsim::scenario::arm2
