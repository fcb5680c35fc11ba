#pragma once
// Neural adaptive anti-coupling control (NNAC) of the NNAC paper (IEEE Access, "Learning-
// based neural adaptive anti-coupling control for a class of robots under input and
// structural coupled uncertainties"), section III, for the 3-DOF arm of control/arm3_model,
// and the two baselines of its section IV. Notation of the paper: x1 = q, x2 = w = q',
// f = -H^-1 C q', g = H^-1 (5), all from the nominal model (the controller knows H and C
// exactly; what it does not know is d(t) and chi of control/coupling_uncertainty).
//
//   e1 = q - y_d,  e2 = q' - x2c
//   (16)  x2c  = -k0 int e1 - k1 e1 + y_d'
//         x2c' = -k0 e1 - k1 (q' - y_d') + y_d''          (exact, no differentiation)
//   (24)  u_c  = g^-1 [ -k2 e2 - e1 - f - phi_rho - Thetahat^T Phi + x2c' ]
//                - Dhat phi_d - 1/4 g e2
//   (25)  phi_d   = g e2 / sqrt(e2^T g g e2 + eps_d^2)
//   (36)  phi_rho = 16 e2 rho / (Gamma_r e2^T e2) * Tanh(e2/eps_rho)^T Tanh(e2/eps_rho),
//         rho = q^T q + q'^T q'  (9)
//   (26)  u = -varthetahat u_c s / sqrt(s^2 + eps_v^2),  s = e2^T g varthetahat u_c
//   (27)  Dhat'         =  Gamma_D e2^T g phi_d         - Gamma_D lambda_D Dhat
//         Thetahat'     =  Gamma_Theta Phi e2^T         - Gamma_Theta lambda_Theta Thetahat
//         varthetahat'  = -Gamma_vartheta e2^T g u_c    - Gamma_vartheta lambda_vartheta varthetahat
//   (56)  r' = -gamma0 r + rho,  r(0) = r0  (gamma0 = 5)
//
// Reading of (24): the printed (24) closes the bracket g^-1[...] before "- Dhat phi_d -
// 1/4 g e2"; with that reading, substituting (24) into (7) gives exactly the error
// dynamics (28) used by the proof (g u_c contributes -Dhat g phi_d - 1/4 g^T g e2), so it
// is the one implemented. Remark 1 reprints (24) with both terms inside the bracket,
// which does not give (28).
// The network term Thetahat^T Phi is used at acceleration level (inside g^-1[...]), as in
// (24), (27) and (28); the proof's (39) writes it inside e2^T g (...), which is
// inconsistent with (28) and (44), which drop the g.
//
// Variants (section IV: "NNAC with CUC", "NNAC without CUC", "AC without CUC"). The paper
// does not define "without coupling-uncertainty compensation (CUC)"; here CUC is the set
// of terms introduced for chi: the auxiliary signal r as a network input (for the
// internal-state part phi_2(eta), (18)-(21)), phi_rho (36) (for rho/Gamma_r in V, (35)),
// the Young term -1/4 g e2 (from (20)), and the indirect actual law (26) with its estimate
// varthetahat (27c) (for the input-related part p_tau tau, (23), (43)). Which terms each
// controller keeps is decided in exactly one place, structureOf() in nnac_controller.cpp.

#include "control/controller.hpp"
#include "control/model/arm3_model.hpp"
#include "control/model/serialize.hpp"
#include "control/rbf_network.hpp"

#include <Eigen/Core>

#include <string>

namespace fbsim::control {

enum class Arm3ControllerKind {
  kNnacCuc,    ///< "nnac_cuc": the full law (16), (24)-(27), (36), (56)
  kNnacNoCuc,  ///< "nnac": NNAC without CUC
  kAdaptive,   ///< "ac": conventional adaptive control without CUC
};

/// "nnac_cuc", "nnac", "ac".
std::string toString(Arm3ControllerKind kind);
/// @throws std::invalid_argument listing the valid names.
Arm3ControllerKind parseArm3ControllerKind(const std::string& name);

/// The terms of the full law a controller keeps.
struct NnacStructure {
  bool neural_network = true;  ///< -Thetahat^T Phi in (24), Thetahat adapted by (27)
  bool r_in_network = true;    ///< network input Phi(e2, x, r) (else Phi(e2, x))
  bool phi_rho = true;         ///< -phi_rho (36) in (24)
  bool young_term = true;      ///< -1/4 g e2 in (24)
  bool indirect_law = true;    ///< u from (26) with varthetahat adapted by (27); else u = u_c
};

/// The one place where the three controllers are defined (see the .cpp for what each
/// leaves out relative to the full law).
NnacStructure structureOf(Arm3ControllerKind kind);

/// Gains and constants. No defaults here: the paper's numbers and the chosen ones are the
/// scenario config's defaults (scenarios/arm3_coupled/arm3_coupled_config.hpp).
struct NnacParameters {
  double k0 = 0.0, k1 = 0.0, k2 = 0.0;                                 ///< (16), (24)
  double Gamma_Theta = 0.0, Gamma_vartheta = 0.0, Gamma_D = 0.0;       ///< (27)
  double lambda_Theta = 0.0, lambda_vartheta = 0.0, lambda_D = 0.0;    ///< (27)
  double gamma0 = 0.0;                                                 ///< (56) decay of r [1/s]
  double eps_rho = 0.0;   ///< (36) [rad/s]
  double eps_d = 0.0;     ///< (25) [rad/s / (kg m^2)]
  double eps_v = 0.0;     ///< (26) [(rad/s)(rad/s^2)]
  double Gamma_r = 0.0;   ///< (29), (36)
  double Theta0 = 0.0;      ///< Thetahat(0), every entry
  double vartheta0 = 0.0;   ///< varthetahat(0)
  double D0 = 0.0;          ///< Dhat(0)
  double r0 = 0.0;          ///< r(0) of (56)

  /// The config keys, in the order they are written (control/model/serialize.hpp).
  template <class Archive>
  void serialize(Archive& a) {
    a.visit("k0", k0, spec::positive());
    a.visit("k1", k1, spec::positive());
    a.visit("k2", k2, spec::positive());
    a.visit("Gamma_Theta", Gamma_Theta, spec::positive());
    a.visit("Gamma_vartheta", Gamma_vartheta, spec::positive());
    a.visit("Gamma_D", Gamma_D, spec::positive());
    a.visit("lambda_Theta", lambda_Theta, spec::positive());
    a.visit("lambda_vartheta", lambda_vartheta, spec::positive());
    a.visit("lambda_D", lambda_D, spec::positive());
    a.visit("gamma0", gamma0, spec::positive());
    a.visit("Theta0", Theta0, spec::finite());
    a.visit("vartheta0", vartheta0, spec::finite());
    a.visit("D0", D0, spec::finite());
    a.visit("r0", r0, spec::nonNegative("be >= 0 and finite (r(t) >= 0, (15))"));
    a.visit("eps_rho", eps_rho, spec::positive());
    a.visit("eps_d", eps_d, spec::positive());
    a.visit("eps_v", eps_v, spec::positive());
    a.visit("Gamma_r", Gamma_r, spec::positive());
  }
};

/// The RBF basis of Phi(e2, x, r): `nodes` centres evenly spaced on the segment from the
/// lower to the upper corner of the box below (makeRbfOnSegment), all of width `width`.
/// Input order z = [e2 (3), q (3), q' (3), r (1)]; without r_in_network the r entry is dropped.
struct NnacRbfSpec {
  int nodes = 0;
  double width = 0.0;
  Eigen::Vector3d e2_lower = Eigen::Vector3d::Zero(), e2_upper = Eigen::Vector3d::Zero();  ///< [rad/s]
  Eigen::Vector3d q_lower = Eigen::Vector3d::Zero(), q_upper = Eigen::Vector3d::Zero();    ///< [rad]
  Eigen::Vector3d qd_lower = Eigen::Vector3d::Zero(), qd_upper = Eigen::Vector3d::Zero();  ///< [rad/s]
  double r_lower = 0.0, r_upper = 0.0;

  /// The config keys, in the order they are written (control/model/serialize.hpp).
  template <class Archive>
  void serialize(Archive& a) {
    a.visit("nodes", nodes, spec::inRange(1, 1000, "be in [1, 1000]"));
    a.visit("width", width, spec::positive());
    a.visit("e2_lower", e2_lower, spec::finite());
    a.visit("e2_upper", e2_upper, spec::finite());
    a.visit("q_lower", q_lower, spec::finite());
    a.visit("q_upper", q_upper, spec::finite());
    a.visit("qd_lower", qd_lower, spec::finite());
    a.visit("qd_upper", qd_upper, spec::finite());
    a.visit("r_lower", r_lower, spec::finite());
    a.visit("r_upper", r_upper, spec::finite());
  }
};

struct NnacModel {
  Arm3ControllerKind kind = Arm3ControllerKind::kNnacCuc;
  NnacStructure structure;
  Arm3Model arm;          ///< nominal model giving f and g
  NnacParameters params;
  RbfModel rbf;           ///< 10 inputs with r_in_network, else 9; 0 nodes without a network
};

/// @throws std::invalid_argument naming the parameter: a gain, adaptive gain, damping,
///         eps or Gamma_r not positive and finite (those of terms the variant does not
///         use are not checked), an invalid arm model or RBF spec.
NnacModel makeNnacModel(Arm3ControllerKind kind, const Arm3Model& arm, const NnacParameters& params,
                        const NnacRbfSpec& rbf);

/// Controller state.
struct NnacState {
  Eigen::Vector3d e1_integral = Eigen::Vector3d::Zero();  ///< int_0^t e1 (16) [rad s]
  Eigen::MatrixXd Theta_hat;   ///< N x 3 network weights (27)
  double vartheta_hat = 0.0;   ///< (27); constant (= vartheta0, unused) without the indirect law
  double D_hat = 0.0;          ///< (27)
  double r = 0.0;              ///< auxiliary signal (56), integrated by every variant (recorded)
};

/// The state at t = 0 from the parameters' initial values.
NnacState makeInitialNnacState(const NnacModel& model);

/// Measurements and reference at time t.
struct NnacInput {
  double t = 0.0;
  Eigen::Vector3d q = Eigen::Vector3d::Zero(), qdot = Eigen::Vector3d::Zero();  ///< measured q [rad], q' [rad/s]
  Eigen::Vector3d yd = Eigen::Vector3d::Zero(), yd_dot = Eigen::Vector3d::Zero(), yd_ddot = Eigen::Vector3d::Zero();
};

/// Everything one evaluation computes.
struct NnacOutput {
  Eigen::Vector3d u = Eigen::Vector3d::Zero();        ///< control torque tau sent to the joints [N m]
  Eigen::Vector3d u_c = Eigen::Vector3d::Zero();      ///< nominal law (24) [N m]
  Eigen::Vector3d e1 = Eigen::Vector3d::Zero(), e2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d x2c = Eigen::Vector3d::Zero(), x2c_dot = Eigen::Vector3d::Zero();
  Eigen::Vector3d phi_d = Eigen::Vector3d::Zero();    ///< (25)
  Eigen::Vector3d phi_rho = Eigen::Vector3d::Zero();  ///< (36), zero if unused
  Eigen::Vector3d nn = Eigen::Vector3d::Zero();       ///< Thetahat^T Phi, zero if unused
  Eigen::VectorXd Phi;                                ///< basis (N), empty without a network
  Eigen::VectorXd z;                                  ///< the network's input [e2, q, q', (r)], empty without one
  double rho = 0.0;                                   ///< q^T q + q'^T q'
  double s = 0.0;                                     ///< e2^T g varthetahat u_c of (26)
  Arm3Data dyn;                                       ///< H, g, C, f at the measured state
};

/// Evaluates the law at `input` with state `state` (no state change).
/// @throws std::invalid_argument if the input is not finite; std::runtime_error as
///         computeArm3Dynamics.
void computeNnacOutput(const NnacModel& model, const NnacState& state, const NnacInput& input, NnacOutput& out);

/// Time derivative of the state.
struct NnacStateRate {
  Eigen::Vector3d e1_integral = Eigen::Vector3d::Zero();
  Eigen::MatrixXd Theta_hat;
  double vartheta_hat = 0.0, D_hat = 0.0, r = 0.0;
};

/// Right-hand sides of (27), (56) and de1_integral/dt = e1 at the evaluation `out`.
void computeNnacStateRate(const NnacModel& model, const NnacState& state, const NnacOutput& out,
                          NnacStateRate& rate);

/// Advances the state by dt from the rates at `out` (explicit Euler; r of (56) exactly,
/// with rho held over the step, as it is linear in r).
/// @throws std::invalid_argument if dt <= 0.
void stepNnacState(const NnacModel& model, NnacState& state, const NnacOutput& out, double dt);
/// The same with the rates written into `rate` (reused: no allocation once sized).
void stepNnacState(const NnacModel& model, NnacState& state, const NnacOutput& out, double dt, NnacStateRate& rate);

// ---- building blocks (each tested on its own in tests/test_nnac_controller.cpp) ----

/// (16): x2c = -k0 int e1 - k1 e1 + y_d'.
Eigen::Vector3d computeVirtualControl(double k0, double k1, const Eigen::Vector3d& e1_integral,
                                      const Eigen::Vector3d& e1, const Eigen::Vector3d& yd_dot);
/// Time derivative of (16): x2c' = -k0 e1 - k1 e1' + y_d''.
Eigen::Vector3d computeVirtualControlRate(double k0, double k1, const Eigen::Vector3d& e1,
                                          const Eigen::Vector3d& e1_dot, const Eigen::Vector3d& yd_ddot);
/// (25) phi_d = g e2 / sqrt(e2^T g^T g e2 + eps_d^2). @throws std::invalid_argument if eps_d <= 0.
Eigen::Vector3d computePhiD(const Eigen::Matrix3d& g, const Eigen::Vector3d& e2, double eps_d);
/// (36) phi_rho, evaluated as 16 rho / Gamma_r * S(e2) e2 with S = |Tanh(e2/eps)|^2 / |e2|^2,
/// S -> 1/eps^2 as e2 -> 0, so phi_rho -> 16 rho e2 / (Gamma_r eps^2) -> 0 (no 0/0); exactly
/// zero at e2 = 0. @throws std::invalid_argument if eps_rho <= 0 or Gamma_r <= 0.
Eigen::Vector3d computePhiRho(double rho, const Eigen::Vector3d& e2, double eps_rho, double Gamma_r);
/// (26) u = -varthetahat u_c s / sqrt(s^2 + eps_v^2), s = e2^T g varthetahat u_c.
/// @throws std::invalid_argument if eps_v <= 0.
Eigen::Vector3d computeActualControl(const Eigen::Vector3d& u_c, const Eigen::Vector3d& e2, const Eigen::Matrix3d& g,
                                     double vartheta_hat, double eps_v);
/// (27), first line.
double computeDHatRate(double Gamma_D, double lambda_D, double D_hat, const Eigen::Vector3d& e2,
                       const Eigen::Matrix3d& g, const Eigen::Vector3d& phi_d);
/// (27), second line (N x 3).
Eigen::MatrixXd computeThetaHatRate(double Gamma_Theta, double lambda_Theta, const Eigen::MatrixXd& Theta_hat,
                                    const Eigen::VectorXd& Phi, const Eigen::Vector3d& e2);
/// The same into `rate` (the same numbers; no allocation once rate is N x 3).
void computeThetaHatRate(double Gamma_Theta, double lambda_Theta, const Eigen::MatrixXd& Theta_hat,
                         const Eigen::VectorXd& Phi, const Eigen::Vector3d& e2, Eigen::MatrixXd& rate);
/// (27), third line.
double computeVarthetaHatRate(double Gamma_vartheta, double lambda_vartheta, double vartheta_hat,
                              const Eigen::Vector3d& e2, const Eigen::Matrix3d& g, const Eigen::Vector3d& u_c);
/// (56) r' = -gamma0 r + rho.
double computeAuxiliarySignalRate(double gamma0, double r, double rho);

/// Wires model and state for a lockstep loop: computeOutput at t_k, then advance(dt).
class Arm3Controller {
 public:
  using Input = NnacInput;
  using Output = NnacOutput;

  explicit Arm3Controller(NnacModel model);

  /// Evaluates the law at the current state (see computeNnacOutput).
  const NnacOutput& computeOutput(const NnacInput& input);
  /// Advances the state by dt from the last output. @throws std::logic_error if
  /// computeOutput has not been called since the last advance.
  void advance(double dt);
  /// Back to the initial state of the model (makeInitialNnacState).
  void reset();

  [[nodiscard]] const NnacModel& model() const { return model_; }
  [[nodiscard]] const NnacState& state() const { return state_; }
  [[nodiscard]] const NnacOutput& output() const { return out_; }

 private:
  NnacModel model_;
  NnacState state_;
  NnacOutput out_;
  NnacStateRate rate_;  // advance()'s rates, reused
  bool have_output_ = false;
};

static_assert(Controller<Arm3Controller>);

}  // namespace fbsim::control
