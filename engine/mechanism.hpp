#pragma once
// A mechanism (engine/mechanism_model.hpp, e.g. read from SDFormat) built in Bullet:
// one multibody per tree of the spanning forest, a Bullet constraint per cut joint
// (engine/cut_joint_constraint.hpp), the loops closed by the mass-metric projection of
// engine/loop_closure.hpp, assembly by Gauss-Newton on the constraint residuals, and the
// parallel robot's velocity Jacobians and singularity measures from the loop
// constraints, all from Bullet-side Jacobians (no robot-specific kinematics).
//
// Coordinates: every joint position is SDFormat's (0 at the drawn configuration); the
// stacked velocity v of the mechanism lists, tree by tree, a floating base's
// [omega_W (3), v_W of the COM (3)] and then the tree's joint rates (Bullet's layout).

#include "engine/loop_closure.hpp"
#include "engine/mechanism_model.hpp"
#include "engine/multibody.hpp"
#include "engine/world.hpp"

#include <Eigen/Core>
#include <LinearMath/btTransform.h>

#include <memory>
#include <string>
#include <vector>

namespace fbsim::engine {

struct MechanismOptions {
  LoopProjectionOptions projection;
  /// Assembly: largest residual accepted [m, rad] and Gauss-Newton iterations.
  double assembly_tolerance = 1e-12;
  int assembly_iterations = 60;
  /// A universal joint inside the tree becomes two revolute joints and a cross between
  /// them; Bullet needs a body there. Its mass and inertia are this fraction of the
  /// child link's (1e-6: the motion changes by that relative order, well below the
  /// tolerances of every check).
  double universal_cross_fraction = 1e-6;
  /// Rank tolerance (relative) of the redundant-row detection after assembly.
  double rank_tolerance = 1e-9;
};

/// The parallel robot's first-order kinematics at one configuration.
struct MechanismVelocityJacobians {
  /// Task twist (the task frame's selected components: v for x, y, z and omega for roll,
  /// pitch, yaw, in world) per actuated rate: t = forward * qdot_a.
  Eigen::MatrixXd forward;
  /// Actuated rates per task twist (when forward is square and invertible): qdot_a = inverse * t.
  Eigen::MatrixXd inverse;
  /// Every coordinate's rate per actuated rate: v = passive * qdot_a (actuated rows = I).
  Eigen::MatrixXd passive;
  /// Type II (parallel) measure: sigma_min / sigma_max of the constraint block on the
  /// passive coordinates (0: the robot moves with its actuators locked).
  double type2 = 0.0;
  /// Type I (serial) measure: sigma_min / sigma_max of [constraint rows; task rows] over
  /// all coordinates (0: an actuator moves with the task frame held).
  double type1 = 0.0;
};

class Mechanism {
 public:
  /// Builds the mechanism at its drawn configuration and assembles it there (actuated
  /// joints at 0), then sets aside redundant constraint rows (planar loops).
  /// @throws ModelError for a model planMechanism refuses, LoopClosureError when the loops
  ///   cannot be closed (naming the cut joint and its residual) or the model is
  ///   over-constrained (the constraint rows leave the actuators no motion).
  Mechanism(MechanismModel model, World& world, const MechanismOptions& options = {});
  Mechanism(const Mechanism&) = delete;
  Mechanism& operator=(const Mechanism&) = delete;

  [[nodiscard]] const MechanismModel& model() const { return model_; }
  [[nodiscard]] const MechanismPlan& plan() const { return plan_; }
  [[nodiscard]] std::vector<MultiBody>& bodies() { return bodies_; }
  [[nodiscard]] bool hasLoops() const { return static_cast<bool>(loops_); }
  /// The loop closure (@throws std::logic_error for a model without loops).
  [[nodiscard]] LoopClosure& loops();
  /// Constraint rows set aside as redundant (e.g. "j3: row 2"), empty for spatial loops.
  [[nodiscard]] const std::vector<std::string>& droppedRows() const { return dropped_rows_; }

  /// Size of the stacked velocity v.
  [[nodiscard]] int numVelocities() const { return n_; }
  [[nodiscard]] int numActuated() const { return static_cast<int>(actuated_.size()); }
  [[nodiscard]] std::vector<std::string> actuatedNames() const;
  /// Stacked index of each actuated joint.
  [[nodiscard]] const std::vector<int>& actuatedIndices() const { return actuated_index_; }
  [[nodiscard]] Eigen::VectorXd actuatedPositions() const;
  [[nodiscard]] Eigen::VectorXd actuatedRates() const;
  /// Adds efforts [N m or N] to the actuated joints for the next step.
  void addActuatorEfforts(const Eigen::VectorXd& tau);

  /// Moves the actuated joints to `q_actuated` (SDFormat joint positions) and closes the
  /// loops by Gauss-Newton, by continuation from the current configuration (steps of at
  /// most 0.05 rad or m of the actuated joints), so the assembly mode of the current
  /// configuration is kept; every rate is set to 0.
  /// @throws LoopClosureError naming the loop and its residual when it cannot close.
  LoopAssemblyReport assemble(const Eigen::VectorXd& q_actuated);
  /// Assembly at a task pose (the generic inverse kinematics): Gauss-Newton on the loop
  /// residuals and the task-frame error together, every coordinate free, from the current
  /// configuration (its assembly mode; the pose is approached by continuation in steps of
  /// at most 0.02 m / 0.02 rad). Position coordinates' error is p - x; with all three
  /// angles named the orientation error is the rotation vector of R R_des^T, otherwise
  /// each named angle's difference. Rates are set to 0.
  /// @return the actuated joint positions reached.
  /// @throws ModelError without a task frame or loops; LoopClosureError naming the residual
  ///   when the pose cannot be reached (the configuration before the call is restored).
  Eigen::VectorXd assembleAtTaskPose(const Eigen::VectorXd& x_task);
  /// Largest loop residual now [m, rad] (0 without loops).
  [[nodiscard]] double loopClosureError() const;
  /// Projection after a step (kNone only measures); a model without loops returns zeros.
  LoopProjectionReport projectLoops(LoopProjection mode);

  /// Stacked velocity v and the stacked constraint Jacobian (active rows) in its layout.
  [[nodiscard]] Eigen::VectorXd velocities() const;
  [[nodiscard]] Eigen::MatrixXd constraintJacobian() const;

  /// Task frame pose in world and its selected coordinates (x, y, z of the origin;
  /// roll, pitch, yaw of R = Rz(yaw) Ry(pitch) Rx(roll)).
  /// @throws ModelError when the model names no task frame.
  [[nodiscard]] Eigen::Isometry3d taskFramePose() const;
  [[nodiscard]] Eigen::VectorXd taskCoordinates() const;
  /// Selected twist components of the task frame (v_W for x, y, z; omega_W for angles),
  /// and its Jacobian rows in the stacked layout.
  [[nodiscard]] Eigen::VectorXd taskTwist() const;
  [[nodiscard]] Eigen::MatrixXd taskJacobian() const;
  /// Forward / inverse velocity Jacobians and singularity measures at the current
  /// configuration. @throws ModelError without a task frame.
  [[nodiscard]] MechanismVelocityJacobians velocityJacobians() const;

  /// Kinetic energy of every simulated body [J] (Bullet's link velocities, principal
  /// inertias), and the potential energy in the world's gravity [J] (0 at z = 0).
  [[nodiscard]] double kineticEnergy() const;
  [[nodiscard]] double potentialEnergy() const;

  /// World pose of a model link (its SDFormat frame).
  [[nodiscard]] Eigen::Isometry3d linkPose(int link) const;
  /// Visual geometry placed in world, for the renderer (welded links included).
  void appendPlacedVisuals(std::vector<PlacedGeometry>& out) const;

  /// Generalized gravity force Q_g on the stacked coordinates (layout of velocities()):
  /// the sum over every simulated link of J_com^T m g, with J_com the Jacobian of the
  /// link's centre of mass from Bullet (fillConstraintJacobianMultiDof) and g the world's
  /// gravity, so that Q_g . v is gravity's power. The actuator efforts that hold the
  /// mechanism still against gravity are -velocityJacobians().passive^T Q_g.
  [[nodiscard]] Eigen::VectorXd generalizedGravity() const;

 private:
  LoopAssemblyReport assembleAt(const Eigen::VectorXd& q_actuated);
  // Every body's base transform and 1-DOF joint positions, to restore after a failed assembly.
  using Configuration = std::vector<std::pair<btTransform, std::vector<double>>>;
  [[nodiscard]] Configuration configuration() const;
  void setConfiguration(const Configuration& c);

  struct LinkPlace {
    int body = -1;       // index into bodies_ (-1: welded / world)
    int bt_link = -1;
    Eigen::Isometry3d X_CL = Eigen::Isometry3d::Identity();  // SDF link frame in Bullet's COM frame
  };
  struct Dof {
    int body = -1;
    int bt_dof = 0;  // Bullet dof index in the body's velocity vector (0..5 base, 6+ joints)
  };

  MechanismModel model_;
  MechanismOptions options_;
  MechanismPlan plan_;
  std::vector<MultiBody> bodies_;
  std::vector<LinkPlace> places_;
  std::vector<int> body_offset_;   // per body: first stacked index
  std::vector<int> loop_to_mech_;  // loop-closure stacked index -> mechanism stacked index
  std::vector<int> actuated_;      // joint indices
  std::vector<int> actuated_index_;
  std::vector<std::pair<int, int>> actuated_dof_;  // (body, Bullet link)
  std::vector<Geometry> welded_visuals_;
  std::vector<Eigen::Isometry3d> welded_poses_;
  std::shared_ptr<LoopClosure> loops_;  // shared with the world's direct solve (solver "direct")
  std::vector<std::string> dropped_rows_;
  Eigen::Vector3d gravity_ = Eigen::Vector3d::Zero();
  int n_ = 0;
};

}  // namespace fbsim::engine
