// The analytic two-link arm of control/arm2_model (the paper's (5.1) with the lc1 fix)
// against the Bullet arm built from assets/arm2/arm2.urdf by the arm2_delay scenario:
// parameters, M from Bullet's M^-1, bias forces C q' + G, tip position and Jacobian (also
// against central differences of Bullet's tip position), and one lockstep step.
//
// Why relative 1e-10: Bullet and the analytic model compute the same quantities in double
// precision; M comes from inverting Bullet's M^-1 (cond(M) < 60 on this arm, so ~1e-14),
// the payload's 1e-12 kg m^2 inertia that the analytic point mass neglects is 1e-12
// relative to M22 >= 0.83 kg m^2. 1e-10 leaves two orders of margin above both and is
// still far below any modelling error (a wrong lc, I or sign is >= 1e-2 relative).
#include "control/model/arm2_model.hpp"
#include "engine/lockstep.hpp"
#include "engine/multibody_kinematics.hpp"
#include "engine/urdf_model.hpp"
#include "scenarios/arm2_delay/arm2_delay_config.hpp"
#include "scenarios/arm2_delay/arm2_delay_run.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>

namespace fbsim {
namespace {

namespace arm2 = scenario::arm2;

constexpr double kRelTol = 1e-10;

double relErr(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double scale) {
  return (a - b).cwiseAbs().maxCoeff() / scale;
}

TEST(Arm2Bullet, UrdfCarriesTheConfigDefaults) {
  // Single source: the numbers the controller's model uses (config defaults) are the URDF's.
  const engine::UrdfModel urdf = engine::parseUrdfFile(arm2::resolveAssetPath(arm2::PlantConfig{}.urdf));
  const arm2::Arm2UrdfParameters u = arm2::readArm2UrdfParameters(urdf);
  const control::Arm2Model a = arm2::defaultArm2Model();
  // Decimal literals of the same numbers: equal to the last bit or one ulp.
  EXPECT_DOUBLE_EQ(u.arm.m1, a.m1);
  EXPECT_DOUBLE_EQ(u.arm.m2, a.m2);
  EXPECT_DOUBLE_EQ(u.arm.l1, a.l1);
  EXPECT_DOUBLE_EQ(u.arm.l2, a.l2);
  EXPECT_DOUBLE_EQ(u.arm.lc1, a.lc1);
  EXPECT_DOUBLE_EQ(u.arm.lc2, a.lc2);
  EXPECT_DOUBLE_EQ(u.arm.I1, a.I1);
  EXPECT_DOUBLE_EQ(u.arm.I2, a.I2);
  EXPECT_DOUBLE_EQ(u.payload_mass, arm2::PlantConfig{}.payload_mass);
  EXPECT_LE(u.payload_inertia, 1e-12);  // the point mass stand-in the analytic model neglects
  EXPECT_NO_THROW(arm2::checkUrdfMatchesArm(urdf, a));
}

TEST(Arm2Bullet, ScenarioRefusesAnArmThatDiffersFromTheUrdf) {
  const engine::UrdfModel urdf = engine::parseUrdfFile(arm2::resolveAssetPath(arm2::PlantConfig{}.urdf));
  control::Arm2Model a = arm2::defaultArm2Model();
  a.lc1 = 0.4;
  try {
    arm2::checkUrdfMatchesArm(urdf, a);
    FAIL() << "mismatch accepted";
  } catch (const scenario::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("arm.lc1"), std::string::npos) << e.what();
  }
}

class Arm2BulletRandom : public ::testing::Test {
 protected:
  void SetUp() override {
    cfg.plant.payload_mass = 0.7;  // not the URDF's 0.5: the override must reach Bullet
    plant = arm2::buildArm2Plant(cfg);
    model = cfg.arm;
    // engine::computeForwardDynamics reads q'' as the change of q' over a Bullet step of
    // 1 s, and Bullet clamps joint rates to +-getMaxCoordinateVelocity() (100 rad/s by
    // default) after that step: whenever |q' + q'' * 1 s| > 100 (it reaches ~130 on this
    // arm at random states) the helper's q'' and bias forces are wrong. The clamp never acts
    // in the scenario (dt = 1 ms, |q'| < 1 rad/s); it is lifted here so that the helper
    // measures the dynamics. The lockstep test below needs no such change.
    plant.body->bullet().setMaxCoordinateVelocity(1e9);
  }
  arm2::Arm2DelayConfig cfg;
  arm2::Arm2Plant plant;
  control::Arm2Model model;
  std::mt19937_64 rng{2014};
  std::uniform_real_distribution<double> angle{-std::numbers::pi, std::numbers::pi};
  std::uniform_real_distribution<double> rate{-4.0, 4.0};
  Eigen::Vector3d gravity() const { return {0.0, 0.0, -cfg.arm.g}; }
};

TEST_F(Arm2BulletRandom, MassMatrixBiasForcesAndTipJacobianAgree) {
  const double m_p = cfg.plant.payload_mass;
  engine::MultiBody& body = *plant.body;
  double worst_M = 0, worst_b = 0, worst_J = 0, worst_fd = 0, worst_p = 0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d q(angle(rng), angle(rng)), qd(rate(rng), rate(rng));
    body.setState(q, qd);

    const Eigen::Matrix2d M = control::computeArm2MassMatrix(model, m_p, q);
    const Eigen::MatrixXd M_bt = engine::computeMassMatrix(body);
    worst_M = std::max(worst_M, relErr(M_bt, M, M.cwiseAbs().maxCoeff()));

    const Eigen::Vector2d Cqd = control::computeArm2CoriolisMatrix(model, m_p, q, qd) * qd;
    const Eigen::Vector2d G = control::computeArm2Gravity(model, m_p, q);
    const Eigen::VectorXd b_bt = engine::computeBiasForces(body, gravity());
    // Scale: the size of the terms being summed (rounding is relative to them).
    const double b_scale = Cqd.cwiseAbs().maxCoeff() + G.cwiseAbs().maxCoeff() + 1e-3;
    worst_b = std::max(worst_b, relErr(b_bt, Cqd + G, b_scale));

    // Tip: world (x, y, z) <-> plane (x, up) with world y = 0 (see control/model/arm2_model.hpp).
    const Eigen::Vector2d p_plane = control::computeArm2TipPosition(model, q);
    const Eigen::Vector3d p_W = body.comPose(plant.payload_link).translation();
    worst_p = std::max(worst_p, relErr(p_W, Eigen::Vector3d(p_plane(0), 0.0, p_plane(1)), 1.0));
    const Eigen::Matrix2d J = control::computeArm2TipJacobian(model, q);
    Eigen::Matrix<double, 3, 2> J_W;
    J_W << J.row(0), 0.0, 0.0, J.row(1);
    const Eigen::MatrixXd J_bt = engine::computePointJacobian(body, plant.payload_link, p_W);
    worst_J = std::max(worst_J, relErr(J_bt, J_W, J.cwiseAbs().maxCoeff() + 1e-3));

    // Central differences of Bullet's own tip position, step 1e-5: truncation
    // step^2 |p'''| / 6 ~ 3e-11 m, rounding 2e-16 * 2 m / step ~ 4e-11: tolerance 1e-9.
    const double s = 1e-5;
    Eigen::Matrix<double, 3, 2> J_fd;
    for (int k = 0; k < 2; ++k) {
      Eigen::Vector2d dq = Eigen::Vector2d::Zero();
      dq(k) = s;
      body.setState(q + dq, qd);
      const Eigen::Vector3d p_plus = body.comPose(plant.payload_link).translation();
      body.setState(q - dq, qd);
      const Eigen::Vector3d p_minus = body.comPose(plant.payload_link).translation();
      J_fd.col(k) = (p_plus - p_minus) / (2 * s);
    }
    worst_fd = std::max(worst_fd, relErr(J_fd, J_W, J.cwiseAbs().maxCoeff() + 1e-3));
  }
  EXPECT_LT(worst_M, kRelTol);
  EXPECT_LT(worst_b, kRelTol);
  EXPECT_LT(worst_p, kRelTol);
  EXPECT_LT(worst_J, kRelTol);
  EXPECT_LT(worst_fd, 1e-9);
  RecordProperty("worst_rel_M", std::to_string(worst_M));
  RecordProperty("worst_rel_bias", std::to_string(worst_b));
  RecordProperty("worst_rel_J", std::to_string(worst_J));
  std::printf("worst relative errors: M %.2e, bias %.2e, tip %.2e, J %.2e, J vs FD %.2e\n", worst_M, worst_b,
              worst_p, worst_J, worst_fd);
}

TEST_F(Arm2BulletRandom, BulletMassMatrixRateMinusTwoCIsSkewSymmetric) {
  // M' = dM/dt along q' from central differences of Bullet's M in the unit direction
  // n = q'/|q'|, times |q'|; C analytic: N = M' - 2C must be skew. Step 1e-4: truncation
  // step^2 |d3M/ds3| / 6 ~ 3e-9, rounding |M error| / (2 step) ~ 1e-12 / 2e-4 = 5e-9, both
  // times |q'| <= 5.7: tolerance 1e-7 (a wrong C term is O(1)).
  const double m_p = cfg.plant.payload_mass;
  engine::MultiBody& body = *plant.body;
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector2d q(angle(rng), angle(rng)), qd(rate(rng), rate(rng));
    const Eigen::Vector2d n = qd.normalized();
    const double s = 1e-4;
    body.setState(q + s * n, qd);
    const Eigen::MatrixXd M_plus = engine::computeMassMatrix(body);
    body.setState(q - s * n, qd);
    const Eigen::MatrixXd M_minus = engine::computeMassMatrix(body);
    const Eigen::MatrixXd Mdot = (M_plus - M_minus) / (2 * s) * qd.norm();
    const Eigen::MatrixXd N = Mdot - 2.0 * control::computeArm2CoriolisMatrix(model, m_p, q, qd);
    EXPECT_LT((N + N.transpose()).cwiseAbs().maxCoeff(), 1e-7) << i;
  }
}

TEST_F(Arm2BulletRandom, OneLockstepStepIsSemiImplicitEulerOfTheAnalyticModel) {
  // Bullet's multibody step: q'' from the dynamics, q'_1 = q'_0 + dt q'', q_1 = q_0 + dt q'_1.
  // Through JointLockstep (effort + additive disturbance) and World (gravity from config),
  // the step must match the analytic model's q'' with the true payload: 1e-10 relative
  // to the change of q' (one 2x2 solve, cond < 60).
  const double m_p = cfg.plant.payload_mass;
  engine::MultiBody& body = *plant.body;
  engine::JointLockstep lock(*plant.world, body, Eigen::VectorXd::Constant(2, 1e9));
  const double dt = cfg.dt;
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector2d q(angle(rng), angle(rng)), qd(rate(rng), rate(rng));
    const Eigen::Vector2d tau(5 * rate(rng), 5 * rate(rng)), w(2 * rate(rng), 2 * rate(rng));
    body.setState(q, qd);
    const Eigen::Vector2d qdd = control::computeArm2MassMatrix(model, m_p, q)
                                    .lu()
                                    .solve(tau + w - control::computeArm2CoriolisMatrix(model, m_p, q, qd) * qd -
                                           control::computeArm2Gravity(model, m_p, q));
    lock.advance(Eigen::VectorXd(tau), Eigen::VectorXd(w));
    const Eigen::Vector2d qd1 = body.qdot(), q1 = body.q();
    const double scale = dt * qdd.cwiseAbs().maxCoeff() + 1e-6;
    EXPECT_LT((qd1 - (qd + dt * qdd)).cwiseAbs().maxCoeff() / scale, kRelTol) << i;
    EXPECT_LT((q1 - (q + dt * qd1)).cwiseAbs().maxCoeff(), 1e-13) << i;  // exact up to rounding of q ~ pi
  }
}

// A second arm, inline, with every parameter distinct (an lc1/lc2, l1/l2 or m1/m2 mix-up
// changes M or G by >= 1e-2 relative) and a distractor: a heavy fixed link on the base,
// which must not change the arm's dynamics. Built straight through the engine API.
constexpr const char* kDistinctArmUrdf = R"(<?xml version="1.0"?>
<robot name="arm2_distinct">
  <link name="base"/>
  <joint name="mount" type="fixed"><parent link="base"/><child link="camera"/>
    <origin xyz="0.3 0.2 -0.5" rpy="0.1 0.2 0.3"/></joint>
  <link name="camera"><inertial><origin xyz="0.1 0 0"/><mass value="3.0"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial></link>
  <joint name="joint1" type="revolute"><parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0"/><axis xyz="0 -1 0"/><limit lower="-7" upper="7" effort="0" velocity="0"/></joint>
  <link name="link1"><inertial><origin xyz="0.37 0 0"/><mass value="1.7"/>
    <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.11" iyz="0" izz="0.11"/></inertial></link>
  <joint name="joint2" type="revolute"><parent link="link1"/><child link="link2"/>
    <origin xyz="0.9 0 0"/><axis xyz="0 -1 0"/><limit lower="-7" upper="7" effort="0" velocity="0"/></joint>
  <link name="link2"><inertial><origin xyz="0.31 0 0"/><mass value="0.8"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.045" iyz="0" izz="0.045"/></inertial></link>
  <joint name="payload_joint" type="fixed"><parent link="link2"/><child link="payload"/>
    <origin xyz="0.7 0 0"/></joint>
  <link name="payload"><inertial><origin xyz="0 0 0"/><mass value="0.35"/>
    <inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/></inertial></link>
</robot>)";

TEST(Arm2Bullet, DistinctParametersAndADistractorLinkAgreeWithTheAnalyticModel) {
  control::Arm2Model model;
  model.m1 = 1.7;
  model.m2 = 0.8;
  model.l1 = 0.9;
  model.l2 = 0.7;
  model.lc1 = 0.37;
  model.lc2 = 0.31;
  model.I1 = 0.11;
  model.I2 = 0.045;
  model.g = 9.81;
  const double m_p = 0.35;
  const engine::UrdfModel urdf = engine::parseUrdfString(kDistinctArmUrdf, "inline arm2_distinct", FBSIM_TESTS_DIR);
  const arm2::Arm2UrdfParameters read = arm2::readArm2UrdfParameters(urdf);
  EXPECT_EQ(read.arm.lc1, 0.37);
  EXPECT_EQ(read.arm.lc2, 0.31);
  engine::WorldConfig wc;
  wc.gravity = Eigen::Vector3d(0, 0, -model.g);
  engine::World world(wc);
  engine::MultiBody body = engine::buildMultiBody(urdf, world);
  body.bullet().setMaxCoordinateVelocity(1e9);  // see the fixture above
  const int tip = body.btLinkOf("payload");
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi), rate(-4.0, 4.0);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector2d q(angle(rng), angle(rng)), qd(rate(rng), rate(rng));
    body.setState(q, qd);
    const Eigen::Matrix2d M = control::computeArm2MassMatrix(model, m_p, q);
    EXPECT_LT(relErr(engine::computeMassMatrix(body), M, M.cwiseAbs().maxCoeff()), kRelTol) << i;
    const Eigen::Vector2d Cqd = control::computeArm2CoriolisMatrix(model, m_p, q, qd) * qd;
    const Eigen::Vector2d G = control::computeArm2Gravity(model, m_p, q);
    EXPECT_LT(relErr(engine::computeBiasForces(body, wc.gravity), Cqd + G,
                     Cqd.cwiseAbs().maxCoeff() + G.cwiseAbs().maxCoeff() + 1e-3),
              kRelTol)
        << i;
    const Eigen::Vector3d p_W = body.comPose(tip).translation();
    const Eigen::Vector2d p = control::computeArm2TipPosition(model, q);
    EXPECT_LT(relErr(p_W, Eigen::Vector3d(p(0), 0.0, p(1)), 1.0), kRelTol) << i;
    const Eigen::Matrix2d J = control::computeArm2TipJacobian(model, q);
    Eigen::Matrix<double, 3, 2> J_W;
    J_W << J.row(0), 0.0, 0.0, J.row(1);
    EXPECT_LT(relErr(engine::computePointJacobian(body, tip, p_W), J_W, J.cwiseAbs().maxCoeff() + 1e-3), kRelTol) << i;
  }
}

}  // namespace
}  // namespace fbsim
