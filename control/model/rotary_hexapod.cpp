#include "control/model/rotary_hexapod.hpp"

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

constexpr const char* kRobot = "rotary_hexapod";

std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

std::string vec6(const RotaryHexapodVector6& v) {
  std::string s = "[";
  for (int k = 0; k < 6; ++k) s += (k ? ", " : "") + num(v[k]);
  return s + "]";
}

void checkLeg(int leg, const char* who) {
  if (leg < 0 || leg > 5)
    throw std::invalid_argument(std::string(who) + ": leg index " + std::to_string(leg) + " is not in 0..5");
}

void requirePositive(double v, const char* field) {
  if (!std::isfinite(v) || !(v > 0.0))
    throwSpatialRobotParameterError(kRobot, field, "must be finite and > 0 (got " + num(v) + ")");
}

double wrapToPi(double a) {
  const double w = std::remainder(a, 2.0 * std::numbers::pi);  // in [-pi, pi]
  return w == -std::numbers::pi ? std::numbers::pi : w;
}

Eigen::Matrix3d rotationOf(const RotaryHexapodVector6& pose) {
  const Eigen::Vector3d rpy = pose.tail<3>();
  return rotationFromRpy(rpy);
}

// Rod vectors s_k = x + R p_k - C_k(alpha_k) (crank tip -> ball) and r_k = R p_k, columns.
void rodVectors(const RotaryHexapodParameters& p, const RotaryHexapodLayout& L, const Eigen::Vector3d& x,
                const Eigen::Matrix3d& R, const RotaryHexapodVector6& alpha, RotaryHexapodPoints& s,
                RotaryHexapodPoints& r) {
  r = R * L.platform_point;
  for (int k = 0; k < 6; ++k) s.col(k) = x + r.col(k) - rotaryHexapodCrankTip(L, p.crank_length, k, alpha[k]);
}

}  // namespace

RotaryHexapodLayout rotaryHexapodLayout(const RotaryHexapodParameters& p) {
  RotaryHexapodLayout L;
  for (int k = 0; k < 6; ++k) {
    const int j = k / 2;
    const double side = (k % 2 == 0) ? -1.0 : 1.0;
    const double third = j * 2.0 * std::numbers::pi / 3.0;
    const double beta = third + side * p.base_pair_half_angle;
    const double gamma = third + side * p.platform_pair_half_angle;
    const Eigen::Vector3d er(std::cos(beta), std::sin(beta), 0.0);
    const Eigen::Vector3d et(-std::sin(beta), std::cos(beta), 0.0);
    L.crank_centre.col(k) = p.base_radius * er;
    L.crank_axis.col(k) = side * er;
    L.crank_zero.col(k) = side * et;
    L.crank_up.col(k) = Eigen::Vector3d::UnitZ();
    L.platform_point.col(k) = p.platform_radius * Eigen::Vector3d(std::cos(gamma), std::sin(gamma), 0.0);
  }
  return L;
}

RotaryHexapodVector6 rotaryHexapodHomePose(const RotaryHexapodParameters& p) {
  RotaryHexapodVector6 q = RotaryHexapodVector6::Zero();
  q[2] = p.home_height;
  return q;
}

void validateRotaryHexapodParameters(const RotaryHexapodParameters& p) {
  requirePositive(p.base_radius, "base_radius");
  requirePositive(p.crank_length, "crank_length");
  requirePositive(p.rod_length, "rod_length");
  requirePositive(p.platform_radius, "platform_radius");
  requirePositive(p.base_mass, "base_mass");
  requirePositive(p.crank_mass, "crank_mass");
  requirePositive(p.crank_half_width, "crank_half_width");
  requirePositive(p.rod_mass, "rod_mass");
  requirePositive(p.rod_radius, "rod_radius");
  requirePositive(p.platform_mass, "platform_mass");
  requirePositive(p.platform_thickness, "platform_thickness");
  requirePositive(p.home_height, "home_height");
  const double third = std::numbers::pi / 3.0;
  if (!(p.base_pair_half_angle > 0.0 && p.base_pair_half_angle < third))
    throwSpatialRobotParameterError(kRobot, "base_pair_half_angle",
                                    "must lie in (0, pi/3) rad (got " + num(p.base_pair_half_angle) + ")");
  if (!(p.platform_pair_half_angle > 0.0 && p.platform_pair_half_angle < third))
    throwSpatialRobotParameterError(kRobot, "platform_pair_half_angle",
                                    "must lie in (0, pi/3) rad (got " + num(p.platform_pair_half_angle) + ")");
  if (!(p.rod_length > p.crank_length))
    throwSpatialRobotParameterError(kRobot, "rod_length",
                                    "must be > crank_length = " + num(p.crank_length) + " (got " + num(p.rod_length) + ")");
  const RotaryHexapodVector6 home = rotaryHexapodHomePose(p);
  RotaryHexapodVector6 alpha = RotaryHexapodVector6::Zero();
  try {
    alpha = rotaryHexapodInverseKinematics(p, home, RotaryHexapodCrankBranch::kOutward);
  } catch (const SpatialRobotUnreachableError& e) {
    throwSpatialRobotParameterError(kRobot, "home_height", "the home pose is not reachable: " + std::string(e.what()));
  }
  const RotaryHexapodSingularityMeasures m = rotaryHexapodSingularityMeasures(p, home, alpha);
  if (!(m.type1 >= 0.05) || !(m.type2 >= 0.05))
    throwSpatialRobotParameterError(kRobot, "home_height",
                                    num(p.home_height) + " m puts the home pose too close to a singularity (type I measure " +
                                        num(m.type1) + ", type II " + num(m.type2) + ", both must be >= 0.05)");
}

Eigen::Vector3d rotaryHexapodCrankTip(const RotaryHexapodLayout& L, double crank_length, int leg, double alpha) {
  checkLeg(leg, "rotaryHexapodCrankTip");
  const Eigen::Vector3d C =
      L.crank_centre.col(leg) + crank_length * (std::cos(alpha) * L.crank_zero.col(leg) + std::sin(alpha) * L.crank_up.col(leg));
  return C;
}

Eigen::Vector3d rotaryHexapodCrankTipVelocity(const RotaryHexapodLayout& L, double crank_length, int leg, double alpha) {
  checkLeg(leg, "rotaryHexapodCrankTipVelocity");
  const Eigen::Vector3d dC = crank_length * (-std::sin(alpha) * L.crank_zero.col(leg) + std::cos(alpha) * L.crank_up.col(leg));
  return dC;
}

RotaryHexapodPoints rotaryHexapodPlatformJoints(const RotaryHexapodParameters& p, const RotaryHexapodVector6& pose) {
  const RotaryHexapodLayout L = rotaryHexapodLayout(p);
  const Eigen::Vector3d x = pose.head<3>();
  const RotaryHexapodPoints T = (rotationOf(pose) * L.platform_point).colwise() + x;
  return T;
}

double rotaryHexapodLegInverseKinematics(const RotaryHexapodParameters& p, int leg, const RotaryHexapodVector6& pose,
                                         RotaryHexapodCrankBranch branch) {
  checkLeg(leg, "rotaryHexapodLegInverseKinematics");
  if (!pose.allFinite())
    throw SpatialRobotUnreachableError("rotaryHexapodInverseKinematics: pose " + vec6(pose) + " is not finite");
  const RotaryHexapodLayout L = rotaryHexapodLayout(p);
  const Eigen::Vector3d x = pose.head<3>();
  const Eigen::Vector3d T = x + rotationOf(pose) * L.platform_point.col(leg);
  // |d - l_c (cos a v + sin a w)|^2 = l_r^2  <=>  e cos a + f sin a = g.
  const Eigen::Vector3d d = T - L.crank_centre.col(leg);
  const double e = d.dot(L.crank_zero.col(leg));
  const double f = d.dot(L.crank_up.col(leg));
  const double g = (d.squaredNorm() + p.crank_length * p.crank_length - p.rod_length * p.rod_length) / (2.0 * p.crank_length);
  const double rho = std::hypot(e, f);
  if (!(std::abs(g) <= rho))
    throw SpatialRobotUnreachableError("rotaryHexapodInverseKinematics: pose " + vec6(pose) +
                                       " is outside the workspace of leg " + std::to_string(leg + 1) +
                                       " (the rod's sphere misses the crank circle: |g| = " + num(std::abs(g)) +
                                       " m > hypot(e, f) = " + num(rho) + " m)");
  const double phi = std::atan2(f, e);
  const double half = std::acos(g / rho);
  return wrapToPi(branch == RotaryHexapodCrankBranch::kOutward ? phi - half : phi + half);
}

RotaryHexapodVector6 rotaryHexapodInverseKinematics(const RotaryHexapodParameters& p, const RotaryHexapodVector6& pose,
                                                    RotaryHexapodCrankBranch branch) {
  RotaryHexapodVector6 alpha;
  for (int k = 0; k < 6; ++k) alpha[k] = rotaryHexapodLegInverseKinematics(p, k, pose, branch);
  return alpha;
}

RotaryHexapodVector6 rotaryHexapodLoopResiduals(const RotaryHexapodParameters& p, const RotaryHexapodVector6& pose,
                                                const RotaryHexapodVector6& alpha) {
  const RotaryHexapodLayout L = rotaryHexapodLayout(p);
  RotaryHexapodPoints s, r;
  rodVectors(p, L, pose.head<3>(), rotationOf(pose), alpha, s, r);
  RotaryHexapodVector6 res;
  for (int k = 0; k < 6; ++k) res[k] = s.col(k).norm() - p.rod_length;
  return res;
}

RotaryHexapodForwardResult rotaryHexapodForwardKinematics(const RotaryHexapodParameters& p, const RotaryHexapodVector6& alpha,
                                                          const RotaryHexapodVector6& start_pose,
                                                          const RotaryHexapodForwardOptions& opt) {
  if (!alpha.allFinite())
    throw std::invalid_argument("rotaryHexapodForwardKinematics: crank angles " + vec6(alpha) + " are not finite");
  if (!start_pose.allFinite())
    throw std::invalid_argument("rotaryHexapodForwardKinematics: start pose " + vec6(start_pose) + " is not finite");
  if (!(opt.tolerance > 0.0) || opt.max_iterations < 1 || !(opt.min_rcond >= 0.0) || opt.max_step_halvings < 0)
    throw std::invalid_argument(
        "rotaryHexapodForwardKinematics: options need tolerance > 0, max_iterations >= 1, min_rcond >= 0, "
        "max_step_halvings >= 0");
  const RotaryHexapodLayout L = rotaryHexapodLayout(p);
  Eigen::Vector3d x = start_pose.head<3>();
  Eigen::Matrix3d R = rotationOf(start_pose);
  RotaryHexapodPoints s, r;
  auto residual = [&](const Eigen::Vector3d& xx, const Eigen::Matrix3d& RR) {
    rodVectors(p, L, xx, RR, alpha, s, r);
    RotaryHexapodVector6 f;
    for (int k = 0; k < 6; ++k) f[k] = s.col(k).norm() - p.rod_length;
    return f;
  };
  auto poseOf = [](const Eigen::Vector3d& xx, const Eigen::Matrix3d& RR) {
    RotaryHexapodVector6 q;
    q.head<3>() = xx;
    q.tail<3>() = rpyFromRotation(RR);
    return q;
  };
  RotaryHexapodVector6 f = residual(x, R);
  RotaryHexapodForwardResult res;
  for (int it = 0;; ++it) {
    res.iterations = it;
    res.residual = f.cwiseAbs().maxCoeff();
    if (res.residual <= opt.tolerance) {
      res.pose = poseOf(x, R);
      return res;
    }
    if (it == opt.max_iterations)
      throw SpatialRobotConvergenceError("rotaryHexapodForwardKinematics: no convergence in " +
                                         std::to_string(opt.max_iterations) + " Newton iterations (residual " +
                                         num(res.residual) + " m > tolerance " + num(opt.tolerance) +
                                         " m) for crank angles " + vec6(alpha) + " from start pose " + vec6(start_pose) +
                                         "; last pose " + vec6(poseOf(x, R)));
    // d|s_k| = u_k . (dx + dtheta x r_k) = u_k . dx + (r_k x u_k) . dtheta, u_k = s_k / |s_k|.
    RotaryHexapodMatrix6 J;
    for (int k = 0; k < 6; ++k) {
      const Eigen::Vector3d u = s.col(k).normalized();
      J.block<1, 3>(k, 0) = u.transpose();
      J.block<1, 3>(k, 3) = r.col(k).cross(u).transpose() / p.platform_radius;  // scaled: dimensionless columns
    }
    const double rc = inverseConditionNumber<6>(J);
    if (!(rc >= opt.min_rcond))
      throw SpatialRobotSingularityError("rotaryHexapodForwardKinematics: singular Newton matrix at iterate " +
                                         std::to_string(it) + " pose " + vec6(poseOf(x, R)) + " (sigma_min/sigma_max = " +
                                         num(rc) + " < " + num(opt.min_rcond) + ")");
    const RotaryHexapodVector6 step = -J.fullPivLu().solve(f);
    const double fnorm = f.norm();
    double t = 1.0;
    bool accepted = false;
    for (int h = 0; h <= opt.max_step_halvings; ++h, t *= 0.5) {
      const Eigen::Vector3d dx = t * step.head<3>();
      const Eigen::Vector3d dtheta = t * step.tail<3>() / p.platform_radius;
      const Eigen::Vector3d x_new = x + dx;
      const double angle = dtheta.norm();
      Eigen::Matrix3d R_new = R;
      if (angle > 0.0) R_new = Eigen::AngleAxisd(angle, dtheta / angle).toRotationMatrix() * R;
      const RotaryHexapodVector6 f_new = residual(x_new, R_new);
      if (f_new.norm() < fnorm) {
        x = x_new;
        R = R_new;
        f = f_new;
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      f = residual(x, R);
      throw SpatialRobotConvergenceError("rotaryHexapodForwardKinematics: no Newton step reduces the residual " +
                                         num(res.residual) + " m at iterate " + std::to_string(it) + " pose " +
                                         vec6(poseOf(x, R)) + " (crank angles " + vec6(alpha) +
                                         " may not assemble near start pose " + vec6(start_pose) + ")");
    }
  }
}

RotaryHexapodVelocityJacobians rotaryHexapodVelocityJacobians(const RotaryHexapodParameters& p,
                                                              const RotaryHexapodVector6& pose,
                                                              const RotaryHexapodVector6& alpha) {
  const RotaryHexapodLayout L = rotaryHexapodLayout(p);
  RotaryHexapodPoints s, r;
  rodVectors(p, L, pose.head<3>(), rotationOf(pose), alpha, s, r);
  RotaryHexapodVelocityJacobians J;
  for (int k = 0; k < 6; ++k) {
    // d/dt |s_k|^2 = 0: s_k . (v + omega x r_k) = s_k . dC_k/dalpha alphadot_k.
    J.A.block<1, 3>(k, 0) = s.col(k).transpose();
    J.A.block<1, 3>(k, 3) = r.col(k).cross(s.col(k)).transpose();
    J.B(k, k) = s.col(k).dot(rotaryHexapodCrankTipVelocity(L, p.crank_length, k, alpha[k]));
  }
  return J;
}

RotaryHexapodSingularityMeasures rotaryHexapodSingularityMeasures(const RotaryHexapodParameters& p,
                                                                  const RotaryHexapodVector6& pose,
                                                                  const RotaryHexapodVector6& alpha) {
  const RotaryHexapodLayout L = rotaryHexapodLayout(p);
  RotaryHexapodPoints s, r;
  rodVectors(p, L, pose.head<3>(), rotationOf(pose), alpha, s, r);
  RotaryHexapodSingularityMeasures m;
  m.type1 = 1.0;
  RotaryHexapodMatrix6 U;
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector3d u = s.col(k) / s.col(k).norm();
    const Eigen::Vector3d dC = rotaryHexapodCrankTipVelocity(L, p.crank_length, k, alpha[k]);
    const double v = std::abs(u.dot(dC)) / dC.norm();
    if (v < m.type1) {
      m.type1 = v;
      m.type1_leg = k;
    }
    U.block<1, 3>(k, 0) = u.transpose();
    U.block<1, 3>(k, 3) = r.col(k).cross(u).transpose() / p.platform_radius;
  }
  m.type2 = inverseConditionNumber<6>(U);
  return m;
}

RotaryHexapodMatrix6 rotaryHexapodForwardJacobian(const RotaryHexapodParameters& p, const RotaryHexapodVector6& pose,
                                                  const RotaryHexapodVector6& alpha, double min_type2) {
  const RotaryHexapodSingularityMeasures m = rotaryHexapodSingularityMeasures(p, pose, alpha);
  if (!(m.type2 >= min_type2))
    throw SpatialRobotSingularityError("rotaryHexapodForwardJacobian: Type II singularity at pose " + vec6(pose) +
                                       " (measure " + num(m.type2) + " < " + num(min_type2) + ")");
  const RotaryHexapodVelocityJacobians J = rotaryHexapodVelocityJacobians(p, pose, alpha);
  return forwardFromLegRows<6>(J.A, J.B);
}

RotaryHexapodMatrix6 rotaryHexapodInverseJacobian(const RotaryHexapodParameters& p, const RotaryHexapodVector6& pose,
                                                  const RotaryHexapodVector6& alpha, double min_type1) {
  const RotaryHexapodSingularityMeasures m = rotaryHexapodSingularityMeasures(p, pose, alpha);
  if (!(m.type1 >= min_type1))
    throw SpatialRobotSingularityError("rotaryHexapodInverseJacobian: Type I singularity of leg " +
                                       std::to_string(m.type1_leg + 1) + " at pose " + vec6(pose) + " (measure " +
                                       num(m.type1) + " < " + num(min_type1) + ")");
  const RotaryHexapodVelocityJacobians J = rotaryHexapodVelocityJacobians(p, pose, alpha);
  return inverseFromLegRows<6>(J.A, J.B);
}

RotaryHexapodMatrix6 rotaryHexapodTwistFromPoseRate(const RotaryHexapodVector6& pose) {
  RotaryHexapodMatrix6 T = RotaryHexapodMatrix6::Identity();
  const Eigen::Vector3d rpy = pose.tail<3>();
  T.block<3, 3>(3, 3) = rpyRateToAngularVelocity(rpy);
  return T;
}

std::string rotaryHexapodCrankJointName(int leg) {
  checkLeg(leg, "rotaryHexapodCrankJointName");
  return "motor_" + std::to_string(leg + 1);
}

ActuatedJointMap<6> rotaryHexapodActuatedJointMap(const RotaryHexapodParameters& p) {
  validateRotaryHexapodParameters(p);
  ActuatedJointMap<6> map;
  for (int k = 0; k < 6; ++k) map.sdf_joint[static_cast<std::size_t>(k)] = rotaryHexapodCrankJointName(k);
  map.offset = rotaryHexapodInverseKinematics(p, rotaryHexapodHomePose(p), RotaryHexapodCrankBranch::kOutward);
  map.sign = RotaryHexapodVector6::Ones();
  return map;
}

RotaryHexapodVector6 rotaryHexapodPoseFromSdfJoints(const RotaryHexapodParameters& p, const RotaryHexapodVector6& q_sdf) {
  return rotaryHexapodPoseFromSdfJoints(p, q_sdf, rotaryHexapodHomePose(p));
}

RotaryHexapodVector6 rotaryHexapodPoseFromSdfJoints(const RotaryHexapodParameters& p, const RotaryHexapodVector6& q_sdf,
                                                    const RotaryHexapodVector6& start_pose,
                                                    const RotaryHexapodForwardOptions& options) {
  const ActuatedJointMap<6> map = rotaryHexapodActuatedJointMap(p);
  const RotaryHexapodVector6 alpha = map.naturalFromSdf(q_sdf);
  return rotaryHexapodForwardKinematics(p, alpha, start_pose, options).pose;
}

UniversalAxes rotaryHexapodCrankTipUniversalAxes(const RotaryHexapodParameters& p, int leg) {
  checkLeg(leg, "rotaryHexapodCrankTipUniversalAxes");
  const RotaryHexapodLayout L = rotaryHexapodLayout(p);
  const RotaryHexapodVector6 home = rotaryHexapodHomePose(p);
  const double alpha0 = rotaryHexapodLegInverseKinematics(p, leg, home, RotaryHexapodCrankBranch::kOutward);
  const Eigen::Vector3d s0 = rotaryHexapodPlatformJoints(p, home).col(leg) - rotaryHexapodCrankTip(L, p.crank_length, leg, alpha0);
  UniversalAxes ax;
  ax.axis = L.crank_axis.col(leg);
  ax.axis2 = ax.axis.cross(s0.normalized()).normalized();
  return ax;
}

std::vector<SdfJointPosition> rotaryHexapodSdfTreeJointPositions(const RotaryHexapodParameters& p,
                                                                 const RotaryHexapodVector6& pose,
                                                                 const RotaryHexapodVector6& alpha) {
  const ActuatedJointMap<6> map = rotaryHexapodActuatedJointMap(p);
  const RotaryHexapodLayout L = rotaryHexapodLayout(p);
  const RotaryHexapodVector6 home = rotaryHexapodHomePose(p);
  const RotaryHexapodPoints T0 = rotaryHexapodPlatformJoints(p, home);
  const RotaryHexapodPoints T = rotaryHexapodPlatformJoints(p, pose);
  const RotaryHexapodVector6 q_sdf = map.sdfFromNatural(alpha);
  std::vector<SdfJointPosition> out;
  for (int k = 0; k < 6; ++k) {
    SdfJointPosition j;
    j.name = map.sdf_joint[static_cast<std::size_t>(k)];
    j.type = "revolute";
    j.angles[0] = q_sdf[k];
    out.push_back(j);
  }
  Eigen::Matrix3d R_rod_1 = Eigen::Matrix3d::Identity();
  for (int k = 0; k < 6; ++k) {
    const UniversalAxes ax = rotaryHexapodCrankTipUniversalAxes(p, k);
    const Eigen::Vector3d s0 = T0.col(k) - rotaryHexapodCrankTip(L, p.crank_length, k, map.offset[k]);
    const Eigen::Vector3d s = T.col(k) - rotaryHexapodCrankTip(L, p.crank_length, k, alpha[k]);
    // The rod turns by R(u_k, psi) R(axis2, q2) from the drawn configuration; the crank already
    // turned by the motor's q_sdf about the same u_k.
    const Eigen::Vector2d a = universalAnglesTurning(ax.axis, ax.axis2, s0.normalized(), s.normalized());
    SdfJointPosition j;
    j.name = "crank_tip_" + std::to_string(k + 1);
    j.type = "universal";
    j.angles = Eigen::Vector2d(std::remainder(a[0] - q_sdf[k], 2.0 * std::numbers::pi), a[1]);  // both axes u_k as written
    out.push_back(j);
    if (k == 0) R_rod_1 = (Eigen::AngleAxisd(a[0], ax.axis) * Eigen::AngleAxisd(a[1], ax.axis2)).toRotationMatrix();
  }
  SdfJointPosition ball;
  ball.name = "platform_ball_1";
  ball.type = "ball";
  ball.rotation = R_rod_1.transpose() * rotationOf(pose);
  out.push_back(ball);
  return out;
}

}  // namespace fbsim::control
