// Analytic two-link arm model of Ren, Sun & Fu (2014), (5.1)-(5.4): hand-computed values,
// and independent paths (kinetic energy from the centres of mass, potential energy from
// heights, Christoffel symbols, finite differences).
#include "control/model/arm2_model.hpp"
#include "arm2_test_support.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

namespace fbsim::control {
namespace {

using fbsim::testing::arm2HandModel;
constexpr double kPayload = 0.5;

// Hand values are exact decimals computed on paper; the comparison only has to absorb
// double rounding of a handful of operations on O(10) numbers.
constexpr double kHandTol = 1e-12;

TEST(Arm2Model, LumpedConstantsByHand) {
  const Arm2Lumped c = computeArm2Lumped(arm2HandModel(), kPayload);
  EXPECT_NEAR(c.m1bar, 1.92, kHandTol);  // 2*0.16 + 1 + 0.1 + 0.5
  EXPECT_NEAR(c.m2bar, 0.46, kHandTol);  // 0.09 + 0.05 + 0.5*0.64
  EXPECT_NEAR(c.m3bar, 0.70, kHandTol);  // 0.3 + 0.5*0.8
  EXPECT_NEAR(c.m4bar, 2.30, kHandTol);  // 2*0.4 (lc1, not lc2) + 1 + 0.5
  EXPECT_NEAR(c.m5bar, 0.70, kHandTol);  // 0.3 + 0.4
}

TEST(Arm2Model, MassGravityCoriolisByHand) {
  const Arm2Model model = arm2HandModel();
  // Horizontal, stretched: cos q2 = 1.
  const Eigen::Matrix2d M0 = computeArm2MassMatrix(model, kPayload, Eigen::Vector2d(0.0, 0.0));
  EXPECT_NEAR(M0(0, 0), 3.78, kHandTol);
  EXPECT_NEAR(M0(0, 1), 1.16, kHandTol);
  EXPECT_NEAR(M0(1, 0), 1.16, kHandTol);
  EXPECT_NEAR(M0(1, 1), 0.46, kHandTol);
  const Eigen::Vector2d G0 = computeArm2Gravity(model, kPayload, Eigen::Vector2d(0.0, 0.0));
  EXPECT_NEAR(G0(0), 30.0, kHandTol);
  EXPECT_NEAR(G0(1), 7.0, kHandTol);
  const Eigen::Vector2d nominal = computeArm2NominalGravity(model, Eigen::Vector2d(0.0, 0.0));
  EXPECT_NEAR(nominal(0), 21.0, kHandTol);  // (2*0.4 + 1)*10 + 0.3*10
  EXPECT_NEAR(nominal(1), 3.0, kHandTol);
  const Eigen::Vector2d Phi = computeArm2GravityRegressor(model, Eigen::Vector2d(0.0, 0.0));
  EXPECT_NEAR(Phi(0), 18.0, kHandTol);
  EXPECT_NEAR(Phi(1), 8.0, kHandTol);

  // Link 1 up, link 2 pointing back down-left: q = [pi/2, pi/2], cos q2 = 0, sin q2 = 1, cos(q1+q2) = -1.
  const Eigen::Vector2d q(std::numbers::pi / 2, std::numbers::pi / 2);
  const Eigen::Vector2d qd(1.0, 2.0);
  const Eigen::Matrix2d M1 = computeArm2MassMatrix(model, kPayload, q);
  EXPECT_NEAR(M1(0, 0), 2.38, kHandTol);
  EXPECT_NEAR(M1(0, 1), 0.46, kHandTol);
  EXPECT_NEAR(M1(1, 1), 0.46, kHandTol);
  const Eigen::Vector2d G1 = computeArm2Gravity(model, kPayload, q);
  EXPECT_NEAR(G1(0), -7.0, kHandTol);
  EXPECT_NEAR(G1(1), -7.0, kHandTol);
  const Eigen::Matrix2d C = computeArm2CoriolisMatrix(model, kPayload, q, qd);
  EXPECT_NEAR(C(0, 0), -1.4, kHandTol);
  EXPECT_NEAR(C(0, 1), -2.1, kHandTol);
  EXPECT_NEAR(C(1, 0), 0.7, kHandTol);
  EXPECT_NEAR(C(1, 1), 0.0, kHandTol);
  // Textbook form: (C q')_1 = -m3bar s2 (2 q1' q2' + q2'^2), (C q')_2 = m3bar s2 q1'^2.
  const Eigen::Vector2d Cqd = C * qd;
  EXPECT_NEAR(Cqd(0), -0.7 * (4.0 + 4.0), kHandTol);
  EXPECT_NEAR(Cqd(1), 0.7, kHandTol);
}

// Independent model: centres of mass and tip in the plane, their Jacobians, and energies.
struct Independent {
  Eigen::Matrix2d M;
  double P;
};
Independent independentModel(const Arm2Model& m, double m_p, const Eigen::Vector2d& q) {
  const double s1 = std::sin(q(0)), c1 = std::cos(q(0));
  const double s12 = std::sin(q(0) + q(1)), c12 = std::cos(q(0) + q(1));
  Eigen::Matrix2d Jc1 = Eigen::Matrix2d::Zero(), Jc2, Jt;
  Jc1 << -m.lc1 * s1, 0.0, m.lc1 * c1, 0.0;
  Jc2 << -m.l1 * s1 - m.lc2 * s12, -m.lc2 * s12, m.l1 * c1 + m.lc2 * c12, m.lc2 * c12;
  Jt << -m.l1 * s1 - m.l2 * s12, -m.l2 * s12, m.l1 * c1 + m.l2 * c12, m.l2 * c12;
  const Eigen::RowVector2d w1(1.0, 0.0), w2(1.0, 1.0);  // angular velocity rows
  Independent r;
  r.M = m.m1 * Jc1.transpose() * Jc1 + m.m2 * Jc2.transpose() * Jc2 + m_p * Jt.transpose() * Jt +
        m.I1 * w1.transpose() * w1 + m.I2 * w2.transpose() * w2;
  const double y_c1 = m.lc1 * s1, y_c2 = m.l1 * s1 + m.lc2 * s12, y_t = m.l1 * s1 + m.l2 * s12;
  r.P = m.g * (m.m1 * y_c1 + m.m2 * y_c2 + m_p * y_t);
  return r;
}

class Arm2ModelRandom : public ::testing::Test {
 protected:
  std::mt19937_64 rng{20140626};
  std::uniform_real_distribution<double> angle{-std::numbers::pi, std::numbers::pi};
  std::uniform_real_distribution<double> rate{-3.0, 3.0};
  std::uniform_real_distribution<double> mass{0.0, 2.0};
  Arm2Model model = arm2HandModel();
};

TEST_F(Arm2ModelRandom, MassMatrixMatchesCentreOfMassJacobians) {
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d q(angle(rng), angle(rng));
    const double m_p = mass(rng);
    const Eigen::Matrix2d M = computeArm2MassMatrix(model, m_p, q);
    // Same quantity by two algebraic routes with O(1) entries: rounding only.
    EXPECT_LT((M - independentModel(model, m_p, q).M).cwiseAbs().maxCoeff(), 1e-13) << "state " << i;
    EXPECT_GT(M.determinant(), 0.0);
  }
}

TEST_F(Arm2ModelRandom, GravityIsTheGradientOfThePotential) {
  // Central differences, step 1e-6: truncation ~ step^2 |P'''| ~ 1e-11, rounding ~ 1e-16 * P / step ~ 1e-9.
  const double step = 1e-6, tol = 1e-8;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d q(angle(rng), angle(rng));
    const double m_p = mass(rng);
    const Eigen::Vector2d G = computeArm2Gravity(model, m_p, q);
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2d dq = Eigen::Vector2d::Zero();
      dq(j) = step;
      const double fd =
          (independentModel(model, m_p, q + dq).P - independentModel(model, m_p, q - dq).P) / (2 * step);
      EXPECT_NEAR(G(j), fd, tol) << "state " << i << " joint " << j;
    }
    // G = G0 + Phi m_p exactly (Assumption 2.1, (5.2)).
    const Eigen::Vector2d split =
        computeArm2NominalGravity(model, q) + computeArm2GravityRegressor(model, q) * m_p;
    EXPECT_LT((G - split).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_NEAR(computeArm2PotentialEnergy(model, m_p, q), independentModel(model, m_p, q).P, 1e-13);
  }
}

TEST_F(Arm2ModelRandom, CoriolisMatchesChristoffelSymbolsAndSkewSymmetry) {
  const double step = 1e-6;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d q(angle(rng), angle(rng));
    const Eigen::Vector2d qd(rate(rng), rate(rng));
    const double m_p = mass(rng);
    // dM/dq_k by central differences (M is trigonometric: error ~ step^2 ~ 1e-12, rounding ~ 1e-10).
    Eigen::Matrix2d dM[2];
    for (int k = 0; k < 2; ++k) {
      Eigen::Vector2d dq = Eigen::Vector2d::Zero();
      dq(k) = step;
      dM[k] = (computeArm2MassMatrix(model, m_p, q + dq) - computeArm2MassMatrix(model, m_p, q - dq)) / (2 * step);
    }
    EXPECT_LT(dM[0].cwiseAbs().maxCoeff(), 1e-9);  // M does not depend on q1
    EXPECT_LT((dM[1] - computeArm2MassMatrixDerivativeQ2(model, m_p, q)).cwiseAbs().maxCoeff(), 1e-9);
    // c_i = sum_jk (dM_ij/dq_k - 1/2 dM_jk/dq_i) q'_j q'_k.
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (int ii = 0; ii < 2; ++ii)
      for (int j = 0; j < 2; ++j)
        for (int k = 0; k < 2; ++k) c(ii) += (dM[k](ii, j) - 0.5 * dM[ii](j, k)) * qd(j) * qd(k);
    const Eigen::Vector2d Cqd = computeArm2CoriolisMatrix(model, m_p, q, qd) * qd;
    EXPECT_LT((Cqd - c).cwiseAbs().maxCoeff(), 1e-8) << "state " << i;  // FD error times |q'|^2 <= 9
    // M' - 2C skew-symmetric (analytic M' = dM/dq2 q2'): exact up to rounding.
    const Eigen::Matrix2d N = computeArm2MassMatrixDerivativeQ2(model, m_p, q) * qd(1) -
                              2.0 * computeArm2CoriolisMatrix(model, m_p, q, qd);
    EXPECT_LT((N + N.transpose()).cwiseAbs().maxCoeff(), 1e-13) << "state " << i;
  }
}

TEST_F(Arm2ModelRandom, TipJacobianMatchesFiniteDifferences) {
  const double step = 1e-6;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d q(angle(rng), angle(rng));
    const Eigen::Matrix2d J = computeArm2TipJacobian(model, q);
    for (int k = 0; k < 2; ++k) {
      Eigen::Vector2d dq = Eigen::Vector2d::Zero();
      dq(k) = step;
      const Eigen::Vector2d fd =
          (computeArm2TipPosition(model, q + dq) - computeArm2TipPosition(model, q - dq)) / (2 * step);
      EXPECT_LT((J.col(k) - fd).cwiseAbs().maxCoeff(), 1e-9) << "state " << i;  // step^2 + 1e-16/step
    }
  }
}

TEST(Arm2Model, KineticEnergyIsQuadraticForm) {
  const Arm2Model model = arm2HandModel();
  // q2 = 0: M = [[3.78, 1.16], [1.16, 0.46]]; q' = [1, -1]: q'Mq' = 3.78 - 2.32 + 0.46 = 1.92.
  EXPECT_NEAR(computeArm2KineticEnergy(model, kPayload, Eigen::Vector2d(0.3, 0.0), Eigen::Vector2d(1.0, -1.0)), 0.96,
              kHandTol);
}

TEST(Arm2Model, ValidationNamesTheParameter) {
  Arm2Model m = arm2HandModel();
  EXPECT_NO_THROW(validateArm2Model(m));
  m.lc2 = 0.9;  // beyond l2 = 0.8
  try {
    validateArm2Model(m);
    FAIL() << "lc2 > l2 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lc2"), std::string::npos);
  }
  m = arm2HandModel();
  m.I1 = 0.0;
  EXPECT_THROW(validateArm2Model(m), std::invalid_argument);
  m = arm2HandModel();
  m.g = std::nan("");
  EXPECT_THROW(validateArm2Model(m), std::invalid_argument);
  EXPECT_THROW(validateArm2Model(Arm2Model{}), std::invalid_argument);  // no defaults: must be set
}

}  // namespace
}  // namespace fbsim::control
