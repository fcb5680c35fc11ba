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
#include "scenarios/common/memory_limit.hpp"

#include <array>
#include <cmath>
#include <set>
#include <sstream>
#include <utility>
#include <string>
#include <vector>

namespace fbsim::scenario::arm2 {

/// Link parameters known to the controller (5.1). The paper uses "the same as in [7]"
/// (Ge & Harris 1998) without printing them. CHOSEN: uniform slender rods, the upper arm
/// longer and heavier than the forearm (2 kg, 1 m and 1 kg, 0.8 m), the scale of [7]'s
/// two-link examples. lc1 != lc2 on purpose, so that the paper's misprint (lc2 for lc1 in
/// m4bar and G0) would show (a 2 N m gravity error). The disturbance [8, 6] N m of section 5
/// is then about 25% of the shoulder's gravity torque with the arm horizontal.
struct ArmConfig {
  double m1 = 2.0;                 ///< [kg]  link 1 mass                               (5.1) m1bar, m4bar
  double m2 = 1.0;                 ///< [kg]  link 2 mass                               (5.1) m1bar..m5bar
  double l1 = 1.0;                 ///< [m]   link 1 length                             (5.1), (5.4)
  double l2 = 0.8;                 ///< [m]   link 2 length (to the payload)            (5.1), (5.4)
  double lc1 = 0.5;                ///< [m]   joint 1 to link 1's centre of mass (l1/2)  (5.1) m1bar, m4bar
  double lc2 = 0.4;                ///< [m]   joint 2 to link 2's centre of mass (l2/2)  (5.1) m2bar, m3bar, m5bar
  double I1 = 2.0 * 1.0 * 1.0 / 12.0;  ///< [kg m^2] m1 l1^2/12 about the centre of mass (5.1) m1bar
  double I2 = 1.0 * 0.8 * 0.8 / 12.0;  ///< [kg m^2] m2 l2^2/12                          (5.1) m2bar
  double g = 9.81;                 ///< [m/s^2] also the Bullet world's gravity (-z)    (5.1) G, (5.3), (5.4)
};

/// The simulated arm (Bullet). Its payload is the unknown theta = m_p of (5.2).
struct PlantConfig {
  std::string urdf = "arm2/arm2.urdf";  ///< relative to the assets folder, or absolute
  /// [kg] TRUE payload m_p, applied to the URDF's payload link; the controller does not
  /// see it. CHOSEN: half a link mass (the paper does not print its value). Must be > 0
  /// (Bullet needs positive link masses).
  double payload_mass = 0.5;
  /// [N m] actuator saturation |tau_i| <= effort_limit; 0 = none. The paper has none.
  double effort_limit = 0.0;
};

/// Gains of (5.6)-(5.9) and (4.7). None is printed in the paper; all are CHOSEN here.
struct ControllerConfig {
  /// "full" = (5.9), tau = tau_pre + u with u of (4.7); "pre_feedback" = (5.10) as printed
  /// (no u). Default: the full L2 controller, the law whose dissipation inequality (4.11)
  /// the paper proves.
  std::string law = "full";
  /// dH/dX inside u needs theta (in M and in dH/dthetahat): "estimate" = certainty
  /// equivalence (implementable, default); "oracle" = the true payload (diagnostic only).
  std::string gradient_theta = "estimate";
  std::array<double, 2> q0{1.57, 0.0};  ///< [rad] target q^0, GIVEN in section 5     (2.6)
  /// Lambda = diag [N m/rad]                                                          (2.6), (5.7)
  /// CHOSEN: stiffness well above the gravity stiffness a wrong payload estimate leaves
  /// at the upright target, g (l1 + l2) |thetahat - m_p| ~ 9 N m/rad for a 0.5 kg error,
  /// so the upright equilibrium stays stable whatever thetahat does; with the inertia at the
  /// target the undamped modes are 4.4 and 22 rad/s, slow against dt = 1 ms.
  std::array<double, 2> lambda{100.0, 50.0};
  /// K_D = diag(k_d1, k_d2), the damping on the DELAYED rate q'(t-h) [N m s/rad]          (5.7)
  /// CHOSEN: half of K_D1, so that the undelayed damping dominates the delayed one
  /// (for x'' + a x' + b x'(t-h) + k x = 0 the loop is stable for every delay when a > |b|);
  /// with the full law u adds K_D + h'h/2 more undelayed damping (Q_p = K_D below).
  std::array<double, 2> k_d{10.0, 5.0};
  /// K_D1 = diag(k_d11, k_d22), damping on the current rate q'(t) [N m s/rad]           (5.7)
  /// CHOSEN: about critical damping of the stiffness Lambda together with K_D.
  std::array<double, 2> k_d1{20.0, 10.0};
  /// Gamma0 = lambda3 [J/kg^2], adaptation gain 1/Gamma0 in (5.6), weight in H (5.5).
  /// CHOSEN: the law integrates to thetahat ~ thetahat(0) - (g/Gamma0) (rise of the tip),
  /// so Gamma0 = 10 moves the estimate by ~0.5 kg per metre of tip rise, the payload's scale.
  double gamma0 = 10.0;
  /// Q of (4.7)/(4.8), 5x5 symmetric positive definite over X = [q1 q2 p1 p2 thetahat].
  /// CHOSEN: diag(1, 1, k_d1, k_d2, 1). The momentum block Q_p = K_D minimises the damping u
  /// must inject, Q_p + K_D Q_p^-1 K_D >= 2 K_D with equality at Q_p = K_D (Lemma 4.1); the
  /// q and thetahat entries only weight the history term of V (4.8) and are set to 1.
  std::array<std::array<double, 5>, 5> Q{{{1.0, 0.0, 0.0, 0.0, 0.0},
                                          {0.0, 1.0, 0.0, 0.0, 0.0},
                                          {0.0, 0.0, 10.0, 0.0, 0.0},
                                          {0.0, 0.0, 0.0, 5.0, 0.0},
                                          {0.0, 0.0, 0.0, 0.0, 1.0}}};
  /// h(X) of (4.1), constant 2x2 full rank: z = h q'. CHOSEN: identity, the penalty output
  /// is the joint rate itself [rad/s].
  std::array<std::array<double, 2>, 2> h{{{1.0, 0.0}, {0.0, 1.0}}};
  /// Attenuation level gamma of Theorem 4.1. CHOSEN: 4, the smallest round value with
  /// gamma^2 = 16 > max(k_d1, k_d2) = 10 (section 5); it also satisfies (4.6) read with R's
  /// momentum block K_D1: min(k_d11, k_d22) = 10 >= 1/(2 gamma^2).
  double gamma = 4.0;
  /// [kg] initial function phi(t) = thetahat(t) on [-h, 0] (5.7). CHOSEN: 0, no prior
  /// knowledge of the payload.
  double thetahat_initial = 0.0;
};

/// Square disturbance w added to the joint torques, GIVEN in section 5.
struct DisturbanceConfig {
  std::array<double, 2> amplitude{8.0, 6.0};  ///< [N m]                               (5.1) w
  double t_on = 1.0;   ///< [s] on for t_on <= t < t_off (steps k with t_on <= k dt < t_off)
  double t_off = 1.5;  ///< [s]
};

/// One run: delay h and initial state X0 = [q1, q2, q1', q2'] (GIVEN in section 5).
/// Before t = 0 the arm is taken at rest at X0's position (initial function for q'(t-h)
/// is zero), which matches the paper's X0 with zero rates.
struct CaseConfig {
  std::string name;                ///< output sub-folder; [A-Za-z0-9_.-]+, unique
  double delay = 0.5;              ///< [s] h of (2.2), >= 0
  std::array<double, 4> x0{1.57, 0.0, 0.0, 0.0};  ///< [rad, rad, rad/s, rad/s]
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
};

struct OutputConfig {
  /// Write every n-th step to data.csv (metrics use every step). CHOSEN: 10 (100 Hz),
  /// fine enough for the figures and keeps CSV formatting out of the step rate.
  int csv_every = 10;
};

struct Arm2DelayConfig {
  double dt = 1e-3;    ///< [s] simulation and controller step, GIVEN ("dt = 1 ms" of the issue; the paper prints none)
  double t_end = 20.0; ///< [s] CHOSEN: the h = 2.5 s run needs ~8 s to settle; 20 s shows it stays settled
  ArmConfig arm;
  PlantConfig plant;
  ControllerConfig controller;
  DisturbanceConfig disturbance;
  /// The three runs of section 5 (Figures 2 and 3).
  std::vector<CaseConfig> cases{
      {"h0.5_X01", 0.5, {1.57, 0.0, 0.0, 0.0}},  // Figure 2: h = 0.5 s from X0^1 (the target)
      {"h0.5_X02", 0.5, {2.0, 0.5, 0.0, 0.0}},   // Figure 3 left: h = 0.5 s from X0^2
      {"h2.5_X02", 2.5, {2.0, 0.5, 0.0, 0.0}},   // Figure 3 right: h = 2.5 s from X0^2
  };
  MetricsConfig metrics;
  OutputConfig output;
};

// ---- JSON ----------------------------------------------------------------------------------

inline void to_json(Json& j, const ArmConfig& a) {
  j = Json{{"m1", a.m1}, {"m2", a.m2}, {"l1", a.l1}, {"l2", a.l2}, {"lc1", a.lc1},
           {"lc2", a.lc2}, {"I1", a.I1}, {"I2", a.I2}, {"g", a.g}};
}
inline void from_json(const Json& j, ArmConfig& a) {
  j.at("m1").get_to(a.m1);
  j.at("m2").get_to(a.m2);
  j.at("l1").get_to(a.l1);
  j.at("l2").get_to(a.l2);
  j.at("lc1").get_to(a.lc1);
  j.at("lc2").get_to(a.lc2);
  j.at("I1").get_to(a.I1);
  j.at("I2").get_to(a.I2);
  j.at("g").get_to(a.g);
}
inline void to_json(Json& j, const PlantConfig& p) {
  j = Json{{"urdf", p.urdf}, {"payload_mass", p.payload_mass}, {"effort_limit", p.effort_limit}};
}
inline void from_json(const Json& j, PlantConfig& p) {
  j.at("urdf").get_to(p.urdf);
  j.at("payload_mass").get_to(p.payload_mass);
  j.at("effort_limit").get_to(p.effort_limit);
}
inline void to_json(Json& j, const ControllerConfig& c) {
  j = Json{{"law", c.law},       {"gradient_theta", c.gradient_theta}, {"q0", c.q0},
           {"lambda", c.lambda}, {"k_d", c.k_d},
           {"k_d1", c.k_d1},     {"gamma0", c.gamma0},
           {"Q", c.Q},           {"h", c.h},
           {"gamma", c.gamma},   {"thetahat_initial", c.thetahat_initial}};
}
inline void from_json(const Json& j, ControllerConfig& c) {
  j.at("law").get_to(c.law);
  j.at("gradient_theta").get_to(c.gradient_theta);
  j.at("q0").get_to(c.q0);
  j.at("lambda").get_to(c.lambda);
  j.at("k_d").get_to(c.k_d);
  j.at("k_d1").get_to(c.k_d1);
  j.at("gamma0").get_to(c.gamma0);
  j.at("Q").get_to(c.Q);
  j.at("h").get_to(c.h);
  j.at("gamma").get_to(c.gamma);
  j.at("thetahat_initial").get_to(c.thetahat_initial);
}
inline void to_json(Json& j, const DisturbanceConfig& d) {
  j = Json{{"amplitude", d.amplitude}, {"t_on", d.t_on}, {"t_off", d.t_off}};
}
inline void from_json(const Json& j, DisturbanceConfig& d) {
  j.at("amplitude").get_to(d.amplitude);
  j.at("t_on").get_to(d.t_on);
  j.at("t_off").get_to(d.t_off);
}
inline void to_json(Json& j, const CaseConfig& c) { j = Json{{"name", c.name}, {"delay", c.delay}, {"x0", c.x0}}; }
inline void from_json(const Json& j, CaseConfig& c) {
  // Arrays are replaced whole by mergeConfig, so the keys of a case are checked here.
  if (!j.is_object()) throw ConfigError("config: every entry of 'cases' must be an object {name, delay, x0}");
  for (const auto& [key, value] : j.items()) {
    if (key != "name" && key != "delay" && key != "x0") throw ConfigError("config: unknown key 'cases[].'" + key + "'");
  }
  j.at("name").get_to(c.name);
  j.at("delay").get_to(c.delay);
  j.at("x0").get_to(c.x0);
}
inline void to_json(Json& j, const MetricsConfig& m) {
  j = Json{{"settling_band", m.settling_band},
           {"divergence_bound", m.divergence_bound},
           {"thetahat_window", m.thetahat_window},
           {"thetahat_tolerance", m.thetahat_tolerance}};
}
inline void from_json(const Json& j, MetricsConfig& m) {
  j.at("settling_band").get_to(m.settling_band);
  j.at("divergence_bound").get_to(m.divergence_bound);
  j.at("thetahat_window").get_to(m.thetahat_window);
  j.at("thetahat_tolerance").get_to(m.thetahat_tolerance);
}
inline void to_json(Json& j, const OutputConfig& o) { j = Json{{"csv_every", o.csv_every}}; }
inline void from_json(const Json& j, OutputConfig& o) { j.at("csv_every").get_to(o.csv_every); }
inline void to_json(Json& j, const Arm2DelayConfig& c) {
  j = Json{{"dt", c.dt},
           {"t_end", c.t_end},
           {"arm", c.arm},
           {"plant", c.plant},
           {"controller", c.controller},
           {"disturbance", c.disturbance},
           {"cases", c.cases},
           {"metrics", c.metrics},
           {"output", c.output}};
}
inline void from_json(const Json& j, Arm2DelayConfig& c) {
  j.at("dt").get_to(c.dt);
  j.at("t_end").get_to(c.t_end);
  j.at("arm").get_to(c.arm);
  j.at("plant").get_to(c.plant);
  j.at("controller").get_to(c.controller);
  j.at("disturbance").get_to(c.disturbance);
  j.at("cases").get_to(c.cases);
  j.at("metrics").get_to(c.metrics);
  j.at("output").get_to(c.output);
}

// ---- conversion and validation ---------------------------------------------------------------

inline control::Arm2Model toArm2Model(const ArmConfig& a) {
  control::Arm2Model m;
  m.m1 = a.m1;
  m.m2 = a.m2;
  m.l1 = a.l1;
  m.l2 = a.l2;
  m.lc1 = a.lc1;
  m.lc2 = a.lc2;
  m.I1 = a.I1;
  m.I2 = a.I2;
  m.g = a.g;
  return m;
}

/// Controller parameters for one case (delay h) from the config.
/// @throws ConfigError for an unknown law or gradient_theta.
inline control::Arm2L2Params toArm2L2Params(const Arm2DelayConfig& cfg, double delay) {
  const ControllerConfig& c = cfg.controller;
  control::Arm2L2Params p;
  p.q0 = Eigen::Vector2d(c.q0[0], c.q0[1]);
  p.lambda = Eigen::Vector2d(c.lambda[0], c.lambda[1]);
  p.k_d = Eigen::Vector2d(c.k_d[0], c.k_d[1]);
  p.k_d1 = Eigen::Vector2d(c.k_d1[0], c.k_d1[1]);
  p.gamma0 = c.gamma0;
  for (int r = 0; r < 5; ++r)
    for (int k = 0; k < 5; ++k) p.Q(r, k) = c.Q[static_cast<std::size_t>(r)][static_cast<std::size_t>(k)];
  for (int r = 0; r < 2; ++r)
    for (int k = 0; k < 2; ++k) p.h(r, k) = c.h[static_cast<std::size_t>(r)][static_cast<std::size_t>(k)];
  p.gamma = c.gamma;
  p.delay = delay;
  p.dt = cfg.dt;
  if (c.law == "full") {
    p.law = control::Arm2L2Law::Full;
  } else if (c.law == "pre_feedback") {
    p.law = control::Arm2L2Law::PreFeedback;
  } else {
    throw ConfigError("config: 'controller.law' must be \"full\" or \"pre_feedback\" (got \"" + c.law + "\")");
  }
  if (c.gradient_theta == "estimate") {
    p.gradient_theta = control::Arm2GradientTheta::Estimate;
  } else if (c.gradient_theta == "oracle") {
    p.gradient_theta = control::Arm2GradientTheta::Oracle;
    p.theta_oracle = cfg.plant.payload_mass;
  } else {
    throw ConfigError("config: 'controller.gradient_theta' must be \"estimate\" or \"oracle\" (got \"" +
                      c.gradient_theta + "\")");
  }
  p.thetahat_initial = c.thetahat_initial;
  p.qdot_initial = Eigen::Vector2d::Zero();  // at rest before t = 0 (see CaseConfig)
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

namespace detail {
inline void requirePositiveFinite(double v, const std::string& key, const std::string& unit = "") {
  require(std::isfinite(v) && v > 0.0, key, "be positive and finite" + (unit.empty() ? "" : " " + unit), v);
}
inline void requireFinite(double v, const std::string& key) { require(std::isfinite(v), key, "be finite", v); }
inline std::string indexed(const std::string& key, std::size_t i) { return key + "[" + std::to_string(i) + "]"; }
}  // namespace detail

/// Checks every value, naming the key: ranges and finiteness of every number, the strings,
/// the cases, the conditions of Theorem 4.1, and the memory the run would keep
/// (kRunMemoryLimitBytes). @throws ConfigError.
inline void validateArm2DelayConfig(const Arm2DelayConfig& cfg) {
  using detail::indexed;
  using detail::requireFinite;
  using detail::requirePositiveFinite;
  require(std::isfinite(cfg.dt) && cfg.dt > 0.0 && cfg.dt <= 0.01, "dt", "be in (0, 0.01] s", cfg.dt);
  require(std::isfinite(cfg.t_end) && cfg.t_end >= cfg.dt && cfg.t_end <= 1e5, "t_end", "be in [dt, 1e5] s",
          cfg.t_end);
  const double steps = cfg.t_end / cfg.dt;
  require(std::abs(steps - std::round(steps)) <= 1e-9 * steps, "t_end", "be a whole number of steps dt", cfg.t_end);
  // arm: the analytic model (and, through checkUrdfMatchesArm, the URDF's arm).
  const std::pair<const char*, double> arm[] = {{"m1", cfg.arm.m1},   {"m2", cfg.arm.m2}, {"l1", cfg.arm.l1},
                                                {"l2", cfg.arm.l2},   {"lc1", cfg.arm.lc1}, {"lc2", cfg.arm.lc2},
                                                {"I1", cfg.arm.I1},   {"I2", cfg.arm.I2}, {"g", cfg.arm.g}};
  for (const auto& [name, value] : arm) requirePositiveFinite(value, std::string("arm.") + name);
  try {
    control::validateArm2Model(toArm2Model(cfg.arm));
  } catch (const std::invalid_argument& e) {
    throw ConfigError(std::string("config: 'arm': ") + e.what());
  }
  requirePositiveFinite(cfg.plant.payload_mass, "plant.payload_mass", "(Bullet needs a positive link mass)");
  require(std::isfinite(cfg.plant.effort_limit) && cfg.plant.effort_limit >= 0.0, "plant.effort_limit",
          "be >= 0 and finite (0 = no saturation)", cfg.plant.effort_limit);
  if (cfg.plant.urdf.empty()) throw ConfigError("config: 'plant.urdf' must name a URDF file");
  // controller: every number named here; the structural conditions (Q symmetric positive
  // definite, h full rank, Theorem 4.1's gamma) by validateArm2L2Params below, per case.
  const ControllerConfig& k = cfg.controller;
  for (std::size_t i = 0; i < 2; ++i) {
    requireFinite(k.q0[i], indexed("controller.q0", i));
    requirePositiveFinite(k.lambda[i], indexed("controller.lambda", i));
    requirePositiveFinite(k.k_d[i], indexed("controller.k_d", i));
    requirePositiveFinite(k.k_d1[i], indexed("controller.k_d1", i));
    for (std::size_t j = 0; j < 2; ++j) requireFinite(k.h[i][j], indexed(indexed("controller.h", i), j));
  }
  for (std::size_t i = 0; i < 5; ++i)
    for (std::size_t j = 0; j < 5; ++j) requireFinite(k.Q[i][j], indexed(indexed("controller.Q", i), j));
  requirePositiveFinite(k.gamma0, "controller.gamma0");
  requirePositiveFinite(k.gamma, "controller.gamma");
  requireFinite(k.thetahat_initial, "controller.thetahat_initial");
  for (std::size_t i = 0; i < 2; ++i) requireFinite(cfg.disturbance.amplitude[i], indexed("disturbance.amplitude", i));
  require(std::isfinite(cfg.disturbance.t_on) && cfg.disturbance.t_on >= 0.0, "disturbance.t_on", "be >= 0 and finite",
          cfg.disturbance.t_on);
  require(std::isfinite(cfg.disturbance.t_off) && cfg.disturbance.t_off >= cfg.disturbance.t_on, "disturbance.t_off",
          "be >= disturbance.t_on and finite", cfg.disturbance.t_off);
  requirePositiveFinite(cfg.metrics.settling_band, "metrics.settling_band", "[rad]");
  requirePositiveFinite(cfg.metrics.divergence_bound, "metrics.divergence_bound", "[rad]");
  requirePositiveFinite(cfg.metrics.thetahat_window, "metrics.thetahat_window", "[s]");
  requirePositiveFinite(cfg.metrics.thetahat_tolerance, "metrics.thetahat_tolerance", "[kg]");
  require(cfg.output.csv_every >= 1, "output.csv_every", "be >= 1", cfg.output.csv_every);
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
    require(std::isfinite(c.delay) && c.delay >= 0.0, key + ".delay", "be >= 0 s and finite", c.delay);
    for (std::size_t j = 0; j < 4; ++j) requireFinite(c.x0[j], indexed(key + ".x0", j));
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
