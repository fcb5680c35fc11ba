// engine::LoopClosure on the Stewart platform's six spherical joints: the stacked
// constraint Jacobian against finite differences of the pivot positions, the position
// projection closing the loops to rounding, and the velocity projection being the
// mass-metric one (an impulse M dv = J^T lambda, orthogonal in M to every admissible
// motion, never adding kinetic energy), checked with a mass matrix assembled
// independently of the projection's own algebra.

#include "control/model/stewart_geometry.hpp"
#include "control/parsers/stewart_geometry_file.hpp"
#include "engine/bullet_conversions.hpp"
#include "engine/loop_closure.hpp"
#include "engine/multibody_kinematics.hpp"
#include "engine/stewart_model.hpp"
#include "engine/world.hpp"
#include "stewart_engine_test_support.hpp"
#include "stewart_test_support.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <random>

namespace fbsim::engine {
namespace {

using control::StewartVector6;
using fbsim::testing::randomPose;
using fbsim::testing::randomizeVelocities;
using fbsim::testing::stewartPreset;

// The whole system's mass matrix in the stacked layout, assembled independently:
// each leg's joint-space M from Bullet (computeMassMatrix), the platform's from its mass
// and world inertia R diag(I) R^T (layout [omega, v]).
Eigen::MatrixXd systemMassMatrix(StewartModel& model, const control::StewartGeometry& g) {
  // Stacking order of LoopClosure: bodies in order of first appearance, leg1, platform, leg2, ...
  const auto& cs = model.loops().constraints();
  std::vector<const btMultiBody*> order;
  for (const auto& c : cs)
    for (const btMultiBody* b : {c.body_a, c.body_b})
      if (std::find(order.begin(), order.end(), b) == order.end()) order.push_back(b);
  const int n = model.loops().numVelocities();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  int offset = 0;
  for (const btMultiBody* b : order) {
    if (b == &model.platform().bullet()) {
      const Eigen::Matrix3d R = toEigen(b->getBaseWorldTransform().getBasis());
      M.block<3, 3>(offset, offset) = R * g.platform_inertia_principal.asDiagonal() * R.transpose();
      M.block<3, 3>(offset + 3, offset + 3) = g.platform_mass * Eigen::Matrix3d::Identity();
      offset += 6;
    } else {
      for (int i = 0; i < 6; ++i) {
        if (&model.leg(i).bullet() != b) continue;
        M.block<3, 3>(offset, offset) = computeMassMatrix(model.leg(i));
      }
      offset += 3;
    }
  }
  EXPECT_EQ(offset, n);
  return M;
}

TEST(LoopClosure, StacksPlatformAndLegs) {
  const auto g = stewartPreset("mathworks");
  World world(WorldConfig{});
  StewartModel model(g, world);
  EXPECT_EQ(model.loops().numVelocities(), 6 + 6 * 3);
  EXPECT_EQ(model.loops().constraints().size(), 6u);
}

// J v = d(phi)/dt: compared with central differences of the residual along a random
// velocity, moving legs (joint coordinates) and platform (COM and orientation) by +-h v.
// Central differences of smooth pivot positions are O(h^2): 1e-6 of |J v| at h = 1e-5.
TEST(LoopClosure, JacobianMatchesFiniteDifferences) {
  std::mt19937 rng(11);
  const auto g = stewartPreset("mathworks");
  World world(WorldConfig{});
  StewartModel model(g, world);
  for (int trial = 0; trial < 20; ++trial) {
    model.setTaskState(randomPose(rng), StewartVector6::Zero());
    randomizeVelocities(model, rng, 1.0);
    const Eigen::VectorXd v = model.loops().velocities();
    const Eigen::VectorXd Jv = model.loops().jacobian() * v;
    const double h = 1e-5;
    auto shifted = [&](double s) {
      std::vector<Eigen::VectorXd> q0;
      for (int i = 0; i < 6; ++i) q0.push_back(model.leg(i).q());
      btMultiBody& p = model.platform().bullet();
      const btTransform X0 = p.getBaseWorldTransform();
      for (int i = 0; i < 6; ++i) model.leg(i).setState(q0[static_cast<std::size_t>(i)] + s * h * model.leg(i).qdot(), model.leg(i).qdot());
      const Eigen::Vector3d w = toEigen(p.getBaseOmega()), vc = toEigen(p.getBaseVel());
      btTransform X = X0;
      X.setOrigin(X0.getOrigin() + toBt(Eigen::Vector3d(s * h * vc)));
      const Eigen::Matrix3d R = Eigen::AngleAxisd(s * h * w.norm(), w.normalized()).toRotationMatrix() * toEigen(X0.getBasis());
      X.setRotation(toBtQuat(R));
      p.setBaseWorldTransform(X);
      const Eigen::VectorXd phi = model.loops().residual();
      for (int i = 0; i < 6; ++i) model.leg(i).setState(q0[static_cast<std::size_t>(i)], model.leg(i).qdot());
      p.setBaseWorldTransform(X0);
      return phi;
    };
    const Eigen::VectorXd fd = (shifted(1.0) - shifted(-1.0)) / (2 * h);
    EXPECT_LT((fd - Jv).norm(), 1e-6 * Jv.norm()) << "trial " << trial;
  }
}

// Legs knocked off the platform by up to 1e-4 rad / 1e-4 m per joint: the projection
// closes every loop to the tolerance (1e-13 m) in a few Gauss-Newton steps.
TEST(LoopClosure, PositionProjectionClosesLoopsToRounding) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1e-4, 1e-4);
  for (const std::string name : {"mathworks", "lebret36"}) {
    const auto g = stewartPreset(name);
    World world(WorldConfig{});
    StewartModel model(g, world);
    for (int trial = 0; trial < 20; ++trial) {
      model.setTaskState(randomPose(rng), StewartVector6::Zero());
      for (int i = 0; i < 6; ++i) {
        MultiBody& leg = model.leg(i);
        leg.setState(leg.q() + Eigen::Vector3d(u(rng), u(rng), u(rng)), leg.qdot());
      }
      ASSERT_GT(model.loopClosureError(), 1e-6);
      const auto report = model.projectLoops(LoopProjection::kPositions);
      EXPECT_LT(report.position_error_after, 1e-13) << name;
      EXPECT_LT(model.loopClosureError(), 1e-13) << name;
      EXPECT_LE(report.iterations, 4) << name;
    }
  }
}

// The velocity projection is the mass-metric one: afterwards J v+ = 0; the change is an
// impulse (M dv lies in the range of J^T); it is M-orthogonal to every motion the loops
// admit (w with J w = 0); and it never adds kinetic energy. M is assembled independently
// (systemMassMatrix), so a projection in another metric (identity, legs only) fails here.
TEST(LoopClosure, VelocityProjectionIsTheMassMetricImpulse) {
  std::mt19937 rng(13);
  const auto g = stewartPreset("mathworks");
  World world(WorldConfig{});
  StewartModel model(g, world);
  for (int trial = 0; trial < 20; ++trial) {
    model.setTaskState(randomPose(rng), StewartVector6::Zero());
    randomizeVelocities(model, rng, 0.5);
    const Eigen::MatrixXd M = systemMassMatrix(model, g);
    const Eigen::MatrixXd J = model.loops().jacobian();
    const Eigen::VectorXd v0 = model.loops().velocities();
    model.projectLoops(LoopProjection::kPositionsAndVelocities);
    const Eigen::VectorXd v1 = model.loops().velocities();
    const Eigen::VectorXd dv = v1 - v0;
    EXPECT_LT((J * v1).norm(), 1e-10 * (J * v0).norm());
    // M dv = J^T lambda for the least-squares lambda, to rounding.
    const Eigen::VectorXd Mdv = M * dv;
    const Eigen::VectorXd lambda = J.transpose().colPivHouseholderQr().solve(Mdv);
    EXPECT_LT((J.transpose() * lambda - Mdv).norm(), 1e-9 * Mdv.norm()) << "trial " << trial;
    // Orthogonal in M to the null space of J.
    const Eigen::MatrixXd N = Eigen::FullPivLU<Eigen::MatrixXd>(J).kernel();
    ASSERT_EQ(N.cols(), model.loops().numVelocities() - 18);
    EXPECT_LT((N.transpose() * Mdv).norm(), 1e-9 * Mdv.norm() * N.norm());
    EXPECT_LE(v1.dot(M * v1), v0.dot(M * v0));
  }
}

// A chain whose loops are open by more than the correctable distance is refused, not
// snapped together.
TEST(LoopClosure, RefusesAChainThatCameApart) {
  const auto g = stewartPreset("mathworks");
  World world(WorldConfig{});
  StewartModel model(g, world);
  MultiBody& leg = model.leg(2);
  leg.setState(leg.q() + Eigen::Vector3d(0.0, 0.0, 0.5), leg.qdot());
  EXPECT_THROW(model.projectLoops(LoopProjection::kPositionsAndVelocities), LoopClosureError);
  EXPECT_NO_THROW(model.projectLoops(LoopProjection::kNone));
}

// The same spherical joint given twice makes J M^-1 J^T singular: refused with a clear error.
TEST(LoopClosure, RefusesRedundantConstraints) {
  const auto g = stewartPreset("mathworks");
  World world(WorldConfig{});
  StewartModel model(g, world);
  auto cs = model.loops().constraints();
  cs.push_back(cs.front());
  LoopClosure redundant(cs);
  MultiBody& leg = model.leg(0);
  leg.setState(leg.q() + Eigen::Vector3d(1e-5, 0.0, 0.0), leg.qdot());
  try {
    redundant.project(LoopProjection::kPositions);
    FAIL() << "expected LoopClosureError";
  } catch (const LoopClosureError& e) {
    EXPECT_NE(std::string(e.what()).find("rank deficient"), std::string::npos) << e.what();
  }
}

TEST(LoopClosure, ParsesProjectionNames) {
  for (auto m : {LoopProjection::kNone, LoopProjection::kPositions, LoopProjection::kPositionsAndVelocities})
    EXPECT_EQ(parseLoopProjection(toString(m)), m);
  EXPECT_THROW(parseLoopProjection("legs"), std::invalid_argument);
}

}  // namespace
}  // namespace fbsim::engine
