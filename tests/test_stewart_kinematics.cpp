// Stewart inverse kinematics, leg-rate Jacobian (vector form) and forward kinematics.
#include "control/model/stewart_kinematics.hpp"
#include "control/parsers/stewart_geometry_file.hpp"
#include "stewart_test_support.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <unsupported/Eigen/AutoDiff>

#include <Eigen/LU>
#include <Eigen/SVD>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace fc = fbsim::control;

namespace {

using fbsim::testing::randomPoses;
using fbsim::testing::stewartPreset;


// Leg lengths written independently of the library (elementary rotations by hand), templated
// so that Eigen's AutoDiff can differentiate it.
template <typename S>
Eigen::Matrix<S, 6, 1> legLengthsIndependent(const fc::StewartGeometry& g, const Eigen::Matrix<S, 6, 1>& q) {
  using std::sqrt;
  using V3 = Eigen::Matrix<S, 3, 1>;
  Eigen::Matrix<S, 6, 1> L;
  for (int i = 0; i < 6; ++i) {
    const V3 p = g.p_PT.col(i).cast<S>();
    const V3 T = fbsim::testing::platformPointIndependent(g, q, p);
    const V3 l = T - g.p_WB.col(i).cast<S>();
    L(i) = sqrt(l.squaredNorm());
  }
  return L;
}

fc::StewartMatrix6 centralDifferenceJacobian(const fc::StewartGeometry& g, const fc::StewartVector6& q, double h) {
  fc::StewartMatrix6 J;
  for (int k = 0; k < 6; ++k) {
    fc::StewartVector6 dq = fc::StewartVector6::Zero();
    dq(k) = h;
    J.col(k) = (fc::stewartLegLengths(g, q + dq) - fc::stewartLegLengths(g, q - dq)) / (2 * h);
  }
  return J;
}

}  // namespace

TEST(StewartKinematics, InverseKinematicsByHandForTranslations) {
  const fc::StewartGeometry g = stewartPreset("mathworks");
  fc::StewartVector6 q;
  q << 0.3, -0.2, 0.4, 0, 0, 0;
  fc::StewartKinematicsData d;
  fc::computeStewartInverseKinematics(g, q, d);
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d T = g.p_PT.col(i) + Eigen::Vector3d(0.3, -0.2, 2.0 + 0.4);
    const Eigen::Vector3d l = T - g.p_WB.col(i);
    // 1e-14: same arithmetic in a different order.
    EXPECT_NEAR(d.L(i), l.norm(), 1e-14);
    EXPECT_LT((d.u_W.col(i) - l / l.norm()).norm(), 1e-14);
    EXPECT_LT((d.p_WT.col(i) - T).norm(), 1e-14);
  }
  // Z is an offset from the neutral height: at q = 0 the centre is at [0, 0, 2].
  fc::computeStewartInverseKinematics(g, fc::StewartVector6::Zero(), d);
  EXPECT_TRUE(d.p_WP.isApprox(Eigen::Vector3d(0, 0, 2.0)));
}

TEST(StewartKinematics, InverseKinematicsAgreesWithIndependentFormAtRandomPoses) {
  for (const char* name : {"mathworks", "lebret36"}) {
    const fc::StewartGeometry g = stewartPreset(name);
    for (const fc::StewartVector6& q : randomPoses(g, 100, 11)) {
      // 1e-14 m: both are a few rotations and a norm of O(1) numbers.
      EXPECT_LT((fc::stewartLegLengths(g, q) - legLengthsIndependent<double>(g, q)).cwiseAbs().maxCoeff(), 1e-14)
          << name;
    }
  }
}

TEST(StewartKinematics, JacobianMatchesCentralFiniteDifferences) {
  // Step h = 1e-6. Error of a central difference: truncation h^2/6 |L'''| ~ 1e-12 * O(1)
  // plus rounding ~ eps |L| / h ~ 2.2e-16 * 5 m / 1e-6 ~ 1e-9. Tolerance 1e-8 relative to
  // max(1, max |J|): ten times the rounding bound, and far below any real mistake (a wrong
  // sign or a missing E gives O(0.1..1) errors).
  const double h = 1e-6;
  int checked = 0;
  double worst = 0.0;
  for (const char* name : {"mathworks", "lebret36"}) {
    const fc::StewartGeometry g = stewartPreset(name);
    for (const fc::StewartVector6& q : randomPoses(g, 150, 1234)) {
      const fc::StewartMatrix6 J = fc::stewartLegJacobian(g, q);
      const fc::StewartMatrix6 J_fd = centralDifferenceJacobian(g, q, h);
      const double scale = std::max(1.0, J.cwiseAbs().maxCoeff());
      const double err = (J - J_fd).cwiseAbs().maxCoeff() / scale;
      worst = std::max(worst, err);
      EXPECT_LT(err, 1e-8) << name << " q = " << q.transpose();
      ++checked;
    }
  }
  EXPECT_EQ(checked, 300);
  fbsim::testing::recordMeasured("worst_relative_fd_error", worst);
}

TEST(StewartKinematics, JacobianMatchesAutoDiff) {
  using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, 6, 1>>;
  for (const char* name : {"mathworks", "lebret36"}) {
    const fc::StewartGeometry g = stewartPreset(name);
    for (const fc::StewartVector6& q : randomPoses(g, 100, 99)) {
      Eigen::Matrix<AD, 6, 1> qa;
      for (int k = 0; k < 6; ++k) qa(k) = AD(q(k), 6, k);
      const Eigen::Matrix<AD, 6, 1> La = legLengthsIndependent<AD>(g, qa);
      fc::StewartMatrix6 J_ad;
      for (int i = 0; i < 6; ++i) J_ad.row(i) = La(i).derivatives().transpose();
      // Both exact derivatives evaluated in floating point: 1e-12 leaves room for the
      // rounding of O(10) intermediate products.
      EXPECT_LT((fc::stewartLegJacobian(g, q) - J_ad).cwiseAbs().maxCoeff(), 1e-12) << name;
    }
  }
}

TEST(StewartKinematics, JacobianRowIsLegDirectionAndMoment) {
  // Independent reading of the rows: with the platform twist (v, omega), L_i' = u_i . (v + omega x r_i).
  const fc::StewartGeometry g = stewartPreset("mathworks");
  fc::StewartVector6 q;
  q << 0.1, -0.2, 0.3, 0.2, -0.3, 0.5;
  fc::StewartKinematicsData d;
  fc::computeStewartLegJacobian(g, q, d);
  const Eigen::Vector3d v(0.3, -0.1, 0.2), omega(0.4, 0.7, -0.2);
  fc::StewartVector6 qdot;
  qdot << v, fc::stewartInverseAngularVelocityMap(q.tail<3>()) * omega;
  const fc::StewartVector6 Ldot = d.J_L_q * qdot;
  for (int i = 0; i < 6; ++i) {
    const double expected = d.u_W.col(i).dot(v + omega.cross(d.r_WT.col(i)));
    EXPECT_NEAR(Ldot(i), expected, 1e-14);
  }
}

TEST(StewartKinematics, ConditionNumber) {
  EXPECT_DOUBLE_EQ(fc::stewartConditionNumber(fc::StewartMatrix6::Identity()), 1.0);
  fc::StewartVector6 s;
  s << 1, 2, 3, 4, 5, 6;
  EXPECT_NEAR(fc::stewartConditionNumber(s.asDiagonal().toDenseMatrix()), 6.0, 1e-14);
  fc::StewartMatrix6 Z = fc::StewartMatrix6::Identity();
  Z(5, 5) = 0.0;
  EXPECT_EQ(fc::stewartConditionNumber(Z), std::numeric_limits<double>::infinity());
}

TEST(StewartKinematics, ForwardKinematicsRoundTrip) {
  fc::StewartKinematicsData d;
  for (const char* name : {"mathworks", "lebret36"}) {
    const fc::StewartGeometry g = stewartPreset(name);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> noise(-0.05, 0.05);
    // cond <= 30: near a singularity a second assembly mode can lie closer than the 0.05
    // perturbation of the guess (seen at cond ~ 94: another solution 0.025 away), and Newton
    // may legitimately converge there.
    for (const fc::StewartVector6& q : randomPoses(g, 100, 77, {.max_cond = 30.0})) {
      const fc::StewartVector6 L = fc::stewartLegLengths(g, q);
      fc::StewartVector6 guess = q;
      for (int k = 0; k < 6; ++k) guess(k) += noise(rng);
      const fc::StewartForwardKinematicsResult r = fc::solveStewartForwardKinematics(g, L, guess, d);
      // Pose error <= ||J^-1|| * sqrt(6) * leg residual (linearisation); Newton stops at a
      // residual <= 1e-12 m, so allow that bound with a factor 10 plus rounding 1e-13.
      const double inv_norm = 1.0 / Eigen::JacobiSVD<fc::StewartMatrix6>(fc::stewartLegJacobian(g, q)).singularValues()(5);
      const double tol = 10 * inv_norm * std::sqrt(6.0) * 1e-12 + 1e-13;
      EXPECT_LT((r.q - q).cwiseAbs().maxCoeff(), tol) << name << " q = " << q.transpose();
      EXPECT_LE(r.residual, 1e-12);
      EXPECT_LT(r.iterations, 10);  // quadratic convergence from 0.05 away
      EXPECT_LT((d.L - L).cwiseAbs().maxCoeff(), 1e-12);  // data holds the solution
    }
  }
}

TEST(StewartKinematics, ForwardKinematicsFromHomeReachesNearbyPose) {
  const fc::StewartGeometry g = stewartPreset("mathworks");
  fc::StewartVector6 q;
  q << 0.3, 0.2, 0.6, 0.2, 0.5, 1.0;  // the paper's qd (offset from home)
  fc::StewartKinematicsData d;
  const auto r = fc::solveStewartForwardKinematics(g, fc::stewartLegLengths(g, q), fc::StewartVector6::Zero(), d);
  EXPECT_LT((r.q - q).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(StewartKinematics, ForwardKinematicsFailuresThrow) {
  const fc::StewartGeometry g = stewartPreset("mathworks");
  fc::StewartKinematicsData d;
  // Unreachable: every leg 0.5 m, but base joints are on r = 3 m and platform joints on
  // r = 1 m, so each leg is at least 2 m long.
  EXPECT_THROW((void)fc::solveStewartForwardKinematics(g, fc::StewartVector6::Constant(0.5), fc::StewartVector6::Zero(), d),
               fc::StewartConvergenceError);
  // Too few iterations from a far guess.
  fc::StewartVector6 q;
  q << 0.3, 0.2, 0.6, 0.2, 0.5, 1.0;
  fc::StewartForwardKinematicsOptions one;
  one.max_iterations = 1;
  try {
    (void)fc::solveStewartForwardKinematics(g, fc::stewartLegLengths(g, q), fc::StewartVector6::Zero(), d, one);
    FAIL() << "no exception";
  } catch (const fc::StewartConvergenceError& e) {
    EXPECT_NE(std::string(e.what()).find("no convergence in 1 Newton"), std::string::npos) << e.what();
  }
  // Singular: all platform joints at the centre, so rotations do not change any leg length.
  fc::StewartGeometry point = g;
  point.p_PT.setZero();
  // Columns 4-6 vanish up to rounding (~1e-16), so sigma_min is rounding noise.
  EXPECT_GT(fc::stewartConditionNumber(fc::stewartLegJacobian(point, fc::StewartVector6::Zero())), 1e12);
  try {
    (void)fc::solveStewartForwardKinematics(point, fc::StewartVector6::Constant(3.0), fc::StewartVector6::Zero(), d);
    FAIL() << "no exception";
  } catch (const fc::StewartSingularityError& e) {
    EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos) << e.what();
  }
  // Bad input.
  EXPECT_THROW((void)fc::solveStewartForwardKinematics(g, -fc::StewartVector6::Ones(), fc::StewartVector6::Zero(), d),
               std::invalid_argument);
  fc::StewartVector6 nan_q = fc::StewartVector6::Zero();
  nan_q(2) = std::nan("");
  EXPECT_THROW((void)fc::solveStewartForwardKinematics(g, fc::StewartVector6::Constant(3.0), nan_q, d),
               std::invalid_argument);
  EXPECT_THROW((void)fc::stewartLegLengths(g, nan_q), fc::StewartSingularityError);
}

TEST(StewartKinematics, ZeroLengthLegThrows) {
  fc::StewartGeometry g = stewartPreset("mathworks");
  g.p_PT.col(2) = g.p_WB.col(2) - Eigen::Vector3d(0, 0, g.neutral_height);  // joint 3 on its base joint at home
  try {
    (void)fc::stewartLegLengths(g, fc::StewartVector6::Zero());
    FAIL() << "no exception";
  } catch (const fc::StewartSingularityError& e) {
    EXPECT_NE(std::string(e.what()).find("leg 3"), std::string::npos) << e.what();
  }
}
