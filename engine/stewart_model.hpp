#pragma once
// The Stewart platform as a closed kinematic chain in Bullet's Featherstone engine.
//
// Seven multibodies:
// - six legs i = 1..6, each with a fixed base (the ground) and three links:
//     link 0  universal-joint cross, revolute about a1_i, at the base joint B_i
//     link 1  lower leg part, revolute about a2_i (carried by the cross)
//     link 2  upper leg part, prismatic along the leg; its coordinate IS the leg
//             length L_i (joint centre to joint centre), and the leg force acts here
//   At zero joint angles every leg points along its home-pose direction u0_i; the
//   leg frame is [a1_i, a2_i, u0_i] with a1_i horizontal and perpendicular to u0_i.
// - the platform: a floating base with no links.
// The six platform joints are spherical: btMultiBodyPoint2Point constraints between each
// upper-leg tip and its platform attachment point close the loops. The loop-closure
// error (largest tip-to-attachment distance) is measured every step.

#include "control/model/stewart_dynamics.hpp"
#include "control/model/stewart_geometry.hpp"
#include "engine/explicit_point_constraint.hpp"
#include "engine/geometry.hpp"
#include "engine/loop_closure.hpp"
#include "engine/mechanism.hpp"
#include "engine/multibody.hpp"
#include "engine/world.hpp"

#include <Eigen/Core>

#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

class btMultiBody;

namespace fbsim::engine {

struct StewartModelOptions {
  /// Mass [kg] and principal inertia [kg m^2] of each universal-joint cross. The paper
  /// gives none; Bullet's articulated-body algorithm needs a body here. Its COM is the
  /// joint centre, fixed in the world, so its mass never enters the dynamics (no gravity
  /// load, no translation); its inertia about the first joint axis does, and the analytic
  /// model (control/model/stewart_dynamics.hpp) includes it with the same default.
  double cross_mass = 0.1;
  double cross_inertia = control::StewartDynamicsOptions{}.cross_inertia;
  /// Folder of the generated meshes the visuals use (assets/meshes).
  std::string meshes_dir = std::string(FBSIM_ASSETS_DIR) + "/meshes";
  /// Refuse poses whose leg lengths leave the geometry's [leg_length_min, leg_length_max]
  /// (the Bullet legs themselves have no stroke limit).
  bool enforce_leg_limits = true;
  /// Home-pose offset q at which the chain is assembled (the paper's q(0) for a run).
  control::StewartVector6 q_initial = control::StewartVector6::Zero();
  /// Leg stroke: give each prismatic leg joint Bullet joint limits at the geometry's
  /// [leg_length_min, leg_length_max] (btMultiBodyJointLimitConstraint, unilateral).
  /// Off by default: the paper's model has no stroke limits.
  bool leg_stroke_limits = false;
  /// The projection's algebra (engine/loop_closure.hpp); kBulletRows is the one before
  /// issue 11's speed-up, kept to measure against.
  LoopAlgebra loop_algebra = LoopAlgebra::kExplicit;
  /// The rows of the six platform joints for Bullet's solvers (sequential impulse, MLCP):
  /// Bullet's btMultiBodyPoint2Point, or the same rows with M^-1 J^T from the loop
  /// closure's explicit algebra, formed once per step (ExplicitPointConstraint). The
  /// hand-built chain only (the SDF build adds the generic mechanism's constraints).
  SolverRowAlgebra solver_rows = SolverRowAlgebra::kBullet;
};

/// Measured platform state in the paper's task coordinates.
struct StewartTaskState {
  control::StewartVector6 q = control::StewartVector6::Zero();   ///< [X, Y, Z, beta, gamma, delta], Z from neutral height
  control::StewartVector6 qdot = control::StewartVector6::Zero();  ///< their rates (Euler-angle rates, not omega)
  Eigen::Vector3d omega_W = Eigen::Vector3d::Zero();              ///< platform angular velocity in W [rad/s]
  Eigen::Vector3d v_WP = Eigen::Vector3d::Zero();                 ///< platform centre velocity in W [m/s]
};

class StewartModel {
 public:
  /// Builds the two multibodies and six constraints in `world` at pose options.q_initial
  /// (legs at rest, lengths from inverse kinematics). The world owns the Bullet objects.
  /// @throws ModelError when the pose is not assemblable (leg lengths outside the
  ///   geometry's limits) or a leg direction is degenerate for its universal joint.
  StewartModel(const control::StewartGeometry& geometry, World& world, const StewartModelOptions& options = {});
  /// The same chain read from an SDFormat file (tools/robot_sdf/make_stewart writes the
  /// presets' files, assets/stewart/*.sdf) and built by the generic closed-chain code
  /// (engine/mechanism.hpp): six 3-link legs named leg<i>_cross / _lower / _upper, a
  /// floating "platform", the six ball joints cut. Its prismatic joint positions are
  /// L - L0 (SDFormat's zero is the drawn home pose); this class reports L as the other
  /// constructor does. `geometry` is what the file must agree with (joint points, masses,
  /// platform COM and inertia, to 1e-9 relative): the controllers believe it.
  /// @throws ModelError naming the file and what differs, or what the file lacks.
  StewartModel(const control::StewartGeometry& geometry, const std::filesystem::path& sdf_file, World& world,
               const StewartModelOptions& options = {});

  [[nodiscard]] const control::StewartGeometry& geometry() const { return geometry_; }

  /// Platform pose and rates read from Bullet. `previous_q` unwraps the yaw angle
  /// delta (and gamma) onto the branch nearest the previous sample.
  [[nodiscard]] StewartTaskState measureTask(const control::StewartVector6* previous_q = nullptr) const;
  /// Leg lengths L_i and rates L_i' from the prismatic joints.
  [[nodiscard]] control::StewartVector6 legLengths() const;
  [[nodiscard]] control::StewartVector6 legRates() const;
  /// Largest distance [m] between an upper-leg tip and its platform attachment point.
  [[nodiscard]] double loopClosureError() const;
  /// Projection onto the closed-chain manifold in the mass metric of the whole system
  /// (platform and legs together; engine/loop_closure.hpp explains why this metric keeps
  /// the physics). kNone only measures.
  /// @throws LoopClosureError when the chain has come apart or the loops are degenerate.
  LoopProjectionReport projectLoops(LoopProjection mode);
  /// The generic loop closure of the six spherical platform joints.
  [[nodiscard]] LoopClosure& loops() { return *loops_; }
  /// NOT PHYSICAL, kept only to measure what it does (docs/stewart.md): each leg's joints
  /// re-solved from the platform pose and its rates overwritten from the platform twist,
  /// with no reaction on the platform. This injects momentum every step and changes the
  /// trajectory the motion converges to as dt shrinks.
  /// @return the loop-closure error [m] before the projection.
  double projectLegsKinematically();
  /// Adds leg forces [N] (positive extends the leg) for the next step.
  void addLegForces(const control::StewartVector6& tau);
  /// Puts the chain at task pose q with task rates qdot (legs consistent by inverse
  /// kinematics; Bullet joint rates from the leg Jacobians).
  /// @throws ModelError as the constructor (leg limits as set in the options).
  void setTaskState(const control::StewartVector6& q, const control::StewartVector6& qdot);

  /// Leg `i` (0-based) and the platform as multibodies.
  [[nodiscard]] MultiBody& leg(int i) { return legs_.at(static_cast<std::size_t>(i)); }
  [[nodiscard]] MultiBody& platform() { return platform_; }
  /// Visual geometry of base, legs and platform, placed in world, for the renderer.
  void appendPlacedVisuals(std::vector<PlacedGeometry>& out) const;

 private:
  // Puts leg i's joints where its tip reaches p_WT and moves with velocity v_WT.
  void setLegTip(int i, const Eigen::Vector3d& p_WT, const Eigen::Vector3d& v_WT);

  control::StewartGeometry geometry_;
  struct SdfParts;
  StewartModel(const control::StewartGeometry& geometry, World& world, const StewartModelOptions& options,
               SdfParts parts);
  void finishConstruction(World& world, const StewartModelOptions& options);

  std::array<Eigen::Matrix3d, 6> R_W_leg0_;  // leg frame at zero joint angles, columns a1, a2, u0
  std::shared_ptr<Mechanism> mechanism_;     // the generic build, when read from SDFormat
  control::StewartVector6 prismatic_offset_ = control::StewartVector6::Zero();  // L = joint position + offset
  std::vector<MultiBody> legs_;
  MultiBody platform_;
  std::shared_ptr<LoopClosure> loops_;  // shared with the world's direct solve (solver "direct")
  std::vector<Geometry> base_visuals_;
  bool enforce_leg_limits_ = true;
};

}  // namespace fbsim::engine
