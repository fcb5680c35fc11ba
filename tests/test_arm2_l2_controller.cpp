// Energy-based adaptive L2 controller of Ren, Sun & Fu (2014), (4.7), (5.5)-(5.9): every term
// against hand-computed values, the delayed Hamiltonian structure (3.4) against the plant
// (5.1), the dissipation identity behind (4.11), and the controller unit's bookkeeping.
#include "control/arm2_l2_controller.hpp"
#include "controller_step.hpp"
#include "arm2_test_support.hpp"

#include <Eigen/LU>
#include <Eigen/QR>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <algorithm>
#include <vector>
#include <stdexcept>
#include <string>

namespace fbsim::control {
namespace {

// t_k of the controller's next step.
double k_end_t(const Arm2L2Controller& c, const Arm2L2Params& p) { return static_cast<double>(c.steps()) * p.dt; }
using fbsim::testing::stepController;

using fbsim::testing::arm2HandModel;

Arm2L2Params handParams() {
  Arm2L2Params p;
  p.q0 = Eigen::Vector2d(1.0, 0.5);
  p.lambda = Eigen::Vector2d(10.0, 5.0);
  p.k_d = Eigen::Vector2d(2.0, 1.0);
  p.k_d1 = Eigen::Vector2d(3.0, 4.0);
  p.gamma0 = 4.0;
  p.Q = Matrix5d::Zero();
  p.Q.diagonal() << 1.0, 1.0, 2.0, 0.5, 3.0;
  p.h = Eigen::Vector2d(1.0, 2.0).asDiagonal();
  p.gamma = 2.0;  // gamma^2 = 4 > max(k_d) = 2; 1/(2 gamma^2) = 0.125 <= min(k_d1) = 3
  p.delay = 0.02;
  p.dt = 0.01;
  return p;
}

// Hand values are short decimal sums of O(10) numbers: only double rounding to absorb.
constexpr double kHandTol = 1e-12;

TEST(Arm2L2Controller, PreFeedbackTorqueByHand) {
  // q = [0, 0]: G0 = [21, 3], Phi = [18, 8] (see test_arm2_model).
  const Eigen::Vector2d tau = computeArm2PreFeedbackTorque(arm2HandModel(), handParams(), Eigen::Vector2d(0.0, 0.0),
                                                           Eigen::Vector2d(1.0, -1.0), Eigen::Vector2d(0.5, 2.0),
                                                           /*thetahat=*/0.2, /*thetahat(t-h)=*/0.6);
  // G0 + Phi*0.1 + Phi*0.3 - Lambda (q - q0) - K_D q'(t-h) - K_D1 q'
  //  = [21 + 1.8 + 5.4 + 10 - 1 - 3, 3 + 0.8 + 2.4 + 2.5 - 2 + 4]
  EXPECT_NEAR(tau(0), 34.2, kHandTol);
  EXPECT_NEAR(tau(1), 10.7, kHandTol);
}

TEST(Arm2L2Controller, AdaptationRateByHand) {
  // -1/(2*4) [Phi.q' + Phi.q'(t-h)] = -0.125 [(18 - 8) + (9 + 16)] = -4.375
  EXPECT_NEAR(computeArm2ThetaHatRate(arm2HandModel(), handParams(), Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.0, -1.0),
                                      Eigen::Vector2d(0.5, 2.0)),
              -4.375, kHandTol);
}

TEST(Arm2L2Controller, HamiltonianAndGradientByHand) {
  const Arm2Model model = arm2HandModel();
  const Arm2L2Params params = handParams();
  // q = [0, 0], q' = [1, -1], theta = 0.5: K = 0.96 (test_arm2_model), P_g = 1/2 (10*1 + 5*0.25),
  // Gamma0/2 (0.2 - 0.5)^2 = 0.18.
  EXPECT_NEAR(computeArm2Hamiltonian(model, params, 0.5, Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.0, -1.0), 0.2),
              0.96 + 5.625 + 0.18, kHandTol);
  // q = [0, pi/2] (sin q2 = 1), q' = [1, 2], theta = 0.5 (m3bar = 0.7):
  // dH/dq2 = m3bar s2 (q1'^2 + q1' q2') + lambda2 (q2 - q0_2) = 0.7*3 + 5 (pi/2 - 0.5).
  const Vector5d g = computeArm2HamiltonianGradient(model, params, 0.5, Eigen::Vector2d(0.0, std::numbers::pi / 2),
                                                    Eigen::Vector2d(1.0, 2.0), 0.2);
  EXPECT_NEAR(g(0), 10.0 * (0.0 - 1.0), kHandTol);
  EXPECT_NEAR(g(1), 2.1 + 5.0 * (std::numbers::pi / 2 - 0.5), kHandTol);
  EXPECT_EQ(g(2), 1.0);
  EXPECT_EQ(g(3), 2.0);
  EXPECT_NEAR(g(4), 4.0 * (0.2 - 0.5), kHandTol);
}

TEST(Arm2L2Controller, HamiltonianGradientMatchesFiniteDifferencesAtConstantMomentum) {
  // Independent path for dH/dq: H(q, p, thetahat) with p held fixed, central differences
  // (step 1e-6: truncation ~ 1e-12, rounding ~ 1e-16 * H / step ~ 1e-9 for H ~ 10).
  const Arm2Model model = arm2HandModel();
  const Arm2L2Params params = handParams();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector2d q(u(rng), u(rng)), qd(u(rng), u(rng));
    const double theta = 0.5 + 0.2 * u(rng), thetahat = u(rng);
    const Eigen::Vector2d p = computeArm2MassMatrix(model, theta, q) * qd;
    auto H_of = [&](const Eigen::Vector2d& qq, const Eigen::Vector2d& pp, double th) {
      const Eigen::Vector2d v = computeArm2MassMatrix(model, theta, qq).lu().solve(pp);
      return computeArm2Hamiltonian(model, params, theta, qq, v, th);
    };
    const Vector5d g = computeArm2HamiltonianGradient(model, params, theta, q, qd, thetahat);
    const double s = 1e-6;
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2d dq = Eigen::Vector2d::Zero();
      dq(j) = s;
      EXPECT_NEAR(g(j), (H_of(q + dq, p, thetahat) - H_of(q - dq, p, thetahat)) / (2 * s), 1e-7) << i;
      Eigen::Vector2d dp = Eigen::Vector2d::Zero();
      dp(j) = s;
      EXPECT_NEAR(g(2 + j), (H_of(q, p + dp, thetahat) - H_of(q, p - dp, thetahat)) / (2 * s), 1e-7) << i;
    }
    EXPECT_NEAR(g(4), (H_of(q, p, thetahat + s) - H_of(q, p, thetahat - s)) / (2 * s), 1e-7) << i;
  }
}

TEST(Arm2L2Controller, L2InputByHandForDiagonalQ) {
  // With Q = diag(Q_q, Q_p, Q_th) the momentum rows of S x, S = Q + (J1-R1) Q^-1 (J1-R1)', are
  //   Q_p v + K_D Q_p^-1 K_D v + 1/(4 Gamma0^2 Q_th) Phi Phi' v + 1/(2 Gamma0) K_D Q_p^-1 Phi s
  // (x = [x_q; v; s]); u = -1/2 [(S x)_p + h'h v]. At q = [0, 0] (Phi = [18, 8]), v = [1, -1],
  // s = -1.2, K_D = diag(2, 1), Q_p = diag(2, 0.5), Q_th = 3, Gamma0 = 4, h'h = diag(1, 4):
  //   Q_p v = [2, -0.5]; K_D Q_p^-1 K_D v = [2, -2]; Phi Phi'v/192 = [0.9375, 5/12];
  //   K_D Q_p^-1 Phi s / 8 = [-2.7, -2.4]; h'h v = [1, -4].
  const Arm2L2Params params = handParams();
  Vector5d x;
  x << -10.0, -2.5, 1.0, -1.0, -1.2;
  const Matrix5d Q_inv = params.Q.inverse();
  const Eigen::Vector2d u = computeArm2L2Input(arm2HandModel(), params, Q_inv, Eigen::Vector2d(0.0, 0.0), x);
  EXPECT_NEAR(u(0), -0.5 * (2.0 + 2.0 + 0.9375 - 2.7 + 1.0), kHandTol);
  EXPECT_NEAR(u(1), -0.5 * (-0.5 - 2.0 + 5.0 / 12.0 - 2.4 - 4.0), kHandTol);
  // The penalty output (4.1): z = h q'.
  const Eigen::Vector2d z = computeArm2PenaltyOutput(params, x);
  EXPECT_EQ(z(0), 1.0);
  EXPECT_EQ(z(1), -2.0);
}

// (5.8) typed from the paper, as an independent assembly of J1 - R1 and J - R.
Matrix5d printedJ1MinusR1(const Eigen::Vector2d& Phi, const Arm2L2Params& p) {
  const double l3 = p.gamma0;
  Matrix5d J1 = Matrix5d::Zero();
  J1(2, 4) = Phi(0) / (2 * l3);
  J1(3, 4) = Phi(1) / (2 * l3);
  J1(4, 2) = -Phi(0) / (2 * l3);
  J1(4, 3) = -Phi(1) / (2 * l3);
  Matrix5d R1 = Matrix5d::Zero();
  R1(2, 2) = p.k_d(0);
  R1(3, 3) = p.k_d(1);
  return J1 - R1;
}
Matrix5d printedJMinusR(const Eigen::Vector2d& Phi, const Arm2L2Params& p) {
  const double l3 = p.gamma0;
  Matrix5d J = Matrix5d::Zero();
  J(0, 2) = 1;
  J(1, 3) = 1;
  J(2, 0) = -1;
  J(3, 1) = -1;
  J(2, 4) = Phi(0) / (2 * l3);
  J(3, 4) = Phi(1) / (2 * l3);
  J(4, 2) = -Phi(0) / (2 * l3);
  J(4, 3) = -Phi(1) / (2 * l3);
  Matrix5d R = Matrix5d::Zero();
  R(2, 2) = p.k_d1(0);
  R(3, 3) = p.k_d1(1);
  return J - R;
}

Matrix5d randomSpd(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Matrix5d A;
  for (int i = 0; i < 25; ++i) A(i / 5, i % 5) = u(rng);
  return A * A.transpose() + 0.5 * Matrix5d::Identity();
}

TEST(Arm2L2Controller, L2InputMatchesLiteralFormulaForGeneralQ) {
  // (4.7) assembled literally: Moore-Penrose inverse of gc from a complete orthogonal
  // decomposition, (5.8) typed in, full 5x5 products. Tolerance: products of O(10) entries
  // with a Q of condition number <= ~20: 1e-11 absolute.
  const Arm2Model model = arm2HandModel();
  Arm2L2Params params = handParams();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  Eigen::Matrix<double, 5, 2> gc = Eigen::Matrix<double, 5, 2>::Zero();
  gc(2, 0) = 1;
  gc(3, 1) = 1;
  const Eigen::Matrix<double, 2, 5> gc_pinv = gc.completeOrthogonalDecomposition().pseudoInverse();
  for (int i = 0; i < 100; ++i) {
    params.Q = randomSpd(rng);
    params.h << u(rng), u(rng), u(rng), u(rng);
    const Eigen::Vector2d q(u(rng), u(rng));
    Vector5d x;
    for (int j = 0; j < 5; ++j) x(j) = u(rng);
    const Matrix5d A = printedJ1MinusR1(computeArm2GravityRegressor(model, q), params);
    EXPECT_LT((A - computeArm2J1MinusR1(model, params, q)).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((printedJMinusR(computeArm2GravityRegressor(model, q), params) - computeArm2JMinusR(model, params, q))
                  .cwiseAbs()
                  .maxCoeff(),
              1e-15);
    const Eigen::Vector2d expected =
        -0.5 * (gc_pinv * (params.Q + A * params.Q.inverse() * A.transpose()) +
                params.h.transpose() * params.h * gc.transpose()) *
        x;
    const Eigen::Vector2d got = computeArm2L2Input(model, params, params.Q.inverse(), q, x);
    EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-11) << i;
  }
}

TEST(Arm2L2Controller, StructureMatricesAreSkewAndDissipative) {
  const Arm2Model model = arm2HandModel();
  const Arm2L2Params params = handParams();
  const Eigen::Vector2d q(0.3, -1.1);
  const Matrix5d JR = computeArm2JMinusR(model, params, q);
  const Matrix5d J1R1 = computeArm2J1MinusR1(model, params, q);
  // J = (A - A')/2 skew by construction; R = -(A + A')/2 must be the printed diag(0, 0, K_D1, 0).
  Matrix5d R = -(JR + JR.transpose()) / 2, R1 = -(J1R1 + J1R1.transpose()) / 2;
  Matrix5d R_expected = Matrix5d::Zero(), R1_expected = Matrix5d::Zero();
  R_expected(2, 2) = 3.0;
  R_expected(3, 3) = 4.0;
  R1_expected(2, 2) = 2.0;
  R1_expected(3, 3) = 1.0;
  EXPECT_EQ(R, R_expected);
  EXPECT_EQ(R1, R1_expected);
}

// Random state and delayed state for the structural tests.
struct Sample {
  Eigen::Vector2d q, qd, q_h, qd_h, u, w;
  double theta, thetahat, thetahat_h;
};
Sample randomSample(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> a(-std::numbers::pi, std::numbers::pi), r(-3.0, 3.0), m(0.0, 1.5);
  Sample s;
  s.q = {a(rng), a(rng)};
  s.qd = {r(rng), r(rng)};
  s.q_h = {a(rng), a(rng)};
  s.qd_h = {r(rng), r(rng)};
  s.u = {5 * r(rng), 5 * r(rng)};
  s.w = {3 * r(rng), 3 * r(rng)};
  s.theta = m(rng);
  s.thetahat = m(rng);
  s.thetahat_h = m(rng);
  return s;
}

// Plant (5.1) with the true payload: returns X' = [q'; p'; thetahat'] for tau = tau_pre + u.
Vector5d plantStateRate(const Arm2Model& model, const Arm2L2Params& params, const Sample& s) {
  const Eigen::Vector2d tau =
      computeArm2PreFeedbackTorque(model, params, s.q, s.qd, s.qd_h, s.thetahat, s.thetahat_h) + s.u;
  const Eigen::Matrix2d M = computeArm2MassMatrix(model, s.theta, s.q);
  const Eigen::Vector2d qdd =
      M.lu().solve(tau + s.w - computeArm2CoriolisMatrix(model, s.theta, s.q, s.qd) * s.qd -
                   computeArm2Gravity(model, s.theta, s.q));
  Vector5d Xd;
  Xd.head<2>() = s.qd;
  Xd.segment<2>(2) = computeArm2MassMatrixDerivativeQ2(model, s.theta, s.q) * s.qd(1) * s.qd + M * qdd;  // p' = M'q' + Mq''
  Xd(4) = computeArm2ThetaHatRate(model, params, s.q, s.qd, s.qd_h);
  return Xd;
}

TEST(Arm2L2Controller, PreFeedbackTurnsThePlantIntoTheDelayedHamiltonianSystem) {
  // Theorem 3.1: with (5.7), the plant (5.1) is X' = (J-R) dH/dX + (J1-R1) dH/dX(t-h) + gc u + gd w
  // (K_c == 0). Both sides are evaluated independently: the left from the plant's
  // accelerations, the right from the structure matrices and dH/dX at the TRUE payload.
  // Tolerance 1e-10 relative: one 2x2 solve with cond(M) < 100 on O(100) torques.
  const Arm2Model model = arm2HandModel();
  const Arm2L2Params params = handParams();
  std::mt19937_64 rng(31);
  for (int i = 0; i < 200; ++i) {
    const Sample s = randomSample(rng);
    const Vector5d lhs = plantStateRate(model, params, s);
    const Vector5d x = computeArm2HamiltonianGradient(model, params, s.theta, s.q, s.qd, s.thetahat);
    const Vector5d x_h = computeArm2HamiltonianGradient(model, params, s.theta, s.q_h, s.qd_h, s.thetahat_h);
    Vector5d rhs = computeArm2JMinusR(model, params, s.q) * x + computeArm2J1MinusR1(model, params, s.q) * x_h;
    rhs.segment<2>(2) += s.u + s.w;
    const double scale = 1.0 + lhs.cwiseAbs().maxCoeff();
    EXPECT_LT((lhs - rhs).cwiseAbs().maxCoeff(), 1e-10 * scale) << "sample " << i;
  }
}

TEST(Arm2L2Controller, DissipationIdentityAndWhereTheoremFourOneNeedsMore) {
  // Along the closed loop with the full u evaluated at the TRUE gradient, the Lyapunov
  // functional (4.8) has, exactly (completing the squares of the proof of Theorem 4.1),
  //   D := V' + x'(R - gd gd'/(2 gamma^2)) x - 1/2 (gamma^2 |w|^2 - |z|^2)
  //      = 1/2 [x'S x - x_p'(S x)_p] - 1/2 |Q^-1 a - x_h|_Q^2 - 1/2 |gamma w - x_p/gamma|^2,
  // S = Q + (J1-R1) Q^-1 (J1-R1)', a = (J1-R1)' x, x = dH/dX(t), x_h = dH/dX(t-h).
  // The paper's proof takes gc gc^+ = I, i.e. drops the first bracket. Check the identity
  // with V' from the plant's accelerations (independent of u's formula), then show a
  // state where D > 0, so (4.11) cannot hold pointwise; the scenario measures it integrated.
  const Arm2Model model = arm2HandModel();
  Arm2L2Params params = handParams();
  std::mt19937_64 rng(43);
  for (int i = 0; i < 200; ++i) {
    params.Q = randomSpd(rng);
    const Matrix5d Q_inv = params.Q.inverse();
    Sample s = randomSample(rng);
    const Vector5d x = computeArm2HamiltonianGradient(model, params, s.theta, s.q, s.qd, s.thetahat);
    const Vector5d x_h = computeArm2HamiltonianGradient(model, params, s.theta, s.q_h, s.qd_h, s.thetahat_h);
    s.u = computeArm2L2Input(model, params, Q_inv, s.q, x);
    const Vector5d Xd = plantStateRate(model, params, s);
    const double Vdot = x.dot(Xd) + 0.5 * x.dot(params.Q * x) - 0.5 * x_h.dot(params.Q * x_h);
    const Eigen::Vector2d x_p = x.segment<2>(2);
    const Eigen::Vector2d z = computeArm2PenaltyOutput(params, x);
    const double g2 = params.gamma * params.gamma;
    const double D = Vdot + params.k_d1.dot(x_p.cwiseAbs2()) - x_p.squaredNorm() / (2 * g2) -
                     0.5 * (g2 * s.w.squaredNorm() - z.squaredNorm());
    const Matrix5d A = computeArm2J1MinusR1(model, params, s.q);
    const Vector5d Sx = params.Q * x + A * (Q_inv * (A.transpose() * x));
    const Vector5d r = Q_inv * (A.transpose() * x) - x_h;
    const double identity = 0.5 * (x.dot(Sx) - x_p.dot(Sx.segment<2>(2))) - 0.5 * r.dot(params.Q * r) -
                            0.5 * (params.gamma * s.w - x_p / params.gamma).squaredNorm();
    const double scale = 1.0 + std::abs(Vdot) + x.squaredNorm();
    EXPECT_NEAR(D, identity, 1e-10 * scale) << "sample " << i;
  }
  // Counterexample: at rest at q != q0 with thetahat = theta, having been at rest at q0 one
  // delay earlier, w = 0. Then z = 0, H' = 0, and V' = 1/2 x'Q x - 1/2 x_h'Q x_h > 0.
  params = handParams();
  Sample s{};
  s.q = Eigen::Vector2d(0.2, 0.1);
  s.qd = Eigen::Vector2d::Zero();
  s.q_h = params.q0;
  s.qd_h = Eigen::Vector2d::Zero();
  s.w = Eigen::Vector2d::Zero();
  s.theta = s.thetahat = s.thetahat_h = 0.5;
  const Vector5d x = computeArm2HamiltonianGradient(model, params, s.theta, s.q, s.qd, s.thetahat);
  const Vector5d x_h = computeArm2HamiltonianGradient(model, params, s.theta, s.q_h, s.qd_h, s.thetahat_h);
  s.u = computeArm2L2Input(model, params, params.Q.inverse(), s.q, x);
  const double Vdot = x.dot(plantStateRate(model, params, s)) + 0.5 * x.dot(params.Q * x) - 0.5 * x_h.dot(params.Q * x_h);
  EXPECT_GT(Vdot, 0.0);  // while the right-hand side of (4.11) is 1/2 (gamma^2 |w|^2 - |z|^2) = 0
  EXPECT_NEAR(Vdot, 0.5 * x.dot(params.Q * x), 1e-12);
}

TEST(Arm2L2Controller, HamiltonianAtPayloadIsTheFreeFunctionsBitForBit) {
  // The scenario's per-sample evaluation (lumped constants once, sin q2 and cos q2 once)
  // must be the same numbers as H and dH/dX evaluated term by term.
  const Arm2Model model = arm2HandModel();
  const Arm2L2Params params = handParams();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (const double theta : {0.0, 0.5, 1.7}) {
    const Arm2HamiltonianAtPayload at(model, params, theta);
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector2d q(u(rng), u(rng)), qd(u(rng), u(rng));
      const double thetahat = u(rng);
      const Arm2HamiltonianAtPayload::Value v = at(q, qd, thetahat);
      EXPECT_EQ(v.H, computeArm2Hamiltonian(model, params, theta, q, qd, thetahat)) << i;
      EXPECT_EQ(v.dHdX, computeArm2HamiltonianGradient(model, params, theta, q, qd, thetahat)) << i;
    }
  }
}

TEST(Arm2L2Controller, StepBookkeepingDelaysAndEuler) {
  const Arm2Model model = arm2HandModel();
  Arm2L2Params params = handParams();  // dt = 0.01, h = 0.02: two whole steps
  params.qdot_initial = Eigen::Vector2d(0.25, -0.5);
  params.thetahat_initial = 0.3;
  Arm2L2Controller ctrl(model, params);
  std::vector<double> thetahats;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector2d q(0.1 * k, -0.05 * k), qd(k, 2.0 * k);
    const double thetahat_before = ctrl.thetahat();
    thetahats.push_back(thetahat_before);
    const Arm2L2Output& out = stepController(ctrl, k * params.dt, params.dt, {0.0, q, qd});
    const Eigen::Vector2d qd_h = k >= 2 ? Eigen::Vector2d(k - 2, 2.0 * (k - 2)) : params.qdot_initial;
    EXPECT_EQ(out.qdot_delayed, qd_h) << k;
    EXPECT_EQ(out.thetahat, thetahat_before);
    EXPECT_EQ(out.thetahat_delayed, k >= 2 ? thetahats[k - 2] : 0.3) << k;
    EXPECT_EQ(out.tau_pre,
              computeArm2PreFeedbackTorque(model, params, q, qd, qd_h, thetahat_before, out.thetahat_delayed));
    EXPECT_EQ(out.dHdX(4), 0.0);  // certainty equivalence: theta := thetahat
    EXPECT_EQ(out.dHdX, computeArm2HamiltonianGradient(model, params, thetahat_before, q, qd, thetahat_before)) << k;
    EXPECT_EQ(out.u, computeArm2L2Input(model, params, ctrl.Q_inv(), q, out.dHdX));
    EXPECT_EQ(out.tau, out.tau_pre + out.u);
    EXPECT_EQ(out.thetahat_rate, computeArm2ThetaHatRate(model, params, q, qd, qd_h));
    EXPECT_DOUBLE_EQ(ctrl.thetahat(), thetahat_before + params.dt * out.thetahat_rate);
  }
  // computeOutput once per step (the delay lines record one sample), advance only after it.
  (void)ctrl.computeOutput({k_end_t(ctrl, params), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()});
  EXPECT_THROW((void)ctrl.computeOutput({k_end_t(ctrl, params), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()}),
               std::logic_error);
  EXPECT_THROW(ctrl.advance(2.0 * params.dt), std::invalid_argument);  // not the controller's dt
  ctrl.advance(params.dt);
  EXPECT_THROW(ctrl.advance(params.dt), std::logic_error);
  EXPECT_THROW(stepController(ctrl, 0.5, params.dt, {}), std::logic_error);  // t != 9 dt
  ctrl.reset();
  EXPECT_EQ(ctrl.thetahat(), 0.3);
  EXPECT_NO_THROW(stepController(ctrl, 0.0, params.dt, {}));
  EXPECT_THROW(stepController(ctrl, 0.01, params.dt, {0.0, Eigen::Vector2d(std::nan(""), 0.0), Eigen::Vector2d::Zero()}), std::invalid_argument);

  params.law = Arm2L2Law::PreFeedback;
  Arm2L2Controller pre(model, params);
  const Arm2L2Output& out = stepController(pre, 0.0, params.dt, {0.0, Eigen::Vector2d(0.3, 0.2), Eigen::Vector2d(1.0, 1.0)});
  EXPECT_EQ(out.u, Eigen::Vector2d::Zero());
  EXPECT_EQ(out.tau, out.tau_pre);

  params.law = Arm2L2Law::Full;
  params.gradient_theta = Arm2GradientTheta::Oracle;
  params.theta_oracle = 0.5;
  Arm2L2Controller oracle(model, params);
  const Arm2L2Output& o = stepController(oracle, 0.0, params.dt, {0.0, Eigen::Vector2d(0.3, 0.2), Eigen::Vector2d(1.0, 1.0)});
  EXPECT_NEAR(o.dHdX(4), params.gamma0 * (0.3 - 0.5), kHandTol);
}

TEST(Arm2L2Controller, AdaptationIntegratesTheLawAlongAKnownTrajectory) {
  // Drive the controller along q(t) = [1 + 0.5 sin 3t, 0.4 cos 2t] (exact q') and compare
  // thetahat(T) with the law integrated independently: the undelayed half is exact,
  //   -1/(2 Gamma0) int Phi(q)'q' = -(g/(2 Gamma0)) [y_tip(T) - y_tip(0)]   (Phi = g grad y_tip),
  // and the delayed half, -1/(2 Gamma0) int_h^T Phi(q(s))' q'(s - h) ds (q' = 0 before 0),
  // by composite Simpson on 20000 panels (error ~ 1e-14). Explicit Euler is first order:
  // the error must halve with dt (ratio in [1.8, 2.2]) and be below 2 dt * max|thetahat''| T.
  const Arm2Model model = arm2HandModel();
  Arm2L2Params params = handParams();
  params.delay = 0.3;
  params.thetahat_initial = 0.1;
  auto q_of = [](double t) { return Eigen::Vector2d(1.0 + 0.5 * std::sin(3 * t), 0.4 * std::cos(2 * t)); };
  auto qd_of = [](double t) { return Eigen::Vector2d(1.5 * std::cos(3 * t), -0.8 * std::sin(2 * t)); };
  const double T = 2.0;
  const auto y_tip = [&](double t) { return computeArm2TipPosition(model, q_of(t))(1); };
  const int n = 20000;
  double simpson = 0.0;
  const double a = params.delay, hs = (T - a) / n;
  for (int i = 0; i <= n; ++i) {
    const double s = a + i * hs;
    const double f = computeArm2GravityRegressor(model, q_of(s)).dot(qd_of(s - params.delay));
    simpson += f * (i == 0 || i == n ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0));
  }
  simpson *= hs / 3.0;
  const double expected = params.thetahat_initial - model.g / (2 * params.gamma0) * (y_tip(T) - y_tip(0.0)) -
                          simpson / (2 * params.gamma0);
  double errors[2];
  for (int pass = 0; pass < 2; ++pass) {
    params.dt = pass == 0 ? 1e-3 : 5e-4;
    Arm2L2Controller ctrl(model, params);
    const auto steps = static_cast<int>(std::lround(T / params.dt));
    for (int k = 0; k < steps; ++k) stepController(ctrl, k * params.dt, params.dt, {0.0, q_of(k * params.dt), qd_of(k * params.dt)});
    errors[pass] = std::abs(ctrl.thetahat() - expected);
  }
  // Euler's global error is about dt/2 * int |thetahat''| dt <= dt/2 * T * max|thetahat''|; the
  // maximum is taken from central differences of the rate on a 1 ms grid, with a factor 2 margin.
  double max_second = 0.0;
  auto rate_at = [&](double t) {
    const Eigen::Vector2d qd_h = t >= params.delay ? qd_of(t - params.delay) : Eigen::Vector2d::Zero();
    return computeArm2ThetaHatRate(model, params, q_of(t), qd_of(t), qd_h);
  };
  for (double t = 1e-3; t < T - 1e-3; t += 1e-3) {
    if (std::abs(t - params.delay) < 2e-3) continue;  // the rate jumps where q'(t-h) switches on
    max_second = std::max(max_second, std::abs(rate_at(t + 1e-4) - rate_at(t - 1e-4)) / 2e-4);
  }
  EXPECT_LT(errors[0], 2.0 * 0.5 * 1e-3 * T * max_second);
  EXPECT_GT(errors[0] / errors[1], 1.8);
  EXPECT_LT(errors[0] / errors[1], 2.2);
}

TEST(Arm2L2Controller, ValidationNamesTheProblem) {
  const Arm2Model model = arm2HandModel();
  auto expectThrow = [&](Arm2L2Params p, const std::string& needle) {
    try {
      Arm2L2Controller c(model, p);
      ADD_FAILURE() << "accepted, expected an error mentioning " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  Arm2L2Params p = handParams();
  p.gamma = 1.4;  // gamma^2 = 1.96 < max(k_d) = 2
  expectThrow(p, "gamma^2 > max(k_d1, k_d2)");
  p = handParams();
  p.k_d1 = Eigen::Vector2d(0.1, 3.0);  // 0.1 < 1/(2*4)
  expectThrow(p, "(4.6)");
  p = handParams();
  p.Q(0, 0) = -1.0;
  expectThrow(p, "positive definite");
  p = handParams();
  p.Q(0, 1) = 0.1;
  expectThrow(p, "symmetric");
  p = handParams();
  p.h(1, 1) = 0.0;
  expectThrow(p, "full column rank");
  p = handParams();
  p.delay = -0.1;
  expectThrow(p, "delay");
  p = handParams();
  p.lambda(1) = 0.0;
  expectThrow(p, "lambda");
  p = handParams();
  p.gradient_theta = Arm2GradientTheta::Oracle;
  expectThrow(p, "theta_oracle");
}

}  // namespace
}  // namespace fbsim::control
