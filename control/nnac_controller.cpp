#include "control/nnac_controller.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace fbsim::control {

std::string toString(Arm3ControllerKind kind) {
  switch (kind) {
    case Arm3ControllerKind::kNnacCuc: return "nnac_cuc";
    case Arm3ControllerKind::kNnacNoCuc: return "nnac";
    case Arm3ControllerKind::kAdaptive: return "ac";
  }
  return "unknown";
}

Arm3ControllerKind parseArm3ControllerKind(const std::string& name) {
  if (name == "nnac_cuc") return Arm3ControllerKind::kNnacCuc;
  if (name == "nnac") return Arm3ControllerKind::kNnacNoCuc;
  if (name == "ac") return Arm3ControllerKind::kAdaptive;
  throw std::invalid_argument("unknown controller '" + name + "': expected nnac_cuc, nnac or ac");
}

NnacStructure structureOf(Arm3ControllerKind kind) {
  NnacStructure s;  // all terms on: the full law
  switch (kind) {
    case Arm3ControllerKind::kNnacCuc:
      // NNAC with CUC: (16), (24) with every term, (25), (26), (27), (36), network Phi(e2, x, r).
      break;
    case Arm3ControllerKind::kNnacNoCuc:
      // NNAC without CUC leaves out, relative to the full law: r as a network input (the
      // network is Phi(e2, x)), phi_rho (36), the Young term -1/4 g e2, and the indirect
      // law (26) with its estimate varthetahat (27, third line): u = u_c. It keeps the
      // virtual control (16), the feedback and model terms of (24), the network
      // -Thetahat^T Phi with its law (27) and the disturbance-bound term -Dhat phi_d (25), (27).
      s.r_in_network = false;
      s.phi_rho = false;
      s.young_term = false;
      s.indirect_law = false;
      break;
    case Arm3ControllerKind::kAdaptive:
      // Conventional adaptive control without CUC leaves out everything NNAC without CUC
      // leaves out and, in addition, the neural network (no Thetahat^T Phi, no Thetahat
      // law): u = g^-1 [-k2 e2 - e1 - f + x2c'] - Dhat phi_d with the adaptive bound Dhat of (27).
      s.neural_network = false;
      s.r_in_network = false;
      s.phi_rho = false;
      s.young_term = false;
      s.indirect_law = false;
      break;
  }
  return s;
}

namespace {

void requirePositive(double v, const char* name) {
  if (!std::isfinite(v) || v <= 0.0) {
    throw std::invalid_argument(std::string("NnacParameters: ") + name + " = " + std::to_string(v) +
                                " must be positive and finite");
  }
}

void requireFinite(double v, const char* name) {
  if (!std::isfinite(v)) {
    throw std::invalid_argument(std::string("NnacParameters: ") + name + " must be finite");
  }
}

void requireFiniteVector(const Eigen::Vector3d& v, const char* name) {
  if (!v.allFinite()) {
    throw std::invalid_argument(std::string("computeNnacOutput: input ") + name + " is not finite");
  }
}

}  // namespace

NnacModel makeNnacModel(Arm3ControllerKind kind, const Arm3Model& arm, const NnacParameters& params,
                        const NnacRbfSpec& rbf) {
  validateArm3Model(arm);
  NnacModel model;
  model.kind = kind;
  model.structure = structureOf(kind);
  model.arm = arm;
  model.params = params;
  const NnacStructure& s = model.structure;
  const NnacParameters& p = params;
  requirePositive(p.k0, "k0");
  requirePositive(p.k1, "k1");
  requirePositive(p.k2, "k2");
  requirePositive(p.Gamma_D, "Gamma_D");
  requirePositive(p.lambda_D, "lambda_D");
  requirePositive(p.eps_d, "eps_d");
  requirePositive(p.gamma0, "gamma0");
  requireFinite(p.D0, "D0");
  requireFinite(p.r0, "r0");
  if (p.r0 < 0.0) {
    throw std::invalid_argument("NnacParameters: r0 = " + std::to_string(p.r0) + " must be >= 0 (r(t) >= 0, (15))");
  }
  if (s.neural_network) {
    requirePositive(p.Gamma_Theta, "Gamma_Theta");
    requirePositive(p.lambda_Theta, "lambda_Theta");
    requireFinite(p.Theta0, "Theta0");
  }
  if (s.phi_rho) {
    requirePositive(p.eps_rho, "eps_rho");
    requirePositive(p.Gamma_r, "Gamma_r");
  }
  if (s.indirect_law) {
    requirePositive(p.Gamma_vartheta, "Gamma_vartheta");
    requirePositive(p.lambda_vartheta, "lambda_vartheta");
    requirePositive(p.eps_v, "eps_v");
    requireFinite(p.vartheta0, "vartheta0");
  }
  if (s.neural_network) {
    if (rbf.nodes < 1) {
      throw std::invalid_argument("NnacRbfSpec: nodes = " + std::to_string(rbf.nodes) + " must be >= 1");
    }
    const int n_in = s.r_in_network ? 10 : 9;
    Eigen::VectorXd lower(n_in), upper(n_in);
    lower.segment<3>(0) = rbf.e2_lower;
    lower.segment<3>(3) = rbf.q_lower;
    lower.segment<3>(6) = rbf.qd_lower;
    upper.segment<3>(0) = rbf.e2_upper;
    upper.segment<3>(3) = rbf.q_upper;
    upper.segment<3>(6) = rbf.qd_upper;
    if (s.r_in_network) {
      lower(9) = rbf.r_lower;
      upper(9) = rbf.r_upper;
    }
    if (!lower.allFinite() || !upper.allFinite()) {
      throw std::invalid_argument("NnacRbfSpec: the centre box must be finite");
    }
    model.rbf = makeRbfOnSegment(lower, upper, rbf.nodes, rbf.width);
  }
  return model;
}

NnacState makeInitialNnacState(const NnacModel& model) {
  NnacState state;
  state.e1_integral.setZero();
  state.Theta_hat = Eigen::MatrixXd::Constant(model.rbf.size(), 3, model.params.Theta0);
  state.vartheta_hat = model.params.vartheta0;
  state.D_hat = model.params.D0;
  state.r = model.params.r0;
  return state;
}

Eigen::Vector3d computeVirtualControl(double k0, double k1, const Eigen::Vector3d& e1_integral,
                                      const Eigen::Vector3d& e1, const Eigen::Vector3d& yd_dot) {
  return -k0 * e1_integral - k1 * e1 + yd_dot;
}

Eigen::Vector3d computeVirtualControlRate(double k0, double k1, const Eigen::Vector3d& e1,
                                          const Eigen::Vector3d& e1_dot, const Eigen::Vector3d& yd_ddot) {
  return -k0 * e1 - k1 * e1_dot + yd_ddot;
}

Eigen::Vector3d computePhiD(const Eigen::Matrix3d& g, const Eigen::Vector3d& e2, double eps_d) {
  if (!std::isfinite(eps_d) || eps_d <= 0.0) {
    throw std::invalid_argument("computePhiD: eps_d = " + std::to_string(eps_d) + " must be positive");
  }
  const Eigen::Vector3d ge2 = g * e2;
  return ge2 / std::sqrt(ge2.squaredNorm() + eps_d * eps_d);
}

Eigen::Vector3d computePhiRho(double rho, const Eigen::Vector3d& e2, double eps_rho, double Gamma_r) {
  if (!std::isfinite(eps_rho) || eps_rho <= 0.0) {
    throw std::invalid_argument("computePhiRho: eps_rho = " + std::to_string(eps_rho) + " must be positive");
  }
  if (!std::isfinite(Gamma_r) || Gamma_r <= 0.0) {
    throw std::invalid_argument("computePhiRho: Gamma_r = " + std::to_string(Gamma_r) + " must be positive");
  }
  const double m = e2.cwiseAbs().maxCoeff();
  if (m == 0.0) {
    return Eigen::Vector3d::Zero();  // the limit e2 -> 0
  }
  // S = sum tanh^2(e2_i/eps) / |e2|^2 = sum h_i^2 w_i^2 / (eps^2 sum w_i^2),
  // h_i = tanh(x_i) / x_i (-> 1 at x_i = 0), x_i = e2_i / eps, w_i = e2_i / max|e2_j|:
  // no 0/0 and no underflow of e2^T e2 however small e2 is.
  const Eigen::Vector3d w = e2 / m;
  double num = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double x = e2(i) / eps_rho;
    const double h = x == 0.0 ? 1.0 : std::tanh(x) / x;
    num += h * h * w(i) * w(i);
  }
  const double S = num / (eps_rho * eps_rho * w.squaredNorm());
  return (16.0 * rho / Gamma_r * S) * e2;
}

Eigen::Vector3d computeActualControl(const Eigen::Vector3d& u_c, const Eigen::Vector3d& e2, const Eigen::Matrix3d& g,
                                     double vartheta_hat, double eps_v) {
  if (!std::isfinite(eps_v) || eps_v <= 0.0) {
    throw std::invalid_argument("computeActualControl: eps_v = " + std::to_string(eps_v) + " must be positive");
  }
  const double s = e2.dot(g * (vartheta_hat * u_c));
  return -vartheta_hat * u_c * (s / std::sqrt(s * s + eps_v * eps_v));
}

double computeDHatRate(double Gamma_D, double lambda_D, double D_hat, const Eigen::Vector3d& e2,
                       const Eigen::Matrix3d& g, const Eigen::Vector3d& phi_d) {
  return Gamma_D * e2.dot(g * phi_d) - Gamma_D * lambda_D * D_hat;
}

void computeThetaHatRate(double Gamma_Theta, double lambda_Theta, const Eigen::MatrixXd& Theta_hat,
                         const Eigen::VectorXd& Phi, const Eigen::Vector3d& e2, Eigen::MatrixXd& rate) {
  if (Theta_hat.rows() != Phi.size() || Theta_hat.cols() != 3) {
    throw std::invalid_argument("computeThetaHatRate: Theta_hat is " + std::to_string(Theta_hat.rows()) + " x " +
                                std::to_string(Theta_hat.cols()) + ", expected " + std::to_string(Phi.size()) +
                                " x 3");
  }
  // Gamma Phi e2^T - Gamma lambda Theta_hat, element by element as the one expression
  // would evaluate it (the outer product first, then the difference), without its temporary.
  rate.noalias() = Gamma_Theta * Phi * e2.transpose();
  rate -= Gamma_Theta * lambda_Theta * Theta_hat;
}

Eigen::MatrixXd computeThetaHatRate(double Gamma_Theta, double lambda_Theta, const Eigen::MatrixXd& Theta_hat,
                                    const Eigen::VectorXd& Phi, const Eigen::Vector3d& e2) {
  Eigen::MatrixXd rate;
  computeThetaHatRate(Gamma_Theta, lambda_Theta, Theta_hat, Phi, e2, rate);
  return rate;
}

double computeVarthetaHatRate(double Gamma_vartheta, double lambda_vartheta, double vartheta_hat,
                              const Eigen::Vector3d& e2, const Eigen::Matrix3d& g, const Eigen::Vector3d& u_c) {
  return -Gamma_vartheta * e2.dot(g * u_c) - Gamma_vartheta * lambda_vartheta * vartheta_hat;
}

double computeAuxiliarySignalRate(double gamma0, double r, double rho) { return -gamma0 * r + rho; }

void computeNnacOutput(const NnacModel& model, const NnacState& state, const NnacInput& input, NnacOutput& out) {
  requireFiniteVector(input.q, "q");
  requireFiniteVector(input.qdot, "qdot");
  requireFiniteVector(input.yd, "yd");
  requireFiniteVector(input.yd_dot, "yd_dot");
  requireFiniteVector(input.yd_ddot, "yd_ddot");
  const NnacParameters& p = model.params;
  const NnacStructure& s = model.structure;

  computeArm3Dynamics(model.arm, input.q, input.qdot, out.dyn);
  const Eigen::Matrix3d& H = out.dyn.H;  // g^-1
  const Eigen::Matrix3d& g = out.dyn.g;

  out.e1 = input.q - input.yd;
  out.x2c = computeVirtualControl(p.k0, p.k1, state.e1_integral, out.e1, input.yd_dot);
  out.e2 = input.qdot - out.x2c;
  out.x2c_dot = computeVirtualControlRate(p.k0, p.k1, out.e1, input.qdot - input.yd_dot, input.yd_ddot);
  out.rho = input.q.squaredNorm() + input.qdot.squaredNorm();

  out.phi_d = computePhiD(g, out.e2, p.eps_d);
  out.phi_rho = s.phi_rho ? computePhiRho(out.rho, out.e2, p.eps_rho, p.Gamma_r) : Eigen::Vector3d::Zero();
  if (s.neural_network) {
    Eigen::VectorXd& z = out.z;
    z.resize(model.rbf.inputSize());
    z.segment<3>(0) = out.e2;
    z.segment<3>(3) = input.q;
    z.segment<3>(6) = input.qdot;
    if (s.r_in_network) {
      z(9) = state.r;
    }
    computeRbfBasis(model.rbf, z, out.Phi);
    out.nn = state.Theta_hat.transpose() * out.Phi;
  } else {
    out.Phi.resize(0);
    out.z.resize(0);
    out.nn.setZero();
  }

  // (24)
  const Eigen::Vector3d bracket = -p.k2 * out.e2 - out.e1 - out.dyn.f - out.phi_rho - out.nn + out.x2c_dot;
  out.u_c = H * bracket - state.D_hat * out.phi_d;
  if (s.young_term) {
    out.u_c -= 0.25 * (g * out.e2);
  }
  // (26) or u = u_c
  out.s = out.e2.dot(g * (state.vartheta_hat * out.u_c));
  out.u = s.indirect_law ? computeActualControl(out.u_c, out.e2, g, state.vartheta_hat, p.eps_v) : out.u_c;
}

void computeNnacStateRate(const NnacModel& model, const NnacState& state, const NnacOutput& out,
                          NnacStateRate& rate) {
  const NnacParameters& p = model.params;
  const NnacStructure& s = model.structure;
  rate.e1_integral = out.e1;
  rate.D_hat = computeDHatRate(p.Gamma_D, p.lambda_D, state.D_hat, out.e2, out.dyn.g, out.phi_d);
  if (s.neural_network) {
    computeThetaHatRate(p.Gamma_Theta, p.lambda_Theta, state.Theta_hat, out.Phi, out.e2, rate.Theta_hat);
  } else {
    rate.Theta_hat.resize(0, 3);
  }
  rate.vartheta_hat = s.indirect_law ? computeVarthetaHatRate(p.Gamma_vartheta, p.lambda_vartheta,
                                                              state.vartheta_hat, out.e2, out.dyn.g, out.u_c)
                                     : 0.0;
  rate.r = computeAuxiliarySignalRate(p.gamma0, state.r, out.rho);
}

void stepNnacState(const NnacModel& model, NnacState& state, const NnacOutput& out, double dt) {
  NnacStateRate rate;
  stepNnacState(model, state, out, dt, rate);
}

void stepNnacState(const NnacModel& model, NnacState& state, const NnacOutput& out, double dt, NnacStateRate& rate) {
  if (!std::isfinite(dt) || dt <= 0.0) {
    throw std::invalid_argument("stepNnacState: dt = " + std::to_string(dt) + " must be positive");
  }
  computeNnacStateRate(model, state, out, rate);
  state.e1_integral += dt * rate.e1_integral;
  state.D_hat += dt * rate.D_hat;
  if (model.structure.neural_network) {
    state.Theta_hat += dt * rate.Theta_hat;
  }
  state.vartheta_hat += dt * rate.vartheta_hat;
  // (56) is linear in r: r_{k+1} = e^{-gamma0 dt} r_k + (1 - e^{-gamma0 dt}) / gamma0 * rho_k.
  const double a = model.params.gamma0;
  state.r = std::exp(-a * dt) * state.r - std::expm1(-a * dt) / a * out.rho;
}

Arm3Controller::Arm3Controller(NnacModel model) : model_(std::move(model)), state_(makeInitialNnacState(model_)) {}

const NnacOutput& Arm3Controller::computeOutput(const NnacInput& input) {
  computeNnacOutput(model_, state_, input, out_);
  have_output_ = true;
  return out_;
}

void Arm3Controller::reset() {
  state_ = makeInitialNnacState(model_);
  out_ = NnacOutput{};
  have_output_ = false;
}

void Arm3Controller::advance(double dt) {
  if (!have_output_) {
    throw std::logic_error("Arm3Controller::advance: computeOutput must run first at this step");
  }
  stepNnacState(model_, state_, out_, dt, rate_);
  have_output_ = false;
}

}  // namespace fbsim::control
