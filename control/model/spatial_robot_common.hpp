#pragma once
// Shared pieces of the spatial parallel robots of the model layer (control/model/delta_robot.hpp,
// control/model/rotary_hexapod.hpp): their error types, SDFormat's roll-pitch-yaw convention
// (control/model/orientation.hpp) and the map between a robot's natural actuated
// coordinates and the joint positions of its SDFormat file (docs/robots_spatial.md,
// docs/sdf_models.md). Eigen only.

#include "control/model/orientation.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <stdexcept>
#include <string>

namespace fbsim::control {

/// A parameter struct field is missing, not finite or physically invalid. The message is
/// "<robot> parameters: field '<field>': <problem>".
class SpatialRobotParameterError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Inverse or forward kinematics has no solution (a pose outside the workspace, crank or
/// arm angles that do not assemble). The message names the arm / leg.
class SpatialRobotUnreachableError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A velocity map was asked for at (or numerically at) a Type I or Type II singularity.
class SpatialRobotSingularityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An iterative solver (the rotary hexapod's forward kinematics) did not converge.
class SpatialRobotConvergenceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "<robot> parameters: field '<field>': <problem>" as a SpatialRobotParameterError.
[[noreturn]] inline void throwSpatialRobotParameterError(const std::string& robot, const std::string& field,
                                                         const std::string& problem) {
  throw SpatialRobotParameterError(robot + " parameters: field '" + field + "': " + problem);
}

/// The map between a robot's natural actuated coordinates and the positions of the
/// actuated joints of its SDFormat file (whose drawn configuration is the zero of every
/// joint): natural_i = offset_i + sign_i * q_sdf_i. offset is the natural value in the
/// drawn configuration, sign is +1 or -1 (the SDF joint axis along or against the natural
/// coordinate's positive sense).
template <int N>
struct ActuatedJointMap {
  std::array<std::string, N> sdf_joint;  ///< the actuated joints' names in the SDF file, in natural order
  Eigen::Matrix<double, N, 1> offset = Eigen::Matrix<double, N, 1>::Zero();  ///< [rad] natural value at q_sdf = 0
  Eigen::Matrix<double, N, 1> sign = Eigen::Matrix<double, N, 1>::Ones();    ///< +1 or -1

  /// Natural coordinates from SDF joint positions.
  [[nodiscard]] Eigen::Matrix<double, N, 1> naturalFromSdf(const Eigen::Matrix<double, N, 1>& q_sdf) const {
    const Eigen::Matrix<double, N, 1> n = offset + sign.cwiseProduct(q_sdf);
    return n;
  }
  /// SDF joint positions from natural coordinates (sign is +-1, its own inverse).
  [[nodiscard]] Eigen::Matrix<double, N, 1> sdfFromNatural(const Eigen::Matrix<double, N, 1>& natural) const {
    const Eigen::Matrix<double, N, 1> q = sign.cwiseProduct(natural - offset);
    return q;
  }
  /// Rates: d(natural)/dt = sign .* d(q_sdf)/dt (and the same map back).
  [[nodiscard]] Eigen::Matrix<double, N, 1> naturalRateFromSdf(const Eigen::Matrix<double, N, 1>& qdot_sdf) const {
    const Eigen::Matrix<double, N, 1> n = sign.cwiseProduct(qdot_sdf);
    return n;
  }
  /// A forward Jacobian (task velocity = J natural rates, e.g. deltaForwardJacobian) as the
  /// Jacobian of the task velocity in the SDF joint rates: J diag(sign).
  template <int M>
  [[nodiscard]] Eigen::Matrix<double, M, N> forwardJacobianInSdfRates(const Eigen::Matrix<double, M, N>& J) const {
    const Eigen::Matrix<double, M, N> Js = J * sign.asDiagonal();
    return Js;
  }
  /// An inverse Jacobian (natural rates = K task velocity) as SDF joint rates = diag(sign) K.
  template <int M>
  [[nodiscard]] Eigen::Matrix<double, N, M> inverseJacobianInSdfRates(const Eigen::Matrix<double, N, M>& K) const {
    const Eigen::Matrix<double, N, M> Ks = sign.asDiagonal() * K;
    return Ks;
  }
};

/// The position of one joint of an SDF file's spanning tree in some configuration, in
/// SDFormat's terms (docs/sdf_models.md): for a revolute `angles[0]` is its angle; for a
/// universal `angles` = [q_axis, q_axis2], the child's orientation relative to the parent being
/// R(axis, q_axis) R(axis2, q_axis2) times the drawn one (a revolute about `<axis>` on the
/// parent side, then one about `<axis2>` on the child side, axes as drawn); for a ball
/// `rotation` = R_parent^T R_child R_drawn^T with R_drawn the drawn relative orientation (the
/// identity in the spatial robots' files, whose link frames all have the model's axes).
struct SdfJointPosition {
  std::string name;
  std::string type;                                           ///< "revolute", "universal" or "ball"
  Eigen::Vector2d angles = Eigen::Vector2d::Zero();           ///< [rad]
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();     ///< ball only
};

/// The two axes of a universal joint as an SDF file writes them (model frame, drawn configuration).
struct UniversalAxes {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   ///< <axis>, parent side
  Eigen::Vector3d axis2 = Eigen::Vector3d::UnitY();  ///< <axis2>, child side
};

/// The two angles of a universal joint that turn a rod: the total rotation psi about a1 and the
/// angle q2 about a2 with R(a1, psi) R(a2, q2) d0 = d, for unit a1 and d0, d, and unit a2
/// perpendicular to a1 and to d0 (the universals of the spatial robots' files). Of the two
/// solutions the one with |q2| <= pi/2, the one reached continuously from the drawn
/// configuration (q2 = 0) as long as d stays off a1 (the joint's gimbal lock).
inline Eigen::Vector2d universalAnglesTurning(const Eigen::Vector3d& a1, const Eigen::Vector3d& a2,
                                              const Eigen::Vector3d& d0, const Eigen::Vector3d& d) {
  // R(a2, q2) d0 = cos q2 d0 + sin q2 (a2 x d0) must have the a1-component of d (a rotation
  // about a1 keeps it): A cos q2 + B sin q2 = C with hypot(A, B) = 1 (a1 lies in the plane
  // spanned by d0 and a2 x d0).
  const Eigen::Vector3d b = a2.cross(d0);
  const double A = a1.dot(d0), B = a1.dot(b), C = a1.dot(d);
  const double phi = std::atan2(B, A);
  const double half = std::acos(std::clamp(C / std::hypot(A, B), -1.0, 1.0));
  const double wrap_a = std::remainder(phi - half, 2.0 * std::numbers::pi);
  const double wrap_b = std::remainder(phi + half, 2.0 * std::numbers::pi);
  const double q2 = std::abs(wrap_a) <= std::abs(wrap_b) ? wrap_a : wrap_b;
  const Eigen::Vector3d w = std::cos(q2) * d0 + std::sin(q2) * b;
  const double psi = std::atan2(a1.dot(w.cross(d)), w.dot(d) - a1.dot(w) * a1.dot(d));
  return {psi, q2};
}

}  // namespace fbsim::control
