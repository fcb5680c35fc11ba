// Writes the Stewart platform presets (assets/stewart/<preset>.json) as SDFormat files
// (assets/stewart/<preset>.sdf) with the structure of engine/stewart_model.hpp: six legs
// of three links (universal-joint cross, lower part, upper part) hanging from a welded
// base, the platform a floating link, the six spherical platform joints cut.
//   make_stewart <dir> [--force]   writes <dir>/stewart/{mathworks,lebret36}.sdf
// Joint positions are SDFormat's: the prismatic coordinate is L - L0, the leg's length
// minus its length at the home pose (q = 0), the drawn configuration.

#include "control/model/stewart_dynamics.hpp"
#include "control/model/stewart_geometry.hpp"
#include "control/parsers/stewart_geometry_file.hpp"
#include "tools/robot_sdf/sdf_text.hpp"
#include "tools/robot_sdf/write_generated.hpp"

#include <iostream>

namespace {

using fbsim::tools::SdfJoint;
using fbsim::tools::SdfLink;
using fbsim::tools::SdfModel;
using fbsim::tools::SdfVisual;

// The engine's defaults for the cross (engine/stewart_model.hpp, StewartModelOptions).
constexpr double kCrossMass = 0.1;

SdfModel stewartSdf(const fbsim::control::StewartGeometry& g) {
  const double cross_inertia = fbsim::control::StewartDynamicsOptions{}.cross_inertia;
  const auto frames = fbsim::control::stewartUniversalJointFrames(g);
  const fbsim::control::StewartPoints p_WT = fbsim::control::stewartPlatformJointsWorld(g, fbsim::control::StewartVector6::Zero());
  SdfModel m;
  m.name = "stewart_" + g.name;
  m.comment = "Stewart platform preset '" + g.name +
              "' (assets/stewart/" + g.name + ".json), written by tools/robot_sdf/make_stewart.cpp: do not edit. "
              "Drawn at the home pose; prismatic joint positions are L - L0.";
  SdfLink base;
  base.name = "base";
  base.mass = 1.0;  // welded to the world: never simulated
  base.inertia = Eigen::Matrix3d::Identity();
  double radius = 0.0;
  for (int i = 0; i < 6; ++i) radius = std::max(radius, g.p_WB.col(i).norm());
  SdfVisual plate;
  plate.shape = "cylinder";
  plate.size = Eigen::Vector3d(radius * 1.15, 0.05, 0);
  plate.pose.xyz = Eigen::Vector3d(0, 0, -0.025);
  base.visuals.push_back(plate);
  m.links.push_back(base);
  SdfJoint weld;
  weld.name = "base_weld";
  weld.type = "fixed";
  weld.parent = "world";
  weld.child = "base";
  m.joints.push_back(weld);

  SdfLink platform;
  platform.name = "platform";
  platform.pose.xyz = Eigen::Vector3d(0, 0, g.neutral_height);
  platform.mass = g.platform_mass;
  platform.com = g.p_PC;
  platform.inertia = g.platform_inertia_principal.asDiagonal();
  SdfVisual disc;
  disc.shape = "cylinder";
  double pr = 0.0;
  for (int i = 0; i < 6; ++i) pr = std::max(pr, g.p_PT.col(i).head<2>().norm());
  disc.size = Eigen::Vector3d(pr * 1.15, 0.06, 0);
  disc.pose.xyz = platform.pose.xyz;
  platform.visuals.push_back(disc);

  for (int i = 0; i < 6; ++i) {
    const std::string leg = "leg" + std::to_string(i + 1);
    const Eigen::Matrix3d& R = frames[static_cast<std::size_t>(i)];
    const Eigen::Vector3d B = g.p_WB.col(i);
    const Eigen::Vector3d T = p_WT.col(i);
    const double L0 = (T - B).norm();
    const Eigen::Vector3d u0 = R.col(2);
    fbsim::tools::SdfPose at_B;
    at_B.xyz = B;
    at_B.rpy = fbsim::control::rpyFromRotation(R);
    SdfLink cross;
    cross.name = leg + "_cross";
    cross.pose = at_B;
    cross.mass = kCrossMass;
    cross.inertia = cross_inertia * Eigen::Matrix3d::Identity();
    SdfLink lower;
    lower.name = leg + "_lower";
    lower.pose = at_B;
    lower.mass = g.leg_lower.mass;
    lower.com = Eigen::Vector3d(0, 0, g.leg_lower.com_from_joint);
    lower.inertia = g.leg_lower.inertia_principal.asDiagonal();
    SdfVisual lv;
    lv.shape = "cylinder";
    lv.size = Eigen::Vector3d(0.04, g.leg_lower.length, 0);
    lv.pose.xyz = B + 0.5 * g.leg_lower.length * u0;
    lv.pose.rpy = at_B.rpy;
    lower.visuals.push_back(lv);
    SdfLink upper;
    upper.name = leg + "_upper";
    upper.pose = at_B;
    upper.mass = g.leg_upper.mass;
    upper.com = Eigen::Vector3d(0, 0, L0 - g.leg_upper.com_from_joint);
    upper.inertia = g.leg_upper.inertia_principal.asDiagonal();
    SdfVisual uv;
    uv.shape = "cylinder";
    uv.size = Eigen::Vector3d(0.025, g.leg_upper.length, 0);
    uv.pose.xyz = T - 0.5 * g.leg_upper.length * u0;
    uv.pose.rpy = at_B.rpy;
    upper.visuals.push_back(uv);
    m.links.push_back(cross);
    m.links.push_back(lower);
    m.links.push_back(upper);

    SdfJoint u1;
    u1.name = leg + "_u1";
    u1.type = "revolute";
    u1.parent = "base";
    u1.child = cross.name;
    u1.position = B;
    u1.axis = R.col(0);
    SdfJoint u2 = u1;
    u2.name = leg + "_u2";
    u2.parent = cross.name;
    u2.child = lower.name;
    u2.axis = R.col(1);
    SdfJoint p;
    p.name = leg + "_prismatic";
    p.type = "prismatic";
    p.parent = lower.name;
    p.child = upper.name;
    p.position = B;
    p.axis = u0;
    p.actuated = true;
    p.lower = g.leg_length_min - L0;
    p.upper = g.leg_length_max - L0;
    SdfJoint s;
    s.name = leg + "_platform_joint";
    s.type = "ball";
    s.parent = upper.name;
    s.child = "platform";
    s.position = T;
    s.cut = true;
    m.joints.push_back(u1);
    m.joints.push_back(u2);
    m.joints.push_back(p);
    m.joints.push_back(s);
  }
  m.links.push_back(platform);
  m.task.link = "platform";
  m.task.coordinates = "x y z roll pitch yaw";
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  return fbsim::tools::generatorMain(argc, argv, "make_stewart", [](std::vector<fbsim::tools::GeneratedFile>& out) {
    for (const char* preset : {"mathworks", "lebret36"}) {
      const auto g = fbsim::control::loadStewartGeometry(fbsim::control::stewartPresetPath(FBSIM_ASSETS_DIR, preset));
      out.push_back({std::string("stewart/") + preset + ".sdf", fbsim::tools::sdfText(stewartSdf(g))});
    }
  });
}
