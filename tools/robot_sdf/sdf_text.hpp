#pragma once
// Writes the SDFormat 1.9 text of a robot file from the model layer's numbers: links with
// their inertia and simple visuals, joints with the project's extension elements
// (docs/sdf_models.md). Every pose and axis is written in the model frame
// (relative_to / expressed_in "__model__"), so a generator only needs world-frame
// geometry. Numbers are written with 17 significant digits: the files round-trip a double.

#include "control/model/orientation.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdio>
#include <string>
#include <vector>

namespace fbsim::tools {

/// x y z roll pitch yaw (SDFormat's convention: R = Rz(yaw) Ry(pitch) Rx(roll)).
struct SdfPose {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
};


inline std::string sdfNumber(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v == 0.0 ? 0.0 : v);  // no "-0"
  return buf;
}

inline std::string sdfVector(const Eigen::Vector3d& v) {
  return sdfNumber(v[0]) + " " + sdfNumber(v[1]) + " " + sdfNumber(v[2]);
}

inline std::string sdfPoseText(const SdfPose& p) { return sdfVector(p.xyz) + " " + sdfVector(p.rpy); }

/// A visual: "box" (size = edge lengths), "cylinder" (size = radius, length, unused,
/// along the visual frame's z) or "sphere" (size[0] = radius).
struct SdfVisual {
  std::string shape = "box";
  Eigen::Vector3d size = Eigen::Vector3d::Constant(0.01);
  SdfPose pose;  ///< in the model frame
};

struct SdfLink {
  std::string name;
  SdfPose pose;  ///< link frame in the model frame (the drawn configuration)
  double mass = 1.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< centre of mass in the link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Identity();  ///< about the COM, link axes
  std::vector<SdfVisual> visuals;
};

struct SdfJoint {
  std::string name;
  std::string type;    ///< fixed, revolute, continuous, prismatic, universal, ball
  std::string parent;  ///< a link name or "world"
  std::string child;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< joint origin in the model frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();     ///< model frame
  Eigen::Vector3d axis2 = Eigen::Vector3d::UnitY();    ///< universal only, model frame
  bool actuated = false;  ///< <fbsim:actuated/>
  bool cut = false;       ///< <fbsim:cut/>
  double lower = -1e16, upper = 1e16;  ///< limits written when finite-looking (|v| < 1e15)
};

struct SdfTaskFrame {
  std::string link;
  SdfPose pose;  ///< in the frame of `link`
  std::string coordinates = "x y z roll pitch yaw";
};

struct SdfModel {
  std::string name;
  std::string comment;  ///< written at the top of the file (where the numbers come from)
  std::vector<SdfLink> links;
  std::vector<SdfJoint> joints;
  SdfTaskFrame task;
};

inline std::string sdfText(const SdfModel& m) {
  std::string s = "<?xml version=\"1.0\"?>\n";
  if (!m.comment.empty()) s += "<!-- " + m.comment + " -->\n";
  s += "<sdf version=\"1.9\" xmlns:fbsim=\"urn:fbsim:sdf:1\">\n  <model name=\"" + m.name + "\">\n";
  for (const SdfLink& l : m.links) {
    s += "    <link name=\"" + l.name + "\">\n      <pose>" + sdfPoseText(l.pose) + "</pose>\n";
    s += "      <inertial>\n        <pose>" + sdfVector(l.com) + " 0 0 0</pose>\n";
    s += "        <mass>" + sdfNumber(l.mass) + "</mass>\n        <inertia>";
    const Eigen::Matrix3d& I = l.inertia;
    s += "<ixx>" + sdfNumber(I(0, 0)) + "</ixx><ixy>" + sdfNumber(I(0, 1)) + "</ixy><ixz>" + sdfNumber(I(0, 2)) +
         "</ixz><iyy>" + sdfNumber(I(1, 1)) + "</iyy><iyz>" + sdfNumber(I(1, 2)) + "</iyz><izz>" +
         sdfNumber(I(2, 2)) + "</izz></inertia>\n      </inertial>\n";
    int k = 0;
    for (const SdfVisual& v : l.visuals) {
      s += "      <visual name=\"v" + std::to_string(k++) + "\">\n        <pose relative_to=\"__model__\">" +
           sdfPoseText(v.pose) + "</pose>\n        <geometry>";
      if (v.shape == "box") s += "<box><size>" + sdfVector(v.size) + "</size></box>";
      if (v.shape == "cylinder")
        s += "<cylinder><radius>" + sdfNumber(v.size[0]) + "</radius><length>" + sdfNumber(v.size[1]) +
             "</length></cylinder>";
      if (v.shape == "sphere") s += "<sphere><radius>" + sdfNumber(v.size[0]) + "</radius></sphere>";
      s += "</geometry>\n      </visual>\n";
    }
    s += "    </link>\n";
  }
  for (const SdfJoint& j : m.joints) {
    s += "    <joint name=\"" + j.name + "\" type=\"" + j.type + "\">\n      <parent>" + j.parent +
         "</parent>\n      <child>" + j.child + "</child>\n      <pose relative_to=\"__model__\">" +
         sdfVector(j.position) + " 0 0 0</pose>\n";
    if (j.type != "fixed" && j.type != "ball") {
      s += "      <axis><xyz expressed_in=\"__model__\">" + sdfVector(j.axis) + "</xyz>";
      if (j.lower > -1e15 || j.upper < 1e15)
        s += "<limit><lower>" + sdfNumber(j.lower) + "</lower><upper>" + sdfNumber(j.upper) + "</upper></limit>";
      s += "</axis>\n";
    }
    if (j.type == "universal")
      s += "      <axis2><xyz expressed_in=\"__model__\">" + sdfVector(j.axis2) + "</xyz></axis2>\n";
    if (j.actuated) s += "      <fbsim:actuated/>\n";
    if (j.cut) s += "      <fbsim:cut/>\n";
    s += "    </joint>\n";
  }
  if (!m.task.link.empty())
    s += "    <fbsim:task_frame link=\"" + m.task.link + "\">\n      <fbsim:pose>" + sdfPoseText(m.task.pose) +
         "</fbsim:pose>\n      <fbsim:coordinates>" + m.task.coordinates + "</fbsim:coordinates>\n    </fbsim:task_frame>\n";
  s += "  </model>\n</sdf>\n";
  return s;
}

}  // namespace fbsim::tools
