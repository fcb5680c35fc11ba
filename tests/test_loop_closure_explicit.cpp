// The closed-chain step's fast algebra (issue 11), against Bullet's own:
// - LoopAlgebra::kExplicit's constraint Jacobian and per-body inverse mass matrices equal
//   Bullet's (fillContactJacobianMultiDof, the articulated-body algorithm's M^-1) on the
//   Stewart platform at random states and on the SDF mechanisms at their assembled poses;
// - a projection with kExplicit lands where one with kBulletRows does;
// - the "direct" solver: after its velocity solve J v+ = -erp phi / dt holds to rounding,
//   and one step of it equals one step of Bullet's sequential-impulse solver iterated to
//   convergence from the same state.

#include "control/model/stewart_geometry.hpp"
#include "engine/bullet_conversions.hpp"
#include "engine/errors.hpp"
#include "engine/loop_closure.hpp"
#include "engine/mechanism.hpp"
#include "engine/multibody_kinematics.hpp"
#include "engine/sdf_model.hpp"
#include "engine/stewart_model.hpp"
#include "engine/world.hpp"
#include "stewart_engine_test_support.hpp"
#include "stewart_test_support.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

namespace fbsim::engine {
namespace {

using control::StewartVector6;
using fbsim::testing::randomPose;
using fbsim::testing::randomizeVelocities;
using fbsim::testing::stewartPreset;

// M^-1 of one body from Bullet's articulated-body algorithm (unit generalized forces
// through calcAccelerationDeltasMultiDof), in LoopClosure's layout: [omega, v, joints]
// for a floating base, the joints only for a fixed one.
Eigen::MatrixXd bulletInverseMass(btMultiBody& b) {
  btAlignedObjectArray<btScalar> r;
  btAlignedObjectArray<btVector3> v;
  btAlignedObjectArray<btMatrix3x3> m;
  b.computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, r, v, m, false, false, false);
  const int full = 6 + b.getNumDofs();
  const int first = b.hasFixedBase() ? 6 : 0;
  Eigen::MatrixXd Minv(full - first, full - first);
  std::vector<btScalar> f(static_cast<std::size_t>(full)), a(static_cast<std::size_t>(full));
  for (int c = first; c < full; ++c) {
    std::fill(f.begin(), f.end(), 0.0);
    f[static_cast<std::size_t>(c)] = 1.0;
    b.calcAccelerationDeltasMultiDof(f.data(), a.data(), r, v);
    for (int i = first; i < full; ++i) Minv(i - first, c - first) = a[static_cast<std::size_t>(i)];
  }
  b.clearForcesAndTorques();
  return Minv;
}

// The bodies of a closure in its stacking order (first appearance in the constraints).
std::vector<btMultiBody*> stackOrder(const LoopClosure& loops) {
  std::vector<btMultiBody*> order;
  for (const auto& c : loops.constraints())
    for (btMultiBody* b : {c.body_a, c.body_b})
      if (std::find(order.begin(), order.end(), b) == order.end()) order.push_back(b);
  return order;
}

// kExplicit's J and M^-1 against Bullet's, relative to their largest entries.
void expectExplicitAlgebraMatchesBullet(LoopClosure& loops, const std::string& what) {
  const Eigen::MatrixXd J_bt = loops.jacobian();
  const Eigen::MatrixXd J_ex = loops.explicitJacobian();
  ASSERT_EQ(J_ex.rows(), J_bt.rows());
  ASSERT_EQ(J_ex.cols(), J_bt.cols());
  EXPECT_LT((J_ex - J_bt).cwiseAbs().maxCoeff(), 1e-13 * std::max(1.0, J_bt.cwiseAbs().maxCoeff())) << what;
  const Eigen::MatrixXd Minv = loops.explicitInverseMassMatrix();
  int offset = 0;
  for (btMultiBody* b : stackOrder(loops)) {
    const Eigen::MatrixXd block = bulletInverseMass(*b);
    const auto s = block.rows();
    const double scale = block.cwiseAbs().maxCoeff();
    EXPECT_LT((Minv.block(offset, offset, s, s) - block).cwiseAbs().maxCoeff(), 1e-10 * scale)
        << what << ": body at stacked offset " << offset;
    offset += static_cast<int>(s);
  }
  EXPECT_EQ(offset, loops.numVelocities()) << what;
}

TEST(LoopClosureExplicit, StewartJacobianAndInverseMassAreBullets) {
  std::mt19937 rng(31);
  for (const std::string name : {"mathworks", "lebret36"}) {
    const auto g = stewartPreset(name);
    World world(WorldConfig{});
    StewartModel model(g, world);
    for (int trial = 0; trial < 5; ++trial) {
      model.setTaskState(randomPose(rng), StewartVector6::Zero());
      expectExplicitAlgebraMatchesBullet(model.loops(), name + " trial " + std::to_string(trial));
    }
  }
}

TEST(LoopClosureExplicit, MechanismJacobiansAndInverseMassAreBullets) {
  const std::string assets = FBSIM_ASSETS_DIR;
  for (const std::string file : {"delta/delta.sdf", "four_bar/four_bar.sdf", "five_bar/five_bar.sdf",
                                 "rotary_hexapod/rotary_hexapod.sdf", "stewart/mathworks.sdf"}) {
    World world(WorldConfig{});
    Mechanism mech(parseSdfFile(assets + "/" + file), world);
    ASSERT_TRUE(mech.hasLoops()) << file;
    expectExplicitAlgebraMatchesBullet(mech.loops(), file);
  }
}

// The same projection from the same state with either algebra. Loops opened by ~1e-4 m:
// the same positions to rounding. Loops closed, velocities inconsistent: the same
// velocities to rounding (with open loops the two velocity projections differ at O(dq):
// kBulletRows' M^-1 after the position step mixes the start point's articulated inertias
// with the new link transforms, kExplicit keeps the start point's M^-1).
TEST(LoopClosureExplicit, ProjectionAgreesWithBulletRowAlgebra) {
  const auto g = stewartPreset("mathworks");
  std::mt19937 rng(5);
  for (int trial = 0; trial < 4; ++trial) {
    const StewartVector6 q = randomPose(rng, 0.2, 0.2);
    for (const double open : {3e-5, 0.0}) {
      std::array<Eigen::VectorXd, 2> x_after, v_after;
      std::array<LoopProjectionReport, 2> reports;
      for (int a = 0; a < 2; ++a) {
        World world(WorldConfig{});
        StewartModel model(g, world);
        model.setTaskState(q, StewartVector6::Zero());
        std::mt19937 vel_rng(100 + trial);
        randomizeVelocities(model, vel_rng, 0.3);
        if (open > 0.0) model.loops().applyPositionStep(Eigen::VectorXd::Constant(model.loops().numVelocities(), open));
        LoopProjectionOptions o;
        o.algebra = a == 0 ? LoopAlgebra::kExplicit : LoopAlgebra::kBulletRows;
        LoopClosure loops(model.loops().constraints(), o);
        reports[static_cast<std::size_t>(a)] = loops.project(LoopProjection::kPositionsAndVelocities);
        Eigen::VectorXd x(6 * 3 + 7);  // leg joints, platform position and quaternion
        for (int i = 0; i < 6; ++i) x.segment<3>(3 * i) = model.leg(i).q();
        const btTransform X = model.platform().bullet().getBaseWorldTransform();
        x.segment<3>(18) = toEigen(X.getOrigin());
        const btQuaternion r = X.getRotation();
        x.segment<4>(21) << r.x(), r.y(), r.z(), r.w();
        x_after[static_cast<std::size_t>(a)] = x;
        v_after[static_cast<std::size_t>(a)] = loops.velocities();
      }
      const std::string what = "trial " + std::to_string(trial) + (open > 0.0 ? " open" : " closed");
      EXPECT_EQ(reports[0].iterations, reports[1].iterations) << what;
      EXPECT_LT(reports[0].velocity_error_after, 1e-12) << what;
      EXPECT_LT(reports[1].velocity_error_after, 1e-12) << what;
      EXPECT_LT((x_after[0] - x_after[1]).cwiseAbs().maxCoeff(), 1e-13) << what;
      if (open > 0.0) {
        EXPECT_GT(reports[0].position_error_before, 1e-5) << what;
        EXPECT_LT(reports[0].position_error_after, 1e-12) << what;
        EXPECT_LT(reports[1].position_error_after, 1e-12) << what;
      } else {
        EXPECT_GT(reports[0].velocity_error_before, 1e-2) << what;
        EXPECT_LT((v_after[0] - v_after[1]).cwiseAbs().maxCoeff(), 1e-12 * v_after[1].cwiseAbs().maxCoeff()) << what;
      }
    }
  }
}

// One step of the direct solver from a state with open loops and inconsistent velocities:
// the solved velocities satisfy J(q_n) v+ = -erp phi(q_n) / dt (checked after the step by
// re-running the solve's algebra independently: J from Bullet's fillContactJacobian).
TEST(LoopClosureExplicit, DirectSolveMeetsTheBaumgarteTarget) {
  const auto g = stewartPreset("mathworks");
  WorldConfig wc;
  wc.solver = ConstraintSolverType::kDirect;
  wc.erp = 0.8;
  World world(wc);
  StewartModel model(g, world);
  std::mt19937 rng(8);
  model.setTaskState(randomPose(rng, 0.2, 0.2), StewartVector6::Zero());
  randomizeVelocities(model, rng, 0.5);
  model.loops().applyPositionStep(Eigen::VectorXd::Constant(model.loops().numVelocities(), 2e-5));
  const Eigen::VectorXd phi = model.loops().residual();
  ASSERT_GT(phi.cwiseAbs().maxCoeff(), 1e-6);
  // The velocity solve alone, at the current positions (what World::step does after
  // Bullet's articulated-body pass; forward kinematics first, as that pass starts with).
  btAlignedObjectArray<btQuaternion> w2l;
  btAlignedObjectArray<btVector3> lo;
  for (btMultiBody* b : stackOrder(model.loops())) b->forwardKinematics(w2l, lo);
  const Eigen::VectorXd v0 = model.loops().velocities();
  model.loops().solveVelocities(wc.dt, wc.erp);
  const Eigen::VectorXd v1 = model.loops().velocities();
  const Eigen::MatrixXd J = model.loops().jacobian();
  const Eigen::VectorXd target = -wc.erp / wc.dt * phi;
  EXPECT_GT((J * v0 - target).cwiseAbs().maxCoeff(), 1e-3);  // there was something to do
  EXPECT_LT((J * v1 - target).cwiseAbs().maxCoeff(), 1e-10 * target.cwiseAbs().maxCoeff());
  // The change is an impulse: M dv = J^T lambda, i.e. dv lies in the range of M^-1 J^T.
  const Eigen::MatrixXd MinvJt = model.loops().explicitInverseMassMatrix() * J.transpose();
  const Eigen::VectorXd dv = v1 - v0;
  const Eigen::VectorXd lambda = MinvJt.colPivHouseholderQr().solve(dv);
  EXPECT_LT((MinvJt * lambda - dv).norm(), 1e-10 * dv.norm());
}

// One World::step with the direct solver against one with Bullet's sequential impulses
// iterated to convergence, from the same state with leg forces: the same velocities and
// positions afterwards (Bullet's iterations converge to the exact solve of the same rows).
TEST(LoopClosureExplicit, DirectStepEqualsConvergedSequentialImpulse) {
  const auto g = stewartPreset("mathworks");
  std::mt19937 rng(12);
  const StewartVector6 q = randomPose(rng, 0.2, 0.2);
  StewartVector6 qdot;
  qdot << 0.1, -0.2, 0.05, 0.2, -0.1, 0.3;
  StewartVector6 tau;
  tau << 2e4, -1e4, 3e4, 0.5e4, -2e4, 1e4;
  std::array<Eigen::VectorXd, 2> v, phi;
  for (int a = 0; a < 2; ++a) {
    WorldConfig wc;
    wc.solver = a == 0 ? ConstraintSolverType::kDirect : ConstraintSolverType::kSequentialImpulse;
    wc.solver_iterations = 3000;
    wc.erp = 0.2;
    World world(wc);
    StewartModel model(g, world);
    model.setTaskState(q, qdot);
    model.addLegForces(tau);
    world.step();
    v[static_cast<std::size_t>(a)] = model.loops().velocities();
    phi[static_cast<std::size_t>(a)] = model.loops().residual();
  }
  const double scale = v[1].cwiseAbs().maxCoeff();
  EXPECT_GT(scale, 0.05);
  EXPECT_LT((v[0] - v[1]).cwiseAbs().maxCoeff(), 1e-8 * scale);
  EXPECT_LT((phi[0] - phi[1]).cwiseAbs().maxCoeff(), 1e-11);
}

// One step k of two twin Stewart models under the same leg forces (3e4 N sin(6 t + i) on
// leg i), each world stepped and its loops projected (positions and velocities).
void stepTwins(World& world_a, StewartModel& a, World& world_b, StewartModel& b, int k) {
  StewartVector6 tau;
  for (int i = 0; i < 6; ++i) tau(i) = 3e4 * std::sin(6.0 * k * world_a.config().dt + i);
  a.addLegForces(tau);
  b.addLegForces(tau);
  world_a.step();
  world_b.step();
  a.loops().project(LoopProjection::kPositionsAndVelocities);
  b.loops().project(LoopProjection::kPositionsAndVelocities);
}

// The direct solver's closure projects velocities in the metric of the projected
// positions (kProjected) and its next solve takes the kept J, M^-1 J^T and factors instead
// of forming them: the motion must be the same to the bit as when the solve forms its own
// (reuse_factorization off), including after the bodies were moved between a projection
// and the next step (the kept matrices then belong to other positions and must not be used).
TEST(LoopClosureExplicit, DirectSolveReusesTheProjectionsFactorisationBitForBit) {
  const auto g = stewartPreset("mathworks");
  std::mt19937 rng(21);
  const StewartVector6 q = randomPose(rng, 0.15, 0.15);
  StewartVector6 qdot;
  qdot << 0.2, -0.1, 0.15, 0.3, -0.2, 0.25;
  WorldConfig wc;
  wc.solver = ConstraintSolverType::kDirect;
  wc.erp = 0.8;
  World world_a(wc), world_b(wc);
  StewartModel a(g, world_a), b(g, world_b);
  ASSERT_EQ(a.loops().options().velocity_metric, VelocityMetric::kProjected);  // set for the direct solver
  ASSERT_TRUE(a.loops().options().reuse_factorization);
  LoopProjectionOptions off = b.loops().options();
  off.reuse_factorization = false;
  b.loops().setOptions(off);
  Eigen::VectorXd kick(a.loops().numVelocities());
  std::uniform_real_distribution<double> u(-1e-4, 1e-4);
  for (Eigen::Index i = 0; i < kick.size(); ++i) kick(i) = u(rng);
  double moved = 0.0;
  for (StewartModel* m : {&a, &b}) m->setTaskState(q, qdot);
  const Eigen::VectorXd v_start = a.loops().velocities();
  for (int k = 0; k < 300; ++k) {
    if (k == 150)
      for (StewartModel* m : {&a, &b}) m->loops().applyPositionStep(kick);  // moved after the projection
    stepTwins(world_a, a, world_b, b, k);
    const Eigen::VectorXd va = a.loops().velocities(), vb = b.loops().velocities();
    const Eigen::VectorXd pa = a.loops().residual(), pb = b.loops().residual();
    ASSERT_EQ(0, std::memcmp(va.data(), vb.data(), sizeof(double) * static_cast<std::size_t>(va.size())))
        << "step " << k << ": velocities differ by " << (va - vb).cwiseAbs().maxCoeff();
    ASSERT_EQ(0, std::memcmp(pa.data(), pb.data(), sizeof(double) * static_cast<std::size_t>(pa.size())))
        << "step " << k << ": residuals differ by " << (pa - pb).cwiseAbs().maxCoeff();
    moved = std::max(moved, (va - v_start).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(moved, 0.05);  // the chain moved: the kept matrices changed every step
}

// kProjected and kIntegrated: the velocity step dv = -M^-1 J^T (J M^-1 J^T)^-1 J v with J
// of the projected positions and M of the projected (kProjected) or of the integrated
// positions (kIntegrated, before the position iterations). Each variant is checked against
// both formulas: it must match its own metric's to rounding and miss the other's. A
// position error of ~1e-3 m is put in before the projection so that the two metrics'
// points are far enough apart for the formulas to differ.
TEST(LoopClosureExplicit, VelocityStepUsesTheChosenMetric) {
  const auto g = stewartPreset("mathworks");
  std::mt19937 rng(5);
  const StewartVector6 q = randomPose(rng, 0.15, 0.15);
  StewartVector6 qdot;
  qdot << 0.3, -0.2, 0.2, 0.4, -0.3, 0.3;
  Eigen::VectorXd kick;
  for (const VelocityMetric metric : {VelocityMetric::kProjected, VelocityMetric::kIntegrated}) {
    World world{WorldConfig{}};
    StewartModel model(g, world);
    LoopClosure& loops = model.loops();
    LoopProjectionOptions o = loops.options();
    o.velocity_metric = metric;
    loops.setOptions(o);
    model.setTaskState(q, qdot);
    if (kick.size() == 0) {
      kick.resize(loops.numVelocities());
      std::uniform_real_distribution<double> u(-2e-3, 2e-3);
      for (Eigen::Index i = 0; i < kick.size(); ++i) kick(i) = u(rng);
    }
    loops.applyPositionStep(kick);
    ASSERT_GT(loops.positionError(), 1e-4);
    const Eigen::MatrixXd Minv_integrated = loops.explicitInverseMassMatrix();
    const Eigen::VectorXd v0 = loops.velocities();
    loops.project(LoopProjection::kPositionsAndVelocities);
    const Eigen::VectorXd dv = loops.velocities() - v0;
    const Eigen::MatrixXd J = loops.explicitJacobian();
    const Eigen::MatrixXd Minv_projected = loops.explicitInverseMassMatrix();
    auto predicted = [&](const Eigen::MatrixXd& Minv) -> Eigen::VectorXd {
      const Eigen::MatrixXd MinvJt = Minv * J.transpose();
      return -MinvJt * (J * MinvJt).ldlt().solve(J * v0);
    };
    const double own = (dv - predicted(metric == VelocityMetric::kProjected ? Minv_projected : Minv_integrated)).norm();
    const double other = (dv - predicted(metric == VelocityMetric::kProjected ? Minv_integrated : Minv_projected)).norm();
    ASSERT_GT(dv.norm(), 1e-4);  // there was something to project (8.8e-4 m/s here)
    std::printf("metric %d: |dv| %.3e, off its own formula %.3e, off the other %.3e (relative)\n",
                static_cast<int>(metric), dv.norm(), own / dv.norm(), other / dv.norm());
    EXPECT_LT(own, 1e-11 * dv.norm()) << "metric " << static_cast<int>(metric);
    EXPECT_GT(other, 1e-6 * dv.norm()) << "metric " << static_cast<int>(metric);
  }
}

// The structured (Woodbury) solve of J M^-1 J^T against the dense LDL^T, on the same
// states: projections of positions and velocities from loops opened by ~1e-3 m at random
// poses and rates, and direct-solver steps; the same results to rounding (1e-12 relative
// for one projection; 1e-9 after 300 steps, where rounding differences grow with the
// motion). The SDF mechanisms without the shape (a delta's legs have more coordinates,
// the planar linkages share no hub) keep the dense solve.
TEST(LoopClosureExplicit, StructuredSolveAgreesWithTheDenseOne) {
  const auto g = stewartPreset("mathworks");
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1e-3, 1e-3);
  for (int trial = 0; trial < 20; ++trial) {
    const StewartVector6 q = randomPose(rng, 0.2, 0.2);
    StewartVector6 qdot;
    for (int i = 0; i < 6; ++i) qdot(i) = 0.5 * u(rng) / 1e-3;
    World world_a{WorldConfig{}}, world_b{WorldConfig{}};
    StewartModel a(g, world_a), b(g, world_b);
    ASSERT_TRUE(a.loops().hasBlockArrowRows());
    LoopProjectionOptions dense = b.loops().options();
    dense.structured_solve = false;
    b.loops().setOptions(dense);
    Eigen::VectorXd kick(a.loops().numVelocities());
    for (Eigen::Index i = 0; i < kick.size(); ++i) kick(i) = u(rng);
    for (StewartModel* m : {&a, &b}) {
      m->setTaskState(q, qdot);
      m->loops().applyPositionStep(kick);
      m->loops().project(LoopProjection::kPositionsAndVelocities);
    }
    ASSERT_TRUE(a.loops().lastSolveStructured());
    ASSERT_FALSE(b.loops().lastSolveStructured());
    const auto ta = a.measureTask(), tb = b.measureTask();
    const Eigen::VectorXd va = a.loops().velocities(), vb = b.loops().velocities();
    EXPECT_LT((ta.q - tb.q).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + ta.q.cwiseAbs().maxCoeff())) << "trial " << trial;
    EXPECT_LT((va - vb).cwiseAbs().maxCoeff(), 1e-12 * va.cwiseAbs().maxCoeff()) << "trial " << trial;
    EXPECT_LT(a.loops().positionError(), 1e-12);
    EXPECT_LT(a.loops().velocityError(), 1e-11 * va.cwiseAbs().maxCoeff());
  }
  // Direct-solver steps (the solve and the projections all structured, or all dense).
  WorldConfig wc;
  wc.solver = ConstraintSolverType::kDirect;
  wc.erp = 0.8;
  World world_a(wc), world_b(wc);
  StewartModel a(g, world_a), b(g, world_b);
  LoopProjectionOptions dense = b.loops().options();
  dense.structured_solve = false;
  b.loops().setOptions(dense);
  StewartVector6 qdot;
  qdot << 0.2, -0.1, 0.15, 0.3, -0.2, 0.25;
  for (StewartModel* m : {&a, &b}) m->setTaskState(StewartVector6::Zero(), qdot);
  for (int k = 0; k < 300; ++k) stepTwins(world_a, a, world_b, b, k);
  ASSERT_TRUE(a.loops().lastSolveStructured());
  const auto ta = a.measureTask(), tb = b.measureTask();
  EXPECT_LT((ta.q - tb.q).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + ta.q.cwiseAbs().maxCoeff()));
  EXPECT_LT((ta.qdot - tb.qdot).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + ta.qdot.cwiseAbs().maxCoeff()));
  EXPECT_GT((ta.qdot - qdot).cwiseAbs().maxCoeff(), 0.05);  // the platform moved
  const std::string assets = FBSIM_ASSETS_DIR;
  for (const std::string file : {"delta/delta.sdf", "four_bar/four_bar.sdf", "five_bar/five_bar.sdf"}) {
    World world(WorldConfig{});
    Mechanism mech(parseSdfFile(assets + "/" + file), world);
    EXPECT_FALSE(mech.loops().hasBlockArrowRows()) << file;
  }
  World world(WorldConfig{});
  Mechanism stewart_sdf(parseSdfFile(assets + "/stewart/mathworks.sdf"), world);
  EXPECT_TRUE(stewart_sdf.loops().hasBlockArrowRows());
}

TEST(LoopClosureExplicit, StructuredSolveFallsBackToTheDenseOneOnASingularLegBlock) {
  // Leg 1 turned into gimbal lock (its second universal-joint angle at pi/2: the leg along
  // the first axis) or to within 1e-7 or 1e-5 rad of it, so its 3 x 3 block
  // J_l M_l^-1 J_l^T is singular to rounding or nearly (smallest Cholesky pivot 5e-11 and
  // 5e-7 of the largest); W keeps full rank through the platform's term. The structured
  // solve must leave such a block to the dense path, which gives the same impulse as a
  // model with the structured solve switched off (taken through the Woodbury form, the
  // velocities were off by 5e-7 and 8e-11 relative). 1e-3 and 0.1 rad from the lock
  // (pivot ratio 5e-3 and about 1), the structured solve takes it and agrees as well.
  const auto g = stewartPreset("mathworks");
  StewartVector6 qdot;
  qdot << 0.1, -0.2, 0.05, 0.2, 0.1, -0.15;
  for (const double offset : {0.0, 1e-7, 1e-5, 1e-3, 1e-1}) {
    World world_a{WorldConfig{}}, world_b{WorldConfig{}};
    StewartModel a(g, world_a), b(g, world_b);
    LoopProjectionOptions dense = b.loops().options();
    dense.structured_solve = false;
    b.loops().setOptions(dense);
    for (StewartModel* m : {&a, &b}) {
      m->setTaskState(StewartVector6::Zero(), qdot);
      const LoopConstraint& c = m->loops().constraints()[0];
      btMultiBody* leg = c.body_a->hasFixedBase() ? c.body_a : c.body_b;
      ASSERT_TRUE(leg->hasFixedBase());
      ASSERT_EQ(leg->getNumLinks(), 3);
      Eigen::VectorXd kick = Eigen::VectorXd::Zero(m->loops().numVelocities());
      const int second_angle = m->loops().stackedIndex(leg, 6 + leg->getLink(1).m_dofOffset);
      ASSERT_GE(second_angle, 0);
      kick(second_angle) = 0.5 * M_PI - offset - leg->getJointPos(1);
      m->loops().applyPositionStep(kick);
      EXPECT_NEAR(leg->getJointPos(1), 0.5 * M_PI - offset, 1e-15);
      m->loops().solveVelocities(1e-3, 0.8);
    }
    EXPECT_EQ(a.loops().lastSolveStructured(), offset > 1e-4) << "offset " << offset;
    EXPECT_FALSE(b.loops().lastSolveStructured());
    const Eigen::VectorXd va = a.loops().velocities(), vb = b.loops().velocities();
    EXPECT_GT(va.cwiseAbs().maxCoeff(), 0.0);
    EXPECT_LT((va - vb).cwiseAbs().maxCoeff(), 1e-12 * va.cwiseAbs().maxCoeff()) << "offset " << offset;
  }
}

TEST(LoopClosureExplicit, DirectSolverNeedsItsSolveAndRefusesJointLimits) {
  EXPECT_EQ(parseConstraintSolver("direct"), ConstraintSolverType::kDirect);
  EXPECT_EQ(toString(ConstraintSolverType::kDirect), "direct");
  WorldConfig wc;
  wc.solver = ConstraintSolverType::kDirect;
  {
    World world(wc);
    EXPECT_THROW(world.step(), std::logic_error);
  }
  {
    World world(WorldConfig{});
    EXPECT_THROW(world.setDirectSolve([](double) {}), std::logic_error);
  }
  World world(wc);
  StewartModelOptions o;
  o.leg_stroke_limits = true;
  EXPECT_THROW({ StewartModel model(stewartPreset("mathworks"), world, o); }, ModelError);
}

}  // namespace
}  // namespace fbsim::engine
