#pragma once
// Roll-pitch-yaw, the orientation convention of SDFormat and URDF, in one place for the
// model layer, the engine and the tools: R = Rz(yaw) Ry(pitch) Rx(roll),
// rpy = [roll, pitch, yaw]. Eigen only.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>

namespace fbsim::control {

/// R = Rz(yaw) Ry(pitch) Rx(roll) of rpy = [roll, pitch, yaw].
inline Eigen::Matrix3d rotationFromRpy(const Eigen::Vector3d& rpy) {
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  return R;
}

/// The inverse of rotationFromRpy with pitch in [-pi/2, pi/2] and roll, yaw in [-pi, pi]
/// (unique away from pitch = +-pi/2, where only roll - yaw or roll + yaw is defined). Pitch
/// from atan2 rather than asin(-R(2,0)): accurate to rounding near +-pi/2 as well.
inline Eigen::Vector3d rpyFromRotation(const Eigen::Matrix3d& R) {
  const double pitch = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

/// E(rpy) with omega_W = E * d(rpy)/dt for R = Rz(yaw) Ry(pitch) Rx(roll):
/// E = [Rz(yaw) Ry(pitch) e_x, Rz(yaw) e_y, e_z]; det E = cos(pitch).
inline Eigen::Matrix3d rpyRateToAngularVelocity(const Eigen::Vector3d& rpy) {
  const double cp = std::cos(rpy[1]), sp = std::sin(rpy[1]);  // pitch
  const double cy = std::cos(rpy[2]), sy = std::sin(rpy[2]);  // yaw
  Eigen::Matrix3d E;
  E << cy * cp, -sy, 0.0,  //
      sy * cp, cy, 0.0,    //
      -sp, 0.0, 1.0;
  return E;
}

}  // namespace fbsim::control
