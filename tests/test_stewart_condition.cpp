// computeConditionNumber's fast path (eigenvalues of J^T J, issue 11) against the 6x6
// Jacobi SVD it replaced: the same cond(J_L) to 1e-10 relative at the platform's poses
// (cond up to 1e3), and within the fast path's error bound eps cond^2 (a few units) at
// random matrices with cond up to 1e4; beyond 1e4 the SVD itself answers (its value).

#include "control/model/stewart_kinematics.hpp"
#include "control/stewart_controllers.hpp"
#include "stewart_test_support.hpp"

#include <Eigen/SVD>
#include <gtest/gtest.h>

#include <limits>
#include <random>

namespace fc = fbsim::control;
using fc::StewartMatrix6;

namespace {

double svdCondition(const StewartMatrix6& J) {
  const Eigen::JacobiSVD<StewartMatrix6> svd(J);
  return svd.singularValues()[0] / svd.singularValues()[5];
}

TEST(ConditionNumber, MatchesTheSvdAtPlatformPoses) {
  for (const std::string name : {"mathworks", "lebret36"}) {
    const auto g = fbsim::testing::stewartPreset(name);
    double worst = 0.0;
    for (const auto& q : fbsim::testing::randomPoses(g, 300, 17)) {
      const StewartMatrix6 J = fc::stewartLegJacobian(g, q);
      const double ref = svdCondition(J);
      worst = std::max(worst, std::abs(fc::computeConditionNumber(J) - ref) / ref);
    }
    EXPECT_LT(worst, 1e-10) << name;
    EXPECT_GT(worst, 0.0) << name;  // a different algorithm: not bit for bit (else this test checks nothing)
  }
}

TEST(ConditionNumber, MatchesTheSvdUpToTheFallback) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    StewartMatrix6 A;
    for (int i = 0; i < 36; ++i) A(i) = u(rng);
    // Singular values spread to a chosen condition number between 1 and 1e6.
    const Eigen::JacobiSVD<StewartMatrix6> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const double target = std::pow(10.0, 6.0 * trial / 199.0);
    Eigen::Matrix<double, 6, 1> s;
    for (int i = 0; i < 6; ++i) s[i] = std::pow(target, -i / 5.0);
    const StewartMatrix6 J = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
    const double ref = svdCondition(J);
    const double c = fc::computeConditionNumber(J);
    if (ref < 9e3) {
      const double eps = std::numeric_limits<double>::epsilon();
      EXPECT_LT(std::abs(c - ref) / ref, 8.0 * eps * std::max(ref * ref, 1e2)) << "cond " << ref;
    } else if (ref > 2e4) {
      EXPECT_EQ(c, ref) << "cond " << ref;  // the SVD's own value
    }
  }
}

}  // namespace
