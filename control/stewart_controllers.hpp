#pragma once
// Controllers of paper 002 (Zhao, Spurgeon, Liang, Li, Zhu: terminal converging adaptive
// control of a 6-DOF Stewart platform with bounded inputs), as pure control code.
//
// Plant, (2):  M(q) q'' + C(q, q') q' + G(q) = J(q) tau,   q = [X Y Z beta gamma delta]^T,
// tau = the six leg forces, G(q) = Y(q) phi (3), phi = [platform mass, upper-leg mass,
// lower-leg mass]. q' is the task-space rate with EULER-ANGLE RATES for the three angles
// (the Lagrangian coordinates of (2)), not the body angular velocity.
//
// Which J. The paper's text calls the Appendix matrix (A25) "the Jacobian matrix"; (A25)
// is, row by row, the gradient of leg length L_i with respect to q (its first three columns
// are dL_i/dX_T, the leg direction), i.e. the leg-rate Jacobian J_L = dL/dq with
// L' = J_L q'. In (2) J multiplies the leg forces and gives task-space generalized forces;
// by virtual power, tau^T L' = tau^T J_L q' = (J_L^T tau)^T q', so the generalized force
// conjugate to q is J_L^T tau and J(q) in (2) is J_L^T. Hence
//      tau = J^{-1} F = J_L^{-T} F,
// with F the bracket of (17)/(22). These controllers take J_L (6x6, = dL/dq) as input and
// solve J_L^T tau = F; they never form J_L^{-1} explicitly.
//
// TCAC, (17):
//   F = Y phihat - L_P1 Tanh(K_P1 dq) - L_P2 Tanh(K_P2 sig(dq)^alpha) - L_D Tanh(K_D q'),
//   dq = q - q_d (16) (q_des in the code).
// AC baseline, (22) (Zergeroglu, Dixon, Behal, Dawson 2000, written for a serial arm; the
// paper runs it through the same J^{-1}):
//   F = Y phihat - L_P Tanh(dq) - L_D Tanh(q').
// Adaptive law, (19)-(21):  phihat' = proj{Omega},
//   Omega = -Gamma Y^T (q' + eps Tanh(K_P1 dq))                        (20)
// (AC: the paper says "a similar adaptive law (19-21)" and Table 1 gives AC its own
//  Gamma and eps; with Remark 4's reduction K_P1 = I, so Omega = -Gamma Y^T (q' + eps Tanh(dq))).
//
// SIGN OF (20), derived from the Lyapunov function (24) (the print of (18)-(20) is garbled).
// (24)/(25) read, with phitilde = phi - phihat (18):
//   V = 1/2 q'^T M q' + eps Tanh(K_P1 dq)^T M q'
//       + sum_i (L_P1,ii / K_P1,ii) ln cosh(K_P1,ii dq_i)
//       + sum_i L_P2,ii int_0^{dq_i} tanh(K_P2,ii sig(r)^alpha) dr
//       + 1/2 phitilde^T Gamma^{-1} phitilde.
// (Completing the square gives (25): 1/2 (q' + eps T1)^T M (q' + eps T1) - 1/2 eps^2 T1^T M T1
//  + ..., T1 = Tanh(K_P1 dq), which is how (25) is printed.)
// Closed loop (23): substituting (17) into (2), J tau = F, so
//   M q'' = -C q' - G + F = -C q' - Y phitilde - L_P1 T1 - L_P2 T2 - L_D TD,
//   T2 = Tanh(K_P2 sig(dq)^alpha), TD = Tanh(K_D q'), since Y phihat - Y phi = -Y phitilde.
// Differentiating (24) (28): d/dt of the ln cosh term is q'^T L_P1 T1, of the integral term
// q'^T L_P2 T2, and phitilde' = -phihat' (phi constant). Using Property 5 (M' - 2C skew),
// (q'^T(M' - 2C)q' = 0; eps T1^T (M' - C) q' = eps T1^T C^T q' with M' = C + C^T)
// the terms of V' that contain phitilde are exactly
//   -(q' + eps T1)^T Y phitilde - phitilde^T Gamma^{-1} phihat'
//     = -phitilde^T [ Y^T (q' + eps T1) + Gamma^{-1} phihat' ].
// They vanish for every phitilde iff phihat' = -Gamma Y^T (q' + eps T1), which is (20) with
// the MINUS sign as printed. What is left of (28)-(30) is phitilde-free:
//   V' = -q'^T L_D TD - eps T1^T (L_P1 T1 + L_P2 T2 + L_D TD)
//        + eps T1^T C^T q' + eps (T1')^T M q'     (+ the projection term below),
// which (31)-(37) bound under Conditions 1-3. With the projection, the leftover term is
// -phitilde^T Gamma^{-1} (proj{Omega} - Omega) = phitilde^T Gamma^{-1} (Omega - proj{Omega})
// <= 0 for diagonal Gamma (see projection.hpp), so (21) never increases V.
// Sanity check on the direction (tested): at rest (q' = 0), above the target (dq > 0) and
// with Y > 0, Omega < 0, so phihat decreases. Physically: a steady offset dq > 0 means
// Y phihat - Y phi = L_P1 T1 + L_P2 T2 > 0, i.e. the estimate overcompensates gravity.
//
// Bound (39): |tau| <= ||J^{-1}||_inf ( ||Y||_inf ||phi|| + lmax(L_P1) + lmax(L_P2) + lmax(L_D) )
// (the print has "L_PD" for L_D). See computeTauBound39 for the reading and assumptions.
//
// Actuator limit: section 4, |tau_i| <= 5e5 N. The controllers clamp each leg force to
// +-tau_max and report the unsaturated command, the clamped one and which legs clamped.

#include <array>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include "control/controller.hpp"
#include "control/model/serialize.hpp"
#include "control/projection.hpp"

namespace fbsim::control {

using StewartVector6 = Eigen::Matrix<double, 6, 1>;
using StewartMatrix6 = Eigen::Matrix<double, 6, 6>;
using StewartRegressor = Eigen::Matrix<double, 6, 3>;  ///< Y(q), (3): G(q) = Y(q) phi
using StewartParamVector = Eigen::Matrix<double, 3, 1>;  ///< phi = [m_platform, m_upper_leg, m_lower_leg]

/// Adaptive law (19)-(21) parameters, shared by TCAC and AC (Table 1 and section 4).
struct StewartAdaptiveLawParams {
  /// Gamma (20), diagonal (the projection argument needs it diagonal). Table 1: Gamma = 5 I.
  StewartParamVector Gamma = StewartParamVector::Constant(5.0);
  /// eps (20), also the cross-term weight of the Lyapunov function (24). Table 1: eps = 500.
  double eps = 500.0;
  /// Lower parameter bounds phi_lo (15), section 4: [1000, 62, 31] kg.
  StewartParamVector phi_lo = StewartParamVector(1000.0, 62.0, 31.0);
  /// Upper parameter bounds phi_hi (15), section 4: [1300, 108, 72] kg.
  StewartParamVector phi_hi = StewartParamVector(1300.0, 108.0, 72.0);
  /// Initial estimate phihat(0), section 4: phihat(0) = phi_lo = [1000, 62, 31] kg.
  StewartParamVector phihat0 = StewartParamVector(1000.0, 62.0, 31.0);

  /// @throws std::invalid_argument naming the field (prefixed by `owner`) if a Gamma entry
  ///         is not > 0, eps is not > 0, phi_lo_i >= phi_hi_i, phihat0 is outside
  ///         [phi_lo, phi_hi], or anything is not finite.
  void validate(const char* owner = "StewartAdaptiveLawParams") const;
  ParameterBox box() const;

  /// The config keys, in the order they are written (control/model/serialize.hpp); a
  /// vector may be one number s for s*[1 1 1]. When phi_lo is given and phihat0 is not,
  /// phihat0 follows phi_lo (section 4's rule phihat(0) = phi_lo).
  template <class Archive>
  void serialize(Archive& a) {
    a.visit("Gamma", Gamma, spec::positiveDiagonal());
    a.visit("eps", eps, spec::positive());
    a.visit("phi_hi", phi_hi, spec::finite().diag());
    const bool lo_given = a.visit("phi_lo", phi_lo, spec::finite().diag());
    const bool phihat0_given = a.visit("phihat0", phihat0, spec::finite().diag());
    if (lo_given && !phihat0_given) phihat0 = phi_lo;
  }
};

/// Leg-force output stage shared by both controllers.
struct StewartActuatorParams {
  /// Per-leg force bound, section 4: |tau_i| <= 5e5 N.
  double tau_max = 5e5;
  /// Not in the paper: the 2-norm condition number of J_L above which J_L is treated as
  /// singular and step() throws instead of returning a meaningless tau = J_L^{-T} F.
  /// 1e8 leaves ~8 significant digits in the solve at double precision (eps_mach ~ 1e-16);
  /// a Stewart platform in a sane workspace has cond(J_L) of order 1-100.
  double max_condition_number = 1e8;
  /// Clamp the leg forces to +-tau_max (the paper's simulation bounds the actuators).
  bool saturate = true;

  /// @throws std::invalid_argument naming the field if tau_max <= 0, max_condition_number
  ///         < 1, or a value is not finite.
  void validate(const char* owner = "StewartActuatorParams") const;

  /// The config keys, in the order they are written (control/model/serialize.hpp).
  template <class Archive>
  void serialize(Archive& a) {
    a.visit("max_condition_number", max_condition_number, spec::atLeast(1.0, "be >= 1 and finite"));
    a.visit("saturate", saturate);
    a.visit("tau_max", tau_max, spec::positive());
  }
};

/// TCAC (17) parameters; defaults are Table 1 of the paper.
struct TcacParams {
  /// Diagonals of the positive definite diagonal gain matrices of (17).
  StewartVector6 L_P1 = StewartVector6::Constant(1e6);  ///< Table 1: L_P1 = 1e6 I  [N]
  StewartVector6 L_P2 = StewartVector6::Constant(1e6);  ///< Table 1: L_P2 = 1e6 I  [N]
  StewartVector6 L_D = StewartVector6::Constant(4.5e4);  ///< Table 1: L_D = 4.5e4 I [N]
  StewartVector6 K_P1 = StewartVector6::Constant(1.0);  ///< Table 1: K_P1 = I [1/m, 1/rad]
  StewartVector6 K_P2 = StewartVector6::Constant(1.0);  ///< Table 1: K_P2 = I
  StewartVector6 K_D = StewartVector6::Constant(1.0);   ///< Table 1: K_D = I  [s/m, s/rad]
  /// Fractional power of sig(dq)^alpha in (17), Table 1: alpha = 0.6; must be in (0, 1).
  double alpha = 0.6;
  StewartAdaptiveLawParams adaptation;  ///< (19)-(21)
  StewartActuatorParams actuator;       ///< section 4 bound, J_L conditioning

  /// @throws std::invalid_argument naming the field if a gain entry is not > 0, alpha is
  ///         not in (0, 1), or the adaptation/actuator parameters are invalid.
  void validate() const;

  /// The config keys, in the order they are written (control/model/serialize.hpp); a gain
  /// diagonal may be one number s for s I. alpha's range (0, 1) is checked by validate().
  template <class Archive>
  void serialize(Archive& a) {
    a.visit("K_D", K_D, spec::positiveDiagonal());
    a.visit("K_P1", K_P1, spec::positiveDiagonal());
    a.visit("K_P2", K_P2, spec::positiveDiagonal());
    a.visit("L_D", L_D, spec::positiveDiagonal());
    a.visit("L_P1", L_P1, spec::positiveDiagonal());
    a.visit("L_P2", L_P2, spec::positiveDiagonal());
    a.visit("actuator", actuator);
    a.visit("adaptation", adaptation);
    a.visit("alpha", alpha);
  }
};

/// AC baseline (22) parameters; defaults are Table 1 of the paper.
struct AcParams {
  StewartVector6 L_P = StewartVector6::Constant(2e6);  ///< Table 1: L_P = 2e6 I [N]
  StewartVector6 L_D = StewartVector6::Constant(4.5e4);  ///< Table 1: L_D = 4.5e4 I [N]
  StewartAdaptiveLawParams adaptation;  ///< "a similar adaptive law (19-21)", Table 1 Gamma, eps
  StewartActuatorParams actuator;

  /// @throws std::invalid_argument naming the field as TcacParams::validate.
  void validate() const;

  /// The config keys, in the order they are written (control/model/serialize.hpp).
  template <class Archive>
  void serialize(Archive& a) {
    a.visit("L_D", L_D, spec::positiveDiagonal());
    a.visit("L_P", L_P, spec::positiveDiagonal());
    a.visit("actuator", actuator);
    a.visit("adaptation", adaptation);
  }
};

/// Measurements and reference for one control step at time t.
struct StewartControllerInput {
  double t = 0.0;                                ///< [s] time of the step t_k
  StewartVector6 q = StewartVector6::Zero();     ///< [X Y Z beta gamma delta], m and rad
  StewartVector6 qdot = StewartVector6::Zero();  ///< q' (Euler-angle rates), m/s and rad/s
  StewartVector6 q_des = StewartVector6::Zero(); ///< set point q_d of (16), m and rad
  StewartMatrix6 J_L_q = StewartMatrix6::Identity();  ///< dL/dq at q (rows: legs), J = J_L^T
  StewartRegressor Y_q = StewartRegressor::Zero();    ///< gravity regressor at q, G = Y phi
};

/// Result of one control step.
struct StewartControllerOutput {
  StewartVector6 tau = StewartVector6::Zero();              ///< leg forces sent, clamped [N]
  StewartVector6 tau_unsaturated = StewartVector6::Zero();  ///< J_L^{-T} F before clamping [N]
  StewartVector6 F = StewartVector6::Zero();   ///< commanded task-space force, the bracket of (17)/(22)
  StewartVector6 F_applied = StewartVector6::Zero();  ///< J_L^T tau: what the clamped tau delivers
  /// Terms of F: F = F_gravity - F_P1 - F_P2 - F_D (AC: F_P2 = 0, F_P1 = L_P Tanh(dq)).
  StewartVector6 F_gravity = StewartVector6::Zero();  ///< Y phihat
  StewartVector6 F_P1 = StewartVector6::Zero();       ///< L_P1 Tanh(K_P1 dq)
  StewartVector6 F_P2 = StewartVector6::Zero();       ///< L_P2 Tanh(K_P2 sig(dq)^alpha)
  StewartVector6 F_D = StewartVector6::Zero();        ///< L_D Tanh(K_D q')
  std::array<bool, 6> saturated{};  ///< leg i was clamped this step
  int n_saturated = 0;              ///< number of legs clamped this step
  StewartParamVector phihat = StewartParamVector::Zero();      ///< estimate used in this step's F
  StewartParamVector omega = StewartParamVector::Zero();       ///< Omega (20) at this step
  StewartParamVector phihat_dot = StewartParamVector::Zero();  ///< proj{Omega} (21)
  /// Projection (21) acted on parameter i this step: froze it (at a bound, Omega_i outward,
  /// proj{Omega_i} = 0 != Omega_i; known after computeOutput) or clamped its Euler step back
  /// onto the bound (depends on dt: set by advance).
  std::array<bool, 3> projection_froze{};
  std::array<bool, 3> projection_clamped{};
  double condition_number_J_L = 0.0;  ///< 2-norm condition number of J_L_q
};

/// Controller state: the estimate, saturation and projection statistics. The statistics
/// only observe: the estimate and tau are computed exactly as without them.
struct StewartControllerState {
  static constexpr double kNever = std::numeric_limits<double>::quiet_NaN();  ///< "never happened"
  StewartParamVector phihat = StewartParamVector::Zero();  ///< estimate for the NEXT step
  std::int64_t steps = 0;                   ///< step() calls completed
  std::array<std::int64_t, 6> saturation_count{};  ///< steps in which leg i was clamped
  std::int64_t steps_with_saturation = 0;   ///< steps in which any leg was clamped
  double max_abs_tau_unsaturated = 0.0;     ///< max_i,t |tau_unsaturated_i| so far [N]
  double last_t = 0.0;                      ///< t of the last step

  // ---- projection (21), per parameter [platform, upper leg, lower leg] ----
  /// Steps in which (21) froze phihat_i (at a bound with Omega_i pointing outward).
  std::array<std::int64_t, 3> projection_freeze_count{};
  /// Steps in which the explicit Euler step overshot a bound and was clamped onto it
  /// (projection.hpp: the discrete counterpart of (21) for a step from inside the box).
  std::array<std::int64_t, 3> projection_clamp_count{};
  /// Steps in which either of the two acted on phihat_i.
  std::array<std::int64_t, 3> projection_count{};
  /// t of the first step in which the projection acted on phihat_i [s]; NaN: never.
  std::array<double, 3> first_projection_t{kNever, kNever, kNever};
  /// Largest |Omega_i| (20) over the steps in which the projection acted on i [kg/s]
  /// (0 if it never acted): how hard the raw law pushed against the bound.
  StewartParamVector max_abs_omega_projected = StewartParamVector::Zero();
  /// The unprojected law: phihat0 + sum_k dt Omega(t_k), explicit Euler on (20) without
  /// (21) and without the clamp, with Omega taken along THIS run's trajectory (which the
  /// projected estimate drove). Not a run without projection: it measures how far the raw
  /// law (20) would have taken each estimate, i.e. what the projection removed [kg].
  StewartParamVector phihat_raw = StewartParamVector::Zero();
  StewartParamVector phihat_raw_min = StewartParamVector::Zero();  ///< min over the run of phihat_raw [kg]
  StewartParamVector phihat_raw_max = StewartParamVector::Zero();  ///< max over the run of phihat_raw [kg]
};

/// Which law of paper 002 a StewartAdaptiveController runs.
enum class StewartLawStructure {
  kTcac,  ///< (17): two proportional terms (Tanh and the fractional sig^alpha), K_P1, K_P2, K_D
  kAc,    ///< (22): one proportional term L_P Tanh(dq), L_D Tanh(q'); (20) with K_P1 = I
};

/// The gains of one law in the form of (17): TcacParams' fields, read by the structure.
/// AC (22) is (17) with L_P1 = L_P, K_P1 = I, K_D = I and no L_P2 term (Remark 4's
/// reduction, which (20) also uses for AC; L_P2 = 0, K_P2 and alpha unused): the structure
/// says which terms exist, as structureOf() does for NNAC.
struct StewartLawGains : TcacParams {
  StewartLawStructure structure = StewartLawStructure::kTcac;
};

/// The one place that maps a paper's parameter set to the law's terms.
/// @throws std::invalid_argument if params.validate() throws.
StewartLawGains lawGainsOf(const TcacParams& params);
StewartLawGains lawGainsOf(const AcParams& params);

/// The adaptive controllers of paper 002, TCAC (17) and the AC baseline (22), with the
/// adaptive law (19)-(21) and the per-leg force bound; the project's controller interface
/// (control/controller.hpp).
class StewartAdaptiveController {
 public:
  using Input = StewartControllerInput;
  using Output = StewartControllerOutput;

  /// @throws std::invalid_argument if params.validate() throws.
  explicit StewartAdaptiveController(const TcacParams& params);
  explicit StewartAdaptiveController(const AcParams& params);

  /// The law at in.t with the current estimate phihat(t): F of (17) or (22), tau = J_L^{-T} F
  /// clamped to +-tau_max, Omega (20) and proj{Omega} (21). Changes no state.
  /// @throws std::invalid_argument if t or an input is not finite;
  ///         std::domain_error if cond(J_L_q) exceeds actuator.max_condition_number.
  const Output& computeOutput(const Input& in);
  /// phihat(t) -> phihat(t + dt) by explicit Euler on (19)-(21) from the last output,
  /// clamped onto [phi_lo, phi_hi] (projection.hpp), and the statistics of the step.
  /// @throws std::invalid_argument if dt is not finite and > 0; std::logic_error if
  ///         computeOutput has not been called since the last advance.
  void advance(double dt);
  /// Back to phihat = phihat0 and zeroed statistics.
  void reset();

  [[nodiscard]] const Output& output() const { return out_; }
  [[nodiscard]] const StewartControllerState& state() const { return state_; }
  [[nodiscard]] const StewartLawGains& gains() const { return gains_; }
  [[nodiscard]] StewartLawStructure structure() const { return gains_.structure; }

 private:
  StewartLawGains gains_;
  ParameterBox box_;  // gains_.adaptation.box(), once (the gains do not change)
  StewartControllerState state_;
  Output out_;
  double t_ = 0.0;  ///< in.t of the last computeOutput
  bool have_output_ = false;
};

static_assert(Controller<StewartAdaptiveController>);

// ---- the output stage and statistics shared with the computed-torque controller ------------

/// tau = J_L^{-T} F (refused above actuator.max_condition_number), clamped per leg to
/// +-tau_max when actuator.saturate, F_applied = J_L^T tau: fills out.condition_number_J_L,
/// tau_unsaturated, tau, saturated, n_saturated, F_applied from out.F.
/// @throws std::domain_error if cond(J_L_q) > max_condition_number or is not finite.
void computeActuatorStage(const StewartMatrix6& J_L_q, const StewartActuatorParams& actuator,
                          StewartControllerOutput& out);
/// Counts one step's saturation in `state` (per leg, steps with any, largest unsaturated
/// |tau|), and the step itself (steps, last_t = t).
void recordActuatorStatistics(const StewartControllerOutput& out, double t, StewartControllerState& state);

// ---- building blocks (exposed for tests and for the scenario's reporting) -------------

/// 2-norm condition number sigma_max / sigma_min of J_L (infinity if sigma_min = 0).
double computeConditionNumber(const StewartMatrix6& J_L_q);

/// Solves J_L^T tau = F, i.e. tau = J^{-1} F with J = J_L^T (see top of file).
/// @throws std::domain_error if cond(J_L_q) > max_condition_number or is not finite.
StewartVector6 computeLegForces(const StewartMatrix6& J_L_q, const StewartVector6& F,
                                double max_condition_number);

/// Omega (20) = -Gamma Y^T (q' + eps tanh_term), tanh_term = Tanh(K_P1 dq) (AC: Tanh(dq)).
StewartParamVector computeAdaptationSignal(const StewartRegressor& Y_q, const StewartVector6& qdot,
                                           const StewartVector6& tanh_term,
                                           const StewartAdaptiveLawParams& adaptation);

/// Induced infinity norm (max row sum) of J^{-1} = J_L^{-T}, the quantity of Property 8
/// (||J^{-1}||_inf <= zeta_J). Equals the induced 1-norm of J_L^{-1}.
/// @throws std::domain_error if J_L_q is singular to working precision.
double computeInverseJacobianInfNorm(const StewartMatrix6& J_L_q);
/// The same with cond(J_L_q) already known (computeConditionNumber(J_L_q), e.g. the
/// controller's StewartControllerOutput::condition_number_J_L of the same matrix): the
/// same result without a second SVD.
double computeInverseJacobianInfNorm(const StewartMatrix6& J_L_q, double condition_number);

/// Induced infinity norm (max row sum) of Y, Assumption 4 (||Y||_inf <= zeta_Y).
double computeRegressorInfNorm(const StewartRegressor& Y_q);

/// A-priori bound (39) on the leg forces:
///   max_i |tau_i| <= zeta_J ( zeta_Y ||phi_bar||_2 + lmax(L_P1) + lmax(L_P2) + lmax(L_D) ),
/// zeta_J = max over the workspace of ||J^{-1}||_inf (Property 8), zeta_Y = max of ||Y||_inf
/// (Assumption 4), phi_bar_i = max(|phi_lo_i|, |phi_hi_i|).
/// Reading of (39): the paper writes ||tau|| (2-norm by its Notation) on the left and the
/// induced infinity norms of J^{-1}, Y on the right, with ||phi||. What follows rigorously
/// from (17) is the bound on ||tau||_inf = max_i |tau_i| (the quantity the actuator limit
/// |tau_i| <= 5e5 N concerns): ||tau||_inf <= ||J^{-1}||_inf ||F||_inf, and since the gains are
/// diagonal and |tanh| <= 1, ||F||_inf <= ||Y||_inf ||phihat||_inf + sum of lmax; ||phihat||_inf
/// <= ||phihat||_2 <= ||phi_bar||_2 because the projection keeps phihat in the box (the paper's
/// ||phi|| must be the estimate's bound: tau contains phihat, not phi). Using ||phi_bar||_2
/// as printed is slightly conservative (1306.4 vs 1300 with the section 4 bounds).
/// @throws std::invalid_argument if zeta_J or zeta_Y is negative or not finite.
double computeTauBound39(const TcacParams& params, double zeta_J, double zeta_Y);
/// (39) for the AC law (22): zeta_J (zeta_Y ||phi_bar||_2 + lmax(L_P) + lmax(L_D)).
double computeTauBound39(const AcParams& params, double zeta_J, double zeta_Y);
/// (39) for the law a controller runs (TCAC's or AC's form by gains.structure).
double computeTauBound39(const StewartLawGains& gains, double zeta_J, double zeta_Y);

/// Conditions 1 and 2 of Theorem 1, computable from the gains and a bound m_bar on
/// lambda_max(M) (Property 1). Condition 3 needs xi_chi and V_M(0), which depend on the
/// plant's C and the initial state, and is not evaluated here.
struct Theorem1Conditions {
  double condition1_lhs = 0.0;  ///< m_bar eps^2
  double condition1_rhs = 0.0;  ///< lmin(L_P1) lmin(K_P1^{-1})
  bool condition1 = false;      ///< lhs <= rhs
  double condition2_lhs = 0.0;  ///< eps
  double condition2_rhs = 0.0;  ///< lmin(L_P1) lmin(K_D^{-1}) / lmin(L_D)
  bool condition2 = false;      ///< lhs <= rhs
};
/// @throws std::invalid_argument if m_bar is not finite and > 0.
Theorem1Conditions evaluateTheorem1Conditions(const TcacParams& params, double m_bar);

}  // namespace fbsim::control
