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
#include "scenarios/common/config_archive.hpp"
#include "scenarios/common/memory_limit.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace fbsim::scenario {

/// The gains of section IV (and the CHOSEN ones it does not give), as the controller's own
/// parameter struct (control/nnac_controller.hpp); the config holds it directly.
inline control::NnacParameters arm3PaperGains() {
  control::NnacParameters c;
  c.k0 = 3.0, c.k1 = 6.0, c.k2 = 6.0;  // GIVEN: (16), (24), section IV
  c.Gamma_Theta = 3.0;             // GIVEN: (27), section IV
  c.Gamma_vartheta = 2.0;          // GIVEN: (27), section IV
  c.Gamma_D = 2.0;                 // GIVEN: (27), section IV
  c.lambda_Theta = 0.2;            // GIVEN: (27), section IV
  c.lambda_vartheta = 0.1;         // GIVEN: (27), section IV
  c.lambda_D = 5.0;                // GIVEN: (27), section IV
  c.gamma0 = 5.0;                  // GIVEN: the -5 r of (56), section IV [1/s]
  c.Theta0 = 0.01;                 // GIVEN: Thetahat(0), every entry, section IV
  c.vartheta0 = 1.5;               // GIVEN: varthetahat(0), section IV
  c.D0 = 0.002;                    // GIVEN: Dhat(0), section IV
  c.r0 = 2.0;                      // GIVEN: r(0) of (56), section IV
  // (36) NOT GIVEN. CHOSEN 0.5 rad/s: near e2 = 0, phi_rho acts as an extra gain
  // 16 rho / (Gamma_r eps_rho^2) = 6.4 rho on e2, a fraction of k2 = 6 for the rho ~ 0.1-1
  // of the run; outside |e2_i| > 0.2554 eps_rho ~ 0.13 rad/s (Lemma 1) it saturates.
  c.eps_rho = 0.5;
  // (25) NOT GIVEN. CHOSEN 0.01: |g e2| for e2 ~ 0.01-0.1 rad/s is ~1e-3-1e-2, so phi_d is
  // a smoothed unit vector over most of the run (the Lemma 2 residual D eps_d is small).
  c.eps_d = 0.01;
  // (26) NOT GIVEN. CHOSEN 0.1. Measured: after the transient the loop settles where
  // |s| = |e2^T g varthetahat u_c| ~ eps_v / 2 whatever eps_v (median |s| over 1-5 s:
  // 0.03, 0.005, 0.0006 for eps_v = 0.1, 0.01, 0.001; data.csv column s), so eps_v
  // barely sets the accuracy (RMS ||e1|| after 1 s: 0.0160, 0.0150, 0.0150 rad), while a
  // small eps_v makes (26) flip the torque's sign from step to step at dt = 1 ms (sign
  // changes of tau_1 over 1-5 s: 1, 1, 371). 0.1 keeps the law smooth after the transient.
  c.eps_v = 0.1;
  // (29), (36) NOT GIVEN. CHOSEN 10: weights r in V and scales phi_rho (see eps_rho).
  c.Gamma_r = 10.0;
  return c;
}

/// RBF basis of Phi(e2, x, r): NOT GIVEN. CHOSEN: 11 Gaussian nodes evenly spaced on the
/// diagonal of the box that holds the run's signals (e2 in [-1, 1] rad/s, q in [-1, 1]
/// rad, q' in [-1.5, 1.5] rad/s, r in [0, 2]), the common choice of this literature
/// (centres c_j = v_j [1 ... 1]); width 2 so that neighbouring nodes overlap and a state
/// anywhere in the box activates several of them (distance to the diagonal ~ 1-2).
inline control::NnacRbfSpec arm3ChosenRbf() {
  control::NnacRbfSpec r;
  r.nodes = 11;      // CHOSEN (above)
  r.width = 2.0;     // CHOSEN (above)
  r.e2_lower = Eigen::Vector3d(-1.0, -1.0, -1.0), r.e2_upper = Eigen::Vector3d(1.0, 1.0, 1.0);    // CHOSEN [rad/s]
  r.q_lower = Eigen::Vector3d(-1.0, -1.0, -1.0), r.q_upper = Eigen::Vector3d(1.0, 1.0, 1.0);      // CHOSEN [rad]
  r.qd_lower = Eigen::Vector3d(-1.5, -1.5, -1.5), r.qd_upper = Eigen::Vector3d(1.5, 1.5, 1.5);    // CHOSEN [rad/s]
  r.r_lower = 0.0, r.r_upper = 2.0;  // CHOSEN
  return r;
}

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
    template <class A>
    void serialize(A& a) {
      a.visit("t_end", t_end, control::spec::inRange(0.0, 1e5, "be in (0, 1e5] s", true));
      a.visit("dt", dt, control::spec::inRange(0.0, 0.01, "be in (0, 0.01] s", true));
      a.visit("gravity", gravity, control::spec::finite());
      a.visit("urdf", urdf);
      a.visit("effort_limit", effort_limit, control::spec::nonNegative("be >= 0 and finite (0 = none)"));
      a.visit("csv_every", csv_every, control::spec::atLeast(1, "be >= 1"));
    }
  } simulation;

  struct Arm {
    /// (51) lumped inertia parameters p [kg m^2], section IV.
    std::vector<double> p{10.0035, 7.7841, 3.4628, 5.1357, 20.3174, 55.7713};
    template <class A>
    void serialize(A& a) {
      a.visit("p", p, control::spec::finite());
    }
  } arm;

  struct Initial {
    Eigen::Vector3d q{0.0675, -0.5738, 0.4536};  ///< q(0) [rad], section IV
    Eigen::Vector3d qd{0.0, 0.0, 0.0};           ///< w(0) = q'(0) [rad/s], section IV
    template <class A>
    void serialize(A& a) {
      a.visit("q", q, control::spec::finite());
      a.visit("qd", qd, control::spec::finite());
    }
  } initial;

  struct Uncertainty {
    double eta0 = 1.0;          ///< eta(0) of (54), section IV
    double eta_decay = 3.0;     ///< the -3 eta of (54) [1/s]
    double chi_q_gain = 0.5;    ///< the 0.5 q sin(t) of (55) [N m / rad]
    double chi_tau_gain = 0.2;  ///< the -0.2 sin(eta) tau of (55) [-]
    /// Apply chi to the plant (the paper: yes). false is a diagnostic run without the
    /// coupled uncertainty (eta is still integrated and recorded).
    bool apply_chi = true;
    template <class A>
    void serialize(A& a) {
      a.visit("eta0", eta0, control::spec::finite());
      a.visit("eta_decay", eta_decay, control::spec::positive());
      a.visit("chi_q_gain", chi_q_gain, control::spec::finite());
      a.visit("chi_tau_gain", chi_tau_gain, control::spec::inRange(-1.0, 1.0, "be in (-1, 1) (Assumption 1)", true, true));
      a.visit("apply_chi", apply_chi);
    }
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
    template <class A>
    void serialize(A& a) {
      a.visit("offset", offset, control::spec::finite());
      a.visit("amplitude", amplitude, control::spec::finite());
      a.visit("omega", omega, control::spec::finite());
      a.visit("phase", phase, control::spec::finite());
    }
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
    template <class A>
    void serialize(A& a) {
      a.visit("offset", offset, control::spec::finite());
      a.visit("amplitude", amplitude, control::spec::finite());
      a.visit("omega", omega, control::spec::finite());
      a.visit("phase", phase, control::spec::finite());
      a.visit("xi", xi, control::spec::positive());
      a.visit("omega_n", omega_n, control::spec::positive());
    }
  } reference;

  /// Gains of (16), (24)-(29), (36), (56): the controller's parameters (arm3PaperGains()).
  control::NnacParameters controller = arm3PaperGains();

  /// The RBF network's basis (arm3ChosenRbf()).
  control::NnacRbfSpec rbf = arm3ChosenRbf();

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
    template <class A>
    void serialize(A& a) {
      a.visit("controllers", controllers);
      a.visit("t_start", t_start);  // in [0, t_end): validate()
      a.visit("max_error_norm", max_error_norm, control::spec::positive());
      a.visit("max_abs_torque", max_abs_torque, control::spec::positive());
    }
  } evaluation;

  /// The config keys, in the order they are written (control/model/serialize.hpp).
  template <class A>
  void serialize(A& a) {
    a.visit("simulation", simulation);
    a.visit("arm", arm);
    a.visit("initial", initial);
    a.visit("uncertainty", uncertainty);
    a.visit("disturbance", disturbance);
    a.visit("reference", reference);
    a.visit("controller", controller);
    a.visit("rbf", rbf);
    a.visit("evaluation", evaluation);
  }

  // ---- conversions to the control/ structs ----
  [[nodiscard]] control::Arm3Model armModel() const {
    control::Arm3Model m;
    for (int i = 0; i < 6; ++i) m.p(i) = arm.p.at(static_cast<std::size_t>(i));
    return m;
  }
  [[nodiscard]] const control::NnacParameters& controllerParameters() const { return controller; }
  [[nodiscard]] const control::NnacRbfSpec& rbfSpec() const { return rbf; }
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
    // Every field's range and finiteness, as declared in serialize() (the key named).
    checkSpecs(*this);
    const auto& s = simulation;
    require(s.t_end >= s.dt, "simulation.t_end", "be at least one step dt", s.t_end);
    const double steps = s.t_end / s.dt;
    require(std::abs(steps - std::round(steps)) <= 1e-9 * steps, "simulation.t_end", "be a whole number of steps dt",
            s.t_end);
    // The joint axes are vertical (checked on the URDF) and (51) has no gravity term: a
    // gravity with a horizontal part would do work the model does not know about.
    require(s.gravity(0) == 0.0 && s.gravity(1) == 0.0, "simulation.gravity",
            "be vertical, [0, 0, g_z] (the joint axes are z and (51) has no gravity term); its x or y",
            s.gravity(0) != 0.0 ? s.gravity(0) : s.gravity(1));
    if (s.urdf.empty()) throw ConfigError("config: 'simulation.urdf' must name a URDF file");
    require(arm.p.size() == 6, "arm.p", "have 6 entries", static_cast<double>(arm.p.size()));
    require(std::isfinite(evaluation.t_start) && evaluation.t_start >= 0.0 && evaluation.t_start < simulation.t_end,
            "evaluation.t_start", "be in [0, t_end)", evaluation.t_start);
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

// ---- JSON: the one mechanism (scenarios/common/config_archive.hpp) ----

inline void to_json(Json& j, const Arm3CoupledConfig& c) { j = toConfigJson(c); }
/// Only the keys present change; @throws ConfigError naming the key.
inline void from_json(const Json& j, Arm3CoupledConfig& c) { readConfig(j, c, "config"); }

}  // namespace fbsim::scenario
