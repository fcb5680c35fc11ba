#pragma once
// URDF parsing into a plain, validated description (no Bullet here): links with their
// full inertial block and geometry, joints with their frames and axes, ordered so that
// every parent comes before its children. engine/multibody.hpp builds Bullet from it.

#include "engine/geometry.hpp"

#include <Eigen/Geometry>

#include <filesystem>
#include <optional>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace fbsim::engine {

struct UrdfInertial {
  double mass = 0.0;                                        ///< [kg], > 0
  Eigen::Isometry3d X_LI = Eigen::Isometry3d::Identity();   ///< inertial frame I in link frame L
  Eigen::Matrix3d I_I = Eigen::Matrix3d::Zero();            ///< inertia about the COM, in I [kg m^2]
};

struct UrdfLink {
  std::string name;
  std::optional<UrdfInertial> inertial;  ///< required for every link but a fixed-base root
  std::vector<Geometry> visuals;
  std::vector<Geometry> collisions;
};

enum class JointType { kRevolute, kContinuous, kPrismatic, kFixed };

struct UrdfJoint {
  std::string name;
  JointType type = JointType::kFixed;
  int parent = -1;  ///< index into UrdfModel::links
  int child = -1;   ///< index into UrdfModel::links
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();  ///< joint frame J (= child link frame at q = 0) in parent link frame P
  Eigen::Vector3d axis_J = Eigen::Vector3d::UnitX();       ///< unit axis in J (unused for fixed joints)
  double lower = 0.0, upper = 0.0;   ///< position limits [rad or m] (revolute, prismatic)
  double effort = 0.0;               ///< effort limit [N m or N]; 0 = not given
  double velocity = 0.0;             ///< velocity limit; 0 = not given
  double damping = 0.0, friction = 0.0;  ///< from <dynamics>, recorded but not applied
  [[nodiscard]] bool movable() const { return type != JointType::kFixed; }
};

struct UrdfModel {
  std::string name;
  std::string source;             ///< file path or label used in error messages
  std::vector<UrdfLink> links;    ///< links[0] is the root; parents precede children
  std::vector<UrdfJoint> joints;  ///< joints[k].child == k + 1 (one joint per non-root link)

  /// Index of the link called `name`. @throws ModelError when there is none.
  [[nodiscard]] int linkIndex(const std::string& link_name) const;
  /// Index of the joint called `name`. @throws ModelError when there is none.
  [[nodiscard]] int jointIndex(const std::string& joint_name) const;
  /// Names of the movable joints in order (the order of q in the built multibody).
  [[nodiscard]] std::vector<std::string> movableJointNames() const;
};

/// Largest URDF read [bytes]; the project's models are a few kB, large robots' a few MB.
inline constexpr std::size_t kMaxUrdfBytes = 16u << 20;  // 16 MiB
/// Deepest XML element nesting accepted in a URDF (robot/link/visual/geometry/mesh is 5;
/// TinyXML recurses once per level, and 100k levels overflow the stack).
inline constexpr int kMaxUrdfXmlDepth = 64;

struct UrdfParseOptions {
  /// A fixed-base model's root link never moves, so it may have no <inertial>.
  bool fixed_base = true;
  /// Check that every mesh file named by a visual or collision element exists.
  bool require_meshes = true;
};

/// Parses and validates a URDF file. Relative mesh paths are resolved against the
/// file's directory; "package://NAME/rest" is resolved as <assets>/rest where the
/// assets folder is the nearest parent folder called "assets".
/// @throws ModelError naming the file (and the link or joint) and the problem: a folder or
///   a file larger than kMaxUrdfBytes, XML syntax errors or elements nested deeper than
///   kMaxUrdfXmlDepth, any value urdfdom cannot read (a mass of "nan", a box size of
///   "inf", "1e400"), links or joints that do not exist, unknown joint types, a missing
///   <inertial>, non-positive or non-finite mass, an inertia that is not finite, not
///   symmetric positive definite or violates the triangle inequality, a non-finite origin
///   (link inertial, visual, collision, joint), a zero or non-finite joint axis,
///   non-finite limits, lower above upper, negative effort or velocity limits, a
///   non-finite or non-positive geometry size, a non-finite or zero mesh scale, a mesh
///   file that is missing, more than one root.
UrdfModel parseUrdfFile(const std::filesystem::path& path, const UrdfParseOptions& options = {});

/// As parseUrdfFile, from a string; `source` names it in errors, `base_dir` resolves meshes.
UrdfModel parseUrdfString(const std::string& xml, const std::string& source,
                          const std::filesystem::path& base_dir, const UrdfParseOptions& options = {});

}  // namespace fbsim::engine
