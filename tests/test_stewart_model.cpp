// The Stewart platform built in Bullet (engine/stewart_model.hpp) against the analytic
// kinematics of control/: assembly, measured pose, leg lengths, and the closed loops
// holding while the platform moves.

#include "control/model/stewart_geometry.hpp"
#include "control/parsers/stewart_geometry_file.hpp"
#include "control/model/stewart_gravity.hpp"
#include "control/model/stewart_kinematics.hpp"
#include "engine/errors.hpp"
#include "engine/stewart_model.hpp"
#include "engine/world.hpp"
#include "stewart_test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace fbsim::engine {
namespace {

using control::StewartVector6;
using fbsim::testing::randomPose;
using fbsim::testing::stewartPreset;

// Assembly from inverse kinematics puts every upper-leg tip on its platform point and
// the prismatic coordinates equal the analytic leg lengths (both to rounding, 1e-12 m on
// 3 m legs), and reading the pose back from Bullet gives the pose we set.
TEST(StewartModel, AssemblesAtRandomPosesWithClosedLoops) {
  std::mt19937 rng(7);
  for (const std::string name : {"mathworks", "lebret36"}) {
    const auto g = stewartPreset(name);
    World world(WorldConfig{});
    StewartModel model(g, world);
    for (int trial = 0; trial < 100; ++trial) {
      const StewartVector6 q = randomPose(rng);
      model.setTaskState(q, StewartVector6::Zero());
      EXPECT_LT(model.loopClosureError(), 1e-12) << name << " q = " << q.transpose();
      EXPECT_LT((model.legLengths() - control::stewartLegLengths(g, q)).norm(), 1e-12);
      EXPECT_LT((model.measureTask().q - q).norm(), 1e-12);
    }
  }
}

// Setting task rates gives Bullet joint rates whose prismatic part is J_L q' exactly
// and a platform twist whose Euler-angle rates read back as q'.
TEST(StewartModel, TaskRatesMapToLegRates) {
  std::mt19937 rng(8);
  const auto g = stewartPreset("mathworks");
  World world(WorldConfig{});
  StewartModel model(g, world);
  std::uniform_real_distribution<double> rate(-0.5, 0.5);
  for (int trial = 0; trial < 100; ++trial) {
    const StewartVector6 q = randomPose(rng);
    StewartVector6 qd;
    for (int k = 0; k < 6; ++k) qd(k) = rate(rng);
    model.setTaskState(q, qd);
    const StewartVector6 Ld = control::stewartLegJacobian(g, q) * qd;
    EXPECT_LT((model.legRates() - Ld).norm(), 1e-10 * (1 + Ld.norm()));
    EXPECT_LT((model.measureTask().qdot - qd).norm(), 1e-10);
  }
}

TEST(StewartModel, RejectsUnreachablePose) {
  const auto g = stewartPreset("mathworks");
  World world(WorldConfig{});
  StewartModelOptions options;
  options.q_initial << 0, 0, 5.0, 0, 0, 0;  // 5 m above home: legs far past their maximum
  EXPECT_THROW({ StewartModel model(g, world, options); }, ModelError);
}

// Leg forces tau = J_L^-T Y(q) phi from the analytic gravity regressor hold the Bullet
// platform still: after one step from rest the platform has moved with accelerations
// near zero. Free fall would give |v| = g dt = 9.81e-3 m/s; we ask for 1e-6 of that,
// the level left by the constraint solver (MLCP: a direct solve).
TEST(StewartModel, GravityRegressorForcesHoldThePlatform) {
  std::mt19937 rng(9);
  for (const std::string name : {"mathworks", "lebret36"}) {
    const auto g = stewartPreset(name);
    WorldConfig wc;
    wc.solver = ConstraintSolverType::kMlcpDantzig;
    World world(wc);
    StewartModel model(g, world);
    for (int trial = 0; trial < 5; ++trial) {
      const StewartVector6 q = randomPose(rng);
      model.setTaskState(q, StewartVector6::Zero());
      const StewartVector6 G = control::stewartGravityVector(g, q, 9.81);
      const StewartVector6 tau = control::stewartLegJacobian(g, q).transpose().fullPivLu().solve(G);
      model.addLegForces(tau);
      world.step();
      const auto s = model.measureTask();
      EXPECT_LT(s.v_WP.norm(), 1e-6 * 9.81 * wc.dt) << name << " q = " << q.transpose();
      EXPECT_LT(s.omega_W.norm(), 1e-6 * 9.81 * wc.dt);
      // Without the forces the platform does fall: the check above can fail.
      model.setTaskState(q, StewartVector6::Zero());
      world.step();
      EXPECT_GT(model.measureTask().v_WP.norm(), 1e-2 * 9.81 * wc.dt);
    }
  }
}

// During a simulated motion the prismatic rates Bullet reports equal J_L(q) q' built from
// Bullet's own platform pose and twist. The two differ only by the first-order splitting
// of Bullet's step (velocities are made consistent with the loops, then positions move),
// so the mismatch is O(dt): 1e-4 of the largest leg rate at dt = 1 ms, and it falls at
// least in proportion to dt when dt is halved twice.
double worstRateMismatch(double dt, double t_end) {
  const auto g = stewartPreset("mathworks");
  WorldConfig wc;
  wc.dt = dt;
  wc.solver = ConstraintSolverType::kMlcpDantzig;
  World world(wc);
  StewartModel model(g, world);
  double worst = 0.0, largest_rate = 0.0;
  const int n = static_cast<int>(std::lround(t_end / dt));
  StewartVector6 q_prev = StewartVector6::Zero();
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    const auto s = model.measureTask(&q_prev);
    q_prev = s.q;
    // Gravity compensation plus a smooth excitation of every axis (in task space), with
    // leg rates up to ~0.5 m/s: the relative mismatch measured here is about
    // 0.15 s/m x max|L'| x dt, so faster motion needs a smaller dt for the same bound.
    StewartVector6 F = control::stewartGravityVector(g, s.q, 9.81);
    for (int a = 0; a < 6; ++a) F(a) += 1e3 * std::sin(0.5 * (a + 1) * t + a) - 4e3 * s.qdot(a);
    model.addLegForces(control::stewartLegJacobian(g, s.q).transpose().fullPivLu().solve(F));
    world.step();
    const auto s1 = model.measureTask(&q_prev);
    const StewartVector6 Ld = model.legRates();
    const StewartVector6 Ld_analytic = control::stewartLegJacobian(g, s1.q) * s1.qdot;
    worst = std::max(worst, (Ld - Ld_analytic).cwiseAbs().maxCoeff());
    largest_rate = std::max(largest_rate, Ld.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(largest_rate, 0.2) << "the excitation should move the legs";
  return worst / largest_rate;
}

TEST(StewartModel, BulletLegRatesEqualJacobianTimesTaskRates) {
  const double e1 = worstRateMismatch(1e-3, 1.0);
  const double e2 = worstRateMismatch(0.5e-3, 1.0);
  const double e4 = worstRateMismatch(0.25e-3, 1.0);
  std::printf("relative leg-rate mismatch: dt=1ms %.3e, 0.5ms %.3e, 0.25ms %.3e\n", e1, e2, e4);
  EXPECT_LT(e1, 1e-4);
  EXPECT_LT(e2, 0.5 * e1 * 1.05);  // 5% slack for the noise of a maximum over a trajectory
  EXPECT_LT(e4, 0.5 * e2 * 1.05);
}

}  // namespace
}  // namespace fbsim::engine
