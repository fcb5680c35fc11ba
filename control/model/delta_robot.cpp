#include "control/model/delta_robot.hpp"

#include "control/model/leg_velocity_map.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace fbsim::control {
namespace {

constexpr const char* kRobot = "delta";

std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

std::string vec3(const Eigen::Vector3d& v) { return "[" + num(v[0]) + ", " + num(v[1]) + ", " + num(v[2]) + "]"; }

void checkArm(int arm, const char* who) {
  if (arm < 0 || arm > 2)
    throw std::invalid_argument(std::string(who) + ": arm index " + std::to_string(arm) + " is not 0, 1 or 2");
}

void requirePositive(double v, const char* field) {
  if (!std::isfinite(v) || !(v > 0.0)) throwSpatialRobotParameterError(kRobot, field, "must be finite and > 0 (got " + num(v) + ")");
}

}  // namespace

void validateDeltaParameters(const DeltaParameters& p) {
  requirePositive(p.base_radius, "base_radius");
  requirePositive(p.platform_radius, "platform_radius");
  requirePositive(p.upper_arm_length, "upper_arm_length");
  requirePositive(p.rod_length, "rod_length");
  requirePositive(p.rod_spacing, "rod_spacing");
  requirePositive(p.base_mass, "base_mass");
  requirePositive(p.upper_arm_mass, "upper_arm_mass");
  requirePositive(p.upper_arm_radius, "upper_arm_radius");
  requirePositive(p.rod_mass, "rod_mass");
  requirePositive(p.rod_radius, "rod_radius");
  requirePositive(p.platform_mass, "platform_mass");
  requirePositive(p.platform_thickness, "platform_thickness");
  if (!(p.platform_radius < p.base_radius))
    throwSpatialRobotParameterError(kRobot, "platform_radius",
                                    "must be < base_radius = " + num(p.base_radius) + " (got " + num(p.platform_radius) +
                                        "): the sphere centres c_i would not surround the platform");
  if (!(p.rod_length > p.upper_arm_length))
    throwSpatialRobotParameterError(kRobot, "rod_length",
                                    "must be > upper_arm_length = " + num(p.upper_arm_length) + " (got " +
                                        num(p.rod_length) + ")");
  if (!(p.rod_spacing > 2.0 * p.rod_radius))
    throwSpatialRobotParameterError(kRobot, "rod_spacing",
                                    "must be > 2 rod_radius = " + num(2.0 * p.rod_radius) + " (got " +
                                        num(p.rod_spacing) + "): the two rods of a parallelogram would overlap");
  if (!p.home_position.allFinite())
    throwSpatialRobotParameterError(kRobot, "home_position", "is not finite (" + vec3(p.home_position) + ")");
  Eigen::Vector3d theta = Eigen::Vector3d::Zero();
  try {
    theta = deltaInverseKinematics(p, p.home_position, DeltaElbowBranch::kOut);
  } catch (const SpatialRobotUnreachableError& e) {
    throwSpatialRobotParameterError(kRobot, "home_position", std::string("is not reachable: ") + e.what());
  }
  const DeltaSingularityMeasures m = deltaSingularityMeasures(p, p.home_position, theta);
  if (!(m.type1 >= 0.05) || !(m.type2 >= 0.05))
    throwSpatialRobotParameterError(kRobot, "home_position",
                                    vec3(p.home_position) + " is too close to a singularity (type I measure " +
                                        num(m.type1) + ", type II " + num(m.type2) + ", both must be >= 0.05)");
}

Eigen::Vector3d deltaRadialDirection(int arm) {
  checkArm(arm, "deltaRadialDirection");
  const double phi = arm * 2.0 * std::numbers::pi / 3.0;
  return {std::cos(phi), std::sin(phi), 0.0};
}

Eigen::Vector3d deltaTangentialDirection(int arm) {
  checkArm(arm, "deltaTangentialDirection");
  const double phi = arm * 2.0 * std::numbers::pi / 3.0;
  return {-std::sin(phi), std::cos(phi), 0.0};
}

Eigen::Vector3d deltaShoulderPoint(const DeltaParameters& p, int arm) {
  const Eigen::Vector3d A = p.base_radius * deltaRadialDirection(arm);
  return A;
}

Eigen::Vector3d deltaElbowPoint(const DeltaParameters& p, int arm, double theta) {
  const Eigen::Vector3d E = deltaShoulderPoint(p, arm) + p.upper_arm_length * (std::cos(theta) * deltaRadialDirection(arm) -
                                                                                std::sin(theta) * Eigen::Vector3d::UnitZ());
  return E;
}

Eigen::Vector3d deltaElbowVelocity(const DeltaParameters& p, int arm, double theta) {
  const Eigen::Vector3d dE = -p.upper_arm_length * (std::sin(theta) * deltaRadialDirection(arm) +
                                                    std::cos(theta) * Eigen::Vector3d::UnitZ());
  return dE;
}

Eigen::Vector3d deltaPlatformAttachment(const DeltaParameters& p, int arm, const Eigen::Vector3d& x) {
  const Eigen::Vector3d Q = x + p.platform_radius * deltaRadialDirection(arm);
  return Q;
}

double deltaArmInverseKinematics(const DeltaParameters& p, int arm, const Eigen::Vector3d& x, DeltaElbowBranch branch) {
  checkArm(arm, "deltaArmInverseKinematics");
  if (!x.allFinite()) throw SpatialRobotUnreachableError("deltaInverseKinematics: x = " + vec3(x) + " is not finite");
  const double La = p.upper_arm_length;
  // Arm-local coordinates of the rod pair's platform end relative to the shoulder point:
  // a radial, y tangential, z vertical. Loop: (a - La c)^2 + y^2 + (z + La s)^2 = Lb^2,
  // i.e. E c + F s + G = 0.
  const Eigen::Vector3d q = deltaPlatformAttachment(p, arm, x) - deltaShoulderPoint(p, arm);
  const double a = q.dot(deltaRadialDirection(arm));
  const double y = q.dot(deltaTangentialDirection(arm));
  const double z = q[2];
  const double E = -2.0 * a * La;
  const double F = 2.0 * z * La;
  const double G = a * a + y * y + z * z + La * La - p.rod_length * p.rod_length;
  const double D = E * E + F * F - G * G;
  if (!(D >= 0.0))
    throw SpatialRobotUnreachableError("deltaInverseKinematics: x = " + vec3(x) + " is outside the workspace of arm " +
                                       std::to_string(arm + 1) + " (discriminant E^2 + F^2 - G^2 = " + num(D) + " < 0)");
  const double sqrtD = std::sqrt(D);
  // t = tan(theta / 2) solves (G - E) t^2 + 2 F t + (G + E) = 0, roots (-F -+ sqrtD) / (G - E).
  // Elbow-out is the root with -sqrtD: it is theta = atan2(F, E) + acos(-G / sqrt(E^2 + F^2))
  // (docs/robots_spatial.md). Each root is taken from whichever of its two equal forms,
  // (-F + sigma sqrtD) / (G - E) = (G + E) / (-F - sigma sqrtD), does not cancel.
  const double sigma = branch == DeltaElbowBranch::kOut ? -1.0 : 1.0;
  const double t = (sigma * F <= 0.0) ? (-F + sigma * sqrtD) / (G - E) : (G + E) / (-F - sigma * sqrtD);
  const double theta = 2.0 * std::atan(t);
  if (!std::isfinite(theta))
    throw SpatialRobotUnreachableError("deltaInverseKinematics: arm " + std::to_string(arm + 1) +
                                       " has no defined angle at x = " + vec3(x));
  return theta;
}

Eigen::Vector3d deltaInverseKinematics(const DeltaParameters& p, const Eigen::Vector3d& x, DeltaElbowBranch branch) {
  Eigen::Vector3d theta;
  for (int i = 0; i < 3; ++i) theta[i] = deltaArmInverseKinematics(p, i, x, branch);
  return theta;
}

Eigen::Vector3d deltaForwardKinematics(const DeltaParameters& p, const Eigen::Vector3d& theta, DeltaAssemblyMode mode) {
  if (!theta.allFinite()) throw std::invalid_argument("deltaForwardKinematics: theta = " + vec3(theta) + " is not finite");
  Eigen::Vector3d c[3];
  for (int i = 0; i < 3; ++i) c[i] = deltaElbowPoint(p, i, theta[i]) - p.platform_radius * deltaRadialDirection(i);
  // Trilateration in the frame ex, ey (plane of the centres), ez = ex x ey = n / |n|.
  const Eigen::Vector3d d01 = c[1] - c[0];
  const Eigen::Vector3d d02 = c[2] - c[0];
  const double d = d01.norm();
  const Eigen::Vector3d n = d01.cross(d02);
  const double scale = d02.norm() * d;
  if (!(d > 0.0) || !(n.norm() > 1e-12 * scale))
    throw SpatialRobotUnreachableError("deltaForwardKinematics: the sphere centres are collinear at theta = " + vec3(theta));
  const Eigen::Vector3d ex = d01 / d;
  const double ix = ex.dot(d02);
  const Eigen::Vector3d ey_raw = d02 - ix * ex;
  const double j = ey_raw.norm();
  const Eigen::Vector3d ey = ey_raw / j;
  const Eigen::Vector3d ez = ex.cross(ey);
  // Equal radii: |P - c0| = |P - c1| = |P - c2| = Lb.
  const double xl = 0.5 * d;
  const double yl = (ix * ix + j * j - 2.0 * ix * xl) / (2.0 * j);
  const double h2 = p.rod_length * p.rod_length - xl * xl - yl * yl;
  if (!(h2 >= 0.0))
    throw SpatialRobotUnreachableError("deltaForwardKinematics: theta = " + vec3(theta) +
                                       " does not assemble (the three rod spheres do not meet: height^2 = " + num(h2) +
                                       " m^2 < 0)");
  const double h = std::sqrt(h2);
  const double side = mode == DeltaAssemblyMode::kBelow ? -1.0 : 1.0;
  const Eigen::Vector3d x = c[0] + xl * ex + yl * ey + side * h * ez;
  return x;
}

Eigen::Vector3d deltaLoopResiduals(const DeltaParameters& p, const Eigen::Vector3d& x, const Eigen::Vector3d& theta) {
  Eigen::Vector3d r;
  for (int i = 0; i < 3; ++i) r[i] = (deltaPlatformAttachment(p, i, x) - deltaElbowPoint(p, i, theta[i])).norm() - p.rod_length;
  return r;
}

DeltaVelocityJacobians deltaVelocityJacobians(const DeltaParameters& p, const Eigen::Vector3d& x,
                                              const Eigen::Vector3d& theta) {
  DeltaVelocityJacobians J;
  for (int i = 0; i < 3; ++i) {
    // d/dt |s_i|^2 = 0 with s_i = x + r e_r,i - E_i(theta_i): s_i . xdot = s_i . dE_i/dtheta thetadot_i.
    const Eigen::Vector3d s = deltaPlatformAttachment(p, i, x) - deltaElbowPoint(p, i, theta[i]);
    J.A.row(i) = s.transpose();
    J.B(i, i) = s.dot(deltaElbowVelocity(p, i, theta[i]));
  }
  return J;
}

DeltaSingularityMeasures deltaSingularityMeasures(const DeltaParameters& p, const Eigen::Vector3d& x,
                                                  const Eigen::Vector3d& theta) {
  DeltaSingularityMeasures m;
  m.type1 = 1.0;
  Eigen::Matrix3d U;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d s = deltaPlatformAttachment(p, i, x) - deltaElbowPoint(p, i, theta[i]);
    const Eigen::Vector3d dE = deltaElbowVelocity(p, i, theta[i]);
    const double v = std::abs(s.dot(dE)) / (s.norm() * dE.norm());
    if (v < m.type1) {
      m.type1 = v;
      m.type1_arm = i;
    }
    U.row(i) = s.transpose() / s.norm();
  }
  m.type2 = inverseConditionNumber<3>(U);
  return m;
}

Eigen::Matrix3d deltaForwardJacobian(const DeltaParameters& p, const Eigen::Vector3d& x, const Eigen::Vector3d& theta,
                                     double min_type2) {
  const DeltaSingularityMeasures m = deltaSingularityMeasures(p, x, theta);
  if (!(m.type2 >= min_type2))
    throw SpatialRobotSingularityError("deltaForwardJacobian: Type II singularity at x = " + vec3(x) + ", theta = " +
                                       vec3(theta) + " (measure " + num(m.type2) + " < " + num(min_type2) + ")");
  const DeltaVelocityJacobians J = deltaVelocityJacobians(p, x, theta);
  return forwardFromLegRows<3>(J.A, J.B);
}

Eigen::Matrix3d deltaInverseJacobian(const DeltaParameters& p, const Eigen::Vector3d& x, const Eigen::Vector3d& theta,
                                     double min_type1) {
  const DeltaSingularityMeasures m = deltaSingularityMeasures(p, x, theta);
  if (!(m.type1 >= min_type1))
    throw SpatialRobotSingularityError("deltaInverseJacobian: Type I singularity of arm " + std::to_string(m.type1_arm + 1) +
                                       " at x = " + vec3(x) + ", theta = " + vec3(theta) + " (measure " + num(m.type1) +
                                       " < " + num(min_type1) + ")");
  const DeltaVelocityJacobians J = deltaVelocityJacobians(p, x, theta);
  return inverseFromLegRows<3>(J.A, J.B);
}

std::string deltaShoulderJointName(int arm) {
  checkArm(arm, "deltaShoulderJointName");
  return "shoulder_" + std::to_string(arm + 1);
}

ActuatedJointMap<3> deltaActuatedJointMap(const DeltaParameters& p) {
  validateDeltaParameters(p);
  ActuatedJointMap<3> map;
  for (int i = 0; i < 3; ++i) map.sdf_joint[static_cast<std::size_t>(i)] = deltaShoulderJointName(i);
  map.offset = deltaInverseKinematics(p, p.home_position, DeltaElbowBranch::kOut);
  map.sign = Eigen::Vector3d::Ones();
  return map;
}

Eigen::Vector3d deltaTaskFromSdfJoints(const DeltaParameters& p, const Eigen::Vector3d& q_sdf) {
  const ActuatedJointMap<3> map = deltaActuatedJointMap(p);
  const Eigen::Vector3d theta = map.naturalFromSdf(q_sdf);
  return deltaForwardKinematics(p, theta, DeltaAssemblyMode::kBelow);
}

UniversalAxes deltaElbowUniversalAxes(const DeltaParameters& p, int arm) {
  const Eigen::Vector3d theta0 = deltaInverseKinematics(p, p.home_position, DeltaElbowBranch::kOut);
  const Eigen::Vector3d s0 = deltaPlatformAttachment(p, arm, p.home_position) - deltaElbowPoint(p, arm, theta0[arm]);
  UniversalAxes ax;
  ax.axis = deltaTangentialDirection(arm);
  ax.axis2 = ax.axis.cross(s0.normalized()).normalized();
  return ax;
}

std::vector<SdfJointPosition> deltaSdfTreeJointPositions(const DeltaParameters& p, const Eigen::Vector3d& x,
                                                         const Eigen::Vector3d& theta) {
  const ActuatedJointMap<3> map = deltaActuatedJointMap(p);
  const Eigen::Vector3d q_sdf = map.sdfFromNatural(theta);
  std::vector<SdfJointPosition> out;
  for (int i = 0; i < 3; ++i) {
    SdfJointPosition j;
    j.name = map.sdf_joint[static_cast<std::size_t>(i)];
    j.type = "revolute";
    j.angles[0] = q_sdf[i];
    out.push_back(j);
  }
  Eigen::Matrix3d R_rod_1a = Eigen::Matrix3d::Identity();
  for (int i = 0; i < 3; ++i) {
    const UniversalAxes ax = deltaElbowUniversalAxes(p, i);
    const Eigen::Vector3d s0 =
        deltaPlatformAttachment(p, i, p.home_position) - deltaElbowPoint(p, i, map.offset[i]);
    const Eigen::Vector3d s = deltaPlatformAttachment(p, i, x) - deltaElbowPoint(p, i, theta[i]);
    // The rod turns by R(e_t, psi) R(axis2, q2) from the drawn configuration; the upper arm
    // already turned by the shoulder's q_sdf about the same e_t.
    const Eigen::Vector2d a = universalAnglesTurning(ax.axis, ax.axis2, s0.normalized(), s.normalized());
    const double q1 = std::remainder(a[0] - q_sdf[i], 2.0 * std::numbers::pi);  // both axes are e_t as written
    for (const char* side : {"_a", "_b"}) {
      SdfJointPosition j;
      j.name = "elbow_" + std::to_string(i + 1) + side;
      j.type = "universal";
      j.angles = Eigen::Vector2d(q1, a[1]);
      out.push_back(j);
    }
    if (i == 0)
      R_rod_1a = (Eigen::AngleAxisd(a[0], ax.axis) * Eigen::AngleAxisd(a[1], ax.axis2)).toRotationMatrix();
  }
  SdfJointPosition ball;
  ball.name = "wrist_1_a";
  ball.type = "ball";
  ball.rotation = R_rod_1a.transpose();  // R_rod^T R_platform with R_platform = I (the platform translates)
  out.push_back(ball);
  return out;
}

}  // namespace fbsim::control
