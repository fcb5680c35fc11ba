#pragma once
// Energy-based adaptive L2-disturbance-attenuation controller of Ren, Sun & Fu (2014) for the
// two-link arm of section 5, with input delay h.
//
// State X = [q1, q2, p1, p2, thetahat] (R^5), p = M(q) q', theta := m_p (the payload mass).
// Hamiltonian (5.5):  H = 1/2 p' M^-1(q) p + 1/2 (q - q0)' Lambda (q - q0) + Gamma0/2 (thetahat - theta)^2.
// Its gradient dH/dX = [dH/dq; dH/dp; dH/dthetahat] with
//   dH/dq       = -1/2 [q' dM/dq_i q']_i + Lambda (q - q0)    (at constant p; M depends on q2 only)
//   dH/dp       = q'
//   dH/dthetahat = Gamma0 (thetahat - theta).
//
// Control law. Pre-feedback (5.7) (= (3.1) with B = I):
//   tau_pre = G0(q) + 1/2 Phi(q) thetahat(t) + 1/2 Phi(q) thetahat(t-h)
//             - Lambda (q - q0) - K_D q'(t-h) - K_D1 q'(t)
// Adaptive law (5.6):  thetahat' = -1/2 Gamma0^-1 Phi(q)' q'(t) - 1/2 Gamma0^-1 Phi(q)' q'(t-h),
//   thetahat(t) = phi (constant) on [-h, 0].
// L2 input (4.7):  u = -1/2 { gc^+ [Q + (J1 - R1) Q^-1 (J1 - R1)'] + h' h gc' } dH/dX,
//   gc = gd = [0; I2; 0] (5x2), gc^+ = gc' (gc has orthonormal columns),
//   J1 - R1 from (3.4)/(5.8): momentum block -K_D, (p, thetahat) block 1/2 Phi Gamma0^-1,
//   (thetahat, p) block -1/2 Gamma0^-1 Phi'. (The paper's (5.8) prints R as zero and R1
//   garbled; from (3.4) R has K_D1 and R1 has K_D in the momentum block.)
// Full law (5.9): tau = tau_pre + u. The paper's (5.10) prints tau without u: that is
// the "pre-feedback" law here. Both are offered (Arm2L2Law).
//
// Certainty equivalence: dH/dX needs the unknown theta twice: in dH/dthetahat and in M(q)
// (m3bar contains m_p) inside dH/dq. The controller evaluates both at the estimate
// thetahat(t) (so dH/dthetahat = 0 in u). An oracle mode evaluates them at the true theta;
// it is not implementable on a real arm and exists to separate the effect of certainty
// equivalence from the rest in experiments.
//
// Penalty output (4.1): z = h(X) gc' dH/dX = h q' (h constant 2x2 here, full column rank).
//
// Input delay: the paper's plant (2.2) receives tau(t, t-h), a torque assembled from
// current signals (q, q', thetahat) and remote signals delayed by h (q'(t-h), thetahat(t-h)).
// The closed loop is the delayed Hamiltonian system (3.4) exactly when the plant applies
// this tau at time t, so the controller delays the remote signals (delay lines) and the
// effort is applied at the current step without a further actuator delay.
//
// Discretisation: the controller runs at a fixed step dt in lockstep with the plant:
// computeOutput({t_k, q_k, q'_k}) with t_k = k dt returns tau_k (held over [t_k, t_{k+1})), then advance(dt)
// moves thetahat on by explicit Euler, thetahat_{k+1} = thetahat_k + dt thetahat'_k.

#include "control/controller.hpp"
#include "control/model/arm2_model.hpp"
#include "control/model/delay_line.hpp"
#include "control/model/serialize.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <string>

namespace fbsim::control {

using Vector5d = Eigen::Matrix<double, 5, 1>;
using Matrix5d = Eigen::Matrix<double, 5, 5>;

/// Which torque law is applied.
enum class Arm2L2Law {
  PreFeedback,  ///< (5.10) as printed: tau = tau_pre (no u)
  Full,         ///< (5.9): tau = tau_pre + u with u of (4.7)
};

/// Which payload value the gradient dH/dX inside u uses.
enum class Arm2GradientTheta {
  Estimate,  ///< certainty equivalence: theta := thetahat(t) (implementable; default)
  Oracle,    ///< the true theta (diagnostic only; needs Arm2L2Params::theta_oracle)
};

/// The names of the laws in a config: "full", "pre_feedback".
std::string toString(Arm2L2Law law);
/// @throws std::invalid_argument for any other name.
Arm2L2Law parseArm2L2Law(const std::string& name);
/// The names of the gradient modes in a config: "estimate", "oracle".
std::string toString(Arm2GradientTheta mode);
/// @throws std::invalid_argument for any other name.
Arm2GradientTheta parseArm2GradientTheta(const std::string& name);

/// Parameters of the controller. Sizes are fixed; the diagonal gains are stored as vectors.
/// The defaults are placeholders; the paper's numbers and the chosen gains live in the
/// scenario config (scenarios/arm2_delay/arm2_delay_config.hpp).
struct Arm2L2Params {
  Eigen::Vector2d q0{0.0, 0.0};         ///< target position q^0 [rad]                        (2.6)
  Eigen::Vector2d lambda{1.0, 1.0};     ///< Lambda = diag(lambda1, lambda2) [N m/rad]        (2.6), (5.5)
  Eigen::Vector2d k_d{1.0, 1.0};        ///< K_D = diag(k_d1, k_d2), on q'(t-h) [N m s/rad]    (5.7)
  Eigen::Vector2d k_d1{1.0, 1.0};       ///< K_D1 = diag(k_d11, k_d22), on q'(t) [N m s/rad]   (5.7)
  double gamma0 = 1.0;                  ///< Gamma0 = lambda3 [J/kg^2]                           (5.5), (5.6)
  Matrix5d Q = Matrix5d::Identity();    ///< Q of (4.7)/(4.8), symmetric positive definite
  Eigen::Matrix2d h = Eigen::Matrix2d::Identity();  ///< h(X) of (4.1), constant, full rank
  double gamma = 2.0;                   ///< attenuation level of Theorem 4.1
  double delay = 0.0;                   ///< input delay h [s]                                 (2.2)
  double dt = 1e-3;                     ///< controller step [s]
  Arm2L2Law law = Arm2L2Law::Full;
  Arm2GradientTheta gradient_theta = Arm2GradientTheta::Estimate;
  double theta_oracle = std::numeric_limits<double>::quiet_NaN();  ///< true m_p, Oracle mode only [kg]
  double thetahat_initial = 0.0;        ///< phi(t) on [-h, 0] for thetahat [kg]               (5.7)
  Eigen::Vector2d qdot_initial{0.0, 0.0}; ///< q'(t) on [-h, 0) (initial function) [rad/s]       (3.4)

  /// The config keys of the law and its gains, in the order they are written
  /// (control/model/serialize.hpp); a diagonal gain may be one number s for s I. Not
  /// keys: delay, dt, theta_oracle and qdot_initial, which belong to a run (the delay of
  /// the case, the plant's step, the true payload, the state before t = 0) and are set by
  /// whoever runs the controller. The structural conditions (Q positive definite, h full
  /// rank, Theorem 4.1's gamma): validateArm2L2Params.
  template <class Archive>
  void serialize(Archive& a) {
    a.visitEnum("law", law, [](Arm2L2Law v) { return toString(v); },
                [](const std::string& s) { return parseArm2L2Law(s); });
    a.visitEnum("gradient_theta", gradient_theta, [](Arm2GradientTheta v) { return toString(v); },
                [](const std::string& s) { return parseArm2GradientTheta(s); });
    a.visit("q0", q0, spec::finite());
    a.visit("lambda", lambda, spec::positiveDiagonal());
    a.visit("k_d", k_d, spec::positiveDiagonal());
    a.visit("k_d1", k_d1, spec::positiveDiagonal());
    a.visit("gamma0", gamma0, spec::positive());
    a.visit("Q", Q, spec::finite());
    a.visit("h", h, spec::finite());
    a.visit("gamma", gamma, spec::positive());
    a.visit("thetahat_initial", thetahat_initial, spec::finite());
  }
};

/// Checks the parameters: Lambda, K_D, K_D1, Gamma0 > 0; Q symmetric positive definite;
/// h full rank; delay >= 0; dt > 0; gamma > 0 with Theorem 4.1's two readings of (4.6):
/// gamma^2 > max(k_d1, k_d2) as the paper states in section 5, and
/// R - gd gd'/(2 gamma^2) >= 0 with R's momentum block K_D1, i.e. min(k_d11, k_d22) >= 1/(2 gamma^2);
/// Oracle mode needs a finite theta_oracle.
/// @throws std::invalid_argument naming the parameter and the problem.
void validateArm2L2Params(const Arm2L2Params& params);

/// dH/dX of (5.5) at X = [q, M(q; theta) q', thetahat], with the payload value `theta`
/// used both in M and in dH/dthetahat (true value or the estimate, see the header).
Vector5d computeArm2HamiltonianGradient(const Arm2Model& model, const Arm2L2Params& params, double theta,
                                        const Eigen::Vector2d& q, const Eigen::Vector2d& qdot, double thetahat);

/// H of (5.5) [J] at q, q' (p = M(q; theta) q') and thetahat, for payload value theta.
double computeArm2Hamiltonian(const Arm2Model& model, const Arm2L2Params& params, double theta,
                              const Eigen::Vector2d& q, const Eigen::Vector2d& qdot, double thetahat);

/// H of (5.5) and dH/dX at one fixed payload value theta (the measured dissipation's
/// truth, evaluated at every sample): the lumped constants of M(q; theta) once, sin q2
/// and cos q2 once per evaluation. The same numbers as computeArm2Hamiltonian and
/// computeArm2HamiltonianGradient with that theta.
class Arm2HamiltonianAtPayload {
 public:
  Arm2HamiltonianAtPayload(const Arm2Model& model, const Arm2L2Params& params, double theta);
  struct Value {
    double H = 0.0;                    ///< [J]
    Vector5d dHdX = Vector5d::Zero();  ///< dH/dX
  };
  Value operator()(const Eigen::Vector2d& q, const Eigen::Vector2d& qdot, double thetahat) const;

 private:
  Arm2L2Params params_;
  double theta_;
  Arm2Lumped lumped_;
};

/// Pre-feedback torque (5.7) without u [N m].
Eigen::Vector2d computeArm2PreFeedbackTorque(const Arm2Model& model, const Arm2L2Params& params,
                                             const Eigen::Vector2d& q, const Eigen::Vector2d& qdot,
                                             const Eigen::Vector2d& qdot_delayed, double thetahat,
                                             double thetahat_delayed);

/// Adaptive law (5.6): thetahat' [kg/s].
double computeArm2ThetaHatRate(const Arm2Model& model, const Arm2L2Params& params, const Eigen::Vector2d& q,
                               const Eigen::Vector2d& qdot, const Eigen::Vector2d& qdot_delayed);

/// J(X) - R(X) of (3.4)/(5.8) (5x5), R with K_D1 in the momentum block.
Matrix5d computeArm2JMinusR(const Arm2Model& model, const Arm2L2Params& params, const Eigen::Vector2d& q);

/// J1(X) - R1(X) of (3.4)/(5.8) (5x5), R1 with K_D in the momentum block.
Matrix5d computeArm2J1MinusR1(const Arm2Model& model, const Arm2L2Params& params, const Eigen::Vector2d& q);

/// L2 input u of (4.7) [N m] for a given gradient dH/dX, with Q_inv = Q^-1.
Eigen::Vector2d computeArm2L2Input(const Arm2Model& model, const Arm2L2Params& params, const Matrix5d& Q_inv,
                                   const Eigen::Vector2d& q, const Vector5d& dHdX);

/// Penalty output z = h gc' dH/dX of (4.1) (= h q').
Eigen::Vector2d computeArm2PenaltyOutput(const Arm2L2Params& params, const Vector5d& dHdX);

/// What one controller step computed (for logging and tests).
struct Arm2L2Output {
  Eigen::Vector2d tau = Eigen::Vector2d::Zero();         ///< effort applied over [t_k, t_k + dt) [N m]
  Eigen::Vector2d tau_pre = Eigen::Vector2d::Zero();     ///< pre-feedback part (5.7) [N m]
  Eigen::Vector2d u = Eigen::Vector2d::Zero();           ///< L2 part (4.7) (zero for PreFeedback) [N m]
  Eigen::Vector2d qdot_delayed = Eigen::Vector2d::Zero();  ///< q'(t_k - h) [rad/s]
  double thetahat = 0.0;                                 ///< thetahat(t_k) [kg]
  double thetahat_delayed = 0.0;                         ///< thetahat(t_k - h) [kg]
  double thetahat_rate = 0.0;                            ///< (5.6) at t_k [kg/s]
  Vector5d dHdX = Vector5d::Zero();                      ///< gradient used in u (estimate or oracle)
  Eigen::Vector2d z = Eigen::Vector2d::Zero();           ///< penalty output h q'(t_k)
};

/// Measurements of one control step.
struct Arm2L2Input {
  double t = 0.0;                                   ///< t_k = k dt [s]
  Eigen::Vector2d q = Eigen::Vector2d::Zero();      ///< joint angles q(t_k) [rad]
  Eigen::Vector2d qdot = Eigen::Vector2d::Zero();   ///< joint rates q'(t_k) [rad/s]
};

/// The controller as a unit (control/controller.hpp): input (t_k, q_k, q'_k), output
/// Arm2L2Output, state thetahat and the two delay lines (q' and thetahat).
class Arm2L2Controller {
 public:
  using Input = Arm2L2Input;
  using Output = Arm2L2Output;

  /// @throws std::invalid_argument from validateArm2Model / validateArm2L2Params.
  Arm2L2Controller(const Arm2Model& model, const Arm2L2Params& params);

  /// The law at t = t_k = k dt (k = number of previous steps): tau_k, held over
  /// [t_k, t_{k+1}). The delay lines record this step's samples q'(t_k) and thetahat(t_k)
  /// here (once per step), which is the only state it changes.
  /// @throws std::logic_error if t is not k dt (within 1e-9 s + 1e-9 |t|): the delay lines
  ///         assume lockstep sampling, or if called twice without advance;
  ///         std::invalid_argument on non-finite q or q'.
  const Output& computeOutput(const Input& in);
  /// thetahat_{k+1} = thetahat_k + dt thetahat'_k (explicit Euler), k -> k + 1.
  /// @throws std::invalid_argument if dt is not the controller's dt; std::logic_error if
  ///         computeOutput has not been called since the last advance.
  void advance(double dt);
  [[nodiscard]] const Output& output() const { return out_; }

  /// Back to t = 0 with thetahat = phi.
  void reset();

  double thetahat() const { return thetahat_; }  ///< thetahat(t_k) for the next step k
  std::int64_t steps() const { return k_; }
  const Arm2Model& model() const { return model_; }
  const Arm2L2Params& params() const { return params_; }
  const Matrix5d& Q_inv() const { return Q_inv_; }

 private:
  Arm2Model model_;
  Arm2L2Params params_;
  Matrix5d Q_inv_;
  DelayLine qdot_line_;
  DelayLine thetahat_line_;
  double thetahat_ = 0.0;
  std::int64_t k_ = 0;
  Arm2L2Output out_;
  bool have_output_ = false;
  Eigen::VectorXd scratch2_ = Eigen::VectorXd::Zero(2);
  Eigen::VectorXd scratch1_ = Eigen::VectorXd::Zero(1);
};

static_assert(Controller<Arm2L2Controller>);

}  // namespace fbsim::control
