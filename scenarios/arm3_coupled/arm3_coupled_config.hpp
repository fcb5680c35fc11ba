#pragma once
// Configuration of the arm3_coupled scenario: the NNAC paper's 3-DOF arm under input and
// structural coupled uncertainties (IEEE Access, "Learning-based neural adaptive
// anti-coupling control ..."), section IV. This is the ONE place for its numbers: every
// number the paper gives is a default here with the equation it feeds; every number it
// does not give is chosen here, with the reason. docs/arm3_coupled.md explains the whole.

#include "control/model/arm3_model.hpp"
#include "control/model/coupling_uncertainty.hpp"
#include "control/nnac_controller.hpp"
#include "scenarios/common/config.hpp"
#include "scenarios/common/memory_limit.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace fbsim::scenario {

struct Arm3CoupledConfig {
  struct Simulation {
    double t_end = 20.0;  ///< CHOSEN [s]: the paper's figures show no time axis; 20 s covers
                          ///< several periods of the slowest reference component (2 pi / 0.5 = 12.6 s).
    double dt = 1e-3;     ///< CHOSEN [s]: fixed step of Bullet and of the controller (lockstep).
    Eigen::Vector3d gravity{0.0, 0.0, -9.81};  ///< [m/s^2] world z up; the joint axes are vertical,
                                               ///< so gravity does no work (kept on to show it).
    std::string urdf = "arm3/arm3.urdf";       ///< relative to the assets folder
    double effort_limit = 0.0;  ///< [N m] actuator bound |tau_i|; 0 = none (the paper has none)
    int csv_every = 10;         ///< CHOSEN: write every 10th step to data.csv (100 Hz); metrics use every step
  } simulation;

  struct Arm {
    /// (51) lumped inertia parameters p [kg m^2], section IV.
    std::vector<double> p{10.0035, 7.7841, 3.4628, 5.1357, 20.3174, 55.7713};
  } arm;

  struct Initial {
    Eigen::Vector3d q{0.0675, -0.5738, 0.4536};  ///< q(0) [rad], section IV
    Eigen::Vector3d qd{0.0, 0.0, 0.0};           ///< w(0) = q'(0) [rad/s], section IV
  } initial;

  struct Uncertainty {
    double eta0 = 1.0;          ///< eta(0) of (54), section IV
    double eta_decay = 3.0;     ///< the -3 eta of (54) [1/s]
    double chi_q_gain = 0.5;    ///< the 0.5 q sin(t) of (55) [N m / rad]
    double chi_tau_gain = 0.2;  ///< the -0.2 sin(eta) tau of (55) [-]
    /// Apply chi to the plant (the paper: yes). false is a diagnostic run without the
    /// coupled uncertainty (eta is still integrated and recorded).
    bool apply_chi = true;
  } uncertainty;

  /// External disturbance d(t) of (4): NOT GIVEN in the paper. CHOSEN: smooth sinusoids of
  /// a few N m, different frequency per joint, sized against the torques the tracking
  /// needs (tens of N m on joint 1, a few on joint 3) so that it matters without
  /// dominating; d_i(t) = offset_i + amplitude_i sin(omega_i t + phase_i) [N m].
  struct Disturbance {
    Eigen::Vector3d offset{0.0, 0.0, 0.0};
    Eigen::Vector3d amplitude{2.0, 1.0, 0.5};
    Eigen::Vector3d omega{2.0, 1.5, 3.0};
    Eigen::Vector3d phase{0.0, 0.5, 1.0};
  } disturbance;

  /// Desired signal: "a time-varying signal" passed through a second-order pre-filter
  /// (xi = 0.9, omega_n = 3, section IV). The raw signal is NOT GIVEN. CHOSEN:
  /// y_r,i(t) = offset_i + amplitude_i sin(omega_i t + phase_i) [rad], amplitudes of a few
  /// tenths of a radian around the origin at periods of 4 - 12 s; the filter starts at
  /// rest at y_r(0), so y_d(0) = y_r(0) = offset + amplitude sin(phase) and the initial
  /// tracking error is q(0) - y_d(0).
  struct Reference {
    Eigen::Vector3d offset{0.0, 0.0, 0.0};
    Eigen::Vector3d amplitude{0.5, 0.4, 0.3};
    Eigen::Vector3d omega{0.5, 1.0, 1.5};
    Eigen::Vector3d phase{0.0, 0.0, 0.0};
    double xi = 0.9;       ///< pre-filter damping ratio, section IV
    double omega_n = 3.0;  ///< pre-filter natural frequency [rad/s], section IV
  } reference;

  struct Controller {
    double k0 = 3.0, k1 = 6.0, k2 = 6.0;  ///< (16), (24), section IV
    double Gamma_Theta = 3.0;             ///< (27), section IV
    double Gamma_vartheta = 2.0;          ///< (27), section IV
    double Gamma_D = 2.0;                 ///< (27), section IV
    double lambda_Theta = 0.2;            ///< (27), section IV
    double lambda_vartheta = 0.1;         ///< (27), section IV
    double lambda_D = 5.0;                ///< (27), section IV
    double gamma0 = 5.0;                  ///< the -5 r of (56), section IV [1/s]
    double Theta0 = 0.01;                 ///< Thetahat(0), every entry, section IV
    double vartheta0 = 1.5;               ///< varthetahat(0), section IV
    double D0 = 0.002;                    ///< Dhat(0), section IV
    double r0 = 2.0;                      ///< r(0) of (56), section IV
    /// (36) NOT GIVEN. CHOSEN 0.5 rad/s: near e2 = 0, phi_rho acts as an extra gain
    /// 16 rho / (Gamma_r eps_rho^2) = 6.4 rho on e2, a fraction of k2 = 6 for the rho ~ 0.1-1
    /// of the run; outside |e2_i| > 0.2554 eps_rho ~ 0.13 rad/s (Lemma 1) it saturates.
    double eps_rho = 0.5;
    /// (25) NOT GIVEN. CHOSEN 0.01: |g e2| for e2 ~ 0.01-0.1 rad/s is ~1e-3-1e-2, so phi_d is
    /// a smoothed unit vector over most of the run (the Lemma 2 residual D eps_d is small).
    double eps_d = 0.01;
    /// (26) NOT GIVEN. CHOSEN 0.1. Measured: after the transient the loop settles where
    /// |s| = |e2^T g varthetahat u_c| ~ eps_v / 2 whatever eps_v (median |s| over 1-5 s:
    /// 0.03, 0.005, 0.0006 for eps_v = 0.1, 0.01, 0.001; data.csv column s), so eps_v
    /// barely sets the accuracy (RMS ||e1|| after 1 s: 0.0160, 0.0150, 0.0150 rad), while a
    /// small eps_v makes (26) flip the torque's sign from step to step at dt = 1 ms (sign
    /// changes of tau_1 over 1-5 s: 1, 1, 371). 0.1 keeps the law smooth after the transient.
    double eps_v = 0.1;
    /// (29), (36) NOT GIVEN. CHOSEN 10: weights r in V and scales phi_rho (see eps_rho).
    double Gamma_r = 10.0;
  } controller;

  /// RBF basis of Phi(e2, x, r): NOT GIVEN. CHOSEN: 11 Gaussian nodes evenly spaced on the
  /// diagonal of the box that holds the run's signals (e2 in [-1, 1] rad/s, q in [-1, 1]
  /// rad, q' in [-1.5, 1.5] rad/s, r in [0, 2]), the common choice of this literature
  /// (centres c_j = v_j [1 ... 1]); width 2 so that neighbouring nodes overlap and a state
  /// anywhere in the box activates several of them (distance to the diagonal ~ 1-2).
  struct Rbf {
    int nodes = 11;
    double width = 2.0;
    Eigen::Vector3d e2_lower{-1.0, -1.0, -1.0}, e2_upper{1.0, 1.0, 1.0};
    Eigen::Vector3d q_lower{-1.0, -1.0, -1.0}, q_upper{1.0, 1.0, 1.0};
    Eigen::Vector3d qd_lower{-1.5, -1.5, -1.5}, qd_upper{1.5, 1.5, 1.5};
    double r_lower = 0.0, r_upper = 2.0;
  } rbf;

  struct Evaluation {
    /// Controllers run by default, all on the same reference, uncertainty and disturbance.
    std::vector<std::string> controllers{"nnac_cuc", "nnac", "ac"};
    double t_start = 1.0;  ///< metrics "after the first second" [s]
    /// CHOSEN [rad]: a run whose tracking-error norm exceeds this has diverged (the
    /// reference stays within ~0.6 rad of the origin; 5 rad means the arm has spun away).
    double max_error_norm = 5.0;
    /// CHOSEN [N m]: a control torque above this means the discrete loop has gone
    /// unstable (torques alternating in sign from step to step) even if the error is still
    /// bounded; the default run peaks at 2.8e3 N m in its first 0.1 s.
    double max_abs_torque = 1e5;
  } evaluation;

  // ---- conversions to the control/ structs ----
  [[nodiscard]] control::Arm3Model armModel() const {
    control::Arm3Model m;
    for (int i = 0; i < 6; ++i) m.p(i) = arm.p.at(static_cast<std::size_t>(i));
    return m;
  }
  [[nodiscard]] control::NnacParameters controllerParameters() const {
    const Controller& c = controller;
    control::NnacParameters p;
    p.k0 = c.k0;
    p.k1 = c.k1;
    p.k2 = c.k2;
    p.Gamma_Theta = c.Gamma_Theta;
    p.Gamma_vartheta = c.Gamma_vartheta;
    p.Gamma_D = c.Gamma_D;
    p.lambda_Theta = c.lambda_Theta;
    p.lambda_vartheta = c.lambda_vartheta;
    p.lambda_D = c.lambda_D;
    p.gamma0 = c.gamma0;
    p.eps_rho = c.eps_rho;
    p.eps_d = c.eps_d;
    p.eps_v = c.eps_v;
    p.Gamma_r = c.Gamma_r;
    p.Theta0 = c.Theta0;
    p.vartheta0 = c.vartheta0;
    p.D0 = c.D0;
    p.r0 = c.r0;
    return p;
  }
  [[nodiscard]] control::NnacRbfSpec rbfSpec() const {
    control::NnacRbfSpec s;
    s.nodes = rbf.nodes;
    s.width = rbf.width;
    s.e2_lower = rbf.e2_lower;
    s.e2_upper = rbf.e2_upper;
    s.q_lower = rbf.q_lower;
    s.q_upper = rbf.q_upper;
    s.qd_lower = rbf.qd_lower;
    s.qd_upper = rbf.qd_upper;
    s.r_lower = rbf.r_lower;
    s.r_upper = rbf.r_upper;
    return s;
  }
  [[nodiscard]] control::CouplingUncertaintyModel uncertaintyModel() const {
    return {uncertainty.eta_decay, uncertainty.chi_q_gain, uncertainty.chi_tau_gain};
  }
  [[nodiscard]] control::DisturbanceModel disturbanceModel() const {
    control::DisturbanceModel d;
    d.offset = disturbance.offset;
    d.amplitude = disturbance.amplitude;
    d.omega = disturbance.omega;
    d.phase = disturbance.phase;
    return d;
  }
  /// y_r(t) [rad].
  [[nodiscard]] Eigen::Vector3d rawReference(double t) const {
    Eigen::Vector3d y;
    for (int i = 0; i < 3; ++i) {
      y(i) = reference.offset(i) + reference.amplitude(i) * std::sin(reference.omega(i) * t + reference.phase(i));
    }
    return y;
  }

  /// What one arm3_coupled binary run keeps in memory per step (docs/reliability.md): the
  /// running controller's series t, e1, tau (7 doubles, Arm3RunResult) and e2, chi, d (9,
  /// for the metrics), the temporaries of its metrics (at most 8 doubles: norms, squared
  /// columns, the effort after t_start); and every finished controller's t, e1, tau (7),
  /// which the binary keeps until comparison.json is written.
  static constexpr double kBytesPerStepRunning = (7 + 9 + 8) * sizeof(double);
  static constexpr double kBytesPerStepFinished = 7 * sizeof(double);
  /// Largest RBF network (rbf.nodes). CHOSEN: 100 times the default 11 nodes, rounded: the
  /// cost of a step grows linearly with the nodes, and summary.json lists every node's
  /// weights.
  static constexpr int kMaxRbfNodes = 1000;

  /// [bytes] the estimate above for this config (in double: inf for an absurd t_end / dt).
  [[nodiscard]] double estimatedMemoryBytes() const {
    const double n = static_cast<double>(evaluation.controllers.size());
    return samplesOf(simulation.t_end, simulation.dt) *
           (kBytesPerStepRunning + std::max(0.0, n - 1.0) * kBytesPerStepFinished);
  }

  /// Checks every number for range and finiteness, the strings, and the memory the run
  /// would keep (kRunMemoryLimitBytes); @throws ConfigError naming the key.
  void validate() const {
    auto finite = [](double v, const std::string& key) { require(std::isfinite(v), key, "be finite", v); };
    auto positive = [](double v, const std::string& key) {
      require(std::isfinite(v) && v > 0.0, key, "be positive and finite", v);
    };
    auto finite3 = [&](const Eigen::Vector3d& v, const std::string& key) {
      for (int i = 0; i < 3; ++i) finite(v(i), key + "[" + std::to_string(i) + "]");
    };
    const auto& s = simulation;
    require(std::isfinite(s.dt) && s.dt > 0.0 && s.dt <= 0.01, "simulation.dt", "be in (0, 0.01] s", s.dt);
    require(std::isfinite(s.t_end) && s.t_end > 0.0 && s.t_end <= 1e5, "simulation.t_end", "be in (0, 1e5] s",
            s.t_end);
    require(s.t_end >= s.dt, "simulation.t_end", "be at least one step dt", s.t_end);
    const double steps = s.t_end / s.dt;
    require(std::abs(steps - std::round(steps)) <= 1e-9 * steps, "simulation.t_end", "be a whole number of steps dt",
            s.t_end);
    finite3(s.gravity, "simulation.gravity");
    // The joint axes are vertical (checked on the URDF) and (51) has no gravity term: a
    // gravity with a horizontal part would do work the model does not know about.
    require(s.gravity(0) == 0.0 && s.gravity(1) == 0.0, "simulation.gravity",
            "be vertical, [0, 0, g_z] (the joint axes are z and (51) has no gravity term); its x or y",
            s.gravity(0) != 0.0 ? s.gravity(0) : s.gravity(1));
    if (s.urdf.empty()) throw ConfigError("config: 'simulation.urdf' must name a URDF file");
    require(std::isfinite(s.effort_limit) && s.effort_limit >= 0.0, "simulation.effort_limit",
            "be >= 0 and finite (0 = none)", s.effort_limit);
    require(s.csv_every >= 1, "simulation.csv_every", "be >= 1", s.csv_every);
    require(arm.p.size() == 6, "arm.p", "have 6 entries", static_cast<double>(arm.p.size()));
    for (std::size_t i = 0; i < arm.p.size(); ++i) finite(arm.p[i], "arm.p[" + std::to_string(i) + "]");
    finite3(initial.q, "initial.q");
    finite3(initial.qd, "initial.qd");
    finite(uncertainty.eta0, "uncertainty.eta0");
    positive(uncertainty.eta_decay, "uncertainty.eta_decay");
    finite(uncertainty.chi_q_gain, "uncertainty.chi_q_gain");
    require(std::isfinite(uncertainty.chi_tau_gain) && std::abs(uncertainty.chi_tau_gain) < 1.0,
            "uncertainty.chi_tau_gain", "be in (-1, 1) (Assumption 1)", uncertainty.chi_tau_gain);
    finite3(disturbance.offset, "disturbance.offset");
    finite3(disturbance.amplitude, "disturbance.amplitude");
    finite3(disturbance.omega, "disturbance.omega");
    finite3(disturbance.phase, "disturbance.phase");
    finite3(reference.offset, "reference.offset");
    finite3(reference.amplitude, "reference.amplitude");
    finite3(reference.omega, "reference.omega");
    finite3(reference.phase, "reference.phase");
    positive(reference.xi, "reference.xi");
    positive(reference.omega_n, "reference.omega_n");
    // Every gain, whichever controllers run (a baseline ignores some of them).
    const auto& k = controller;
    const std::pair<const char*, double> gains[] = {
        {"k0", k.k0},         {"k1", k.k1},           {"k2", k.k2},           {"Gamma_Theta", k.Gamma_Theta},
        {"Gamma_vartheta", k.Gamma_vartheta},          {"Gamma_D", k.Gamma_D}, {"lambda_Theta", k.lambda_Theta},
        {"lambda_vartheta", k.lambda_vartheta},        {"lambda_D", k.lambda_D}, {"gamma0", k.gamma0},
        {"eps_rho", k.eps_rho}, {"eps_d", k.eps_d},   {"eps_v", k.eps_v},     {"Gamma_r", k.Gamma_r}};
    for (const auto& [name, value] : gains) positive(value, std::string("controller.") + name);
    finite(k.Theta0, "controller.Theta0");
    finite(k.vartheta0, "controller.vartheta0");
    finite(k.D0, "controller.D0");
    require(std::isfinite(k.r0) && k.r0 >= 0.0, "controller.r0", "be >= 0 and finite (r(t) >= 0, (15))", k.r0);
    require(rbf.nodes >= 1 && rbf.nodes <= kMaxRbfNodes, "rbf.nodes", "be in [1, 1000]", rbf.nodes);
    positive(rbf.width, "rbf.width");
    const std::pair<const char*, std::pair<const Eigen::Vector3d*, const Eigen::Vector3d*>> boxes[] = {
        {"e2", {&rbf.e2_lower, &rbf.e2_upper}}, {"q", {&rbf.q_lower, &rbf.q_upper}}, {"qd", {&rbf.qd_lower, &rbf.qd_upper}}};
    for (const auto& [name, box] : boxes) {
      finite3(*box.first, std::string("rbf.") + name + "_lower");
      finite3(*box.second, std::string("rbf.") + name + "_upper");
    }
    finite(rbf.r_lower, "rbf.r_lower");
    finite(rbf.r_upper, "rbf.r_upper");
    require(std::isfinite(evaluation.t_start) && evaluation.t_start >= 0.0 && evaluation.t_start < simulation.t_end,
            "evaluation.t_start", "be in [0, t_end)", evaluation.t_start);
    positive(evaluation.max_error_norm, "evaluation.max_error_norm");
    positive(evaluation.max_abs_torque, "evaluation.max_abs_torque");
    require(!evaluation.controllers.empty(), "evaluation.controllers", "name at least one controller", 0.0);
    for (std::size_t i = 0; i < evaluation.controllers.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (evaluation.controllers[i] == evaluation.controllers[j])
          throw ConfigError("config: 'evaluation.controllers': '" + evaluation.controllers[i] +
                            "' appears twice (each controller writes its own folder)");
    // The control/ structs check the rest and name the field; prefix the config section.
    try {
      control::validateArm3Model(armModel());
      control::validateCouplingUncertaintyModel(uncertaintyModel());
      control::validateDisturbanceModel(disturbanceModel());
      for (const std::string& name : evaluation.controllers) {
        (void)control::makeNnacModel(control::parseArm3ControllerKind(name), armModel(), controllerParameters(),
                                     rbfSpec());
      }
    } catch (const std::invalid_argument& e) {
      throw ConfigError(std::string("arm3_coupled config: ") + e.what());
    }
    const double n = static_cast<double>(evaluation.controllers.size());
    char why[256];
    std::snprintf(why, sizeof why, "%.6g samples (t_end / dt + 1) x (%g bytes for the running controller + %g x %g "
                  "bytes kept of the finished ones)", samplesOf(s.t_end, s.dt), kBytesPerStepRunning,
                  std::max(0.0, n - 1.0), kBytesPerStepFinished);
    requireWithinMemoryLimit(estimatedMemoryBytes(),
                             keyValue("simulation.t_end", s.t_end) + " with " + keyValue("simulation.dt", s.dt), why,
                             "shorten simulation.t_end, lengthen simulation.dt or run one controller at a time "
                             "(--controller)");
  }
};

// ---- JSON ----

namespace arm3_json {

inline Json vec(const Eigen::Vector3d& v) { return Json::array({v(0), v(1), v(2)}); }

/// Reads j[key] (section `where`) into v. @throws ConfigError naming "where.key".
inline void readVec(const Json& j, const char* where, const char* key, Eigen::Vector3d& v) {
  if (!j.contains(key)) return;
  const Json& a = j.at(key);
  const std::string name = std::string(where) + "." + key;
  if (!a.is_array() || a.size() != 3) throw ConfigError("config: '" + name + "' must be an array of 3 numbers");
  for (int i = 0; i < 3; ++i) {
    if (!a[static_cast<std::size_t>(i)].is_number()) {
      throw ConfigError("config: '" + name + "' must be an array of 3 numbers");
    }
    v(i) = a[static_cast<std::size_t>(i)].get<double>();
  }
}

template <class T>
void read(const Json& j, const char* key, T& value) {
  if (j.contains(key)) value = j.at(key).get<T>();
}

}  // namespace arm3_json

inline void to_json(Json& j, const Arm3CoupledConfig& c) {
  using arm3_json::vec;
  const auto& s = c.simulation;
  const auto& u = c.uncertainty;
  const auto& d = c.disturbance;
  const auto& r = c.reference;
  const auto& k = c.controller;
  const auto& b = c.rbf;
  const auto& e = c.evaluation;
  j = Json::object();
  j["simulation"] = {{"t_end", s.t_end},         {"dt", s.dt},
                     {"gravity", vec(s.gravity)}, {"urdf", s.urdf},
                     {"effort_limit", s.effort_limit}, {"csv_every", s.csv_every}};
  j["arm"] = {{"p", c.arm.p}};
  j["initial"] = {{"q", vec(c.initial.q)}, {"qd", vec(c.initial.qd)}};
  j["uncertainty"] = {{"eta0", u.eta0}, {"eta_decay", u.eta_decay}, {"chi_q_gain", u.chi_q_gain},
                      {"chi_tau_gain", u.chi_tau_gain}, {"apply_chi", u.apply_chi}};
  j["disturbance"] = {{"offset", vec(d.offset)}, {"amplitude", vec(d.amplitude)}, {"omega", vec(d.omega)},
                      {"phase", vec(d.phase)}};
  j["reference"] = {{"offset", vec(r.offset)}, {"amplitude", vec(r.amplitude)}, {"omega", vec(r.omega)},
                    {"phase", vec(r.phase)},   {"xi", r.xi},                  {"omega_n", r.omega_n}};
  j["controller"] = {{"k0", k.k0},
                     {"k1", k.k1},
                     {"k2", k.k2},
                     {"Gamma_Theta", k.Gamma_Theta},
                     {"Gamma_vartheta", k.Gamma_vartheta},
                     {"Gamma_D", k.Gamma_D},
                     {"lambda_Theta", k.lambda_Theta},
                     {"lambda_vartheta", k.lambda_vartheta},
                     {"lambda_D", k.lambda_D},
                     {"gamma0", k.gamma0},
                     {"Theta0", k.Theta0},
                     {"vartheta0", k.vartheta0},
                     {"D0", k.D0},
                     {"r0", k.r0},
                     {"eps_rho", k.eps_rho},
                     {"eps_d", k.eps_d},
                     {"eps_v", k.eps_v},
                     {"Gamma_r", k.Gamma_r}};
  j["rbf"] = {{"nodes", b.nodes},
              {"width", b.width},
              {"e2_lower", vec(b.e2_lower)},
              {"e2_upper", vec(b.e2_upper)},
              {"q_lower", vec(b.q_lower)},
              {"q_upper", vec(b.q_upper)},
              {"qd_lower", vec(b.qd_lower)},
              {"qd_upper", vec(b.qd_upper)},
              {"r_lower", b.r_lower},
              {"r_upper", b.r_upper}};
  j["evaluation"] = {{"controllers", e.controllers}, {"t_start", e.t_start}, {"max_error_norm", e.max_error_norm},
                     {"max_abs_torque", e.max_abs_torque}};
}

inline void from_json(const Json& j, Arm3CoupledConfig& c) {
  using arm3_json::read;
  using arm3_json::readVec;
  const Json empty = Json::object();
  auto section = [&](const char* name) -> const Json& { return j.contains(name) ? j.at(name) : empty; };
  const Json& s = section("simulation");
  read(s, "t_end", c.simulation.t_end);
  read(s, "dt", c.simulation.dt);
  readVec(s, "simulation", "gravity", c.simulation.gravity);
  read(s, "urdf", c.simulation.urdf);
  read(s, "effort_limit", c.simulation.effort_limit);
  read(s, "csv_every", c.simulation.csv_every);
  read(section("arm"), "p", c.arm.p);
  readVec(section("initial"), "initial", "q", c.initial.q);
  readVec(section("initial"), "initial", "qd", c.initial.qd);
  const Json& u = section("uncertainty");
  read(u, "eta0", c.uncertainty.eta0);
  read(u, "eta_decay", c.uncertainty.eta_decay);
  read(u, "chi_q_gain", c.uncertainty.chi_q_gain);
  read(u, "chi_tau_gain", c.uncertainty.chi_tau_gain);
  read(u, "apply_chi", c.uncertainty.apply_chi);
  const Json& d = section("disturbance");
  readVec(d, "disturbance", "offset", c.disturbance.offset);
  readVec(d, "disturbance", "amplitude", c.disturbance.amplitude);
  readVec(d, "disturbance", "omega", c.disturbance.omega);
  readVec(d, "disturbance", "phase", c.disturbance.phase);
  const Json& r = section("reference");
  readVec(r, "reference", "offset", c.reference.offset);
  readVec(r, "reference", "amplitude", c.reference.amplitude);
  readVec(r, "reference", "omega", c.reference.omega);
  readVec(r, "reference", "phase", c.reference.phase);
  read(r, "xi", c.reference.xi);
  read(r, "omega_n", c.reference.omega_n);
  const Json& k = section("controller");
  read(k, "k0", c.controller.k0);
  read(k, "k1", c.controller.k1);
  read(k, "k2", c.controller.k2);
  read(k, "Gamma_Theta", c.controller.Gamma_Theta);
  read(k, "Gamma_vartheta", c.controller.Gamma_vartheta);
  read(k, "Gamma_D", c.controller.Gamma_D);
  read(k, "lambda_Theta", c.controller.lambda_Theta);
  read(k, "lambda_vartheta", c.controller.lambda_vartheta);
  read(k, "lambda_D", c.controller.lambda_D);
  read(k, "gamma0", c.controller.gamma0);
  read(k, "Theta0", c.controller.Theta0);
  read(k, "vartheta0", c.controller.vartheta0);
  read(k, "D0", c.controller.D0);
  read(k, "r0", c.controller.r0);
  read(k, "eps_rho", c.controller.eps_rho);
  read(k, "eps_d", c.controller.eps_d);
  read(k, "eps_v", c.controller.eps_v);
  read(k, "Gamma_r", c.controller.Gamma_r);
  const Json& b = section("rbf");
  read(b, "nodes", c.rbf.nodes);
  read(b, "width", c.rbf.width);
  readVec(b, "rbf", "e2_lower", c.rbf.e2_lower);
  readVec(b, "rbf", "e2_upper", c.rbf.e2_upper);
  readVec(b, "rbf", "q_lower", c.rbf.q_lower);
  readVec(b, "rbf", "q_upper", c.rbf.q_upper);
  readVec(b, "rbf", "qd_lower", c.rbf.qd_lower);
  readVec(b, "rbf", "qd_upper", c.rbf.qd_upper);
  read(b, "r_lower", c.rbf.r_lower);
  read(b, "r_upper", c.rbf.r_upper);
  const Json& e = section("evaluation");
  read(e, "controllers", c.evaluation.controllers);
  read(e, "t_start", c.evaluation.t_start);
  read(e, "max_error_norm", c.evaluation.max_error_norm);
  read(e, "max_abs_torque", c.evaluation.max_abs_torque);
}

}  // namespace fbsim::scenario
