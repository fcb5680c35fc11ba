#pragma once
// engine::MultiBody: a handle on a btMultiBody owned by a World, with the names and
// frames the rest of the project speaks in. Joint coordinates q are the movable 1-DOF
// joints (revolute, prismatic) in tree order; Bullet places each link's frame at its
// centre of mass along its principal axes (frame C), while models speak of the link frame
// L of their description (URDF): X_CL maps one to the other.

#include "engine/geometry.hpp"
#include "engine/urdf_model.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <vector>

#include <LinearMath/btAlignedObjectArray.h>
#include <LinearMath/btQuaternion.h>
#include <LinearMath/btVector3.h>

class btMultiBody;

namespace fbsim::engine {

class World;

/// Recomputes the cached link and collider world transforms of `body` from its base pose
/// and joint positions (after they were set by hand; Bullet's step refreshes the link
/// transforms itself, unless its world has kinematics on demand,
/// World::setStepKinematicsOnDemand). `world_to_local` and `local_origin` are Bullet's
/// scratch arrays (reused, no allocation once sized).
void refreshWorldTransforms(btMultiBody& body, btAlignedObjectArray<btQuaternion>& world_to_local,
                            btAlignedObjectArray<btVector3>& local_origin);

/// The links' cached world transforms only, as btMultiBody::forwardKinematics sets them
/// (the same bits). Unlike it, this leaves alone the body's parent-to-link rotation
/// matrices, which Bullet's articulated-body pass writes and its unit-impulse response
/// (calcAccelerationDeltasMultiDof) reads. `world_to_local` and `local_origin` are left
/// holding the walk (entry 0 the base, link l at l + 1).
void refreshLinkTransforms(btMultiBody& body, btAlignedObjectArray<btQuaternion>& world_to_local,
                           btAlignedObjectArray<btVector3>& local_origin);

/// A point fixed on `link` (-1: the base), given in the link's COM frame, in world: the
/// walk of btMultiBody::localPosToWorld down the chain through the links' cached
/// parent-to-link rotations and offsets, with the same arithmetic (the same bits),
/// compiled here instead of called in Bullet's library.
/// @pre -1 <= link < body.getNumLinks().
btVector3 linkPointToWorld(const btMultiBody& body, int link, const btVector3& p);

/// btMultiBody::setJointPos of a 1-DOF joint with the same arithmetic, compiled here: the
/// joint position and its link's cached parent-to-link rotation and offset.
void setJointPosition(btMultiBody& body, int link, double q);

struct LinkInfo {
  std::string name;
  int bt_link = -1;                                          ///< Bullet link index, -1 for the base
  Eigen::Isometry3d X_CL = Eigen::Isometry3d::Identity();    ///< link frame L in Bullet's COM frame C
  double mass = 0.0;                                         ///< [kg]
  std::vector<Geometry> visuals;                             ///< in L
};

class MultiBody {
 public:
  /// `links[k]` describes Bullet link k - 1 (links[0] is the base); `dof_links[i]` is
  /// the Bullet link whose single joint coordinate is q(i).
  MultiBody(btMultiBody* body, std::vector<LinkInfo> links, std::vector<std::string> joint_names,
            std::vector<int> dof_links);

  [[nodiscard]] btMultiBody& bullet() { return *body_; }
  [[nodiscard]] const btMultiBody& bullet() const { return *body_; }
  [[nodiscard]] int numDofs() const { return static_cast<int>(dof_links_.size()); }
  [[nodiscard]] const std::vector<std::string>& jointNames() const { return joint_names_; }
  [[nodiscard]] const std::vector<LinkInfo>& links() const { return links_; }
  /// Bullet link index (-1 for the base) of the link called `name`. @throws ModelError.
  [[nodiscard]] int btLinkOf(const std::string& name) const;
  /// Bullet link index driven by q(i).
  [[nodiscard]] int dofLink(int i) const { return dof_links_.at(static_cast<std::size_t>(i)); }

  /// Joint positions q [rad or m] and rates q' of the movable joints.
  [[nodiscard]] Eigen::VectorXd q() const;
  [[nodiscard]] Eigen::VectorXd qdot() const;
  /// q() and qdot() into q and qdot (resized if needed; no allocation when sized).
  void readState(Eigen::VectorXd& q, Eigen::VectorXd& qdot) const;
  /// Sets q and q' and updates the cached link transforms.
  /// @throws std::invalid_argument on a size mismatch or non-finite values.
  void setState(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot);
  /// refreshWorldTransforms with this body's scratch arrays.
  void refreshWorldTransforms();
  /// Adds generalized efforts (N m or N) to the movable joints for the next step
  /// (Bullet clears them after every step). @throws std::invalid_argument on size.
  void addJointEfforts(const Eigen::VectorXd& tau);

  /// Pose of Bullet's COM frame of link `bt_link` (-1: base) in world, from the
  /// current joint positions.
  [[nodiscard]] Eigen::Isometry3d comPose(int bt_link) const;
  /// Pose of the model's link frame L of link `bt_link` in world.
  [[nodiscard]] Eigen::Isometry3d linkPose(int bt_link) const {
    return comPose(bt_link) * links_.at(static_cast<std::size_t>(bt_link + 1)).X_CL;
  }
  /// Appends every visual geometry, placed in world, for the renderer.
  void appendPlacedVisuals(std::vector<PlacedGeometry>& out) const;

 private:
  btMultiBody* body_;
  // Scratch for Bullet's kinematics updates (kept to avoid allocating per call).
  btAlignedObjectArray<btQuaternion> scratch_world_to_local_;
  btAlignedObjectArray<btVector3> scratch_local_origin_;
  std::vector<LinkInfo> links_;
  std::vector<std::string> joint_names_;
  std::vector<int> dof_links_;
};

struct BuildOptions {
  bool fixed_base = true;
  Eigen::Isometry3d X_W_root = Eigen::Isometry3d::Identity();  ///< root link frame in world
  bool island_colliders = false;  ///< give every link an island collider (needed by constraints)
};

/// Builds the URDF model as a btMultiBody inside `world`: the inertial block of each
/// link is diagonalised (principal axes) for Bullet, joint origins and axes are carried
/// into Bullet's COM frames. The world owns the Bullet objects.
/// @throws ModelError when the model does not fit the options (e.g. a floating base
///   without a root inertial).
MultiBody buildMultiBody(const UrdfModel& model, World& world, const BuildOptions& options = {});

/// Principal axes of a symmetric inertia: R_IC (columns = axes, det +1) and the moments,
/// so that I_I = R_IC diag(moments) R_IC^T.
void principalAxes(const Eigen::Matrix3d& I_I, Eigen::Matrix3d& R_IC, Eigen::Vector3d& moments);

}  // namespace fbsim::engine
