#pragma once
// Configuration of the arm2_delay scenario (paper 000: Ren, Sun & Fu 2014, "Energy-based
// L2-disturbance attenuation control for robot manipulator with uncertainties and input
// delay", section 5). Every number the paper gives is a default here, with the equation it
// feeds; every number the paper does not give is chosen here, with the reason. This is the
// one place these numbers live: the URDF (assets/arm2/arm2.urdf) carries the same arm
// parameters, and the scenario refuses to run when the two disagree.

#include "control/arm2_l2_controller.hpp"
#include "control/model/arm2_model.hpp"
#include "scenarios/common/config.hpp"
#include "scenarios/common/config_archive.hpp"
#include "scenarios/common/memory_limit.hpp"

#include <array>
#include <cmath>
#include <set>
#include <sstream>
#include <utility>
#include <string>
#include <vector>

namespace fbsim::scenario::arm2 {

/// Link parameters known to the controller (5.1), the model layer's control::Arm2Model.
/// The paper uses "the same as in [7]" (Ge & Harris 1998) without printing them. CHOSEN:
/// uniform slender rods, the upper arm longer and heavier than the forearm (2 kg, 1 m and
/// 1 kg, 0.8 m), the scale of [7]'s two-link examples. lc1 != lc2 on purpose, so that the
/// paper's misprint (lc2 for lc1 in m4bar and G0) would show (a 2 N m gravity error). The
/// disturbance [8, 6] N m of section 5 is then about 25% of the shoulder's gravity torque
/// with the arm horizontal.
inline control::Arm2Model defaultArm2Model() {
  control::Arm2Model m;
  m.m1 = 2.0;                     // [kg]  link 1 mass                               (5.1) m1bar, m4bar
  m.m2 = 1.0;                     // [kg]  link 2 mass                               (5.1) m1bar..m5bar
  m.l1 = 1.0;                     // [m]   link 1 length                             (5.1), (5.4)
  m.l2 = 0.8;                     // [m]   link 2 length (to the payload)            (5.1), (5.4)
  m.lc1 = 0.5;                    // [m]   joint 1 to link 1's centre of mass (l1/2)  (5.1) m1bar, m4bar
  m.lc2 = 0.4;                    // [m]   joint 2 to link 2's centre of mass (l2/2)  (5.1) m2bar, m3bar, m5bar
  m.I1 = 2.0 * 1.0 * 1.0 / 12.0;  // [kg m^2] m1 l1^2/12 about the centre of mass (5.1) m1bar
  m.I2 = 1.0 * 0.8 * 0.8 / 12.0;  // [kg m^2] m2 l2^2/12                          (5.1) m2bar
  m.g = 9.81;                     // [m/s^2] also the Bullet world's gravity (-z)    (5.1) G, (5.3), (5.4)
  return m;
}

/// The simulated arm (Bullet). Its payload is the unknown theta = m_p of (5.2).
struct PlantConfig {
  std::string urdf = "arm2/arm2.urdf";  ///< relative to the assets folder, or absolute
  /// [kg] TRUE payload m_p, applied to the URDF's payload link; the controller does not
  /// see it. CHOSEN: half a link mass (the paper does not print its value). Must be > 0
  /// (Bullet needs positive link masses).
  double payload_mass = 0.5;
  /// [N m] actuator saturation |tau_i| <= effort_limit; 0 = none. The paper has none.
  double effort_limit = 0.0;

  template <class A>
  void serialize(A& a) {
    a.visit("urdf", urdf);
    a.visit("payload_mass", payload_mass, control::spec::inRange(0.0, 1e300, "be positive and finite (Bullet needs a positive link mass)", true, false));
    a.visit("effort_limit", effort_limit, control::spec::nonNegative("be >= 0 and finite (0 = no saturation)"));
  }
};

/// The law and gains of (5.6)-(5.9) and (4.7), the controller's control::Arm2L2Params
/// (its serialize() names the keys). None is printed in the paper; all are CHOSEN here.
/// delay, dt, theta_oracle and qdot_initial are not config keys: toArm2L2Params sets them
/// for each case.
inline control::Arm2L2Params defaultArm2L2Params() {
  control::Arm2L2Params p;
  // "full" = (5.9), tau = tau_pre + u with u of (4.7); "pre_feedback" = (5.10) as printed
  // (no u). Default: the full L2 controller, the law whose dissipation inequality (4.11)
  // the paper proves.
  p.law = control::Arm2L2Law::Full;
  // dH/dX inside u needs theta (in M and in dH/dthetahat): "estimate" = certainty
  // equivalence (implementable, default); "oracle" = the true payload (diagnostic only).
  p.gradient_theta = control::Arm2GradientTheta::Estimate;
  p.q0 = Eigen::Vector2d(1.57, 0.0);  // [rad] target q^0, GIVEN in section 5     (2.6)
  // Lambda = diag [N m/rad]                                                          (2.6), (5.7)
  // CHOSEN: stiffness well above the gravity stiffness a wrong payload estimate leaves
  // at the upright target, g (l1 + l2) |thetahat - m_p| ~ 9 N m/rad for a 0.5 kg error,
  // so the upright equilibrium stays stable whatever thetahat does; with the inertia at the
  // target the undamped modes are 4.4 and 22 rad/s, slow against dt = 1 ms.
  p.lambda = Eigen::Vector2d(100.0, 50.0);
  // K_D = diag(k_d1, k_d2), the damping on the DELAYED rate q'(t-h) [N m s/rad]          (5.7)
  // CHOSEN: half of K_D1, so that the undelayed damping dominates the delayed one
  // (for x'' + a x' + b x'(t-h) + k x = 0 the loop is stable for every delay when a > |b|);
  // with the full law u adds K_D + h'h/2 more undelayed damping (Q_p = K_D below).
  p.k_d = Eigen::Vector2d(10.0, 5.0);
  // K_D1 = diag(k_d11, k_d22), damping on the current rate q'(t) [N m s/rad]           (5.7)
  // CHOSEN: about critical damping of the stiffness Lambda together with K_D.
  p.k_d1 = Eigen::Vector2d(20.0, 10.0);
  // Gamma0 = lambda3 [J/kg^2], adaptation gain 1/Gamma0 in (5.6), weight in H (5.5).
  // CHOSEN: the law integrates to thetahat ~ thetahat(0) - (g/Gamma0) (rise of the tip),
  // so Gamma0 = 10 moves the estimate by ~0.5 kg per metre of tip rise, the payload's scale.
  p.gamma0 = 10.0;
  // Q of (4.7)/(4.8), 5x5 symmetric positive definite over X = [q1 q2 p1 p2 thetahat].
  // CHOSEN: diag(1, 1, k_d1, k_d2, 1). The momentum block Q_p = K_D minimises the damping u
  // must inject, Q_p + K_D Q_p^-1 K_D >= 2 K_D with equality at Q_p = K_D (Lemma 4.1); the
  // q and thetahat entries only weight the history term of V (4.8) and are set to 1.
  p.Q.setZero();
  p.Q.diagonal() << 1.0, 1.0, 10.0, 5.0, 1.0;
  // h(X) of (4.1), constant 2x2 full rank: z = h q'. CHOSEN: identity, the penalty output
  // is the joint rate itself [rad/s].
  p.h.setIdentity();
  // Attenuation level gamma of Theorem 4.1. CHOSEN: 4, the smallest round value with
  // gamma^2 = 16 > max(k_d1, k_d2) = 10 (section 5); it also satisfies (4.6) read with R's
  // momentum block K_D1: min(k_d11, k_d22) = 10 >= 1/(2 gamma^2).
  p.gamma = 4.0;
  // [kg] initial function phi(t) = thetahat(t) on [-h, 0] (5.7). CHOSEN: 0, no prior
  // knowledge of the payload.
  p.thetahat_initial = 0.0;
  return p;
}

/// Square disturbance w added to the joint torques, GIVEN in section 5.
struct DisturbanceConfig {
  std::array<double, 2> amplitude{8.0, 6.0};  ///< [N m]                               (5.1) w
  double t_on = 1.0;   ///< [s] on for t_on <= t < t_off (steps k with t_on <= k dt < t_off)
  double t_off = 1.5;  ///< [s]

  template <class A>
  void serialize(A& a) {
    a.visit("amplitude", amplitude, control::spec::finite());
    a.visit("t_on", t_on, control::spec::nonNegative());
    a.visit("t_off", t_off);  // >= t_on: validateArm2DelayConfig
  }
};

/// One run: delay h and initial state X0 = [q1, q2, q1', q2'] (GIVEN in section 5).
/// Before t = 0 the arm is taken at rest at X0's position (initial function for q'(t-h)
/// is zero), which matches the paper's X0 with zero rates.
struct CaseConfig {
  std::string name;                ///< output sub-folder; [A-Za-z0-9_.-]+, unique
  double delay = 0.5;              ///< [s] h of (2.2), >= 0
  std::array<double, 4> x0{1.57, 0.0, 0.0, 0.0};  ///< [rad, rad, rad/s, rad/s]

  template <class A>
  void serialize(A& a) {
    a.visit("name", name);  // [A-Za-z0-9_.-]+, unique: validateArm2DelayConfig
    a.visit("delay", delay, control::spec::nonNegative("be >= 0 s and finite"));
    a.visit("x0", x0, control::spec::finite());
  }
};

struct MetricsConfig {
  /// [rad] settling band on max_i |q_i - q0_i|. CHOSEN: 0.01 rad (0.57 deg).
  double settling_band = 0.01;
  /// [rad] a run whose max_i |q_i - q0_i| exceeds this is stopped as diverged. CHOSEN: 3 rad
  /// (six times the largest initial error of section 5; the arm would be hanging down).
  double divergence_bound = 3.0;
  /// [s] "thetahat has converged" when it changes by less than thetahat_tolerance over the
  /// last thetahat_window seconds. CHOSEN: 1 s and 1e-3 kg.
  double thetahat_window = 1.0;
  double thetahat_tolerance = 1e-3;

  template <class A>
  void serialize(A& a) {
    a.visit("settling_band", settling_band, control::spec::inRange(0.0, 1e300, "be positive and finite [rad]", true));
    a.visit("divergence_bound", divergence_bound, control::spec::inRange(0.0, 1e300, "be positive and finite [rad]", true));
    a.visit("thetahat_window", thetahat_window, control::spec::inRange(0.0, 1e300, "be positive and finite [s]", true));
    a.visit("thetahat_tolerance", thetahat_tolerance, control::spec::inRange(0.0, 1e300, "be positive and finite [kg]", true));
  }
};

struct OutputConfig {
  /// Write every n-th step to data.csv (metrics use every step). CHOSEN: 10 (100 Hz),
  /// fine enough for the figures and keeps CSV formatting out of the step rate.
  int csv_every = 10;

  template <class A>
  void serialize(A& a) {
    a.visit("csv_every", csv_every, control::spec::atLeast(1, "be >= 1"));
  }
};

struct Arm2DelayConfig {
  double dt = 1e-3;    ///< [s] simulation and controller step, GIVEN ("dt = 1 ms" of the issue; the paper prints none)
  double t_end = 20.0; ///< [s] CHOSEN: the h = 2.5 s run needs ~8 s to settle; 20 s shows it stays settled
  control::Arm2Model arm = defaultArm2Model();
  PlantConfig plant;
  control::Arm2L2Params controller = defaultArm2L2Params();
  DisturbanceConfig disturbance;
  /// The three runs of section 5 (Figures 2 and 3).
  std::vector<CaseConfig> cases{
      {"h0.5_X01", 0.5, {1.57, 0.0, 0.0, 0.0}},  // Figure 2: h = 0.5 s from X0^1 (the target)
      {"h0.5_X02", 0.5, {2.0, 0.5, 0.0, 0.0}},   // Figure 3 left: h = 0.5 s from X0^2
      {"h2.5_X02", 2.5, {2.0, 0.5, 0.0, 0.0}},   // Figure 3 right: h = 2.5 s from X0^2
  };
  MetricsConfig metrics;
  OutputConfig output;

  /// The config keys, in the order they are written (control/model/serialize.hpp).
  template <class A>
  void serialize(A& a) {
    a.visit("dt", dt, control::spec::inRange(0.0, 0.01, "be in (0, 0.01] s", true));
    a.visit("t_end", t_end);  // in [dt, 1e5], whole steps: validateArm2DelayConfig
    a.visit("arm", arm);
    a.visit("plant", plant);
    a.visit("controller", controller);
    a.visit("disturbance", disturbance);
    a.visit("cases", cases);
    a.visit("metrics", metrics);
    a.visit("output", output);
  }
};

// ---- JSON: the one mechanism (scenarios/common/config_archive.hpp) ----

inline void to_json(Json& j, const Arm2DelayConfig& c) { j = toConfigJson(c); }
/// Only the keys present change; @throws ConfigError naming the key.
inline void from_json(const Json& j, Arm2DelayConfig& c) { readConfig(j, c, "config"); }

// ---- conversion and validation ---------------------------------------------------------------

/// Controller parameters for one case: the config's law and gains with the case's delay
/// h, the step dt, the true payload for the oracle mode (diagnostic only) and the arm at
/// rest before t = 0 (see CaseConfig).
inline control::Arm2L2Params toArm2L2Params(const Arm2DelayConfig& cfg, double delay) {
  control::Arm2L2Params p = cfg.controller;
  p.delay = delay;
  p.dt = cfg.dt;
  if (p.gradient_theta == control::Arm2GradientTheta::Oracle) p.theta_oracle = cfg.plant.payload_mass;
  p.qdot_initial = Eigen::Vector2d::Zero();
  return p;
}

/// What one arm2_delay binary run keeps in memory, per stored sample (docs/reliability.md):
/// - time series: Arm2CaseResult keeps t, max|q - q0| and thetahat at every step (3 doubles),
///   for every case until the top-level summary is written;
/// - delay lines: the controller delays q' (2 doubles) and thetahat (1), the run delays the
///   history integral of V (1): 4 doubles per step of delay, ceil(h/dt) + 2 samples each
///   (control/model/delay_line.hpp), for the case that is running.
inline constexpr double kArm2SeriesBytesPerSample = 3 * sizeof(double);
inline constexpr double kArm2DelayBytesPerSample = 4 * sizeof(double);

struct Arm2MemoryEstimate {
  double samples = 0.0;       ///< steps + 1 per case
  double series_bytes = 0.0;  ///< every case's time series
  double delay_bytes = 0.0;   ///< the delay lines of the case with the longest delay
  std::size_t longest_delay_case = 0;
  [[nodiscard]] double total() const { return series_bytes + delay_bytes; }
};

/// The estimate above for `cfg` (in double: it cannot overflow; inf for an absurd ratio).
inline Arm2MemoryEstimate estimateArm2Memory(const Arm2DelayConfig& cfg) {
  Arm2MemoryEstimate m;
  m.samples = samplesOf(cfg.t_end, cfg.dt);
  m.series_bytes = static_cast<double>(cfg.cases.size()) * m.samples * kArm2SeriesBytesPerSample;
  for (std::size_t i = 0; i < cfg.cases.size(); ++i) {
    const double bytes = (std::ceil(cfg.cases[i].delay / cfg.dt) + 2.0) * kArm2DelayBytesPerSample;
    if (i == 0 || bytes > m.delay_bytes) {
      m.delay_bytes = bytes;
      m.longest_delay_case = i;
    }
  }
  return m;
}

/// Checks every value, naming the key: ranges and finiteness of every number (the Specs of
/// serialize(), checkSpecs), the strings, the cases, the conditions of Theorem 4.1, and the memory the run would keep
/// (kRunMemoryLimitBytes). @throws ConfigError.
inline void validateArm2DelayConfig(const Arm2DelayConfig& cfg) {
  // Every field's range and finiteness, as declared in serialize() (the key named).
  checkSpecs(cfg);
  require(std::isfinite(cfg.t_end) && cfg.t_end >= cfg.dt && cfg.t_end <= 1e5, "t_end", "be in [dt, 1e5] s",
          cfg.t_end);
  const double steps = cfg.t_end / cfg.dt;
  require(std::abs(steps - std::round(steps)) <= 1e-9 * steps, "t_end", "be a whole number of steps dt", cfg.t_end);
  // arm: the analytic model (and, through checkUrdfMatchesArm, the URDF's arm).
  try {
    control::validateArm2Model(cfg.arm);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(std::string("config: 'arm': ") + e.what());
  }
  if (cfg.plant.urdf.empty()) throw ConfigError("config: 'plant.urdf' must name a URDF file");
  // controller: the structural conditions (Q symmetric positive definite, h full rank,
  // Theorem 4.1's gamma) by validateArm2L2Params below, per case.
  require(std::isfinite(cfg.disturbance.t_off) && cfg.disturbance.t_off >= cfg.disturbance.t_on, "disturbance.t_off",
          "be >= disturbance.t_on and finite", cfg.disturbance.t_off);
  if (cfg.cases.empty()) throw ConfigError("config: 'cases' must list at least one run");
  std::set<std::string> names;
  for (std::size_t i = 0; i < cfg.cases.size(); ++i) {
    const CaseConfig& c = cfg.cases[i];
    const std::string key = "cases[" + std::to_string(i) + "]";
    if (c.name.empty() || c.name.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_.-") !=
                              std::string::npos || c.name == "." || c.name == "..") {
      throw ConfigError("config: '" + key + ".name' must be non-empty and use only [A-Za-z0-9_.-] (got \"" + c.name +
                        "\")");
    }
    if (!names.insert(c.name).second) throw ConfigError("config: '" + key + ".name' repeats \"" + c.name + "\"");
  }
  // Memory (before the controllers, whose delay lines would allocate it).
  const Arm2MemoryEstimate mem = estimateArm2Memory(cfg);
  {
    const CaseConfig& c = cfg.cases[mem.longest_delay_case];
    std::ostringstream why;
    why.precision(6);
    why << "delay lines of case " << c.name << ": ceil(h / dt) + 2 = " << std::ceil(c.delay / cfg.dt) + 2.0
        << " samples x " << kArm2DelayBytesPerSample << " bytes";
    requireWithinMemoryLimit(mem.delay_bytes,
                             keyValue("cases[" + std::to_string(mem.longest_delay_case) + "].delay", c.delay) +
                                 " with " + keyValue("dt", cfg.dt),
                             why.str(), "shorten the delay or lengthen dt");
  }
  {
    std::ostringstream why;
    why.precision(6);
    why << cfg.cases.size() << " case(s) x " << mem.samples << " samples (t_end / dt + 1) x "
        << kArm2SeriesBytesPerSample << " bytes of time series + " << formatBytes(mem.delay_bytes)
        << " of delay lines";
    requireWithinMemoryLimit(mem.total(), keyValue("t_end", cfg.t_end) + " with " + keyValue("dt", cfg.dt), why.str(),
                             "shorten t_end, lengthen dt or run one case at a time (--case)");
  }
  for (std::size_t i = 0; i < cfg.cases.size(); ++i) {
    try {
      control::validateArm2L2Params(toArm2L2Params(cfg, cfg.cases[i].delay));
    } catch (const std::invalid_argument& e) {
      throw ConfigError("config: 'controller' (cases[" + std::to_string(i) + "]): " + e.what());
    }
  }
}

}  // namespace fbsim::scenario::arm2
