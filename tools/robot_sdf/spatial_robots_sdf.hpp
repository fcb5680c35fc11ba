#pragma once
// The SDFormat models of the spatial parallel robots (docs/robots_spatial.md), built from the
// model layer's parameter structs and drawn in the configuration its inverse kinematics gives
// at the home pose: assets/delta/delta.sdf (control/model/delta_robot.hpp) and
// assets/rotary_hexapod/rotary_hexapod.sdf (control/model/rotary_hexapod.hpp). Used by
// make_spatial_robots.cpp and by tests/test_spatial_mechanisms.cpp.
//
// Loop modelling (both robots): every rod is a link with a universal joint at its driven end
// and a ball joint at the platform end. A rod with balls at both ends would spin freely about
// its own axis (an idle degree of freedom with only the rod's tiny axial inertia behind it);
// the universal removes that spin and nothing else (its axes are perpendicular to the rod in
// the drawn configuration, far from its own gimbal lock). Every platform ball carries
// <fbsim:cut/> (three constraint rows each), so the platform is a floating body of its own,
// as in the Stewart model. (A ball inside the spanning tree would become three revolutes
// with two light crosses, engine/mechanism.hpp; measured, that made the hexapod's unforced
// energy error at dt = 1 ms 6.5 % instead of 4.2 % and no longer cleanly first order.)

#include "control/model/delta_robot.hpp"
#include "control/model/rotary_hexapod.hpp"
#include "tools/robot_sdf/sdf_text.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdio>
#include <string>

namespace fbsim::tools {
namespace spatial_detail {

inline std::string number(double v) { return sdfNumber(v); }

/// A parameter as the file comment quotes it (10 significant digits; the numbers that matter
/// are in the elements, and the drawn joint values in the comment use number()).
inline std::string shortNumber(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

/// Inertia about the COM of a thin-walled tube of mass m, outer radius r, length L along unit d.
inline Eigen::Matrix3d tubeInertia(double m, double r, double L, const Eigen::Vector3d& d) {
  const double axial = m * r * r;
  const double transverse = m * (r * r / 2.0 + L * L / 12.0);
  const Eigen::Matrix3d P = d * d.transpose();
  const Eigen::Matrix3d I = transverse * (Eigen::Matrix3d::Identity() - P) + axial * P;
  return I;
}

/// Inertia about the COM of a bar of mass m, square section of side a, length L along unit d.
inline Eigen::Matrix3d barInertia(double m, double a, double L, const Eigen::Vector3d& d) {
  const double axial = m * (a * a + a * a) / 12.0;
  const double transverse = m * (a * a + L * L) / 12.0;
  const Eigen::Matrix3d P = d * d.transpose();
  const Eigen::Matrix3d I = transverse * (Eigen::Matrix3d::Identity() - P) + axial * P;
  return I;
}

/// Inertia about the COM of a solid disc of mass m, radius R, thickness h, axis z.
inline Eigen::Matrix3d discInertia(double m, double R, double h) {
  const double axial = m * R * R / 2.0;
  const double transverse = m * (3.0 * R * R + h * h) / 12.0;
  const Eigen::Matrix3d I = Eigen::Vector3d(transverse, transverse, axial).asDiagonal();
  return I;
}

/// A visual (cylinder or box) whose own z axis runs from a to b, centred between them.
inline SdfVisual segmentVisual(const std::string& shape, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& section) {
  SdfVisual v;
  v.shape = shape;
  const Eigen::Vector3d d = (b - a).normalized();
  const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d).toRotationMatrix();
  v.pose.xyz = 0.5 * (a + b);
  v.pose.rpy = control::rpyFromRotation(R);
  v.size = section;
  if (shape == "cylinder") v.size = Eigen::Vector3d(section[0], (b - a).norm(), 0.0);
  if (shape == "box") v.size = Eigen::Vector3d(section[0], section[1], (b - a).norm());
  return v;
}

inline SdfVisual discVisual(const Eigen::Vector3d& centre, double radius, double thickness) {
  SdfVisual v;
  v.shape = "cylinder";
  v.pose.xyz = centre;
  v.size = Eigen::Vector3d(radius, thickness, 0.0);
  return v;
}

inline SdfVisual sphereVisual(const Eigen::Vector3d& centre, double radius) {
  SdfVisual v;
  v.shape = "sphere";
  v.pose.xyz = centre;
  v.size = Eigen::Vector3d(radius, 0.0, 0.0);
  return v;
}

/// A link whose frame is at `origin` with the model's axes.
inline SdfLink axisAlignedLink(const std::string& name, const Eigen::Vector3d& origin, double mass,
                               const Eigen::Vector3d& com_in_model, const Eigen::Matrix3d& inertia) {
  SdfLink l;
  l.name = name;
  l.pose.xyz = origin;
  l.mass = mass;
  l.com = com_in_model - origin;
  l.inertia = inertia;
  return l;
}

inline std::string shortVectorText(const Eigen::VectorXd& v) {
  std::string s;
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? " " : "") + shortNumber(v[i] == 0.0 ? 0.0 : v[i]);
  return s;
}

inline std::string vectorText(const Eigen::VectorXd& v) {
  std::string s;
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? " " : "") + number(v[i]);
  return s;
}

}  // namespace spatial_detail

/// Name of rod `side` (0: a, 1: b) of Delta arm `arm`: rod_<arm+1>_<a|b>, and its two joints.
inline std::string deltaRodSuffix(int arm, int side) { return std::to_string(arm + 1) + (side == 0 ? "_a" : "_b"); }

/// The Delta robot's SDF model in its drawn configuration (platform at params.home_position,
/// upper arms at the elbow-out inverse kinematics). Links: base, upper_arm_<k>, rod_<k>_a,
/// rod_<k>_b, platform. Joints: base_fixed (world), shoulder_<k> (revolute about e_t,k,
/// actuated), elbow_<k>_<a|b> (universal: axis e_t,k on the arm, axis2 e_t,k x rod on the rod),
/// wrist_<k>_<a|b> (ball, rod -> platform; all cut).
/// @throws control::SpatialRobotParameterError as control::validateDeltaParameters.
inline SdfModel deltaSdfModel(const control::DeltaParameters& p) {
  using namespace spatial_detail;
  namespace fc = fbsim::control;
  fc::validateDeltaParameters(p);
  const fc::ActuatedJointMap<3> map = fc::deltaActuatedJointMap(p);
  const Eigen::Vector3d x0 = p.home_position;
  const Eigen::Vector3d theta0 = map.offset;

  SdfModel m;
  m.name = "delta";
  m.comment =
      "Delta robot of Clavel's type, 3-R(SS)2, written by tools/robot_sdf/make_spatial_robots.cpp from "
      "fbsim::control::DeltaParameters (control/model/delta_robot.hpp, where each number's source is given; "
      "docs/robots_spatial.md). Do not edit: regenerate. Model frame: base centre, z up, the platform hangs below. "
      "R = " + shortNumber(p.base_radius) + " m, r = " + shortNumber(p.platform_radius) + " m, upper arm L_a = " +
      shortNumber(p.upper_arm_length) + " m, rods L_b = " + shortNumber(p.rod_length) + " m, rod spacing w = " +
      shortNumber(p.rod_spacing) + " m. Drawn configuration (every joint 0): platform centre at " + shortVectorText(x0) +
      ", upper arm angles below the base plane theta = " + vectorText(theta0) +
      " rad (elbow-out inverse kinematics). Actuated joints shoulder_1..3: theta_i = theta0_i + q_i (axes along "
      "the natural positive sense). Each parallelogram rod has a universal joint at the elbow and a ball at the "
      "platform, so no rod spins idly about its own axis; the six wrist balls are cut joints and the platform "
      "is a floating body. Task frame: the platform centre, coordinates x y z.";

  // Base plate above the shoulder plane.
  const double base_disc_radius = p.base_radius + 0.05;
  const double base_thickness = 0.03;
  SdfLink base = axisAlignedLink("base", Eigen::Vector3d::Zero(), p.base_mass, Eigen::Vector3d(0, 0, base_thickness / 2),
                                 discInertia(p.base_mass, base_disc_radius, base_thickness));
  base.visuals.push_back(discVisual(Eigen::Vector3d(0, 0, base_thickness / 2), base_disc_radius, base_thickness));
  m.links.push_back(base);
  SdfJoint fixed;
  fixed.name = "base_fixed";
  fixed.type = "fixed";
  fixed.parent = "world";
  fixed.child = "base";
  m.joints.push_back(fixed);

  const double half_w = 0.5 * p.rod_spacing;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d et = fc::deltaTangentialDirection(i);
    const Eigen::Vector3d A = fc::deltaShoulderPoint(p, i);
    const Eigen::Vector3d E = fc::deltaElbowPoint(p, i, theta0[i]);
    const Eigen::Vector3d da = (E - A) / p.upper_arm_length;
    const std::string k = std::to_string(i + 1);

    SdfLink arm = axisAlignedLink("upper_arm_" + k, A, p.upper_arm_mass, 0.5 * (A + E),
                                  tubeInertia(p.upper_arm_mass, p.upper_arm_radius, p.upper_arm_length, da));
    arm.visuals.push_back(segmentVisual("cylinder", A, E, Eigen::Vector3d(p.upper_arm_radius, 0, 0)));
    arm.visuals.push_back(
        segmentVisual("cylinder", E - half_w * et, E + half_w * et, Eigen::Vector3d(0.5 * p.upper_arm_radius, 0, 0)));
    m.links.push_back(arm);

    SdfJoint shoulder;
    shoulder.name = fc::deltaShoulderJointName(i);
    shoulder.type = "revolute";
    shoulder.parent = "base";
    shoulder.child = arm.name;
    shoulder.position = A;
    shoulder.axis = et;  // positive = theta increasing (arm moving down): sign +1 in the joint map
    shoulder.actuated = true;
    m.joints.push_back(shoulder);

    const Eigen::Vector3d Q = fc::deltaPlatformAttachment(p, i, x0);
    for (int side = 0; side < 2; ++side) {
      const double sgn = side == 0 ? 1.0 : -1.0;
      const Eigen::Vector3d lower = E + sgn * half_w * et;  // elbow end of the rod
      const Eigen::Vector3d upper = Q + sgn * half_w * et;  // platform end of the rod
      const Eigen::Vector3d dr = (upper - lower).normalized();
      const std::string suffix = deltaRodSuffix(i, side);
      SdfLink rod = axisAlignedLink("rod_" + suffix, lower, p.rod_mass, 0.5 * (lower + upper),
                                    tubeInertia(p.rod_mass, p.rod_radius, p.rod_length, dr));
      rod.visuals.push_back(segmentVisual("cylinder", lower, upper, Eigen::Vector3d(p.rod_radius, 0, 0)));
      rod.visuals.push_back(sphereVisual(upper, 1.5 * p.rod_radius));
      m.links.push_back(rod);

      SdfJoint elbow;
      elbow.name = "elbow_" + suffix;
      elbow.type = "universal";
      elbow.parent = arm.name;
      elbow.child = rod.name;
      elbow.position = lower;
      const fc::UniversalAxes ax = fc::deltaElbowUniversalAxes(p, i);
      elbow.axis = ax.axis;    // e_t: the parallelogram's hinge, on the arm
      elbow.axis2 = ax.axis2;  // perpendicular to the hinge and the rod, on the rod
      m.joints.push_back(elbow);
    }
  }

  const double plate_radius = p.platform_radius + 0.03;
  SdfLink platform = axisAlignedLink("platform", x0, p.platform_mass, x0,
                                     discInertia(p.platform_mass, plate_radius, p.platform_thickness));
  platform.visuals.push_back(discVisual(x0, plate_radius, p.platform_thickness));
  m.links.push_back(platform);
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d Q = fc::deltaPlatformAttachment(p, i, x0);
    const Eigen::Vector3d et = fc::deltaTangentialDirection(i);
    for (int side = 0; side < 2; ++side) {
      const double sgn = side == 0 ? 1.0 : -1.0;
      const std::string suffix = deltaRodSuffix(i, side);
      SdfJoint wrist;
      wrist.name = "wrist_" + suffix;
      wrist.type = "ball";
      wrist.parent = "rod_" + suffix;
      wrist.child = "platform";
      wrist.position = Q + sgn * half_w * et;
      wrist.cut = true;
      m.joints.push_back(wrist);
    }
  }
  m.task.link = "platform";
  m.task.coordinates = "x y z";
  return m;
}

/// The rotary hexapod's SDF model in its drawn configuration (the home pose, cranks at the
/// outward inverse kinematics). Links: base, crank_<k>, rod_<k>, platform. Joints: base_fixed
/// (world), motor_<k> (revolute about u_k, base -> crank_<k>, actuated), crank_tip_<k> (universal: axis u_k on
/// the crank, axis2 u_k x rod on the rod), platform_ball_<k> (ball, rod -> platform;
/// all cut).
/// @throws control::SpatialRobotParameterError as control::validateRotaryHexapodParameters.
inline SdfModel rotaryHexapodSdfModel(const control::RotaryHexapodParameters& p) {
  using namespace spatial_detail;
  namespace fc = fbsim::control;
  fc::validateRotaryHexapodParameters(p);
  const fc::ActuatedJointMap<6> map = fc::rotaryHexapodActuatedJointMap(p);
  const fc::RotaryHexapodVector6 home = fc::rotaryHexapodHomePose(p);
  const fc::RotaryHexapodVector6 alpha0 = map.offset;
  const fc::RotaryHexapodLayout L = fc::rotaryHexapodLayout(p);
  const fc::RotaryHexapodPoints T = fc::rotaryHexapodPlatformJoints(p, home);
  const Eigen::Vector3d x0 = home.head<3>();

  SdfModel m;
  m.name = "rotary_hexapod";
  m.comment =
      "Rotary hexapod 6-RUS, written by tools/robot_sdf/make_spatial_robots.cpp from "
      "fbsim::control::RotaryHexapodParameters (control/model/rotary_hexapod.hpp, where each number's source is "
      "given; docs/robots_spatial.md). Do not edit: regenerate. Model frame: base centre in the plane of the crank "
      "axes, z up. R_b = " + shortNumber(p.base_radius) + " m, crank pair half angle " + shortNumber(p.base_pair_half_angle) +
      " rad, cranks l_c = " + shortNumber(p.crank_length) + " m, rods l_r = " + shortNumber(p.rod_length) + " m, R_p = " +
      shortNumber(p.platform_radius) + " m, platform pair half angle " + shortNumber(p.platform_pair_half_angle) +
      " rad. Drawn configuration (every joint 0): platform pose x y z roll pitch yaw = " + shortVectorText(home) +
      ", crank elevations alpha = " + vectorText(alpha0) +
      " rad (outward inverse kinematics). Actuated joints motor_1..6: alpha_k = alpha0_k + q_k (axes along the "
      "natural positive sense). Each rod has a universal joint at the crank tip and a ball at the platform, so no "
      "rod spins idly about its own axis; the six platform balls are cut joints and the platform is a floating "
      "body. Task frame: the platform centre, coordinates x y z roll pitch yaw "
      "(R = Rz(yaw) Ry(pitch) Rx(roll)).";

  const double base_disc_radius = p.base_radius + 0.05;
  const double base_thickness = 0.03;
  SdfLink base = axisAlignedLink("base", Eigen::Vector3d::Zero(), p.base_mass, Eigen::Vector3d(0, 0, -base_thickness),
                                 discInertia(p.base_mass, base_disc_radius, base_thickness));
  base.visuals.push_back(discVisual(Eigen::Vector3d(0, 0, -base_thickness), base_disc_radius, base_thickness));
  m.links.push_back(base);
  SdfJoint fixed;
  fixed.name = "base_fixed";
  fixed.type = "fixed";
  fixed.parent = "world";
  fixed.child = "base";
  m.joints.push_back(fixed);

  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector3d A = L.crank_centre.col(k);
    const Eigen::Vector3d u = L.crank_axis.col(k);
    const Eigen::Vector3d C = fc::rotaryHexapodCrankTip(L, p.crank_length, k, alpha0[k]);
    const Eigen::Vector3d dc = (C - A) / p.crank_length;
    const std::string n = std::to_string(k + 1);

    SdfLink crank = axisAlignedLink("crank_" + n, A, p.crank_mass, 0.5 * (A + C),
                                    barInertia(p.crank_mass, 2.0 * p.crank_half_width, p.crank_length, dc));
    crank.visuals.push_back(segmentVisual("box", A, C, Eigen::Vector3d::Constant(2.0 * p.crank_half_width)));
    m.links.push_back(crank);
    SdfJoint motor;
    motor.name = fc::rotaryHexapodCrankJointName(k);
    motor.type = "revolute";
    motor.parent = "base";
    motor.child = crank.name;
    motor.position = A;
    motor.axis = u;  // positive = alpha increasing: sign +1 in the joint map
    motor.actuated = true;
    m.joints.push_back(motor);

    const Eigen::Vector3d dr = (T.col(k) - C).normalized();
    SdfLink rod = axisAlignedLink("rod_" + n, C, p.rod_mass, 0.5 * (C + T.col(k)),
                                  tubeInertia(p.rod_mass, p.rod_radius, p.rod_length, dr));
    rod.visuals.push_back(segmentVisual("cylinder", C, T.col(k), Eigen::Vector3d(p.rod_radius, 0, 0)));
    rod.visuals.push_back(sphereVisual(T.col(k), 1.5 * p.rod_radius));
    m.links.push_back(rod);
    SdfJoint tip;
    tip.name = "crank_tip_" + n;
    tip.type = "universal";
    tip.parent = crank.name;
    tip.child = rod.name;
    tip.position = C;
    const fc::UniversalAxes ax = fc::rotaryHexapodCrankTipUniversalAxes(p, k);
    tip.axis = ax.axis;    // u_k, on the crank
    tip.axis2 = ax.axis2;  // perpendicular to u_k and the rod, on the rod
    m.joints.push_back(tip);
  }

  const double plate_radius = p.platform_radius + 0.03;
  SdfLink platform = axisAlignedLink("platform", x0, p.platform_mass, x0,
                                     discInertia(p.platform_mass, plate_radius, p.platform_thickness));
  platform.visuals.push_back(discVisual(x0, plate_radius, p.platform_thickness));
  m.links.push_back(platform);
  for (int k = 0; k < 6; ++k) {
    SdfJoint ball;
    ball.name = "platform_ball_" + std::to_string(k + 1);
    ball.type = "ball";
    ball.parent = "rod_" + std::to_string(k + 1);
    ball.child = "platform";
    ball.position = T.col(k);
    ball.cut = true;
    m.joints.push_back(ball);
  }
  m.task.link = "platform";
  m.task.coordinates = "x y z roll pitch yaw";
  return m;
}

}  // namespace fbsim::tools
