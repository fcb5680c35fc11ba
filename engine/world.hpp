#pragma once
// engine::World: a btMultiBodyDynamicsWorld stepped at a fixed time step. It owns every
// Bullet object it is given (multibodies, colliders, shapes, constraints). Contacts are
// off: colliders made for simulation islands collide with nothing (group 0, mask 0).

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

class btMultiBody;
class btMultiBodyConstraint;
class btMultiBodyDynamicsWorld;
class btCollisionShape;
class btMultiBodyLinkCollider;

namespace fbsim::engine {

enum class ConstraintSolverType {
  kSequentialImpulse,  ///< btMultiBodyConstraintSolver (projected Gauss-Seidel), Bullet's default
  kMlcpDantzig,        ///< btMultiBodyMLCPConstraintSolver with btDantzigSolver (direct pivoting)
  /// No Bullet constraint solver: between Bullet's articulated-body pass (velocities
  /// under the applied forces) and its position integration, the step calls the solve
  /// given to World::setDirectSolve (LoopClosure::solveVelocities: the bilateral rows
  /// solved exactly by one dense factorisation). Bullet's multibody constraints in the
  /// world are not used; unilateral ones (joint limits) are not supported.
  kDirect,
};

struct WorldConfig {
  double dt = 1e-3;                              ///< fixed time step [s]
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};      ///< [m/s^2], world frame (z up)
  ConstraintSolverType solver = ConstraintSolverType::kSequentialImpulse;
  int solver_iterations = 10;                    ///< Bullet's m_numIterations (constraints only)
  double erp = 0.2;                              ///< Baumgarte factor of multibody constraints (m_erp)
  double max_applied_impulse = 1e9;              ///< per-constraint impulse cap [N s], Bullet's default is 100

  /// @throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

/// Parses "sequential_impulse" / "mlcp_dantzig" / "direct". @throws std::invalid_argument otherwise.
ConstraintSolverType parseConstraintSolver(const std::string& name);
std::string toString(ConstraintSolverType type);

class World {
 public:
  /// @throws std::invalid_argument when the config is invalid.
  explicit World(const WorldConfig& config);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  [[nodiscard]] const WorldConfig& config() const { return config_; }
  [[nodiscard]] btMultiBodyDynamicsWorld& bullet() { return *world_; }

  /// Adds a multibody (damping set to zero, sleeping disabled) and takes ownership.
  btMultiBody* addMultiBody(std::unique_ptr<btMultiBody> body);
  /// Gives link `link` (-1: base) of `body` a collider that only joins the simulation
  /// island (no contacts). Multibody constraints are solved per island, and a link with
  /// no collider is in none, so every link of a constrained body needs one.
  void addIslandCollider(btMultiBody* body, int link);
  /// Adds a multibody constraint (impulse cap from the config) and takes ownership.
  btMultiBodyConstraint* addConstraint(std::unique_ptr<btMultiBodyConstraint> constraint);

  /// kDirect: the velocity-level constraint solve of each step, called with dt (replaces
  /// any earlier one).
  void setDirectSolve(std::function<void(double dt)> solve);

  /// Bullet's step opens with a forward-kinematics pass that refreshes every link's cached
  /// world transform (btMultibodyLink::m_cachedWorldTransform). Neither the articulated-
  /// body pass nor the position integration reads it; constraint rows and joint feedback
  /// do. A model whose constraint rows read the transforms through LoopClosure (the
  /// project's ExplicitPointConstraint, the direct solve), which refreshes them itself
  /// when the bodies have moved since its last refresh, can leave the pass out: set
  /// `on_demand`. The step still runs the pass whenever the world holds any other
  /// multibody constraint (Bullet's joint limits, motors and rows read the transforms) or
  /// a link with joint feedback. A world with no constraint and no rigid body at all (a
  /// serial arm) then also skips Bullet's island building and constraint solver, which
  /// would find nothing to solve. After such a step the cached transforms are those of
  /// the last refresh: read link poses through MultiBody (linkPose, comPose), which walk
  /// the chain, or refresh them first (MultiBody::refreshWorldTransforms).
  /// In a world without rigid bodies the same switch also leaves out the pass that ends
  /// Bullet's position integration and sets the colliders' world transforms (nothing in
  /// the step reads them: World's colliders never touch anything). The loop closure's
  /// projection sets them after it moves the bodies; otherwise they too are those of the
  /// last refresh (MultiBody::refreshWorldTransforms sets both).
  void setStepKinematicsOnDemand(bool on_demand);

  /// Advances the world by exactly one step of dt.
  /// @throws std::logic_error for kDirect when no solve was given.
  void step();
  [[nodiscard]] double time() const { return static_cast<double>(steps_) * config_.dt; }
  [[nodiscard]] std::int64_t stepCount() const { return steps_; }
  /// Steps that left Bullet's opening forward-kinematics pass out (kinematics on demand).
  [[nodiscard]] std::int64_t stepsWithoutKinematicsPass() const;
  /// Steps whose position integration left the colliders' transforms alone.
  [[nodiscard]] std::int64_t stepsWithoutColliderPass() const;

 private:
  struct BulletParts;
  WorldConfig config_;
  std::unique_ptr<BulletParts> parts_;
  btMultiBodyDynamicsWorld* world_ = nullptr;  // owned by parts_
  std::int64_t steps_ = 0;
};

}  // namespace fbsim::engine
