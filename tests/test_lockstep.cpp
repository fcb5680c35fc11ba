// engine::JointLockstep: saturation (clipping and counting), the disturbance added after
// saturation, the order measure -> command -> step, and the errors for sizes and
// non-finite values. The plant is a double pendulum with no gravity, so one step from
// rest has the hand-computable result q' = M^-1 tau dt.
//
// A fixed-size disturbance is passed as VectorXd: Eigen's fixed-size vectors are callable
// (index slicing), so advance(tau, Vector2d) also matches the std::function overload and
// is ambiguous.

#include "engine/errors.hpp"
#include "engine/lockstep.hpp"
#include "engine/multibody.hpp"
#include "engine/urdf_model.hpp"
#include "engine/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace fbsim::engine {
namespace {

// Two links on parallel y axes with their centres of mass below the joints, plus a fixed
// distractor link. At q = 0 both links hang along -z: link 1's COM at z = -0.5,
// link 2's joint at z = -1 and its COM at z = -1.4.
constexpr const char* kDoublePendulum = R"(<?xml version="1.0"?>
<robot name="double_pendulum">
  <link name="base"/>
  <link name="upper"><inertial><origin xyz="0 0 -0.5"/><mass value="2"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <link name="lower"><inertial><origin xyz="0 0 -0.4"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="marker"><inertial><mass value="0.1"/>
    <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <joint name="hip" type="continuous"><parent link="base"/><child link="upper"/><axis xyz="0 1 0"/></joint>
  <joint name="knee" type="continuous"><parent link="upper"/><child link="lower"/>
    <origin xyz="0 0 -1"/><axis xyz="0 1 0"/></joint>
  <joint name="marker_mount" type="fixed"><parent link="base"/><child link="marker"/><origin xyz="0.3 0 0"/></joint>
</robot>)";

// Joint-space mass matrix at q = 0 by hand (planar, axes y, links along -z):
//   M11 = I1 + m1 lc1^2 + I2 + m2 (l1 + lc2)^2 = 0.02 + 0.5 + 0.01 + 1.96 = 2.49
//   M12 = I2 + m2 lc2 (l1 + lc2)            = 0.01 + 0.4 * 1.4        = 0.57
//   M22 = I2 + m2 lc2^2                     = 0.01 + 0.16             = 0.17
Eigen::Matrix2d handMassMatrix() {
  Eigen::Matrix2d M;
  M << 2.49, 0.57, 0.57, 0.17;
  return M;
}

WorldConfig noGravity() {
  WorldConfig c;
  c.gravity.setZero();
  c.dt = 1e-3;
  return c;
}

class LockstepTest : public ::testing::Test {
 protected:
  LockstepTest()
      : model_(parseUrdfString(kDoublePendulum, "double_pendulum", ".")),
        world_(noGravity()),
        body_(buildMultiBody(model_, world_)) {}
  UrdfModel model_;
  World world_;
  MultiBody body_;
  const Eigen::Vector2d limit_{3.0, 1.0};
};

// One step of dt from rest with no gravity gives q' = M^-1 tau dt (the velocity term and
// Coriolis are zero at rest). Bullet's articulated-body solve is exact up to rounding of
// numbers of order 1: 1e-12 relative leaves a wide margin.
void expectRateFromEffort(const MultiBody& body, const Eigen::Vector2d& tau, double dt) {
  const Eigen::Vector2d expected = handMassMatrix().inverse() * tau * dt;
  EXPECT_LE((body.qdot() - expected).norm(), 1e-12 * std::max(1.0, expected.norm()))
      << "q' = " << body.qdot().transpose() << ", expected " << expected.transpose();
}

TEST_F(LockstepTest, ConstructorChecksLimits) {
  EXPECT_THROW(JointLockstep(world_, body_, Eigen::VectorXd::Ones(3)), std::invalid_argument);
  EXPECT_THROW(JointLockstep(world_, body_, Eigen::VectorXd::Ones(1)), std::invalid_argument);
  EXPECT_THROW(JointLockstep(world_, body_, Eigen::Vector2d(1.0, 0.0)), std::invalid_argument);
  EXPECT_THROW(JointLockstep(world_, body_, Eigen::Vector2d(-1.0, 1.0)), std::invalid_argument);
  EXPECT_THROW(JointLockstep(world_, body_, Eigen::Vector2d(std::nan(""), 1.0)), std::invalid_argument);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_NO_THROW(JointLockstep(world_, body_, Eigen::Vector2d(inf, inf)));
  try {
    JointLockstep bad(world_, body_, Eigen::VectorXd::Ones(3));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("effort_limit"), std::string::npos) << e.what();
  }
}

TEST_F(LockstepTest, SaturationClipsAndCounts) {
  const JointLockstep loop(world_, body_, limit_);
  int count = -1;
  EXPECT_EQ(loop.saturate(Eigen::Vector2d(2.5, -0.5), count), Eigen::Vector2d(2.5, -0.5));
  EXPECT_EQ(count, 0);
  EXPECT_EQ(loop.saturate(Eigen::Vector2d(3.0, -1.0), count), Eigen::Vector2d(3.0, -1.0));  // on the limit
  EXPECT_EQ(count, 0);
  EXPECT_EQ(loop.saturate(Eigen::Vector2d(4.0, 0.2), count), Eigen::Vector2d(3.0, 0.2));
  EXPECT_EQ(count, 1);
  EXPECT_EQ(loop.saturate(Eigen::Vector2d(-7.0, 1.5), count), Eigen::Vector2d(-3.0, 1.0));
  EXPECT_EQ(count, 2);
  EXPECT_THROW((void)loop.saturate(Eigen::VectorXd::Zero(3), count), std::invalid_argument);
}

TEST_F(LockstepTest, InfiniteLimitNeverSaturates) {
  const double inf = std::numeric_limits<double>::infinity();
  const JointLockstep loop(world_, body_, Eigen::Vector2d(inf, 1.0));
  int count = -1;
  EXPECT_EQ(loop.saturate(Eigen::Vector2d(1e300, 0.5), count), Eigen::Vector2d(1e300, 0.5));
  EXPECT_EQ(count, 0);
}

TEST_F(LockstepTest, MeasureReportsTimeAndState) {
  const JointLockstep loop(world_, body_, limit_);
  body_.setState(Eigen::Vector2d(0.3, -0.2), Eigen::Vector2d(0.05, 0.1));
  const JointMeasurement m = loop.measure();
  EXPECT_EQ(m.t, 0.0);
  EXPECT_EQ(m.q, Eigen::VectorXd(Eigen::Vector2d(0.3, -0.2)));
  EXPECT_EQ(m.qdot, Eigen::VectorXd(Eigen::Vector2d(0.05, 0.1)));
}

TEST_F(LockstepTest, AdvanceAppliesSaturatedCommandForOneStep) {
  JointLockstep loop(world_, body_, limit_);
  const Eigen::Vector2d command(5.0, -0.25);  // joint 1 clipped to 3
  const LockstepStep s = loop.advance(command);
  EXPECT_EQ(s.t, 0.0);  // the time at which the effort was applied, before the step
  EXPECT_EQ(s.tau_command, Eigen::VectorXd(command));
  EXPECT_EQ(s.tau_actuator, Eigen::VectorXd(Eigen::Vector2d(3.0, -0.25)));
  EXPECT_EQ(s.disturbance, Eigen::VectorXd(Eigen::Vector2d::Zero()));  // none given: zeros
  EXPECT_EQ(s.saturated_count, 1);
  EXPECT_EQ(world_.stepCount(), 1);
  EXPECT_EQ(loop.measure().t, world_.config().dt);
  expectRateFromEffort(body_, Eigen::Vector2d(3.0, -0.25), world_.config().dt);
}

TEST_F(LockstepTest, DisturbanceIsAddedAfterSaturation) {
  JointLockstep loop(world_, body_, limit_);
  // Command clipped to (3, -1); the disturbance (2, -4) goes on top, unclipped, so the
  // joints see (5, -5), beyond both limits.
  const LockstepStep s = loop.advance(Eigen::Vector2d(10.0, -10.0), Eigen::VectorXd(Eigen::Vector2d(2.0, -4.0)));
  EXPECT_EQ(s.saturated_count, 2);
  EXPECT_EQ(s.tau_actuator, Eigen::VectorXd(Eigen::Vector2d(3.0, -1.0)));
  EXPECT_EQ(s.disturbance, Eigen::VectorXd(Eigen::Vector2d(2.0, -4.0)));
  expectRateFromEffort(body_, Eigen::Vector2d(5.0, -5.0), world_.config().dt);
}

TEST_F(LockstepTest, DisturbanceFromActuatorEffortSeesTheSaturatedValue) {
  JointLockstep loop(world_, body_, limit_);
  Eigen::VectorXd seen;
  const LockstepStep s = loop.advance(Eigen::Vector2d(-8.0, 0.5), [&](const Eigen::VectorXd& tau_actuator) {
    seen = tau_actuator;
    return Eigen::VectorXd(-0.5 * tau_actuator);  // e.g. a coupling that takes back half
  });
  EXPECT_EQ(seen, Eigen::VectorXd(Eigen::Vector2d(-3.0, 0.5)));
  EXPECT_EQ(s.disturbance, Eigen::VectorXd(Eigen::Vector2d(1.5, -0.25)));
  EXPECT_EQ(s.saturated_count, 1);
  expectRateFromEffort(body_, Eigen::Vector2d(-1.5, 0.25), world_.config().dt);
}

TEST_F(LockstepTest, DisturbanceFunctionIntoAReusedRecordIsTheSameStep) {
  // advanceWithFunctionInto with one record reused over the steps (the arm3 loop's, no
  // allocation) against advance() with a fresh record each step and the same callable on
  // a second, identical world: the same record and the same motion.
  World world2(noGravity());
  MultiBody body2 = buildMultiBody(model_, world2);
  JointLockstep a(world_, body_, limit_), b(world2, body2, limit_);
  LockstepStep reused;
  Eigen::VectorXd seen;
  for (int k = 0; k < 20; ++k) {
    const Eigen::VectorXd tau = Eigen::Vector2d(-8.0 + k, 0.5 - 0.1 * k);
    const LockstepStep expected =
        a.advance(tau, [](const Eigen::VectorXd& tau_actuator) { return Eigen::VectorXd(-0.5 * tau_actuator); });
    b.advanceWithFunctionInto(
        tau,
        [&](const Eigen::VectorXd& tau_actuator, Eigen::VectorXd& w) {
          seen = tau_actuator;
          w = -0.5 * tau_actuator;
        },
        reused);
    EXPECT_EQ(seen, expected.tau_actuator) << k;
    EXPECT_EQ(reused.t, expected.t) << k;
    EXPECT_EQ(reused.tau_command, expected.tau_command) << k;
    EXPECT_EQ(reused.tau_actuator, expected.tau_actuator) << k;
    EXPECT_EQ(reused.disturbance, expected.disturbance) << k;
    EXPECT_EQ(reused.saturated_count, expected.saturated_count) << k;
    EXPECT_EQ(body2.q(), body_.q()) << k;
    EXPECT_EQ(body2.qdot(), body_.qdot()) << k;
  }
  EXPECT_THROW(b.advanceWithFunctionInto(
                   Eigen::VectorXd(Eigen::Vector2d(std::nan(""), 0.0)),
                   [](const Eigen::VectorXd&, Eigen::VectorXd& w) { w.setZero(); }, reused),
               SimulationError);
}

TEST_F(LockstepTest, StepTimesFollowTheWorldClock) {
  JointLockstep loop(world_, body_, limit_);
  const double dt = world_.config().dt;
  for (int k = 0; k < 5; ++k) {
    const LockstepStep s = loop.advance(Eigen::Vector2d(0.1, 0.0));
    EXPECT_EQ(s.t, static_cast<double>(k) * dt);
  }
  EXPECT_EQ(loop.measure().t, 5.0 * dt);
}

TEST_F(LockstepTest, SizeErrors) {
  JointLockstep loop(world_, body_, limit_);
  EXPECT_THROW((void)loop.advance(Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW((void)loop.advance(Eigen::Vector2d::Zero(), Eigen::VectorXd(Eigen::VectorXd::Zero(1))), std::invalid_argument);
  EXPECT_THROW((void)loop.advance(Eigen::Vector2d::Zero(),
                                  [](const Eigen::VectorXd&) { return Eigen::VectorXd(Eigen::VectorXd::Zero(3)); }),
               std::invalid_argument);
  EXPECT_EQ(world_.stepCount(), 0);  // nothing was stepped
}

TEST_F(LockstepTest, NonFiniteCommandIsASimulationError) {
  JointLockstep loop(world_, body_, limit_);
  const double inf = std::numeric_limits<double>::infinity();
  // NaN, and +inf, which saturation alone would have turned into the limit.
  for (const Eigen::Vector2d& bad : {Eigen::Vector2d(std::nan(""), 0.0), Eigen::Vector2d(0.0, inf)}) {
    try {
      (void)loop.advance(bad);
      FAIL() << "expected SimulationError for " << bad.transpose();
    } catch (const SimulationError& e) {
      EXPECT_NE(std::string(e.what()).find("non-finite effort"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW((void)loop.advance(Eigen::Vector2d::Zero(), Eigen::VectorXd(Eigen::Vector2d(0.0, std::nan("")))), SimulationError);
  EXPECT_EQ(world_.stepCount(), 0);  // refused before stepping
  EXPECT_EQ(body_.qdot(), Eigen::VectorXd(Eigen::Vector2d::Zero()));
}

TEST_F(LockstepTest, StateOverflowIsASimulationError) {
  const double inf = std::numeric_limits<double>::infinity();
  JointLockstep loop(world_, body_, Eigen::Vector2d(inf, inf));
  // A finite effort so large that q' = M^-1 tau dt overflows.
  try {
    (void)loop.advance(Eigen::Vector2d(1e308, -1e308));
    FAIL() << "expected SimulationError";
  } catch (const SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fbsim::engine
