// World::setStepKinematicsOnDemand: the Stewart model's step without Bullet's opening
// forward-kinematics pass, its solver rows taking the frames and J the last projection
// kept, moves the bodies exactly as the step with Bullet's pass and everything formed
// afresh, to the bit, also when something moves the bodies between a projection and the
// next step (the loop closure then refreshes the links' cached transforms and its frames
// itself), and the pass is kept when another constraint in the world reads the
// transforms. A serial arm's world (no constraint at all), which also leaves out Bullet's
// empty constraint solver, steps to the bit as the full step. Without rigid bodies the
// step also leaves the colliders' transforms to the projection (or to a refresh).

#include "engine/multibody.hpp"
#include "engine/stewart_model.hpp"
#include "engine/urdf_model.hpp"
#include "engine/world.hpp"
#include "scenarios/arm3_coupled/arm3_coupled_config.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLink.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <gtest/gtest.h>

#include "stewart_test_support.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace fbsim::engine {
namespace {

using control::StewartVector6;
using fbsim::testing::stewartPreset;

struct Setting {
  const char* name;
  ConstraintSolverType solver;
  SolverRowAlgebra rows;
  bool stroke_limits;
};

// Every body's coordinates and rates, in one vector (compared bit for bit).
std::vector<double> stateOf(StewartModel& model) {
  std::vector<double> x;
  auto add = [&](const btMultiBody& b) {
    const btVector3& p = b.getBasePos();
    const btQuaternion& r = b.getWorldToBaseRot();
    x.insert(x.end(), {p.x(), p.y(), p.z(), r.x(), r.y(), r.z(), r.w()});
    for (int l = 0; l < b.getNumLinks(); ++l) x.push_back(b.getJointPos(l));
    for (int j = 0; j < 6 + b.getNumDofs(); ++j) x.push_back(b.getVelocityVector()[j]);
  };
  for (int i = 0; i < 6; ++i) add(model.leg(i).bullet());
  add(model.platform().bullet());
  return x;
}

bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// The world and interpolation transforms of every collider of `b` (base and links).
void addColliders(const btMultiBody& b, std::vector<double>& x) {
  auto add = [&](const btTransform& t) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) x.push_back(t.getBasis()[r][c]);
    for (int c = 0; c < 3; ++c) x.push_back(t.getOrigin()[c]);
  };
  auto addOne = [&](const btMultiBodyLinkCollider* col) {
    if (!col) return;
    add(col->getWorldTransform());
    add(col->getInterpolationWorldTransform());
  };
  addOne(b.getBaseCollider());
  for (int l = 0; l < b.getNumLinks(); ++l) addOne(b.getLink(l).m_collider);
}

std::vector<double> collidersOf(StewartModel& model) {
  std::vector<double> x;
  for (int i = 0; i < 6; ++i) addColliders(model.leg(i).bullet(), x);
  addColliders(model.platform().bullet(), x);
  return x;
}

struct Rig {
  World world;
  StewartModel model;
  StewartVector6 L0;
  bool reference;  // Bullet's pass, and nothing kept across the step by the loop closure
  Rig(const Setting& s, bool on_demand)
      : world(config(s)),
        model(stewartPreset("mathworks"), world, options(s)),
        L0(StewartVector6::Zero()),
        reference(!on_demand) {
    if (!on_demand) world.setStepKinematicsOnDemand(false);  // the model asks for it
    StewartVector6 qdot;
    qdot << 0.1, -0.05, 0.08, 0.2, -0.1, 0.15;
    model.setTaskState(StewartVector6::Zero(), qdot);
    L0 = model.legLengths();
  }
  static WorldConfig config(const Setting& s) {
    WorldConfig wc;
    wc.solver = s.solver;
    wc.solver_iterations = 5;
    wc.erp = 0.8;
    return wc;
  }
  static StewartModelOptions options(const Setting& s) {
    StewartModelOptions mo;
    mo.solver_rows = s.rows;
    mo.leg_stroke_limits = s.stroke_limits;
    return mo;
  }
  void step() {
    model.addLegForces(-2e4 * (model.legLengths() - L0) - 2e3 * model.legRates());
    // The reference reads the frames afresh (forward kinematics), which also drops what
    // the last projection kept for the next solver rows: they are formed from scratch.
    if (reference) (void)model.loops().explicitJacobian();
    world.step();
    model.projectLoops(LoopProjection::kPositionsAndVelocities);
  }
};

const Setting kSettings[] = {
    {"sequential impulse, explicit rows", ConstraintSolverType::kSequentialImpulse, SolverRowAlgebra::kExplicit, false},
    {"direct, explicit rows", ConstraintSolverType::kDirect, SolverRowAlgebra::kExplicit, false},
    {"direct, Bullet's rows", ConstraintSolverType::kDirect, SolverRowAlgebra::kBullet, false},
    // A stroke limit (btMultiBodyJointLimitConstraint) reads the cached rotations: the
    // world keeps Bullet's pass, and the result is the same as with it forced.
    {"sequential impulse, explicit rows, stroke limits", ConstraintSolverType::kSequentialImpulse,
     SolverRowAlgebra::kExplicit, true},
};

TEST(StepKinematicsOnDemand, SameMotionToTheBitAsBulletsPassAlsoWhenTheBodiesAreMoved) {
  for (const Setting& s : kSettings) {
    Rig lazy(s, true), full(s, false);
    for (int k = 0; k < 400; ++k) {
      if (k == 200) {
        // Moved through Bullet's own interface between a projection and the next step (a
        // user's code might): the links' cached transforms no longer belong to the
        // positions, and nothing but the loop closure refreshes them (the chain is opened
        // by 1e-5 m; the step's projection closes it again).
        for (Rig* r : {&lazy, &full}) {
          for (int i = 0; i < 6; ++i) {
            btMultiBody& b = r->model.leg(i).bullet();
            for (int l = 0; l < b.getNumLinks(); ++l) b.setJointPos(l, b.getJointPos(l) + 1e-5 * (l + 1));
          }
          btMultiBody& p = r->model.platform().bullet();
          p.setBasePos(p.getBasePos() + btVector3(2e-6, -1e-6, 3e-6));
        }
      }
      lazy.step();
      full.step();
      ASSERT_TRUE(sameBits(stateOf(lazy.model), stateOf(full.model))) << s.name << ", step " << k;
    }
    EXPECT_LT(lazy.model.loopClosureError(), 1e-12) << s.name;
  }
}

TEST(StepKinematicsOnDemand, TheStepsReallyLeaveBulletsPassOut) {
  // (So the equality above is not the pass running anyway.) With a stroke limit in the
  // world the pass runs in both.
  for (const Setting& s : kSettings) {
    Rig lazy(s, true), full(s, false);
    for (int k = 0; k < 50; ++k) {
      lazy.step();
      full.step();
    }
    EXPECT_EQ(lazy.world.stepsWithoutKinematicsPass(), s.stroke_limits ? 0 : 50) << s.name;
    EXPECT_EQ(full.world.stepsWithoutKinematicsPass(), 0) << s.name;
  }
}

TEST(StepKinematicsOnDemand, TheStepLeavesTheCollidersToTheProjection) {
  // Bullet's position integration ends with a pass that sets the colliders' transforms;
  // the lazy step leaves it out (the colliders keep the transforms they had before the
  // step, where the full step's move) and the projection sets them: after it they are
  // the full step's to the bit. Also with a stroke limit, whose constraint reads the
  // links' cached transforms but not the colliders'.
  for (const Setting& s : kSettings) {
    Rig lazy(s, true), full(s, false);
    for (int k = 0; k < 20; ++k) {
      lazy.step();
      full.step();
    }
    ASSERT_TRUE(sameBits(collidersOf(lazy.model), collidersOf(full.model))) << s.name;
    const std::vector<double> before = collidersOf(lazy.model);
    for (Rig* r : {&lazy, &full}) {
      r->model.addLegForces(-2e4 * (r->model.legLengths() - r->L0));
      r->world.step();
    }
    EXPECT_TRUE(sameBits(collidersOf(lazy.model), before)) << s.name;
    EXPECT_FALSE(sameBits(collidersOf(full.model), before)) << s.name;
    for (Rig* r : {&lazy, &full}) r->model.projectLoops(LoopProjection::kPositionsAndVelocities);
    EXPECT_TRUE(sameBits(collidersOf(lazy.model), collidersOf(full.model))) << s.name;
    EXPECT_EQ(lazy.world.stepsWithoutColliderPass(), 21) << s.name;
    EXPECT_EQ(full.world.stepsWithoutColliderPass(), 0) << s.name;
  }
}

TEST(StepKinematicsOnDemand, AConstraintOfAnotherKindBringsThePassBack) {
  // One of the six point constraints swapped for a joint limit (the same number of
  // constraints): the world sees the other kind and runs Bullet's pass; swapped back, it
  // leaves the pass out again.
  Rig rig(kSettings[0], true);
  for (int k = 0; k < 10; ++k) rig.step();
  btMultiBodyDynamicsWorld& bullet = rig.world.bullet();
  btMultiBodyConstraint* point = bullet.getMultiBodyConstraint(0);
  btMultiBodyJointLimitConstraint limit(&rig.model.leg(0).bullet(), 2, -10.0, 10.0);
  limit.finalizeMultiDof();
  bullet.removeMultiBodyConstraint(point);
  bullet.addMultiBodyConstraint(&limit);
  const std::int64_t skipped = rig.world.stepsWithoutKinematicsPass();
  rig.world.step();
  EXPECT_EQ(rig.world.stepsWithoutKinematicsPass(), skipped);
  bullet.removeMultiBodyConstraint(&limit);
  bullet.addMultiBodyConstraint(point);
  rig.world.step();
  EXPECT_EQ(rig.world.stepsWithoutKinematicsPass(), skipped + 1);
}

TEST(LinkKinematics, PointsJointPositionsAndTransformsAreBulletsToTheBit) {
  // linkPointToWorld, setJointPosition, refreshWorldTransforms and refreshLinkTransforms
  // (compiled in the project) against Bullet's localPosToWorld, setJointPos,
  // forwardKinematics and collider pass, bit for bit, on the Stewart legs (revolute and
  // prismatic joints) and the platform (the base, link -1) at random positions.
  const Setting s = kSettings[0];
  Rig a(s, true), b(s, true);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  auto bits = [](const btVector3& x, const btVector3& y) { return std::memcmp(&x, &y, 3 * sizeof(double)) == 0; };
  for (int trial = 0; trial < 200; ++trial) {
    for (int i = 0; i < 6; ++i) {
      btMultiBody& la = a.model.leg(i).bullet();
      btMultiBody& lb = b.model.leg(i).bullet();
      for (int l = 0; l < la.getNumLinks(); ++l) {
        const double q = la.getJointPos(l) + u(rng);
        la.setJointPos(l, q);
        setJointPosition(lb, l, q);
        ASSERT_TRUE(bits(la.getRVector(l), lb.getRVector(l))) << "leg " << i << " link " << l;
        const btQuaternion ra = la.getParentToLocalRot(l), rb = lb.getParentToLocalRot(l);
        ASSERT_EQ(std::memcmp(&ra, &rb, 4 * sizeof(double)), 0) << "leg " << i << " link " << l;
      }
      const btVector3 p(u(rng), u(rng), u(rng));
      for (int l = -1; l < la.getNumLinks(); ++l)
        ASSERT_TRUE(bits(la.localPosToWorld(l, p), linkPointToWorld(la, l, p))) << "leg " << i << " link " << l;
      // The cached link transforms and the colliders' (refreshWorldTransforms), and the
      // cached ones alone (refreshLinkTransforms), against Bullet's two passes.
      btAlignedObjectArray<btQuaternion> w2l;
      btAlignedObjectArray<btVector3> lo;
      la.forwardKinematics(w2l, lo);
      la.updateCollisionObjectWorldTransforms(w2l, lo);
      if (trial % 2 == 0) {
        refreshWorldTransforms(lb, w2l, lo);
      } else {
        refreshLinkTransforms(lb, w2l, lo);
        lb.updateCollisionObjectWorldTransforms(w2l, lo);  // (Bullet's, for the comparison below)
      }
      auto same = [](const btTransform& x, const btTransform& y) {
        const btMatrix3x3 &bx = x.getBasis(), &by = y.getBasis();
        for (int r = 0; r < 3; ++r)
          if (std::memcmp(&bx[r], &by[r], 3 * sizeof(double)) != 0) return false;
        return std::memcmp(&x.getOrigin(), &y.getOrigin(), 3 * sizeof(double)) == 0;
      };
      for (int l = 0; l < la.getNumLinks(); ++l) {
        ASSERT_TRUE(same(la.getLink(l).m_cachedWorldTransform, lb.getLink(l).m_cachedWorldTransform))
            << "leg " << i << " link " << l;
        if (la.getLink(l).m_collider) {
          ASSERT_TRUE(same(la.getLink(l).m_collider->getWorldTransform(), lb.getLink(l).m_collider->getWorldTransform()))
              << "leg " << i << " link " << l;
        }
      }
    }
    btMultiBody& pa = a.model.platform().bullet();
    const btVector3 p(u(rng), u(rng), u(rng));
    ASSERT_TRUE(bits(pa.localPosToWorld(-1, p), linkPointToWorld(pa, -1, p)));
  }
}

TEST(StepKinematicsOnDemand, AConstraintFreeArmStepsToTheBitAsBulletsFullStep) {
  // The 3-link arm under changing joint efforts, one world with kinematics on demand (no
  // forward kinematics, no island building or constraint solver), one without.
  const UrdfModel urdf =
      parseUrdfFile(std::filesystem::path(FBSIM_ASSETS_DIR) / scenario::Arm3CoupledConfig{}.simulation.urdf);
  struct Arm {
    std::unique_ptr<World> world;
    std::unique_ptr<MultiBody> body;
  };
  auto make = [&](bool on_demand) {
    Arm a;
    a.world = std::make_unique<World>(WorldConfig{});
    BuildOptions bo;
    bo.island_colliders = true;  // (colliders to leave alone; the step is the same without)
    a.body = std::make_unique<MultiBody>(buildMultiBody(urdf, *a.world, bo));
    a.world->setStepKinematicsOnDemand(on_demand);
    a.body->setState(Eigen::Vector3d(0.3, -0.4, 0.5), Eigen::Vector3d(0.5, -0.2, 0.1));
    return a;
  };
  Arm lazy = make(true), full = make(false);
  auto state = [](const Arm& a) {
    const btMultiBody& b = a.body->bullet();
    std::vector<double> x;
    for (int l = 0; l < b.getNumLinks(); ++l) x.push_back(b.getJointPos(l));
    for (int j = 0; j < 6 + b.getNumDofs(); ++j) x.push_back(b.getVelocityVector()[j]);
    return x;
  };
  for (int k = 0; k < 1000; ++k) {
    const double t = 1e-3 * k;
    const Eigen::Vector3d tau(2.0 * std::sin(3.0 * t), -1.5 * std::cos(2.0 * t), 0.5);
    for (Arm* a : {&lazy, &full}) {
      a->body->addJointEfforts(tau);
      a->world->step();
    }
    ASSERT_TRUE(sameBits(state(lazy), state(full))) << "step " << k;
  }
  EXPECT_EQ(lazy.world->stepsWithoutKinematicsPass(), 1000);
  EXPECT_EQ(full.world->stepsWithoutKinematicsPass(), 0);
  // The lazy world left the colliders where they were; MultiBody::refreshWorldTransforms
  // sets them (and the cached transforms) to the full step's, bit for bit.
  auto colliders = [](const Arm& a) {
    std::vector<double> x;
    addColliders(a.body->bullet(), x);
    return x;
  };
  EXPECT_FALSE(sameBits(colliders(lazy), colliders(full)));
  lazy.body->refreshWorldTransforms();
  EXPECT_TRUE(sameBits(colliders(lazy), colliders(full)));
  EXPECT_EQ(lazy.world->stepsWithoutColliderPass(), 1000);
  EXPECT_EQ(full.world->stepsWithoutColliderPass(), 0);
}

}  // namespace
}  // namespace fbsim::engine
