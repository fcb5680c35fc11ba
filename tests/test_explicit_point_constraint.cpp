// ExplicitPointConstraint (engine/explicit_point_constraint.hpp) against Bullet's
// btMultiBodyPoint2Point on the Stewart platform:
// - the solver rows both create at random states (open loops, velocities that violate
//   them) are the same: indices and normals exactly, Jacobians, unit-impulse responses,
//   1 / (J M^-1 J^T) and the Baumgarte right-hand side to kRowTolerance (1e-13) relative
//   (measured: ~1e-15);
// - one World step (sequential impulse or MLCP Dantzig iterating on either set of rows) ends at
//   the same positions and velocities to kStepTolerance (1e-13) relative (measured ~2e-15);
// - the six constraints of a step share one formation of the explicit algebra.

#include "control/model/stewart_geometry.hpp"
#include "engine/bullet_conversions.hpp"
#include "engine/errors.hpp"
#include "engine/explicit_point_constraint.hpp"
#include "engine/loop_closure.hpp"
#include "engine/stewart_model.hpp"
#include "engine/world.hpp"
#include "stewart_engine_test_support.hpp"
#include "stewart_test_support.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyPoint2Point.h>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace fbsim::engine {
namespace {

using control::StewartVector6;
using fbsim::testing::randomizeVelocities;
using fbsim::testing::randomPose;
using fbsim::testing::stewartPreset;

// Relative agreement demanded of every floating-point field of a row (each compared to
// the largest magnitude among the quantities it is made of).
constexpr double kRowTolerance = 1e-13;
// Positions and velocities after one step, relative to each body's largest entry.
constexpr double kStepTolerance = 1e-13;

// What Bullet's step has done when its solver creates the rows: the articulated-body
// inertias (solveExternalForces; dt = 0 keeps the velocities) and the forward kinematics
// at the current positions.
void prepareAsBulletsStep(const std::vector<btMultiBody*>& bodies) {
  btAlignedObjectArray<btScalar> r;
  btAlignedObjectArray<btVector3> v;
  btAlignedObjectArray<btMatrix3x3> m;
  btAlignedObjectArray<btQuaternion> w2l;
  btAlignedObjectArray<btVector3> lo;
  for (btMultiBody* b : bodies) {
    b->computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, r, v, m, false, false, false);
    b->clearForcesAndTorques();
    b->forwardKinematics(w2l, lo);
  }
}

struct Rows {
  btMultiBodyConstraintArray rows;
  btMultiBodyJacobianData data;
};

// The rows of `constraints` as Bullet's multibody solver creates them (companion ids reset,
// one Jacobian data block for all).
void createRows(const std::vector<btMultiBodyConstraint*>& constraints, const std::vector<btMultiBody*>& bodies,
                const btContactSolverInfo& info, Rows& out) {
  for (btMultiBody* b : bodies) b->setCompanionId(-1);
  out.data.m_solverBodyPool = nullptr;  // no rigid bodies: never read
  out.data.m_fixedBodyId = 0;
  for (btMultiBodyConstraint* c : constraints) c->createConstraintRows(out.rows, out.data, info);
}

double maxAbs(const btScalar* x, int n) {
  double m = 0.0;
  for (int i = 0; i < n; ++i) m = std::max(m, std::abs(x[i]));
  return m;
}

double maxDiff(const btScalar* x, const btScalar* y, int n) {
  double m = 0.0;
  for (int i = 0; i < n; ++i) m = std::max(m, std::abs(x[i] - y[i]));
  return m;
}

void expectVectorEq(const btVector3& a, const btVector3& b, double scale, const std::string& what) {
  for (int i = 0; i < 3; ++i) EXPECT_LE(std::abs(a[i] - b[i]), 1e-14 * scale) << what << " [" << i << "]";
}

// The largest relative differences seen, per kind of quantity (printed by the test).
struct Worst {
  double jac = 0.0, delta = 0.0, diag = 0.0, rhs = 0.0;
};

double ratio(double diff, double scale) { return scale > 0.0 ? diff / scale : diff; }

// Row by row, `ex` (ExplicitPointConstraint's) against `bt` (btMultiBodyPoint2Point's).
void expectSameRows(const Rows& ex, const Rows& bt, const std::string& what, Worst& worst) {
  ASSERT_EQ(ex.rows.size(), bt.rows.size()) << what;
  ASSERT_EQ(ex.data.m_jacobians.size(), bt.data.m_jacobians.size()) << what;
  ASSERT_EQ(ex.data.m_deltaVelocitiesUnitImpulse.size(), bt.data.m_deltaVelocitiesUnitImpulse.size()) << what;
  ASSERT_EQ(ex.data.m_deltaVelocities.size(), bt.data.m_deltaVelocities.size()) << what;
  for (int i = 0; i < bt.rows.size(); ++i) {
    const btMultiBodySolverConstraint& e = ex.rows[i];
    const btMultiBodySolverConstraint& b = bt.rows[i];
    const std::string row = what + " row " + std::to_string(i);
    EXPECT_EQ(e.m_orgDofIndex, b.m_orgDofIndex) << row;
    EXPECT_EQ(e.m_multiBodyA, b.m_multiBodyA) << row;
    EXPECT_EQ(e.m_multiBodyB, b.m_multiBodyB) << row;
    EXPECT_EQ(e.m_linkA, b.m_linkA) << row;
    EXPECT_EQ(e.m_linkB, b.m_linkB) << row;
    EXPECT_EQ(e.m_solverBodyIdA, b.m_solverBodyIdA) << row;
    EXPECT_EQ(e.m_solverBodyIdB, b.m_solverBodyIdB) << row;
    EXPECT_EQ(e.m_jacAindex, b.m_jacAindex) << row;
    EXPECT_EQ(e.m_jacBindex, b.m_jacBindex) << row;
    EXPECT_EQ(e.m_deltaVelAindex, b.m_deltaVelAindex) << row;
    EXPECT_EQ(e.m_deltaVelBindex, b.m_deltaVelBindex) << row;
    EXPECT_EQ(e.m_contactNormal1, b.m_contactNormal1) << row;
    EXPECT_EQ(e.m_contactNormal2, b.m_contactNormal2) << row;
    const double lever = std::max(b.m_relpos1CrossNormal.length(), b.m_relpos2CrossNormal.length());
    expectVectorEq(e.m_relpos1CrossNormal, b.m_relpos1CrossNormal, lever, row + " relpos1 x n");
    expectVectorEq(e.m_relpos2CrossNormal, b.m_relpos2CrossNormal, lever, row + " relpos2 x n");
    EXPECT_EQ(e.m_angularComponentA, b.m_angularComponentA) << row;
    EXPECT_EQ(e.m_angularComponentB, b.m_angularComponentB) << row;
    EXPECT_EQ(e.m_appliedImpulse, b.m_appliedImpulse) << row;
    EXPECT_EQ(e.m_appliedPushImpulse, b.m_appliedPushImpulse) << row;
    EXPECT_EQ(e.m_friction, b.m_friction) << row;
    EXPECT_EQ(e.m_cfm, b.m_cfm) << row;
    EXPECT_EQ(e.m_lowerLimit, b.m_lowerLimit) << row;
    EXPECT_EQ(e.m_upperLimit, b.m_upperLimit) << row;
    EXPECT_EQ(e.m_rhsPenetration, b.m_rhsPenetration) << row;
    // Jacobians and unit-impulse responses, each side against its largest entry.
    const int ndof_a = 6 + b.m_multiBodyA->getNumDofs(), ndof_b = 6 + b.m_multiBodyB->getNumDofs();
    const btScalar* jac_e[2] = {&ex.data.m_jacobians[e.m_jacAindex], &ex.data.m_jacobians[e.m_jacBindex]};
    const btScalar* jac_b[2] = {&bt.data.m_jacobians[b.m_jacAindex], &bt.data.m_jacobians[b.m_jacBindex]};
    const btScalar* dv_e[2] = {&ex.data.m_deltaVelocitiesUnitImpulse[e.m_jacAindex],
                               &ex.data.m_deltaVelocitiesUnitImpulse[e.m_jacBindex]};
    const btScalar* dv_b[2] = {&bt.data.m_deltaVelocitiesUnitImpulse[b.m_jacAindex],
                               &bt.data.m_deltaVelocitiesUnitImpulse[b.m_jacBindex]};
    const int ndof[2] = {ndof_a, ndof_b};
    double jv_scale = 0.0;  // sum |J_i v_i|: the scale of the relative velocity
    for (int side = 0; side < 2; ++side) {
      const std::string s = row + (side == 0 ? " side A" : " side B");
      const double jac_diff = maxDiff(jac_e[side], jac_b[side], ndof[side]), jac_scale = maxAbs(jac_b[side], ndof[side]);
      const double dv_diff = maxDiff(dv_e[side], dv_b[side], ndof[side]), dv_scale = maxAbs(dv_b[side], ndof[side]);
      EXPECT_LE(jac_diff, kRowTolerance * jac_scale) << s;
      EXPECT_LE(dv_diff, kRowTolerance * dv_scale) << s;
      worst.jac = std::max(worst.jac, ratio(jac_diff, jac_scale));
      worst.delta = std::max(worst.delta, ratio(dv_diff, dv_scale));
      const btScalar* v = (side == 0 ? b.m_multiBodyA : b.m_multiBodyB)->getVelocityVector();
      for (int j = 0; j < ndof[side]; ++j) jv_scale += std::abs(jac_b[side][j] * v[j]);
    }
    EXPECT_GT(b.m_jacDiagABInv, 0.0) << row;
    EXPECT_LE(std::abs(e.m_jacDiagABInv - b.m_jacDiagABInv), kRowTolerance * b.m_jacDiagABInv) << row;
    worst.diag = std::max(worst.diag, ratio(std::abs(e.m_jacDiagABInv - b.m_jacDiagABInv), b.m_jacDiagABInv));
    // rhs = (-erp phi / dt - J v) / (J M^-1 J^T): against the magnitudes of its two terms.
    const double rhs_scale = b.m_jacDiagABInv * jv_scale + std::abs(b.m_rhs);
    EXPECT_LE(std::abs(e.m_rhs - b.m_rhs), kRowTolerance * rhs_scale) << row << " rhs " << b.m_rhs;
    worst.rhs = std::max(worst.rhs, ratio(std::abs(e.m_rhs - b.m_rhs), rhs_scale));
  }
  // Every row's slot layout is Bullet's, so the solver indexes both sets alike.
  EXPECT_EQ(ex.data.m_deltaVelocities.size(), bt.data.m_deltaVelocities.size()) << what;
}

std::vector<btMultiBody*> bodiesOf(StewartModel& model) {
  std::vector<btMultiBody*> bodies;
  for (int i = 0; i < 6; ++i) bodies.push_back(&model.leg(i).bullet());
  bodies.push_back(&model.platform().bullet());
  return bodies;
}

// A random state: pose, velocities that violate the loops, and the loops opened by
// ~open m (so the Baumgarte term is not zero).
void randomState(StewartModel& model, std::mt19937& rng, double open) {
  model.setTaskState(randomPose(rng, 0.2, 0.2), StewartVector6::Zero());
  randomizeVelocities(model, rng, 0.5);
  std::uniform_real_distribution<double> u(-open, open);
  Eigen::VectorXd dx(model.loops().numVelocities());
  for (Eigen::Index i = 0; i < dx.size(); ++i) dx(i) = u(rng);
  model.loops().applyPositionStep(dx);
}

TEST(ExplicitPointConstraint, RowsAreBulletPoint2PointRows) {
  std::mt19937 rng(17);
  for (const std::string name : {"mathworks", "lebret36"}) {
    const auto g = stewartPreset(name);
    World world(WorldConfig{});
    StewartModel model(g, world);
    const std::vector<btMultiBody*> bodies = bodiesOf(model);
    auto loops = std::make_shared<LoopClosure>(model.loops().constraints());
    std::vector<std::unique_ptr<btMultiBodyConstraint>> bullet, explicit_rows;
    std::vector<btMultiBodyConstraint*> bullet_raw, explicit_raw;
    for (int k = 0; k < 6; ++k) {
      const LoopConstraint& c = loops->constraints()[static_cast<std::size_t>(k)];
      bullet.push_back(std::make_unique<btMultiBodyPoint2Point>(c.body_a, c.link_a, c.body_b, c.link_b, toBt(c.pivot_a),
                                                                toBt(c.pivot_b)));
      explicit_rows.push_back(std::make_unique<ExplicitPointConstraint>(loops, k));
      for (auto* list : {&bullet, &explicit_rows}) {
        list->back()->setMaxAppliedImpulse(1e9);
        list->back()->finalizeMultiDof();
      }
      bullet_raw.push_back(bullet.back().get());
      explicit_raw.push_back(explicit_rows.back().get());
    }
    btContactSolverInfo info;
    info.m_erp = info.m_erp2 = 0.8;
    info.m_timeStep = 1e-3;
    Worst worst;
    for (int trial = 0; trial < 6; ++trial) {
      randomState(model, rng, trial == 0 ? 0.0 : 1e-4);
      prepareAsBulletsStep(bodies);
      Rows bt, ex;
      createRows(bullet_raw, bodies, info, bt);
      createRows(explicit_raw, bodies, info, ex);
      expectSameRows(ex, bt, name + " trial " + std::to_string(trial), worst);
    }
    std::printf("%s: largest relative differences: Jacobian %.2g, M^-1 J^T %.2g, 1/(J M^-1 J^T) %.2g, rhs %.2g\n",
                name.c_str(), worst.jac, worst.delta, worst.diag, worst.rhs);
  }
}

// Positions and velocities of every body: joint coordinates and rates, the platform's base
// position, orientation, velocity and angular velocity.
Eigen::VectorXd stateOf(StewartModel& model) {
  Eigen::VectorXd x(6 * 6 + 13);
  for (int i = 0; i < 6; ++i) {
    x.segment<3>(6 * i) = model.leg(i).q();
    x.segment<3>(6 * i + 3) = model.leg(i).qdot();
  }
  const btMultiBody& p = model.platform().bullet();
  x.segment<3>(36) = toEigen(p.getBasePos());
  const btQuaternion r = p.getWorldToBaseRot();
  x.segment<4>(39) << r.x(), r.y(), r.z(), r.w();
  x.segment<3>(43) = toEigen(p.getBaseVel());
  x.segment<3>(46) = toEigen(p.getBaseOmega());
  return x;
}

TEST(ExplicitPointConstraint, OneStepEqualsPoint2PointStep) {
  const auto g = stewartPreset("mathworks");
  for (const ConstraintSolverType solver : {ConstraintSolverType::kSequentialImpulse, ConstraintSolverType::kMlcpDantzig}) {
    for (int trial = 0; trial < 4; ++trial) {
      Eigen::VectorXd after[2], before[2];
      for (int a = 0; a < 2; ++a) {
        WorldConfig wc;
        wc.solver = solver;
        wc.solver_iterations = 5;
        wc.erp = 0.8;
        wc.max_applied_impulse = 1e9;
        World world(wc);
        StewartModelOptions mo;
        mo.solver_rows = a == 0 ? SolverRowAlgebra::kBullet : SolverRowAlgebra::kExplicit;
        StewartModel model(g, world, mo);
        std::mt19937 rng(40 + static_cast<unsigned>(trial));
        randomState(model, rng, 1e-4);
        StewartVector6 tau;
        for (int i = 0; i < 6; ++i) tau(i) = 2e3 * (i - 2.5);
        model.addLegForces(tau);
        before[a] = stateOf(model);
        world.step();
        after[a] = stateOf(model);
      }
      const std::string what = toString(solver) + " trial " + std::to_string(trial);
      double worst = 0.0;
      ASSERT_TRUE(before[0] == before[1]) << what;
      const Eigen::VectorXd change = after[0] - before[0];
      EXPECT_GT(change.cwiseAbs().maxCoeff(), 1e-4) << what;  // the step did something
      // Per block (positions, rates of each leg; the platform's position, orientation,
      // velocity, angular velocity) against that block's largest entry.
      const int blocks[][2] = {{0, 3}, {3, 3}, {6, 3}, {9, 3}, {12, 3}, {15, 3}, {18, 3}, {21, 3}, {24, 3}, {27, 3},
                               {30, 3}, {33, 3}, {36, 3}, {39, 4}, {43, 3}, {46, 3}};
      for (const auto& blk : blocks) {
        const Eigen::VectorXd ref = after[0].segment(blk[0], blk[1]);
        const double diff = (after[1].segment(blk[0], blk[1]) - ref).cwiseAbs().maxCoeff();
        const double scale = std::max(ref.cwiseAbs().maxCoeff(), 1e-300);
        EXPECT_LE(diff, kStepTolerance * scale) << what << " entries " << blk[0] << ".." << blk[0] + blk[1] - 1 << ": " << diff;
        worst = std::max(worst, diff / scale);
      }
      std::printf("%s: largest relative difference after one step %.2g\n", what.c_str(), worst);
    }
  }
}

TEST(ExplicitPointConstraint, SixConstraintsShareOneFormationPerStep) {
  const auto g = stewartPreset("mathworks");
  WorldConfig wc;
  wc.erp = 0.8;
  wc.max_applied_impulse = 1e9;
  World world(wc);
  StewartModelOptions mo;
  mo.solver_rows = SolverRowAlgebra::kExplicit;
  StewartModel model(g, world, mo);
  const long before = model.loops().solverRowFormations();
  for (int k = 0; k < 10; ++k) {
    world.step();
    model.projectLoops(LoopProjection::kPositionsAndVelocities);
  }
  EXPECT_EQ(model.loops().solverRowFormations() - before, 10);
}

TEST(ExplicitPointConstraint, RefusesWhatItCannotRepresent) {
  EXPECT_THROW(ExplicitPointConstraint(nullptr, 0), std::invalid_argument);
  const auto g = stewartPreset("mathworks");
  World world(WorldConfig{});
  StewartModel model(g, world);
  auto loops = std::make_shared<LoopClosure>(model.loops().constraints());
  EXPECT_THROW(ExplicitPointConstraint(loops, 6), std::invalid_argument);
  EXPECT_THROW(ExplicitPointConstraint(loops, -1), std::invalid_argument);
  EXPECT_EQ(parseSolverRowAlgebra("explicit"), SolverRowAlgebra::kExplicit);
  EXPECT_EQ(parseSolverRowAlgebra("bullet"), SolverRowAlgebra::kBullet);
  EXPECT_THROW(parseSolverRowAlgebra("fast"), std::invalid_argument);
  // The SDF build adds the generic mechanism's constraints: the option is refused there.
  StewartModelOptions mo;
  mo.solver_rows = SolverRowAlgebra::kExplicit;
  World sdf_world(WorldConfig{});
  EXPECT_THROW(StewartModel(g, std::string(FBSIM_ASSETS_DIR) + "/stewart/mathworks.sdf", sdf_world, mo), ModelError);
}

}  // namespace
}  // namespace fbsim::engine
