#include "engine/world.hpp"

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyInplaceSolverIslandCallback.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <BulletDynamics/Featherstone/btMultiBodyMLCPConstraintSolver.h>
#include <BulletDynamics/MLCPSolvers/btDantzigSolver.h>

#include "engine/bullet_conversions.hpp"
#include "engine/explicit_point_constraint.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace fbsim::engine {

void WorldConfig::validate() const {
  if (!(dt > 0.0) || !std::isfinite(dt) || dt > 0.1) throw std::invalid_argument("world.dt must be in (0, 0.1] s");
  if (!gravity.allFinite()) throw std::invalid_argument("world.gravity must be finite");
  if (solver_iterations < 1 || solver_iterations > 100000)
    throw std::invalid_argument("world.solver_iterations must be in [1, 100000]");
  if (!(erp >= 0.0 && erp <= 1.0)) throw std::invalid_argument("world.erp must be in [0, 1]");
  if (!(max_applied_impulse > 0.0)) throw std::invalid_argument("world.max_applied_impulse must be positive");
}

ConstraintSolverType parseConstraintSolver(const std::string& name) {
  if (name == "sequential_impulse") return ConstraintSolverType::kSequentialImpulse;
  if (name == "mlcp_dantzig") return ConstraintSolverType::kMlcpDantzig;
  if (name == "direct") return ConstraintSolverType::kDirect;
  throw std::invalid_argument("world.solver: unknown solver '" + name + "' (sequential_impulse, mlcp_dantzig, direct)");
}

std::string toString(ConstraintSolverType type) {
  switch (type) {
    case ConstraintSolverType::kMlcpDantzig: return "mlcp_dantzig";
    case ConstraintSolverType::kDirect: return "direct";
    case ConstraintSolverType::kSequentialImpulse: break;
  }
  return "sequential_impulse";
}

namespace {

/// Bullet's multibody world without the two passes of its step that serve contacts only,
/// and with an optional direct velocity solve in place of Bullet's constraint solver.
///
/// Contacts: World adds no rigid bodies and gives every collider group 0 and mask 0
/// (addIslandCollider), so no pair of colliders can ever touch; what the skipped passes
/// compute is never read:
/// - predictUnconstraintMotion: the positions at the end of the step, predicted into the
///   colliders' interpolation transforms (btMultiBody::predictPositionsMultiDof), for
///   continuous collision detection and contact generation; the dynamics read the real
///   positions only (the constraint rows, the articulated-body pass, the integration);
/// - performDiscreteCollisionDetection: every collider's AABB in the broadphase and the
///   narrow phase over the (empty) pair cache.
/// Simulation islands (which bodies a constraint joins) come from the constraints and are
/// still built. In the 2-link arm's step the two passes were 12 % of Bullet's
/// instructions (docs/performance.md); the motion is the same to the bit, which the
/// scenarios' byte-identical default outputs show.
///
/// Direct solve (solver "direct", `solve` set): the constraint phase is Bullet's
/// articulated-body pass (solveExternalForces: forward kinematics, gravity,
/// v* = v + dt M^-1 (f - h), forces cleared) followed by `solve` instead of the island
/// building and Bullet's constraint solver; internalSingleStepSimulation then integrates
/// positions as always.
///
/// Kinematics on demand (World::setStepKinematicsOnDemand): solveExternalForces without
/// its opening forward-kinematics pass, when nothing in the step reads the links' cached
/// world transforms but LoopClosure, which refreshes them when the bodies have moved.
/// Everything else it does is done here in the same order with the same calls (Bullet
/// 3.24's btMultiBodyDynamicsWorld::solveExternalForces, built with
/// BT_USE_VIRTUAL_CLEARFORCES_AND_GRAVITY as its header defines, so gravity and the
/// clearing of forces stay where Bullet puts them): the constraints' applied forces
/// cleared, both constraint lists sorted by island for the island callback and the
/// solver prepared (Bullet's solver reads them afterwards), then the articulated-body
/// pass of every awake multibody. A body integrated by RK4 takes Bullet's own path.
///
/// Colliders on demand (the same switch, in a world without rigid bodies): Bullet's
/// position integration (integrateMultiBodyTransforms) ends each body with a pass that
/// sets its colliders' world transforms from the new positions. With no rigid body in the
/// world nothing in the next step reads them: World's colliders have collision group 0
/// and mask 0 and only join islands (by tag), and the broadphase update is skipped with
/// the contact passes. The integration here is Bullet 3.24's loop without that pass; the
/// loop closure's projection sets the colliders after moving the bodies, and
/// MultiBody::refreshWorldTransforms sets them on request.
class ClosedChainDynamicsWorld final : public btMultiBodyDynamicsWorld {
 public:
  using btMultiBodyDynamicsWorld::btMultiBodyDynamicsWorld;
  std::function<void(double)> solve;  ///< the direct velocity solve, or empty: Bullet's solver
  bool kinematics_on_demand = false;  ///< World::setStepKinematicsOnDemand
  std::int64_t passes_skipped = 0;     ///< World::stepsWithoutKinematicsPass
  std::int64_t collider_passes_skipped = 0;  ///< World::stepsWithoutColliderPass

  void integrateTransforms(btScalar timeStep) override {
    if (!kinematics_on_demand || m_nonStaticRigidBodies.size() > 0) {
      btMultiBodyDynamicsWorld::integrateTransforms(timeStep);
      return;
    }
    ++collider_passes_skipped;
    btDiscreteDynamicsWorld::integrateTransforms(timeStep);  // the rigid bodies' (none)
    for (int i = 0; i < m_multiBodies.size(); ++i) {
      btMultiBody* body = m_multiBodies[i];
      if (asleep(*body)) {
        body->clearVelocities();
        continue;
      }
      body->addSplitV();
      if (!body->isPosUpdated()) {
        body->stepPositionsMultiDof(timeStep);
      } else {
        // RK4 left the step's position change after the velocities (Bullet's layout).
        btScalar* change = const_cast<btScalar*>(body->getVelocityVector()) + 6 + body->getNumDofs() +
                           body->getNumDofs() * body->getNumDofs();
        body->stepPositionsMultiDof(1, nullptr, change);
        body->setPosUpdated(false);
      }
      body->substractSplitV();
    }
  }

  void solveExternalForces(btContactSolverInfo& info) override {
    if (kinematics_on_demand && transformsReadThroughLoopClosureOnly()) {
      externalForcesWithoutKinematics(info);
    } else {
      btMultiBodyDynamicsWorld::solveExternalForces(info);
    }
  }
  void externalForcesWithoutKinematics(btContactSolverInfo& info) {
    ++passes_skipped;
    clearMultiBodyConstraintForces();
    m_sortedConstraints.resize(m_constraints.size());
    for (int i = 0; i < m_constraints.size(); ++i) m_sortedConstraints[i] = m_constraints[i];
    m_sortedConstraints.quickSort(btSortConstraintOnIslandPredicate2());
    m_sortedMultiBodyConstraints.resize(m_multiBodyConstraints.size());
    for (int i = 0; i < m_multiBodyConstraints.size(); ++i) m_sortedMultiBodyConstraints[i] = m_multiBodyConstraints[i];
    m_sortedMultiBodyConstraints.quickSort(btSortMultiBodyConstraintOnIslandPredicate());
    m_solverMultiBodyIslandCallback->setup(&info, m_sortedConstraints.size() ? &m_sortedConstraints[0] : nullptr,
                                           m_sortedConstraints.size(),
                                           m_sortedMultiBodyConstraints.size() ? &m_sortedMultiBodyConstraints[0] : nullptr,
                                           m_sortedMultiBodyConstraints.size(), getDebugDrawer());
    m_constraintSolver->prepareSolve(getCollisionWorld()->getNumCollisionObjects(),
                                     getCollisionWorld()->getDispatcher()->getNumManifolds());
    for (int i = 0; i < m_multiBodies.size(); ++i) {
      btMultiBody* body = m_multiBodies[i];
      if (asleep(*body)) continue;
      m_scratch_r.resize(body->getNumLinks() + 1);
      m_scratch_v.resize(body->getNumLinks() + 1);
      m_scratch_m.resize(body->getNumLinks() + 1);
      body->computeAccelerationsArticulatedBodyAlgorithmMultiDof(info.m_timeStep, m_scratch_r, m_scratch_v, m_scratch_m,
                                                                 false, getSolverInfo().m_jointFeedbackInWorldSpace,
                                                                 getSolverInfo().m_jointFeedbackInJointFrame);
    }
  }

  void performDiscreteCollisionDetection() override {
    if (m_nonStaticRigidBodies.size() > 0) btMultiBodyDynamicsWorld::performDiscreteCollisionDetection();
  }
  void solveConstraints(btContactSolverInfo& info) override {
    if (!solve) {
      if (kinematics_on_demand && nothingToSolve() && transformsReadThroughLoopClosureOnly()) {
        // No constraint of either kind and no rigid body (so no contact): Bullet's island
        // building and constraint solver would find nothing to do. What its
        // solveInternalConstraints does to the multibodies is kept: the velocity changes
        // the solver accumulated (none) applied (no joint feedback to compute: checked).
        externalForcesWithoutKinematics(info);
        for (int i = 0; i < m_multiBodies.size(); ++i) m_multiBodies[i]->processDeltaVeeMultiDof2();
        return;
      }
      btMultiBodyDynamicsWorld::solveConstraints(info);
      return;
    }
    solveExternalForces(info);
    solve(info.m_timeStep);
  }

 private:
  // Whether the step may leave the cached world transforms alone: every multibody
  // constraint the project's ExplicitPointConstraint (their kinds re-checked whenever the
  // list of constraints differs from the one last checked; with the direct solve
  // Bullet's constraints are never solved, so any), no link with joint feedback (the
  // articulated-body pass writes it in world axes from the cached rotations) and no body
  // integrated by RK4.
  bool transformsReadThroughLoopClosureOnly() {
    if (!solve && !sameConstraintsAsChecked()) {
      checked_.resize(static_cast<std::size_t>(m_multiBodyConstraints.size()));
      constraints_own_rows_ = true;
      for (int i = 0; i < m_multiBodyConstraints.size(); ++i) {
        checked_[static_cast<std::size_t>(i)] = m_multiBodyConstraints[i];
        constraints_own_rows_ = constraints_own_rows_ &&
                                dynamic_cast<const ExplicitPointConstraint*>(m_multiBodyConstraints[i]) != nullptr;
      }
    }
    if (!solve && !constraints_own_rows_) return false;
    for (int i = 0; i < m_multiBodies.size(); ++i) {
      const btMultiBody& body = *m_multiBodies[i];
      if (body.isUsingRK4Integration()) return false;
      for (int l = 0; l < body.getNumLinks(); ++l)
        if (body.getLink(l).m_jointFeedback != nullptr) return false;
    }
    return true;
  }
  bool nothingToSolve() const {
    return m_multiBodyConstraints.size() == 0 && m_constraints.size() == 0 && m_nonStaticRigidBodies.size() == 0 &&
           getDispatcher()->getNumManifolds() == 0;
  }
  // Bullet's test: a body sleeps when its base's or any link's collider does.
  static bool asleep(const btMultiBody& body) {
    if (body.getBaseCollider() && body.getBaseCollider()->getActivationState() == ISLAND_SLEEPING) return true;
    for (int l = 0; l < body.getNumLinks(); ++l)
      if (body.getLink(l).m_collider && body.getLink(l).m_collider->getActivationState() == ISLAND_SLEEPING) return true;
    return false;
  }
  bool sameConstraintsAsChecked() const {
    if (static_cast<int>(checked_.size()) != m_multiBodyConstraints.size()) return false;
    for (int i = 0; i < m_multiBodyConstraints.size(); ++i)
      if (checked_[static_cast<std::size_t>(i)] != m_multiBodyConstraints[i]) return false;
    return true;
  }
  std::vector<const btMultiBodyConstraint*> checked_{nullptr};  // (one null: unlike any list)
  bool constraints_own_rows_ = false;

 protected:
  void predictUnconstraintMotion(btScalar timeStep) override {
    // A rigid body (none is ever added through World) would need Bullet's own pass.
    if (m_nonStaticRigidBodies.size() > 0) btMultiBodyDynamicsWorld::predictUnconstraintMotion(timeStep);
  }
};

}  // namespace

struct World::BulletParts {
  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  std::unique_ptr<btDantzigSolver> dantzig;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<ClosedChainDynamicsWorld> world;
  btSphereShape island_shape{0.01};  // shared by all island-only colliders
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<btMultiBody>> bodies;

  ~BulletParts() {
    if (!world) return;
    for (auto& c : constraints) world->removeMultiBodyConstraint(c.get());
    for (auto& c : colliders) world->removeCollisionObject(c.get());
    for (auto& b : bodies) world->removeMultiBody(b.get());
  }
};

World::World(const WorldConfig& config) : config_(config), parts_(std::make_unique<BulletParts>()) {
  config_.validate();
  auto& p = *parts_;
  if (config_.solver == ConstraintSolverType::kMlcpDantzig) {
    p.dantzig = std::make_unique<btDantzigSolver>();
    p.solver = std::make_unique<btMultiBodyMLCPConstraintSolver>(p.dantzig.get());
  } else {
    p.solver = std::make_unique<btMultiBodyConstraintSolver>();
  }
  p.world = std::make_unique<ClosedChainDynamicsWorld>(&p.dispatcher, &p.broadphase, p.solver.get(), &p.collision_config);
  world_ = p.world.get();
  world_->setGravity(toBt(config_.gravity));
  auto& info = world_->getSolverInfo();
  info.m_numIterations = config_.solver_iterations;
  info.m_erp = config_.erp;
  info.m_erp2 = config_.erp;
  info.m_globalCfm = 0.0;
  info.m_timeStep = config_.dt;
}

World::~World() = default;

btMultiBody* World::addMultiBody(std::unique_ptr<btMultiBody> body) {
  btMultiBody* raw = body.get();
  raw->setLinearDamping(0.0);   // Bullet's default 0.04 would add drag the papers' models do not have
  raw->setAngularDamping(0.0);
  // Bullet clamps every joint rate to +-100 (rad/s or m/s) by default, silently changing
  // the dynamics above it and hiding a diverging state; no cap here.
  raw->setMaxCoordinateVelocity(std::numeric_limits<btScalar>::infinity());
  raw->setCanSleep(false);
  raw->setHasSelfCollision(false);
  raw->finalizeMultiDof();
  world_->addMultiBody(raw);
  parts_->bodies.push_back(std::move(body));
  return raw;
}

void World::addIslandCollider(btMultiBody* body, int link) {
  auto collider = std::make_unique<btMultiBodyLinkCollider>(body, link);
  collider->setCollisionShape(&parts_->island_shape);
  collider->setActivationState(DISABLE_DEACTIVATION);
  btTransform X = link < 0 ? body->getBaseWorldTransform() : body->getLink(link).m_cachedWorldTransform;
  collider->setWorldTransform(X);
  world_->addCollisionObject(collider.get(), 0, 0);
  if (link < 0) {
    body->setBaseCollider(collider.get());
  } else {
    body->getLink(link).m_collider = collider.get();
  }
  parts_->colliders.push_back(std::move(collider));
}

void World::setStepKinematicsOnDemand(bool on_demand) { parts_->world->kinematics_on_demand = on_demand; }

std::int64_t World::stepsWithoutKinematicsPass() const { return parts_->world->passes_skipped; }

std::int64_t World::stepsWithoutColliderPass() const { return parts_->world->collider_passes_skipped; }

btMultiBodyConstraint* World::addConstraint(std::unique_ptr<btMultiBodyConstraint> constraint) {
  btMultiBodyConstraint* raw = constraint.get();
  raw->setMaxAppliedImpulse(config_.max_applied_impulse);
  raw->finalizeMultiDof();
  world_->addMultiBodyConstraint(raw);
  parts_->constraints.push_back(std::move(constraint));
  return raw;
}

void World::setDirectSolve(std::function<void(double dt)> solve) {
  if (config_.solver != ConstraintSolverType::kDirect)
    throw std::logic_error("World::setDirectSolve: the world's solver is " + toString(config_.solver) + ", not direct");
  parts_->world->solve = std::move(solve);
}

void World::step() {
  if (config_.solver == ConstraintSolverType::kDirect && !parts_->world->solve)
    throw std::logic_error("World::step: the direct solver has no constraint solve (World::setDirectSolve)");
  world_->stepSimulation(config_.dt, 0, config_.dt);
  ++steps_;
}

}  // namespace fbsim::engine
