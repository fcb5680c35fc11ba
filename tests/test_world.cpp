// engine::World and WorldConfig: configuration checks that name the field, the solver
// names, and a fixed step that advances time and physics by exactly dt per step.

#include "engine/multibody.hpp"
#include "engine/urdf_model.hpp"
#include "engine/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

namespace fbsim::engine {
namespace {

// The message of the invalid_argument that validate() throws for `config` ("" if none).
std::string validationError(const WorldConfig& config) {
  try {
    config.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return {};
}

struct BadValue {
  const char* field;
  std::function<void(WorldConfig&)> set;
};

TEST(WorldConfig, DefaultsAreValid) { EXPECT_NO_THROW(WorldConfig{}.validate()); }

TEST(WorldConfig, RejectsBadValuesNamingTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const BadValue cases[] = {
      {"world.dt", [](WorldConfig& c) { c.dt = 0.0; }},
      {"world.dt", [](WorldConfig& c) { c.dt = -1e-3; }},
      {"world.dt", [=](WorldConfig& c) { c.dt = nan; }},
      {"world.dt", [=](WorldConfig& c) { c.dt = inf; }},
      {"world.dt", [](WorldConfig& c) { c.dt = 0.2; }},
      {"world.gravity", [=](WorldConfig& c) { c.gravity.y() = nan; }},
      {"world.gravity", [=](WorldConfig& c) { c.gravity.z() = -inf; }},
      {"world.solver_iterations", [](WorldConfig& c) { c.solver_iterations = 0; }},
      {"world.solver_iterations", [](WorldConfig& c) { c.solver_iterations = -5; }},
      {"world.solver_iterations", [](WorldConfig& c) { c.solver_iterations = 100001; }},
      {"world.erp", [](WorldConfig& c) { c.erp = -0.01; }},
      {"world.erp", [](WorldConfig& c) { c.erp = 1.5; }},
      {"world.erp", [=](WorldConfig& c) { c.erp = nan; }},
      {"world.max_applied_impulse", [](WorldConfig& c) { c.max_applied_impulse = 0.0; }},
      {"world.max_applied_impulse", [](WorldConfig& c) { c.max_applied_impulse = -1.0; }},
      {"world.max_applied_impulse", [=](WorldConfig& c) { c.max_applied_impulse = nan; }},
  };
  for (const auto& bad : cases) {
    WorldConfig c;
    bad.set(c);
    const std::string msg = validationError(c);
    EXPECT_NE(msg.find(bad.field), std::string::npos) << "field " << bad.field << ", message '" << msg << "'";
    // Only the field that is wrong is named.
    for (const auto& other : cases) {
      if (std::string(other.field) != bad.field) {
        EXPECT_EQ(msg.find(other.field), std::string::npos) << msg;
      }
    }
    EXPECT_THROW(World{c}, std::invalid_argument) << bad.field;
  }
}

TEST(WorldConfig, AcceptsBoundaryValues) {
  WorldConfig c;
  c.dt = 0.1;
  c.solver_iterations = 1;
  c.erp = 0.0;
  EXPECT_NO_THROW(c.validate());
  c.solver_iterations = 100000;
  c.erp = 1.0;
  c.max_applied_impulse = std::numeric_limits<double>::infinity();
  EXPECT_NO_THROW(c.validate());
}

TEST(WorldConfig, ConstraintSolverNames) {
  EXPECT_EQ(parseConstraintSolver("sequential_impulse"), ConstraintSolverType::kSequentialImpulse);
  EXPECT_EQ(parseConstraintSolver("mlcp_dantzig"), ConstraintSolverType::kMlcpDantzig);
  for (const auto type : {ConstraintSolverType::kSequentialImpulse, ConstraintSolverType::kMlcpDantzig}) {
    EXPECT_EQ(parseConstraintSolver(toString(type)), type);
  }
  for (const char* bad : {"", "pgs", "Sequential_Impulse", "mlcp_dantzig "}) {
    try {
      (void)parseConstraintSolver(bad);
      FAIL() << "expected invalid_argument for '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("world.solver"), std::string::npos) << msg;
      EXPECT_NE(msg.find("'" + std::string(bad) + "'"), std::string::npos) << msg;
    }
  }
}

// A block on a vertical prismatic joint: under gravity alone it falls with constant
// acceleration -g, so its rate after n steps tells how much time the physics advanced.
constexpr const char* kSlider = R"(<?xml version="1.0"?>
<robot name="slider">
  <link name="base"/>
  <link name="block"><inertial><mass value="1.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="lift" type="prismatic"><parent link="base"/><child link="block"/>
    <axis xyz="0 0 1"/><limit lower="-100" upper="100" effort="0" velocity="0"/></joint>
</robot>)";

TEST(World, TimeIsStepCountTimesDt) {
  WorldConfig c;
  c.dt = 1e-3;  // not a power of two: a running sum of dt would drift
  World world(c);
  EXPECT_EQ(world.time(), 0.0);
  EXPECT_EQ(world.stepCount(), 0);
  for (int n = 1; n <= 10000; ++n) {
    world.step();
    ASSERT_EQ(world.stepCount(), n);
    ASSERT_EQ(world.time(), static_cast<double>(n) * c.dt);
  }
  // 10000 * 1e-3 rounds to exactly 10 (0.001 is 1e-3 + 2.1e-20), a sum of 10000 terms does not.
  EXPECT_EQ(world.time(), 10.0);
}

void expectFreeFall(const WorldConfig& c, int steps) {
  const UrdfModel model = parseUrdfString(kSlider, "slider", ".");
  World world(c);
  MultiBody body = buildMultiBody(model, world);
  for (int n = 0; n < steps; ++n) world.step();
  const double t = world.time();
  const double g = -c.gravity.z();
  // Constant acceleration: q' = -g t exactly in exact arithmetic for any integrator that
  // adds a' dt per step; rounding over `steps` additions of ~1e-2 stays below 1e-12.
  EXPECT_NEAR(body.qdot()(0), -g * t, 1e-12 * std::max(1.0, g * t)) << "dt " << c.dt << ", " << steps << " steps";
  // Position: within first-order integration error of -g t^2 / 2 (semi-implicit Euler is
  // off by exactly g dt t / 2). The margin is rounding: q sums `steps` (<= 1500) terms,
  // about steps * eps ~ 3e-13 relative to |q|, so 1e-12 * g t^2 covers it.
  EXPECT_LE(std::abs(body.q()(0) + 0.5 * g * t * t), 0.5 * g * c.dt * t + 1e-12 * g * t * t) << "dt " << c.dt;
}

TEST(World, StepAdvancesPhysicsByDt) {
  for (const double dt : {1e-3, 2.5e-3, 0.01}) {
    WorldConfig c;
    c.dt = dt;
    expectFreeFall(c, 400);
  }
}

TEST(World, NoCapOnJointRates) {
  // 15 s of free fall at dt = 10 ms ends at q' = -147 m/s, above Bullet's default cap of
  // 100 (rad/s or m/s) on every joint rate, which World removes.
  WorldConfig c;
  c.dt = 0.01;
  expectFreeFall(c, 1500);
}

TEST(World, GravityFromConfig) {
  WorldConfig c;
  c.gravity = Eigen::Vector3d(0.0, 0.0, -3.0);
  expectFreeFall(c, 250);
}

TEST(World, MlcpSolverWorldSteps) {
  WorldConfig c;
  c.solver = ConstraintSolverType::kMlcpDantzig;
  expectFreeFall(c, 100);
}

}  // namespace
}  // namespace fbsim::engine
