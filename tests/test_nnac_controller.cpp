// NNAC law and its baselines (control/nnac_controller): each building block against hand
// values, phi_rho as e2 -> 0, the sign property of (26), the adaptive laws' right-hand
// sides, the reading of (24) against the error dynamics (28) of the proof, and a short
// closed loop on the exact nominal plant.

#include "control/nnac_controller.hpp"
#include "scenarios/arm3_coupled/arm3_coupled_config.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>
#include <stdexcept>

namespace fbsim::control {
namespace {

TEST(NnacBlocks, VirtualControlAndItsRate) {
  // (16) with k0 = 3, k1 = 6: x2c = -3 (1, 0, -1) - 6 (0.1, 0.2, 0) + (0.5, 0, 1) = (-3.1, -1.2, 4).
  const Eigen::Vector3d x2c =
      computeVirtualControl(3.0, 6.0, Eigen::Vector3d(1, 0, -1), Eigen::Vector3d(0.1, 0.2, 0), Eigen::Vector3d(0.5, 0, 1));
  EXPECT_LT((x2c - Eigen::Vector3d(-3.1, -1.2, 4.0)).norm(), 1e-15);
  // x2c' = -3 (0.1, 0.2, 0) - 6 (1, -1, 0.5) + (0, 0, 2) = (-6.3, 5.4, -1).
  const Eigen::Vector3d rate = computeVirtualControlRate(3.0, 6.0, Eigen::Vector3d(0.1, 0.2, 0),
                                                         Eigen::Vector3d(1, -1, 0.5), Eigen::Vector3d(0, 0, 2));
  EXPECT_LT((rate - Eigen::Vector3d(-6.3, 5.4, -1.0)).norm(), 1e-15);
}

TEST(NnacBlocks, PhiDHandValue) {
  // (25): g = diag(2, 1, 0.5), e2 = (1, 0, 2): g e2 = (2, 0, 1), |g e2|^2 = 5, eps_d = 2:
  // phi_d = (2, 0, 1) / sqrt(5 + 4) = (2, 0, 1) / 3.
  const Eigen::Matrix3d g = Eigen::Vector3d(2.0, 1.0, 0.5).asDiagonal();
  const Eigen::Vector3d phi = computePhiD(g, Eigen::Vector3d(1, 0, 2), 2.0);
  EXPECT_LT((phi - Eigen::Vector3d(2.0, 0.0, 1.0) / 3.0).norm(), 1e-15);
  // |phi_d| < 1 always, -> g e2 / |g e2| for large e2.
  EXPECT_NEAR(computePhiD(g, Eigen::Vector3d(1e8, 0, 2e8), 2.0).norm(), 1.0, 1e-15);
  EXPECT_THROW(computePhiD(g, Eigen::Vector3d::Zero(), 0.0), std::invalid_argument);
}

TEST(NnacBlocks, PhiRhoHandValues) {
  // (36): e2 = (1, 0, 0), eps = 1, rho = 2, Gamma_r = 4:
  // 16 * 2 / (4 * 1) * tanh^2(1) * (1, 0, 0) = 8 tanh^2(1) (1, 0, 0).
  const double t1 = std::tanh(1.0);
  Eigen::Vector3d phi = computePhiRho(2.0, Eigen::Vector3d(1, 0, 0), 1.0, 4.0);
  EXPECT_LT((phi - Eigen::Vector3d(8.0 * t1 * t1, 0, 0)).norm(), 1e-14);
  // e2 = (0.5, -0.5, 0), eps = 0.5: Tanh^T Tanh = 2 tanh^2(1), e2^T e2 = 0.5:
  // 16 * 1 / (2 * 0.5) * 2 tanh^2(1) * e2 = 32 tanh^2(1) e2 (rho = 1, Gamma_r = 2).
  phi = computePhiRho(1.0, Eigen::Vector3d(0.5, -0.5, 0), 0.5, 2.0);
  EXPECT_LT((phi - 32.0 * t1 * t1 * Eigen::Vector3d(0.5, -0.5, 0)).norm(), 1e-14);
  // e2^T phi_rho = 16 rho / Gamma_r * Tanh^T Tanh, the identity (35) is built on.
  const Eigen::Vector3d e2(0.3, -1.2, 0.05);
  const Eigen::Vector3d th(std::tanh(0.3 / 0.7), std::tanh(-1.2 / 0.7), std::tanh(0.05 / 0.7));
  EXPECT_NEAR(e2.dot(computePhiRho(1.7, e2, 0.7, 3.0)), 16.0 * 1.7 / 3.0 * th.squaredNorm(), 1e-13);
}

TEST(NnacBlocks, PhiRhoVanishesSmoothlyAsE2GoesToZero) {
  // For small e2, tanh(x) = x - x^3/3: phi_rho = 16 rho/(Gamma_r eps^2) e2 (1 + O(|e2/eps|^2)),
  // so phi_rho -> 0 linearly and is exactly 0 at e2 = 0 (the limit, no 0/0).
  const double rho = 1.3, eps = 0.4, Gr = 5.0, slope = 16.0 * rho / (Gr * eps * eps);
  EXPECT_EQ(computePhiRho(rho, Eigen::Vector3d::Zero(), eps, Gr), Eigen::Vector3d::Zero());
  const Eigen::Vector3d dir(1.0, -2.0, 0.5);
  for (double scale : {1e-3, 1e-6, 1e-12, 1e-100, 1e-200, 1e-310}) {
    const Eigen::Vector3d e2 = scale * dir;
    const Eigen::Vector3d phi = computePhiRho(rho, e2, eps, Gr);
    ASSERT_TRUE(phi.allFinite()) << scale;
    // Relative deviation from the linear limit is ~|e2|^2 / eps^2: <= 4e-5 at 1e-3. Compared
    // per component (a norm of 1e-200 would underflow when squared); 1e-310 is subnormal,
    // where e2 itself carries only a few digits: 1e-3 relative.
    const double tol = scale >= 1e-200 ? std::max(1e-14, 1e-4 * (scale / 1e-3) * (scale / 1e-3)) : 1e-3;
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(phi(i) / e2(i), slope, tol * slope) << "scale " << scale << " component " << i;
    }
  }
  // Along one axis: tanh^2(x/eps)/x^2 -> 1/eps^2 with the x^4 term of tanh^2 = x^2 - 2x^4/3.
  const double x = 1e-2;
  const Eigen::Vector3d phi = computePhiRho(rho, Eigen::Vector3d(x, 0, 0), eps, Gr);
  const double ratio_expected = (1.0 - 2.0 / 3.0 * (x / eps) * (x / eps)) / (eps * eps);
  EXPECT_NEAR(phi(0) / (16.0 * rho / Gr * x), ratio_expected, 1e-6 / (eps * eps));
}

TEST(NnacBlocks, ActualLawHandValueAndSignProperty) {
  // (26): u_c = (1, 2, 0), e2 = (1, 0, 0), g = I, varthetahat = 2, eps_v = 1:
  // s = e2^T g 2 u_c = 2, u = -2 u_c * 2 / sqrt(4 + 1) = -(4/sqrt 5)(1, 2, 0).
  const Eigen::Vector3d u =
      computeActualControl(Eigen::Vector3d(1, 2, 0), Eigen::Vector3d(1, 0, 0), Eigen::Matrix3d::Identity(), 2.0, 1.0);
  EXPECT_LT((u - (-4.0 / std::sqrt(5.0)) * Eigen::Vector3d(1, 2, 0)).norm(), 1e-15);
  // e2^T g u = -s^2 / sqrt(s^2 + eps_v^2) <= 0 whatever the inputs, the property (23)
  // and (39) rely on.
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> v(-3.0, 3.0);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d uc(v(rng), v(rng), v(rng)), e2(v(rng), v(rng), v(rng));
    Eigen::Matrix3d A;
    A << v(rng), v(rng), v(rng), v(rng), v(rng), v(rng), v(rng), v(rng), v(rng);
    const Eigen::Matrix3d g = A * A.transpose() + Eigen::Matrix3d::Identity();
    const double th = 0.5 + std::abs(v(rng));
    const Eigen::Vector3d uu = computeActualControl(uc, e2, g, th, 0.3);
    const double s = e2.dot(g * (th * uc));
    EXPECT_NEAR(e2.dot(g * uu), -s * s / std::sqrt(s * s + 0.09), 1e-12 * (1 + s * s));
    EXPECT_LE(e2.dot(g * uu), 0.0);
  }
  EXPECT_THROW(computeActualControl(Eigen::Vector3d::Ones(), Eigen::Vector3d::Ones(), Eigen::Matrix3d::Identity(),
                                    1.0, 0.0),
               std::invalid_argument);
}

TEST(NnacBlocks, AdaptiveLawRightHandSides) {
  const Eigen::Matrix3d g = Eigen::Vector3d(2.0, 1.0, 0.5).asDiagonal();
  const Eigen::Vector3d e2(1.0, -1.0, 2.0);
  // (27a): Gamma_D = 2, lambda_D = 5, Dhat = 0.1, phi_d = (0.5, 0, 1):
  // e2^T g phi_d = 1*2*0.5 + 0 + 2*0.5*1 = 2 -> 2*2 - 2*5*0.1 = 3.
  EXPECT_NEAR(computeDHatRate(2.0, 5.0, 0.1, e2, g, Eigen::Vector3d(0.5, 0, 1)), 3.0, 1e-15);
  // (27b): Gamma = 3, lambda = 0.2, Phi = (1, 0.5), Thetahat = [[1, 0, 0], [0, 2, 0]]:
  // 3 Phi e2^T - 0.6 Thetahat = [[3, -3, 6], [1.5, -1.5, 3]] - [[0.6, 0, 0], [0, 1.2, 0]].
  Eigen::MatrixXd Th(2, 3);
  Th << 1, 0, 0, 0, 2, 0;
  Eigen::MatrixXd expected(2, 3);
  expected << 2.4, -3.0, 6.0, 1.5, -2.7, 3.0;
  EXPECT_LT((computeThetaHatRate(3.0, 0.2, Th, Eigen::Vector2d(1.0, 0.5), e2) - expected).norm(), 1e-14);
  EXPECT_THROW(computeThetaHatRate(3.0, 0.2, Th, Eigen::Vector3d::Ones(), e2), std::invalid_argument);
  {
    // The form into a reused matrix (the controller's step) is the literal expression bit
    // for bit, at a network's size and with rounding in every term.
    const Eigen::MatrixXd Th_big = Eigen::MatrixXd::Random(40, 3);
    const Eigen::VectorXd Phi = Eigen::VectorXd::Random(40).cwiseAbs();
    const Eigen::Vector3d e2_r = Eigen::Vector3d::Random();
    const double Gamma = 7.3, lambda = 0.013;
    const Eigen::MatrixXd literal = Gamma * Phi * e2_r.transpose() - Gamma * lambda * Th_big;
    Eigen::MatrixXd into = Eigen::MatrixXd::Constant(40, 3, 99.0);
    computeThetaHatRate(Gamma, lambda, Th_big, Phi, e2_r, into);
    EXPECT_EQ(into, literal);
    EXPECT_EQ(computeThetaHatRate(Gamma, lambda, Th_big, Phi, e2_r), literal);
  }
  // (27c): Gamma = 2, lambda = 0.1, varthetahat = 1.5, u_c = (1, 1, 1):
  // e2^T g u_c = 2 - 1 + 1 = 2 -> -2*2 - 2*0.1*1.5 = -4.3.
  EXPECT_NEAR(computeVarthetaHatRate(2.0, 0.1, 1.5, e2, g, Eigen::Vector3d::Ones()), -4.3, 1e-15);
  // (56): r' = -5 * 2 + 0.75 = -9.25.
  EXPECT_DOUBLE_EQ(computeAuxiliarySignalRate(5.0, 2.0, 0.75), -9.25);
}

TEST(NnacStructure, VariantsDropTheDocumentedTerms) {
  const NnacStructure full = structureOf(Arm3ControllerKind::kNnacCuc);
  EXPECT_TRUE(full.neural_network && full.r_in_network && full.phi_rho && full.young_term && full.indirect_law);
  const NnacStructure nn = structureOf(Arm3ControllerKind::kNnacNoCuc);
  EXPECT_TRUE(nn.neural_network);
  EXPECT_FALSE(nn.r_in_network || nn.phi_rho || nn.young_term || nn.indirect_law);
  const NnacStructure ac = structureOf(Arm3ControllerKind::kAdaptive);
  EXPECT_FALSE(ac.neural_network || ac.r_in_network || ac.phi_rho || ac.young_term || ac.indirect_law);
  for (auto k : {Arm3ControllerKind::kNnacCuc, Arm3ControllerKind::kNnacNoCuc, Arm3ControllerKind::kAdaptive}) {
    EXPECT_EQ(parseArm3ControllerKind(toString(k)), k);
  }
  EXPECT_THROW(parseArm3ControllerKind("pid"), std::invalid_argument);
}

// ---- the assembled law, with the scenario's defaults ----

NnacModel defaultModel(Arm3ControllerKind kind) {
  const scenario::Arm3CoupledConfig c;
  return makeNnacModel(kind, c.armModel(), c.controllerParameters(), c.rbfSpec());
}

TEST(NnacController, InitialStateAndNetworkSize) {
  const scenario::Arm3CoupledConfig c;
  const NnacModel full = defaultModel(Arm3ControllerKind::kNnacCuc);
  EXPECT_EQ(full.rbf.inputSize(), 10);
  EXPECT_EQ(full.rbf.size(), c.rbf.nodes);
  const NnacState s = makeInitialNnacState(full);
  EXPECT_EQ(s.Theta_hat.rows(), c.rbf.nodes);
  EXPECT_EQ(s.Theta_hat.cols(), 3);
  EXPECT_EQ(s.Theta_hat, Eigen::MatrixXd::Constant(c.rbf.nodes, 3, 0.01));  // Thetahat(0) = 0.01
  EXPECT_EQ(s.vartheta_hat, 1.5);
  EXPECT_EQ(s.D_hat, 0.002);
  EXPECT_EQ(s.r, 2.0);
  EXPECT_EQ(defaultModel(Arm3ControllerKind::kNnacNoCuc).rbf.inputSize(), 9);
  EXPECT_EQ(defaultModel(Arm3ControllerKind::kAdaptive).rbf.size(), 0);
}

TEST(NnacController, RejectsBadParameters) {
  const scenario::Arm3CoupledConfig c;
  NnacParameters p = c.controllerParameters();
  p.k2 = 0.0;
  EXPECT_THROW(makeNnacModel(Arm3ControllerKind::kAdaptive, c.armModel(), p, c.rbfSpec()), std::invalid_argument);
  p = c.controllerParameters();
  p.eps_v = 0.0;  // only the indirect law uses eps_v
  EXPECT_THROW(makeNnacModel(Arm3ControllerKind::kNnacCuc, c.armModel(), p, c.rbfSpec()), std::invalid_argument);
  EXPECT_NO_THROW(makeNnacModel(Arm3ControllerKind::kNnacNoCuc, c.armModel(), p, c.rbfSpec()));
  NnacRbfSpec r = c.rbfSpec();
  r.width = -1.0;
  EXPECT_THROW(makeNnacModel(Arm3ControllerKind::kNnacCuc, c.armModel(), c.controllerParameters(), r),
               std::invalid_argument);
  EXPECT_NO_THROW(makeNnacModel(Arm3ControllerKind::kAdaptive, c.armModel(), c.controllerParameters(), r));
  const NnacModel m = defaultModel(Arm3ControllerKind::kNnacCuc);
  NnacInput in;
  in.q(1) = NAN;
  NnacOutput out;
  EXPECT_THROW(computeNnacOutput(m, makeInitialNnacState(m), in, out), std::invalid_argument);
}

// Substituting u_c into the nominal plant q'' = f + g u must give the error dynamics (28):
// e2' = -k2 e2 - e1 - Thetahat^T Phi - Dhat g phi_d - 1/4 g^T g e2 - phi_rho + g (u - u_c),
// with the terms a variant drops set to zero. e2' is formed from the plant acceleration
// (computeArm3ForwardDynamics, an independent path) as q'' - x2c'.
TEST(NnacController, NominalLawGivesTheErrorDynamicsOfTheProof) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> v(-1.0, 1.0);
  for (auto kind : {Arm3ControllerKind::kNnacCuc, Arm3ControllerKind::kNnacNoCuc, Arm3ControllerKind::kAdaptive}) {
    const NnacModel m = defaultModel(kind);
    NnacState s = makeInitialNnacState(m);
    for (int trial = 0; trial < 20; ++trial) {
      s.e1_integral = Eigen::Vector3d(v(rng), v(rng), v(rng));
      s.Theta_hat = s.Theta_hat.unaryExpr([&](double) { return v(rng); });
      s.D_hat = 1.0 + v(rng);
      s.vartheta_hat = 1.5 + v(rng);
      s.r = 1.0 + v(rng);
      NnacInput in;
      in.t = 0.3;
      in.q = Eigen::Vector3d(v(rng), v(rng), v(rng));
      in.qdot = Eigen::Vector3d(v(rng), v(rng), v(rng));
      in.yd = Eigen::Vector3d(v(rng), v(rng), v(rng));
      in.yd_dot = Eigen::Vector3d(v(rng), v(rng), v(rng));
      in.yd_ddot = Eigen::Vector3d(v(rng), v(rng), v(rng));
      NnacOutput out;
      computeNnacOutput(m, s, in, out);
      const Eigen::Vector3d qdd = computeArm3ForwardDynamics(m.arm, in.q, in.qdot, out.u);
      const Eigen::Vector3d e2_dot = qdd - out.x2c_dot;
      const Eigen::Matrix3d& g = out.dyn.g;
      Eigen::Vector3d expected = -m.params.k2 * out.e2 - out.e1 - out.nn - s.D_hat * (g * out.phi_d) -
                                 out.phi_rho + g * (out.u - out.u_c);
      if (m.structure.young_term) expected -= 0.25 * g.transpose() * g * out.e2;
      // Sums of terms up to ~1e2 through H and H^-1 (condition ~1e2): 1e-10.
      EXPECT_LT((e2_dot - expected).norm(), 1e-10) << toString(kind) << " trial " << trial;
      if (!m.structure.indirect_law) {
        EXPECT_EQ(out.u, out.u_c);
      }
      if (!m.structure.neural_network) {
        EXPECT_EQ(out.nn, Eigen::Vector3d::Zero());
      }
      if (!m.structure.phi_rho) {
        EXPECT_EQ(out.phi_rho, Eigen::Vector3d::Zero());
      }
    }
  }
}

TEST(NnacController, StateRatesAreThoseOfTheLaws) {
  const NnacModel m = defaultModel(Arm3ControllerKind::kNnacCuc);
  const NnacParameters& p = m.params;
  NnacState s = makeInitialNnacState(m);
  NnacInput in;
  in.q = Eigen::Vector3d(0.0675, -0.5738, 0.4536);
  in.qdot = Eigen::Vector3d(0.1, 0.2, -0.3);
  in.yd_dot = Eigen::Vector3d(0.5, 0.0, 0.0);
  NnacOutput out;
  computeNnacOutput(m, s, in, out);
  NnacStateRate rate;
  computeNnacStateRate(m, s, out, rate);
  EXPECT_EQ(rate.e1_integral, out.e1);
  EXPECT_DOUBLE_EQ(rate.r, -p.gamma0 * s.r + in.q.squaredNorm() + in.qdot.squaredNorm());
  EXPECT_DOUBLE_EQ(rate.D_hat, p.Gamma_D * out.e2.dot(out.dyn.g * out.phi_d) - p.Gamma_D * p.lambda_D * s.D_hat);
  EXPECT_DOUBLE_EQ(rate.vartheta_hat,
                   -p.Gamma_vartheta * out.e2.dot(out.dyn.g * out.u_c) - p.Gamma_vartheta * p.lambda_vartheta * s.vartheta_hat);
  EXPECT_LT((rate.Theta_hat - (p.Gamma_Theta * out.Phi * out.e2.transpose() - p.Gamma_Theta * p.lambda_Theta * s.Theta_hat))
                .norm(),
            1e-14);
  // One Euler step; r exactly (its step from r = 2 with rho held).
  const double dt = 1e-3;
  NnacState s1 = s;
  stepNnacState(m, s1, out, dt);
  EXPECT_NEAR(s1.D_hat, s.D_hat + dt * rate.D_hat, 1e-17);
  EXPECT_NEAR(s1.vartheta_hat, s.vartheta_hat + dt * rate.vartheta_hat, 1e-15);
  const double rho = out.rho, a = p.gamma0;
  EXPECT_NEAR(s1.r, rho / a + (s.r - rho / a) * std::exp(-a * dt), 1e-15);
  EXPECT_THROW(stepNnacState(m, s1, out, 0.0), std::invalid_argument);
  // Without the indirect law varthetahat is not adapted.
  const NnacModel ac = defaultModel(Arm3ControllerKind::kAdaptive);
  NnacState sa = makeInitialNnacState(ac);
  computeNnacOutput(ac, sa, in, out);
  stepNnacState(ac, sa, out, dt);
  EXPECT_EQ(sa.vartheta_hat, 1.5);
}

// Closed loop on the exact nominal plant (no d, no chi): every variant must track. The
// inner loop (16) with e2 = 0 is e1'' + k1 e1' + k0 e1 = 0, s^2 + 6 s + 3 = 0, poles
// -3 +- sqrt(6) = -0.55, -5.45; the slowest decays as e^{-0.55 t}, so from |e1(0)| = 0.73
// the error after 10 s is ~0.73 e^{-5.5} ~ 3e-3 plus what the adaptive terms and e2 add.
// The bound 1e-2 at t = 10 s leaves room for those and fails for a law that does not track.
TEST(NnacController, TracksOnTheNominalPlant) {
  const scenario::Arm3CoupledConfig c;
  for (auto kind : {Arm3ControllerKind::kNnacCuc, Arm3ControllerKind::kNnacNoCuc, Arm3ControllerKind::kAdaptive}) {
    Arm3Controller ctl(defaultModel(kind));
    Eigen::Vector3d q = c.initial.q, qd = c.initial.qd;
    const double dt = 1e-3;
    double e_end = 0.0;
    for (int k = 0; k < 10000; ++k) {
      const double t = k * dt;
      NnacInput in;
      in.t = t;
      in.q = q;
      in.qdot = qd;
      in.yd = Eigen::Vector3d(0.3 * std::sin(t), 0.2 * std::sin(0.5 * t), -0.1);
      in.yd_dot = Eigen::Vector3d(0.3 * std::cos(t), 0.1 * std::cos(0.5 * t), 0.0);
      in.yd_ddot = Eigen::Vector3d(-0.3 * std::sin(t), -0.05 * std::sin(0.5 * t), 0.0);
      const NnacOutput& out = ctl.computeOutput(in);
      const Eigen::Vector3d qdd = computeArm3ForwardDynamics(ctl.model().arm, q, qd, out.u);
      ctl.advance(dt);
      qd += dt * qdd;  // semi-implicit Euler
      q += dt * qd;
      e_end = out.e1.norm();
      ASSERT_TRUE(q.allFinite());
    }
    EXPECT_LT(e_end, 1e-2) << toString(kind);
  }
}

}  // namespace
}  // namespace fbsim::control
