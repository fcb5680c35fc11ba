// Bullet-side kinematics and dynamics of a URDF model built by engine::buildMultiBody,
// checked against tests/reference_dynamics.hpp (plain Eigen from the URDF itself).
// The model has what a careless conversion gets wrong: rotated joint frames, tilted
// axes, an inertial frame that is offset and rotated, a full (non-diagonal) inertia
// tensor, a prismatic joint, and a fixed distractor link carrying mass.

#include "engine/multibody.hpp"
#include "engine/multibody_kinematics.hpp"
#include "engine/urdf_model.hpp"
#include "engine/world.hpp"
#include "reference_dynamics.hpp"

#include <gtest/gtest.h>

#include <random>

namespace fbsim::engine {
namespace {

constexpr const char* kTreeUrdf = R"(<?xml version="1.0"?>
<robot name="tree">
  <link name="base"/>
  <link name="a">
    <inertial><origin xyz="0.1 0.02 0.3" rpy="0.3 -0.2 0.5"/><mass value="2.0"/>
      <inertia ixx="0.05" ixy="0.004" ixz="-0.003" iyy="0.04" iyz="0.002" izz="0.03"/></inertial>
  </link>
  <link name="b">
    <inertial><origin xyz="0.25 0 0.01" rpy="0 0.4 0"/><mass value="1.2"/>
      <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.02" iyz="-0.001" izz="0.015"/></inertial>
  </link>
  <link name="c">
    <inertial><origin xyz="0 0.05 0.1"/><mass value="0.7"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.002"/></inertial>
  </link>
  <link name="tool">
    <inertial><origin xyz="0.02 0 0"/><mass value="0.3"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/></inertial>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.5" rpy="0.1 0 0.2"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
  <joint name="j2" type="continuous"><parent link="a"/><child link="b"/>
    <origin xyz="0.2 0 0.6" rpy="0 -0.3 0"/><axis xyz="0 1 0.2"/></joint>
  <joint name="j3" type="prismatic"><parent link="b"/><child link="c"/>
    <origin xyz="0.5 0 0" rpy="0.2 0.1 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="100" velocity="1"/></joint>
  <joint name="tool_mount" type="fixed"><parent link="c"/><child link="tool"/>
    <origin xyz="0.1 0.1 0.2" rpy="0 0 1"/></joint>
</robot>)";

class MultiBodyKinematicsTest : public ::testing::Test {
 protected:
  MultiBodyKinematicsTest()
      : model_(parseUrdfString(kTreeUrdf, "tree", ".")), world_(WorldConfig{}), body_(buildMultiBody(model_, world_)) {}
  UrdfModel model_;
  World world_;
  MultiBody body_;
  std::mt19937 rng_{12345};
  Eigen::VectorXd random(int n, double scale) {
    std::uniform_real_distribution<double> u(-scale, scale);
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v(i) = u(rng_);
    return v;
  }
};

TEST_F(MultiBodyKinematicsTest, JointOrderFollowsTheUrdfTree) {
  ASSERT_EQ(body_.numDofs(), 3);
  EXPECT_EQ(body_.jointNames(), (std::vector<std::string>{"j1", "j2", "j3"}));
}

// The mass matrix from Bullet's M^-1 matches the Jacobian-sum reference. Both are exact
// up to rounding, and M's condition number here is about 1e3, so inverting M^-1 costs a
// few ulps times 1e3: 1e-10 relative holds with margin.
TEST_F(MultiBodyKinematicsTest, MassMatrixMatchesReference) {
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd q = random(3, 2.5);
    body_.setState(q, Eigen::VectorXd::Zero(3));
    const Eigen::MatrixXd M_bt = computeMassMatrix(body_);
    const Eigen::MatrixXd M_ref = fbsim::testing::referenceMassMatrix(model_, q);
    EXPECT_LE((M_bt - M_ref).norm(), 1e-10 * M_ref.norm()) << "q = " << q.transpose() << "\nBullet\n" << M_bt << "\nref\n" << M_ref;
  }
}

// Bias forces C q' + G: gravity is exact in the reference; C q' uses central differences
// of M with step 1e-6, whose truncation error (~h^2 |M'''|) and rounding (~eps/h |M|)
// are both near 1e-10 of |M| |q'|^2, hence the 1e-8 relative bound.
TEST_F(MultiBodyKinematicsTest, BiasForcesMatchReference) {
  const Eigen::Vector3d g(0, 0, -9.81);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd q = random(3, 2.5);
    const Eigen::VectorXd qd = random(3, 3.0);
    body_.setState(q, qd);
    const Eigen::VectorXd h_bt = computeBiasForces(body_, g);
    const Eigen::VectorXd h_ref = fbsim::testing::referenceCoriolis(model_, q, qd) + fbsim::testing::referenceGravity(model_, q, g);
    EXPECT_LE((h_bt - h_ref).norm(), 1e-8 * (1.0 + h_ref.norm())) << "Bullet " << h_bt.transpose() << "\nref " << h_ref.transpose();
  }
}

// Large rates give accelerations past Bullet's velocity clamp (100 per coordinate); the
// bias forces must not be clipped by it.
TEST_F(MultiBodyKinematicsTest, BiasForcesAtLargeRatesAreNotClipped) {
  const Eigen::Vector3d g(0, 0, -9.81);
  const Eigen::VectorXd q = random(3, 2.5);
  const Eigen::VectorXd qd = Eigen::Vector3d(25.0, -30.0, 20.0);
  body_.setState(q, qd);
  const Eigen::VectorXd h_bt = computeBiasForces(body_, g);
  const Eigen::VectorXd h_ref = fbsim::testing::referenceCoriolis(model_, q, qd) + fbsim::testing::referenceGravity(model_, q, g);
  EXPECT_LE((h_bt - h_ref).norm(), 1e-8 * (1.0 + h_ref.norm())) << "Bullet " << h_bt.transpose() << "\nref " << h_ref.transpose();
}

TEST_F(MultiBodyKinematicsTest, BiasForcesLeaveTheStateUntouched) {
  const Eigen::VectorXd q = random(3, 1.0), qd = random(3, 1.0);
  body_.setState(q, qd);
  (void)computeBiasForces(body_, Eigen::Vector3d(0, 0, -9.81));
  EXPECT_EQ(body_.q(), q);
  EXPECT_EQ(body_.qdot(), qd);
}

// The point Jacobian of a point on the fixed tool link, against the reference: both are
// closed-form, so they agree to rounding (1e-12 of the lever arms, ~1 m).
TEST_F(MultiBodyKinematicsTest, PointJacobianMatchesReference) {
  const int tool = model_.linkIndex("tool");
  const Eigen::Vector3d p_L(0.05, -0.02, 0.1);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd q = random(3, 2.5);
    body_.setState(q, Eigen::VectorXd::Zero(3));
    const auto k = fbsim::testing::referenceKinematics(model_, q);
    const Eigen::Vector3d p_W = k.X_WL[static_cast<std::size_t>(tool)] * p_L;
    // The built body places the same link at the same pose.
    const Eigen::Isometry3d X_bt = body_.linkPose(body_.btLinkOf("tool"));
    EXPECT_LE((X_bt.translation() - k.X_WL[static_cast<std::size_t>(tool)].translation()).norm(), 1e-12);
    EXPECT_LE((X_bt.linear() - k.X_WL[static_cast<std::size_t>(tool)].linear()).norm(), 1e-12);
    const Eigen::MatrixXd J_bt = computePointJacobian(body_, body_.btLinkOf("tool"), p_W);
    const Eigen::MatrixXd J_ref = fbsim::testing::referenceJacobian(model_, k, tool, p_W).bottomRows(3);
    EXPECT_LE((J_bt - J_ref).norm(), 1e-12) << "Bullet\n" << J_bt << "\nref\n" << J_ref;
  }
}

// One simulated step of free motion under gravity matches semi-implicit Euler on the
// reference dynamics: q'' = M^-1 (-C q' - G), q'+ = q' + dt q'', q+ = q + dt q'+.
TEST_F(MultiBodyKinematicsTest, OneWorldStepIsSemiImplicitEulerOfTheReference) {
  const Eigen::VectorXd q = random(3, 1.0), qd = random(3, 1.0);
  body_.setState(q, qd);
  const double dt = world_.config().dt;
  const Eigen::Vector3d g = world_.config().gravity;
  const Eigen::VectorXd h = fbsim::testing::referenceCoriolis(model_, q, qd) + fbsim::testing::referenceGravity(model_, q, g);
  const Eigen::VectorXd qdd = fbsim::testing::referenceMassMatrix(model_, q).ldlt().solve(-h);
  world_.step();
  const Eigen::VectorXd qd_next = qd + dt * qdd;
  EXPECT_LE((body_.qdot() - qd_next).norm(), 1e-9 * (1 + qd_next.norm()));
  EXPECT_LE((body_.q() - (q + dt * qd_next)).norm(), 1e-12 * (1 + q.norm()));
}

TEST_F(MultiBodyKinematicsTest, SetStateRejectsWrongSizes) {
  EXPECT_THROW(body_.setState(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW(body_.addJointEfforts(Eigen::VectorXd::Zero(4)), std::invalid_argument);
}

}  // namespace
}  // namespace fbsim::engine
