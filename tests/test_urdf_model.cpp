// URDF parsing into engine::UrdfModel: what a valid model turns into (link order, joint
// types, frames, axes, limits, inertial blocks, visuals, mesh paths) and, for malformed
// models, a ModelError that names the source and the problem instead of a crash.
//
// Each malformed model is the same small valid arm (a fixed-base root "base", a moving
// link "arm" on joint "shoulder", and a distractor link "camera" on a fixed joint) with
// exactly ONE defect swapped in, so that the error must come from that defect; the test
// ValidArmParses shows the model without a defect is accepted.

#include "engine/errors.hpp"
#include "engine/urdf_model.hpp"
#include "control/parsers/xml_scan.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <variant>

namespace fbsim::engine {
namespace {

namespace fs = std::filesystem;

using fbsim::testing::TempDir;
using fbsim::testing::writeFileMakingFolders;

// ---------------------------------------------------------------------------------------
// The arm with one slot for a defect in the moving link and one in its joint.

constexpr const char* kGoodArmLink = R"(
  <link name="arm">
    <inertial><origin xyz="0 0 -0.25"/><mass value="1.5"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial>
  </link>)";

constexpr const char* kGoodShoulder = R"(
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 1"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="3"/></joint>)";

// Root and distractor: the camera has a valid inertial and a fixed joint to the base.
std::string arm(const std::string& arm_link, const std::string& shoulder) {
  return std::string(R"(<?xml version="1.0"?>
<robot name="arm_test">
  <link name="base"/>
  <link name="camera">
    <inertial><mass value="0.2"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
  </link>
  <joint name="camera_mount" type="fixed"><parent link="base"/><child link="camera"/>
    <origin xyz="0.1 0 0.2"/></joint>)") +
         arm_link + shoulder + "\n</robot>\n";
}

std::string armWithLink(const std::string& arm_link) { return arm(arm_link, kGoodShoulder); }
std::string armWithShoulder(const std::string& shoulder) { return arm(kGoodArmLink, shoulder); }

// The message of the ModelError that parsing `xml` throws ("" and a test failure if none).
std::string parseError(const std::string& xml, const std::string& source, const fs::path& base_dir = ".",
                       const UrdfParseOptions& options = {}) {
  try {
    (void)parseUrdfString(xml, source, base_dir, options);
  } catch (const ModelError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected ModelError, got another exception: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected ModelError for " << source << ", parsing succeeded";
  return {};
}

TEST(UrdfModelErrors, ValidArmParses) {
  const UrdfModel m = parseUrdfString(arm(kGoodArmLink, kGoodShoulder), "good.urdf", ".");
  EXPECT_EQ(m.name, "arm_test");
  EXPECT_EQ(m.source, "good.urdf");
  ASSERT_EQ(m.links.size(), 3u);
  ASSERT_EQ(m.joints.size(), 2u);
  EXPECT_EQ(m.movableJointNames(), std::vector<std::string>{"shoulder"});
}

// ---------------------------------------------------------------------------------------
// Malformed models required by the project: each gives a ModelError naming the source and
// the problem.

TEST(UrdfModelErrors, XmlSyntaxError) {
  // <mass> is never closed: the XML is not well formed.
  const std::string msg = parseError(armWithLink(R"(
  <link name="arm">
    <inertial><origin xyz="0 0 -0.25"/><mass value="1.5">
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial>
  </link>)"),
                                     "syntax.urdf");
  EXPECT_CONTAINS(msg, "syntax.urdf");
  EXPECT_CONTAINS(msg, "invalid URDF");
  // urdfdom 3 parses with TinyXML, which says what went wrong but not where.
  EXPECT_CONTAINS(msg, "end tag");
}

TEST(UrdfModelErrors, XmlSyntaxErrorInFileNamesTheFile) {
  const TempDir tmp;
  const fs::path file = tmp.path() / "broken_arm.urdf";
  writeFileMakingFolders(file, "<robot name=\"x\"><link name=\"base\"></robot>");
  try {
    (void)parseUrdfFile(file);
    FAIL() << "expected ModelError";
  } catch (const ModelError& e) {
    EXPECT_CONTAINS(e.what(), file.string());
    EXPECT_CONTAINS(e.what(), "invalid URDF");
  }
}

TEST(UrdfModelErrors, EmptyDocument) {
  const std::string msg = parseError("", "empty.urdf");
  EXPECT_CONTAINS(msg, "empty.urdf");
  EXPECT_CONTAINS(msg, "invalid URDF");
}

TEST(UrdfModelErrors, MissingInertial) {
  const std::string msg = parseError(armWithLink(R"(<link name="arm"/>)"), "no_inertial.urdf");
  EXPECT_CONTAINS(msg, "no_inertial.urdf");
  EXPECT_CONTAINS(msg, "'arm'");
  EXPECT_CONTAINS(msg, "<inertial>");
}

TEST(UrdfModelErrors, ZeroMass) {
  const std::string msg = parseError(armWithLink(R"(
  <link name="arm">
    <inertial><mass value="0"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial>
  </link>)"),
                                     "zero_mass.urdf");
  EXPECT_CONTAINS(msg, "zero_mass.urdf");
  EXPECT_CONTAINS(msg, "'arm'");
  EXPECT_CONTAINS(msg, "mass must be positive");
  EXPECT_CONTAINS(msg, "got 0 kg");
}

TEST(UrdfModelErrors, NegativeMass) {
  const std::string msg = parseError(armWithLink(R"(
  <link name="arm">
    <inertial><mass value="-1.5"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial>
  </link>)"),
                                     "negative_mass.urdf");
  EXPECT_CONTAINS(msg, "negative_mass.urdf");
  EXPECT_CONTAINS(msg, "'arm'");
  EXPECT_CONTAINS(msg, "mass must be positive");
  EXPECT_CONTAINS(msg, "-1.5");
}

TEST(UrdfModelErrors, MassThatIsNotANumber) {
  // urdfdom cannot read the value; the message still names the source and "mass".
  const std::string msg = parseError(armWithLink(R"(
  <link name="arm">
    <inertial><mass value="heavy"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial>
  </link>)"),
                                     "word_mass.urdf");
  EXPECT_CONTAINS(msg, "word_mass.urdf");
  EXPECT_CONTAINS(msg, "mass");
}

TEST(UrdfModelErrors, InertiaNotPositiveDefinite) {
  // Positive diagonal, but the [xx xy; xy yy] block [0.01 0.02; 0.02 0.01] has the
  // eigenvalue 0.01 - 0.02 = -0.01 < 0.
  const std::string msg = parseError(armWithLink(R"(
  <link name="arm">
    <inertial><mass value="1.5"/><inertia ixx="0.01" ixy="0.02" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>)"),
                                     "indefinite.urdf");
  EXPECT_CONTAINS(msg, "indefinite.urdf");
  EXPECT_CONTAINS(msg, "'arm'");
  EXPECT_CONTAINS(msg, "not positive definite");
}

TEST(UrdfModelErrors, InertiaWithZeroMoment) {
  // Positive semi-definite (a rod with no thickness) is still refused: Bullet needs I > 0.
  const std::string msg = parseError(armWithLink(R"(
  <link name="arm">
    <inertial><mass value="1.5"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0"/></inertial>
  </link>)"),
                                     "flat.urdf");
  EXPECT_CONTAINS(msg, "'arm'");
  EXPECT_CONTAINS(msg, "not positive definite");
}

TEST(UrdfModelErrors, InertiaViolatesTriangleInequality) {
  // Principal moments 0.01, 0.01, 0.03: positive definite, but 0.01 + 0.01 < 0.03, which
  // no mass distribution has (I_a + I_b = I_c + 2 int c^2 dm >= I_c).
  const std::string msg = parseError(armWithLink(R"(
  <link name="arm">
    <inertial><mass value="1.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.03"/></inertial>
  </link>)"),
                                     "triangle.urdf");
  EXPECT_CONTAINS(msg, "triangle.urdf");
  EXPECT_CONTAINS(msg, "'arm'");
  EXPECT_CONTAINS(msg, "triangle inequality");
}

TEST(UrdfModelErrors, TriangleInequalityCheckedOnPrincipalMoments) {
  // The same moments 0.01, 0.01, 0.03, rotated by 45 degrees about x: the diagonal
  // (0.01, 0.02, 0.02) alone satisfies the inequality, the principal moments do not.
  const std::string msg = parseError(armWithLink(R"(
  <link name="arm">
    <inertial><mass value="1.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="-0.01" izz="0.02"/></inertial>
  </link>)"),
                                     "rotated_triangle.urdf");
  EXPECT_CONTAINS(msg, "'arm'");
  EXPECT_CONTAINS(msg, "triangle inequality");
}

TEST(UrdfModelErrors, TriangleInequalityEqualityAccepted) {
  // A thin flat plate has I_a + I_b = I_c exactly: physically possible, so accepted.
  EXPECT_NO_THROW((void)parseUrdfString(armWithLink(R"(
  <link name="arm">
    <inertial><mass value="1.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial>
  </link>)"),
                                        "plate.urdf", "."));
}

TEST(UrdfModelErrors, UnknownJointType) {
  // urdfdom itself refuses a type it does not know; its message comes through and names
  // the joint and the type.
  const std::string msg = parseError(armWithShoulder(R"(
  <joint name="shoulder" type="spherical"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 1"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="3"/></joint>)"),
                                     "spherical.urdf");
  EXPECT_CONTAINS(msg, "spherical.urdf");
  EXPECT_CONTAINS(msg, "invalid URDF");
  EXPECT_CONTAINS(msg, "shoulder");
  EXPECT_CONTAINS(msg, "spherical");
}

TEST(UrdfModelErrors, PlanarJointNotSupported) {
  // A type urdfdom knows but the engine cannot build.
  const std::string msg = parseError(armWithShoulder(R"(
  <joint name="shoulder" type="planar"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 1"/><axis xyz="0 1 0"/></joint>)"),
                                     "planar.urdf");
  EXPECT_CONTAINS(msg, "planar.urdf");
  EXPECT_CONTAINS(msg, "'shoulder'");
  EXPECT_CONTAINS(msg, "planar");
}

TEST(UrdfModelErrors, FloatingJointNotSupported) {
  const std::string msg = parseError(armWithShoulder(R"(
  <joint name="shoulder" type="floating"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 1"/></joint>)"),
                                     "floating.urdf");
  EXPECT_CONTAINS(msg, "'shoulder'");
  EXPECT_CONTAINS(msg, "floating");
}

TEST(UrdfModelErrors, JointParentDoesNotExist) {
  const std::string msg = parseError(armWithShoulder(R"(
  <joint name="shoulder" type="revolute"><parent link="torso"/><child link="arm"/>
    <origin xyz="0 0 1"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="3"/></joint>)"),
                                     "no_parent.urdf");
  EXPECT_CONTAINS(msg, "no_parent.urdf");
  EXPECT_CONTAINS(msg, "shoulder");
  EXPECT_CONTAINS(msg, "torso");
  EXPECT_CONTAINS(msg, "parent");
}

TEST(UrdfModelErrors, JointChildDoesNotExist) {
  const std::string msg = parseError(armWithShoulder(R"(
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="forearm"/>
    <origin xyz="0 0 1"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="3"/></joint>)"),
                                     "no_child.urdf");
  EXPECT_CONTAINS(msg, "no_child.urdf");
  EXPECT_CONTAINS(msg, "shoulder");
  EXPECT_CONTAINS(msg, "forearm");
  EXPECT_CONTAINS(msg, "child");
}

TEST(UrdfModelErrors, JointWithoutParentElement) {
  const std::string msg = parseError(armWithShoulder(R"(
  <joint name="shoulder" type="revolute"><child link="arm"/>
    <origin xyz="0 0 1"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="3"/></joint>)"),
                                     "parent_element.urdf");
  EXPECT_CONTAINS(msg, "parent_element.urdf");
  EXPECT_CONTAINS(msg, "shoulder");
}

TEST(UrdfModelErrors, ZeroJointAxis) {
  const std::string msg = parseError(armWithShoulder(R"(
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 1"/><axis xyz="0 0 0"/><limit lower="-2" upper="2" effort="10" velocity="3"/></joint>)"),
                                     "zero_axis.urdf");
  EXPECT_CONTAINS(msg, "zero_axis.urdf");
  EXPECT_CONTAINS(msg, "'shoulder'");
  EXPECT_CONTAINS(msg, "axis");
}

TEST(UrdfModelErrors, MissingMeshFile) {
  const TempDir tmp;
  const std::string msg = parseError(armWithLink(R"(
  <link name="arm">
    <inertial><origin xyz="0 0 -0.25"/><mass value="1.5"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial>
    <visual><geometry><mesh filename="meshes/forearm.stl"/></geometry></visual>
  </link>)"),
                                     "missing_mesh.urdf", tmp.path());
  EXPECT_CONTAINS(msg, "missing_mesh.urdf");
  EXPECT_CONTAINS(msg, "'arm'");
  EXPECT_CONTAINS(msg, "mesh file 'meshes/forearm.stl' not found");
  EXPECT_CONTAINS(msg, (tmp.path() / "meshes/forearm.stl").string());  // where it looked
}

TEST(UrdfModelErrors, MissingCollisionMeshFile) {
  const TempDir tmp;
  const std::string msg = parseError(armWithLink(R"(
  <link name="arm">
    <inertial><origin xyz="0 0 -0.25"/><mass value="1.5"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial>
    <collision><geometry><mesh filename="hull.stl"/></geometry></collision>
  </link>)"),
                                     "missing_hull.urdf", tmp.path());
  EXPECT_CONTAINS(msg, "'arm' collision 0");
  EXPECT_CONTAINS(msg, "hull.stl");
}

TEST(UrdfModelErrors, MissingMeshAcceptedWhenNotRequired) {
  const TempDir tmp;
  UrdfParseOptions options;
  options.require_meshes = false;
  const UrdfModel m = parseUrdfString(armWithLink(R"(
  <link name="arm">
    <inertial><origin xyz="0 0 -0.25"/><mass value="1.5"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial>
    <visual><geometry><mesh filename="meshes/forearm.stl"/></geometry></visual>
  </link>)"),
                                      "lenient.urdf", tmp.path(), options);
  const auto& vis = m.links.at(static_cast<std::size_t>(m.linkIndex("arm"))).visuals;
  ASSERT_EQ(vis.size(), 1u);
  ASSERT_TRUE(std::holds_alternative<Mesh>(vis[0].shape));
  EXPECT_EQ(std::get<Mesh>(vis[0].shape).path, (tmp.path() / "meshes/forearm.stl").string());
}

TEST(UrdfModelErrors, PackageUriWithoutAssetsFolder) {
  const TempDir tmp;  // no folder called "assets" above it
  const std::string msg = parseError(armWithLink(R"(
  <link name="arm">
    <inertial><mass value="1.5"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial>
    <visual><geometry><mesh filename="package://robot/meshes/forearm.stl"/></geometry></visual>
  </link>)"),
                                     "package.urdf", tmp.path());
  EXPECT_CONTAINS(msg, "'arm'");
  EXPECT_CONTAINS(msg, "package://robot/meshes/forearm.stl");
}

TEST(UrdfModelErrors, NonPositiveBoxSize) {
  const std::string msg = parseError(armWithLink(R"(
  <link name="arm">
    <inertial><mass value="1.5"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial>
    <visual><geometry><box size="0.1 0 0.1"/></geometry></visual>
  </link>)"),
                                     "flat_box.urdf");
  EXPECT_CONTAINS(msg, "flat_box.urdf");
  EXPECT_CONTAINS(msg, "box");
}

TEST(UrdfModelErrors, TwoRootLinks) {
  // "loose" is attached to nothing: the model has two roots.
  const std::string msg = parseError(armWithLink(std::string(kGoodArmLink) + R"(
  <link name="loose">
    <inertial><mass value="1"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>
  </link>)"),
                                     "two_roots.urdf");
  EXPECT_CONTAINS(msg, "two_roots.urdf");
  EXPECT_CONTAINS(msg, "loose");
}

TEST(UrdfModelErrors, JointCycle) {
  // arm -> elbow -> forearm -> wrist -> arm: "arm" gets two parents.
  const std::string msg = parseError(arm(std::string(kGoodArmLink) + R"(
  <link name="forearm">
    <inertial><mass value="1"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>
  </link>
  <joint name="elbow" type="revolute"><parent link="arm"/><child link="forearm"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="3"/></joint>
  <joint name="wrist" type="revolute"><parent link="forearm"/><child link="arm"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="3"/></joint>)",
                                         kGoodShoulder),
                                     "cycle.urdf");
  EXPECT_CONTAINS(msg, "cycle.urdf");
  EXPECT_CONTAINS(msg, "'arm'");
  EXPECT_CONTAINS(msg, "loop");
}

TEST(UrdfModelErrors, LinkWithTwoParents) {
  // "forearm" hangs from both "arm" and the distractor "camera" (no loop, two parents).
  const std::string msg = parseError(arm(std::string(kGoodArmLink) + R"(
  <link name="forearm">
    <inertial><mass value="1"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>
  </link>
  <joint name="elbow" type="revolute"><parent link="arm"/><child link="forearm"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="3"/></joint>
  <joint name="strut" type="fixed"><parent link="camera"/><child link="forearm"/></joint>)",
                                         kGoodShoulder),
                                     "two_parents.urdf");
  EXPECT_CONTAINS(msg, "two_parents.urdf");
  EXPECT_CONTAINS(msg, "'forearm'");
  EXPECT_CONTAINS(msg, "two parents");
}

TEST(UrdfModelErrors, MissingFile) {
  const TempDir tmp;
  const fs::path file = tmp.path() / "does_not_exist.urdf";
  try {
    (void)parseUrdfFile(file);
    FAIL() << "expected ModelError";
  } catch (const ModelError& e) {
    EXPECT_CONTAINS(e.what(), file.string());
    EXPECT_CONTAINS(e.what(), "cannot open");
  }
}

TEST(UrdfModelErrors, UnknownLinkAndJointNames) {
  const UrdfModel m = parseUrdfString(arm(kGoodArmLink, kGoodShoulder), "good.urdf", ".");
  try {
    (void)m.linkIndex("elbow_link");
    FAIL() << "expected ModelError";
  } catch (const ModelError& e) {
    EXPECT_CONTAINS(e.what(), "good.urdf");
    EXPECT_CONTAINS(e.what(), "'elbow_link'");
  }
  try {
    (void)m.jointIndex("elbow");
    FAIL() << "expected ModelError";
  } catch (const ModelError& e) {
    EXPECT_CONTAINS(e.what(), "good.urdf");
    EXPECT_CONTAINS(e.what(), "'elbow'");
  }
}

// ---------------------------------------------------------------------------------------
// Hostile input (issue 13, item 8; docs/reliability.md, "Parsers"): values that are not
// finite numbers, absurd sizes and nesting. urdfdom logs a value it cannot read (nan, inf,
// 1e400) as an error and still returns the model with that link cut short; the loader
// refuses the model with urdfdom's message, which names the link or joint and the value.

TEST(UrdfModelHostile, NanMassNamesTheLinkAndTheValue) {
  // Was "mass must be positive and finite (got 0 kg)": urdfdom had dropped the value.
  const std::string msg = parseError(armWithLink(R"(
  <link name="arm">
    <inertial><mass value="nan"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial>
  </link>)"),
                                     "nan_mass.urdf");
  EXPECT_CONTAINS(msg, "nan_mass.urdf");
  EXPECT_CONTAINS(msg, "mass [nan] is not a float");
  EXPECT_CONTAINS(msg, "Link [arm]");
  EXPECT_EQ(msg.find("got 0 kg"), std::string::npos) << msg;
}

TEST(UrdfModelHostile, NanBoxSizeIsRefused) {
  // Was accepted: urdfdom dropped the visual, the link came out without it.
  const std::string msg = parseError(armWithLink(R"(
  <link name="arm">
    <inertial><mass value="1.5"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial>
    <visual><geometry><box size="0.1 nan 0.1"/></geometry></visual>
  </link>)"),
                                     "nan_box.urdf");
  EXPECT_CONTAINS(msg, "nan_box.urdf");
  EXPECT_CONTAINS(msg, "[nan]");
  EXPECT_CONTAINS(msg, "visual element for Link [arm]");
}

TEST(UrdfModelHostile, NonFiniteTextAnywhereIsRefusedNamingTheElement) {
  // One value at a time, in each kind of attribute the loader reads; inf and 1e400 as nan.
  struct Case {
    std::string link, joint;  // replacements for the arm link and the shoulder joint
    const char* named;        // what the message must name
  };
  const std::string inertia = R"(<inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/>)";
  auto link = [&](const std::string& inside) { return "<link name=\"arm\"><inertial><mass value=\"1\"/>" + inertia + "</inertial>" + inside + "</link>"; };
  auto joint = [](const std::string& inside) {
    return "<joint name=\"shoulder\" type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/>" + inside + "</joint>";
  };
  const std::string limit = R"(<limit lower="-2" upper="2" effort="10" velocity="3"/>)";
  for (const char* bad : {"nan", "inf", "-inf", "1e400"}) {
    const std::string b = bad;
    const Case cases[] = {
        {"<link name=\"arm\"><inertial><mass value=\"1\"/><inertia ixx=\"" + b + "\" ixy=\"0\" ixz=\"0\" iyy=\"0.03\" iyz=\"0\" izz=\"0.001\"/></inertial></link>", kGoodShoulder, "Link [arm]"},
        {"<link name=\"arm\"><inertial><origin xyz=\"0 " + b + " 0\"/><mass value=\"1\"/>" + inertia + "</inertial></link>", kGoodShoulder, "Link [arm]"},
        {link("<visual><origin rpy=\"" + b + " 0 0\"/><geometry><sphere radius=\"0.1\"/></geometry></visual>"), kGoodShoulder, "Link [arm]"},
        {link("<collision><geometry><cylinder radius=\"" + b + "\" length=\"1\"/></geometry></collision>"), kGoodShoulder, "Link [arm]"},
        {link("<visual><geometry><mesh filename=\"a.stl\" scale=\"1 " + b + " 1\"/></geometry></visual>"), kGoodShoulder, "Link [arm]"},
        {kGoodArmLink, joint("<origin xyz=\"" + b + " 0 0\"/><axis xyz=\"0 1 0\"/>" + limit), "joint [shoulder]"},
        {kGoodArmLink, joint("<axis xyz=\"0 " + b + " 0\"/>" + limit), "joint [shoulder]"},
        {kGoodArmLink, joint("<axis xyz=\"0 1 0\"/><limit lower=\"-2\" upper=\"" + b + "\" effort=\"10\" velocity=\"3\"/>"), "joint [shoulder]"},
        {kGoodArmLink, joint("<axis xyz=\"0 1 0\"/>" + limit + "<dynamics damping=\"" + b + "\"/>"), "joint [shoulder]"},
    };
    for (const auto& c : cases) {
      SCOPED_TRACE(c.link + c.joint);
      const std::string msg = parseError(arm(c.link, c.joint), "bad_value.urdf");
      EXPECT_CONTAINS(msg, "bad_value.urdf");
      EXPECT_CONTAINS(msg, b);  // urdfdom quotes the text: "[nan]" or "(nan)"
      EXPECT_CONTAINS(msg, c.named);
    }
  }
}

TEST(UrdfModelHostile, FiniteValuesThatOverflowAreRefused) {
  // Readable numbers whose use overflows: an axis of length 1.4e308 * sqrt 2, an inertia
  // whose eigen-decomposition overflows.
  std::string msg = parseError(armWithShoulder(R"(
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="1e308 1e308 0"/><limit lower="-2" upper="2" effort="10" velocity="3"/></joint>)"),
                               "long_axis.urdf");
  EXPECT_CONTAINS(msg, "joint 'shoulder'");
  EXPECT_CONTAINS(msg, "axis");
  msg = parseError(armWithLink(R"(
  <link name="arm">
    <inertial><mass value="1"/><inertia ixx="1e308" ixy="1e308" ixz="1e308" iyy="1e308" iyz="1e308" izz="1e308"/></inertial>
  </link>)"),
                   "huge_inertia.urdf");
  EXPECT_CONTAINS(msg, "link 'arm'");
  EXPECT_CONTAINS(msg, "inertia");
}

TEST(UrdfModelHostile, LimitsOutOfOrderOrNegativeAreRefused) {
  std::string msg = parseError(armWithShoulder(R"(
  <joint name="shoulder" type="prismatic"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="0.5" upper="-0.5" effort="10" velocity="3"/></joint>)"),
                               "limits.urdf");
  EXPECT_CONTAINS(msg, "limits.urdf: joint 'shoulder'");
  EXPECT_CONTAINS(msg, "lower 0.5 is above upper -0.5");
  msg = parseError(armWithShoulder(R"(
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="-10" velocity="3"/></joint>)"),
                   "effort.urdf");
  EXPECT_CONTAINS(msg, "joint 'shoulder'");
  EXPECT_CONTAINS(msg, "effort -10");
}

TEST(UrdfModelHostile, ZeroMeshScaleIsRefused) {
  const std::string msg = parseError(armWithLink(R"(
  <link name="arm">
    <inertial><mass value="1.5"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial>
    <visual><geometry><mesh filename="a.stl" scale="1 0 1"/></geometry></visual>
  </link>)"),
                                     "scale.urdf", ".", UrdfParseOptions{true, false});
  EXPECT_CONTAINS(msg, "link 'arm' visual 0");
  EXPECT_CONTAINS(msg, "mesh scale must be finite and non-zero (got (1 0 1))");
}

TEST(UrdfModelHostile, ElementsNested100kDeepAreRefusedWithoutCrash) {
  // TinyXML parses and frees elements recursively: this overflowed the stack.
  std::string xml = "<robot name=\"deep\"><link name=\"base\">";
  for (int i = 0; i < 100000; ++i) xml += "<a>";
  for (int i = 0; i < 100000; ++i) xml += "</a>";
  xml += "</link></robot>";
  const std::string msg = parseError(xml, "deep.urdf");
  EXPECT_CONTAINS(msg, "deep.urdf");
  EXPECT_CONTAINS(msg, "nested deeper than 64 levels");
  // Not counted: comments, CDATA, declarations, quoted '>' and self-closing elements.
  EXPECT_EQ(parsers::xmlNestingDepth("<?xml version=\"1.0\"?><!-- <a><a> --><r x='>' y=\"<b>\"><![CDATA[<c><c>]]><d/><e></e></r>", 100), 2);
}

TEST(UrdfModelHostile, JointLoopWithoutARootIsRefusedBeforeUrdfdomLeaksIt) {
  // base -> arm -> base: every link has a parent, urdfdom finds no root and drops the model
  // with the shared_ptr loop inside (found by fuzz_urdf under LeakSanitizer; the input is
  // fuzz/regressions/urdf/leak_joint_loop_without_root.urdf). Refused before urdfdom runs.
  const std::string msg = parseError(armWithShoulder(std::string(kGoodShoulder) + R"(
  <joint name="back" type="fixed"><parent link="arm"/><child link="base"/></joint>)"),
                                     "no_root_loop.urdf");
  EXPECT_CONTAINS(msg, "no_root_loop.urdf");
  EXPECT_CONTAINS(msg, "the joints form a loop through link");
  // A joint that is its own link's parent, too.
  EXPECT_CONTAINS(parseError(armWithShoulder(std::string(kGoodShoulder) + R"(
  <joint name="self" type="fixed"><parent link="camera"/><child link="camera"/></joint>)"),
                             "self.urdf"),
                  "loop through link 'camera'");
  // Joints in comments, or not directly in <robot>, are not joints.
  EXPECT_NO_THROW((void)parseUrdfString(arm(std::string(kGoodArmLink) + R"(
  <!-- <joint name="back" type="fixed"><parent link="arm"/><child link="base"/></joint> -->
  <transmission name="t"><joint name="shoulder"><parent link="arm"/><child link="base"/></joint></transmission>)",
                                            kGoodShoulder),
                                        "comment.urdf", "."));
}

TEST(UrdfModelHostile, TextThatIsNotUtf8OrHoldsNulIsRefusedBeforeTinyXml) {
  // A multi-byte character cut off at the end of the text made TinyXML read past the end
  // (heap-buffer-overflow under ASan, found by fuzz_urdf; the input is
  // fuzz/regressions/urdf/heap_overflow_cut_utf8_at_end.urdf).
  std::string msg = parseError("<robot name=\"r\"><link name=\"base\"><visual><origin rpy=\"1.\xdc\xdc\xdcr\xdcm\xdc", "cut.urdf");
  EXPECT_CONTAINS(msg, "cut.urdf: invalid URDF: text that is not valid UTF-8 at byte");
  msg = parseError(std::string("<robot name=\"r\"><link name=\"base\"/>\0</robot>", 44), "nul.urdf");
  EXPECT_CONTAINS(msg, "nul.urdf: invalid URDF: a NUL byte at byte 35");
  // Latin-1 is not UTF-8; UTF-8 (here in a comment and a name) is read.
  EXPECT_CONTAINS(parseError(armWithLink(std::string(kGoodArmLink) + "<!-- caf\xe9 -->"), "latin1.urdf"), "not valid UTF-8");
  EXPECT_NO_THROW((void)parseUrdfString(arm(std::string(kGoodArmLink) + "<!-- caf\xc3\xa9, \xe2\x82\xac, \xf0\x9f\xa4\x96 -->", kGoodShoulder),
                                        "utf8.urdf", "."));
}

TEST(UrdfModelHostile, FolderAndHugeFileAreRefusedNamingThem) {
  const TempDir tmp;
  try {
    (void)parseUrdfFile(tmp.path());
    FAIL() << "expected ModelError";
  } catch (const ModelError& e) {
    EXPECT_CONTAINS(e.what(), tmp.path().string());
    EXPECT_CONTAINS(e.what(), "is a folder, not a URDF file");
  }
  const fs::path big = tmp.path() / "big.urdf";
  writeFileMakingFolders(big, "<robot/>");
  fs::resize_file(big, kMaxUrdfBytes + 1);  // sparse
  try {
    (void)parseUrdfFile(big);
    FAIL() << "expected ModelError";
  } catch (const ModelError& e) {
    EXPECT_CONTAINS(e.what(), big.string());
    EXPECT_CONTAINS(e.what(), "more than the limit of 16777216 bytes");
  }
}

// ---------------------------------------------------------------------------------------
// Fixed and floating base.

TEST(UrdfModelBase, FixedBaseRootMayHaveNoInertial) {
  const UrdfModel m = parseUrdfString(arm(kGoodArmLink, kGoodShoulder), "good.urdf", ".");
  EXPECT_EQ(m.links[0].name, "base");
  EXPECT_FALSE(m.links[0].inertial.has_value());
}

TEST(UrdfModelBase, FloatingRootNeedsInertial) {
  UrdfParseOptions options;
  options.fixed_base = false;
  const std::string msg = parseError(arm(kGoodArmLink, kGoodShoulder), "floating_root.urdf", ".", options);
  EXPECT_CONTAINS(msg, "floating_root.urdf");
  EXPECT_CONTAINS(msg, "'base'");
  EXPECT_CONTAINS(msg, "<inertial>");
}

TEST(UrdfModelBase, FloatingRootWithInertialAccepted) {
  UrdfParseOptions options;
  options.fixed_base = false;
  const std::string xml = R"(<robot name="puck">
  <link name="body"><inertial><mass value="2"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
</robot>)";
  const UrdfModel m = parseUrdfString(xml, "puck.urdf", ".", options);
  ASSERT_EQ(m.links.size(), 1u);
  EXPECT_TRUE(m.joints.empty());
  ASSERT_TRUE(m.links[0].inertial.has_value());
  EXPECT_EQ(m.links[0].inertial->mass, 2.0);
}

// ---------------------------------------------------------------------------------------
// What a valid model turns into.

// Links and joints are listed children-first and out of order in the file; the model
// must come out with parents first. Tree: base -> j_a -> a -> j_b -> b -> j_c -> c,
// and a -> j_d -> d (fixed).
constexpr const char* kScrambledTree = R"(<?xml version="1.0"?>
<robot name="scrambled">
  <joint name="j_c" type="prismatic"><parent link="b"/><child link="c"/>
    <origin xyz="0.3 0 0"/><axis xyz="3 0 4"/><limit lower="-0.1" upper="0.25" effort="80" velocity="0.5"/>
    <dynamics damping="0.7" friction="0.05"/></joint>
  <link name="c"><inertial><mass value="0.5"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial></link>
  <link name="d"><inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <joint name="j_b" type="continuous"><parent link="a"/><child link="b"/>
    <origin xyz="0 0.2 0" rpy="0.3 -0.4 1.1"/><axis xyz="0 0 -2"/></joint>
  <link name="b"><inertial><mass value="1"/><inertia ixx="1e-2" ixy="0" ixz="0" iyy="1e-2" iyz="0" izz="1e-2"/></inertial></link>
  <joint name="j_d" type="fixed"><parent link="a"/><child link="d"/><origin xyz="0 0 0.05"/></joint>
  <link name="a"><inertial><mass value="2"/><inertia ixx="2e-2" ixy="0" ixz="0" iyy="2e-2" iyz="0" izz="2e-2"/></inertial></link>
  <joint name="j_a" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.5"/><axis xyz="1 1 0"/><limit lower="-1.5" upper="1.25" effort="40" velocity="2.5"/></joint>
  <link name="base"/>
</robot>)";

TEST(UrdfModelParse, ParentsPrecedeChildren) {
  const UrdfModel m = parseUrdfString(kScrambledTree, "scrambled.urdf", ".");
  ASSERT_EQ(m.links.size(), 5u);
  ASSERT_EQ(m.joints.size(), 4u);
  EXPECT_EQ(m.links[0].name, "base");
  for (std::size_t k = 0; k < m.joints.size(); ++k) {
    const UrdfJoint& j = m.joints[k];
    EXPECT_EQ(j.child, static_cast<int>(k) + 1) << j.name;
    EXPECT_GE(j.parent, 0) << j.name;
    EXPECT_LT(j.parent, j.child) << j.name;
  }
  // The tree as written in the file, independent of the order chosen.
  auto parentOf = [&](const std::string& link) {
    const int child = m.linkIndex(link);
    return m.links.at(static_cast<std::size_t>(m.joints.at(static_cast<std::size_t>(child - 1)).parent)).name;
  };
  auto jointOf = [&](const std::string& link) {
    return m.joints.at(static_cast<std::size_t>(m.linkIndex(link) - 1)).name;
  };
  EXPECT_EQ(parentOf("a"), "base");
  EXPECT_EQ(parentOf("b"), "a");
  EXPECT_EQ(parentOf("c"), "b");
  EXPECT_EQ(parentOf("d"), "a");
  EXPECT_EQ(jointOf("a"), "j_a");
  EXPECT_EQ(jointOf("b"), "j_b");
  EXPECT_EQ(jointOf("c"), "j_c");
  EXPECT_EQ(jointOf("d"), "j_d");
  // linkIndex / jointIndex agree with the lists.
  for (std::size_t i = 0; i < m.links.size(); ++i) EXPECT_EQ(m.linkIndex(m.links[i].name), static_cast<int>(i));
  for (std::size_t i = 0; i < m.joints.size(); ++i) EXPECT_EQ(m.jointIndex(m.joints[i].name), static_cast<int>(i));
}

TEST(UrdfModelParse, JointTypesAndMovableNames) {
  const UrdfModel m = parseUrdfString(kScrambledTree, "scrambled.urdf", ".");
  EXPECT_EQ(m.joints[static_cast<std::size_t>(m.jointIndex("j_a"))].type, JointType::kRevolute);
  EXPECT_EQ(m.joints[static_cast<std::size_t>(m.jointIndex("j_b"))].type, JointType::kContinuous);
  EXPECT_EQ(m.joints[static_cast<std::size_t>(m.jointIndex("j_c"))].type, JointType::kPrismatic);
  EXPECT_EQ(m.joints[static_cast<std::size_t>(m.jointIndex("j_d"))].type, JointType::kFixed);
  EXPECT_FALSE(m.joints[static_cast<std::size_t>(m.jointIndex("j_d"))].movable());
  // Movable joints in tree order: every movable joint once, the fixed one left out, and
  // each joint after its parent's joint.
  const auto names = m.movableJointNames();
  ASSERT_EQ(names.size(), 3u);
  std::vector<std::string> expected;
  for (const auto& j : m.joints) {
    if (j.name != "j_d") expected.push_back(j.name);
  }
  EXPECT_EQ(names, expected);
  EXPECT_EQ(names.front(), "j_a");
}

TEST(UrdfModelParse, AxesAreNormalised) {
  const UrdfModel m = parseUrdfString(kScrambledTree, "scrambled.urdf", ".");
  // (1,1,0)/sqrt 2, (0,0,-2)/2, (3,0,4)/5: exact up to one rounding of the division.
  const double r = 1.0 / std::sqrt(2.0);
  EXPECT_LE((m.joints[static_cast<std::size_t>(m.jointIndex("j_a"))].axis_J - Eigen::Vector3d(r, r, 0)).norm(), 1e-15);
  EXPECT_LE((m.joints[static_cast<std::size_t>(m.jointIndex("j_b"))].axis_J - Eigen::Vector3d(0, 0, -1)).norm(), 1e-15);
  EXPECT_LE((m.joints[static_cast<std::size_t>(m.jointIndex("j_c"))].axis_J - Eigen::Vector3d(0.6, 0, 0.8)).norm(), 1e-15);
}

TEST(UrdfModelParse, LimitsAndDynamicsRead) {
  const UrdfModel m = parseUrdfString(kScrambledTree, "scrambled.urdf", ".");
  const UrdfJoint& ja = m.joints[static_cast<std::size_t>(m.jointIndex("j_a"))];
  EXPECT_EQ(ja.lower, -1.5);
  EXPECT_EQ(ja.upper, 1.25);
  EXPECT_EQ(ja.effort, 40.0);
  EXPECT_EQ(ja.velocity, 2.5);
  const UrdfJoint& jc = m.joints[static_cast<std::size_t>(m.jointIndex("j_c"))];
  EXPECT_EQ(jc.lower, -0.1);
  EXPECT_EQ(jc.upper, 0.25);
  EXPECT_EQ(jc.effort, 80.0);
  EXPECT_EQ(jc.velocity, 0.5);
  EXPECT_EQ(jc.damping, 0.7);
  EXPECT_EQ(jc.friction, 0.05);
  // A continuous joint without <limit> or <dynamics>: zeros ("not given").
  const UrdfJoint& jb = m.joints[static_cast<std::size_t>(m.jointIndex("j_b"))];
  EXPECT_EQ(jb.effort, 0.0);
  EXPECT_EQ(jb.velocity, 0.0);
  EXPECT_EQ(jb.damping, 0.0);
  EXPECT_EQ(jb.friction, 0.0);
}

// URDF's rpy is extrinsic roll about x, then pitch about y, then yaw about z (all fixed
// axes): R = Rz(yaw) Ry(pitch) Rx(roll), built here with Eigen independently of urdfdom.
Eigen::Matrix3d rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

TEST(UrdfModelParse, JointOrigins) {
  const UrdfModel m = parseUrdfString(kScrambledTree, "scrambled.urdf", ".");
  const UrdfJoint& jb = m.joints[static_cast<std::size_t>(m.jointIndex("j_b"))];
  // urdfdom goes rpy -> quaternion -> the engine's matrix: a few ulps of 1.
  EXPECT_LE((jb.X_PJ.linear() - rpy(0.3, -0.4, 1.1)).norm(), 1e-14);
  EXPECT_LE((jb.X_PJ.translation() - Eigen::Vector3d(0, 0.2, 0)).norm(), 1e-15);
  const UrdfJoint& jd = m.joints[static_cast<std::size_t>(m.jointIndex("j_d"))];
  EXPECT_LE((jd.X_PJ.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  EXPECT_LE((jd.X_PJ.translation() - Eigen::Vector3d(0, 0, 0.05)).norm(), 1e-15);
}

TEST(UrdfModelParse, InertialOriginRotationAndFullTensor) {
  const std::string xml = arm(R"(
  <link name="arm">
    <inertial><origin xyz="0.1 -0.02 -0.25" rpy="0.2 0.5 -0.7"/><mass value="1.75"/>
      <inertia ixx="0.05" ixy="0.004" ixz="-0.003" iyy="0.04" iyz="0.002" izz="0.03"/></inertial>
  </link>)",
                              kGoodShoulder);
  const UrdfModel m = parseUrdfString(xml, "inertial.urdf", ".");
  const UrdfLink& l = m.links.at(static_cast<std::size_t>(m.linkIndex("arm")));
  ASSERT_TRUE(l.inertial.has_value());
  EXPECT_EQ(l.inertial->mass, 1.75);
  EXPECT_LE((l.inertial->X_LI.translation() - Eigen::Vector3d(0.1, -0.02, -0.25)).norm(), 1e-15);
  EXPECT_LE((l.inertial->X_LI.linear() - rpy(0.2, 0.5, -0.7)).norm(), 1e-14);
  Eigen::Matrix3d I_expected;
  I_expected << 0.05, 0.004, -0.003,  //
      0.004, 0.04, 0.002,             //
      -0.003, 0.002, 0.03;
  EXPECT_EQ(l.inertial->I_I, I_expected);  // copied, not computed: exact
  // The distractor keeps its own inertial.
  const UrdfLink& cam = m.links.at(static_cast<std::size_t>(m.linkIndex("camera")));
  ASSERT_TRUE(cam.inertial.has_value());
  EXPECT_EQ(cam.inertial->mass, 0.2);
}

TEST(UrdfModelParse, VisualsCollisionsAndMaterials) {
  const TempDir tmp;
  writeFileMakingFolders(tmp.path() / "meshes" / "forearm.stl", "solid x\nendsolid x\n");  // only its existence is checked here
  const std::string xml = R"(<?xml version="1.0"?>
<robot name="looks">
  <material name="blue"><color rgba="0 0 1 1"/></material>
  <link name="base">
    <visual><origin xyz="0 0 0.05" rpy="0 0 0.5"/><geometry><box size="0.4 0.3 0.1"/></geometry>
      <material name="blue"/></visual>
  </link>
  <link name="arm">
    <inertial><mass value="1"/><inertia ixx="1e-2" ixy="0" ixz="0" iyy="1e-2" iyz="0" izz="1e-2"/></inertial>
    <visual><geometry><cylinder radius="0.04" length="0.5"/></geometry>
      <material name="red"><color rgba="1 0 0 0.5"/></material></visual>
    <visual><origin xyz="0 0 0.25"/><geometry><sphere radius="0.06"/></geometry></visual>
    <visual><origin xyz="0.1 0.2 0.3" rpy="0.1 0.2 0.3"/>
      <geometry><mesh filename="meshes/forearm.stl" scale="0.001 0.002 0.003"/></geometry></visual>
    <collision><origin xyz="0 0 -0.1"/><geometry><cylinder radius="0.05" length="0.6"/></geometry></collision>
  </link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="3"/></joint>
</robot>)";
  const UrdfModel m = parseUrdfString(xml, "looks.urdf", tmp.path());

  const UrdfLink& base = m.links.at(0);
  ASSERT_EQ(base.visuals.size(), 1u);
  ASSERT_TRUE(std::holds_alternative<Box>(base.visuals[0].shape));
  EXPECT_EQ(std::get<Box>(base.visuals[0].shape).size, Eigen::Vector3d(0.4, 0.3, 0.1));
  EXPECT_LE((base.visuals[0].X_LG.translation() - Eigen::Vector3d(0, 0, 0.05)).norm(), 1e-15);
  EXPECT_LE((base.visuals[0].X_LG.linear() - rpy(0, 0, 0.5)).norm(), 1e-14);
  // A reference to a material defined at the top level takes its colour.
  EXPECT_EQ(base.visuals[0].material, "blue");
  EXPECT_EQ(base.visuals[0].rgba, (Rgba{0, 0, 1, 1}));

  const UrdfLink& a = m.links.at(static_cast<std::size_t>(m.linkIndex("arm")));
  ASSERT_EQ(a.visuals.size(), 3u);
  ASSERT_TRUE(std::holds_alternative<Cylinder>(a.visuals[0].shape));
  EXPECT_EQ(std::get<Cylinder>(a.visuals[0].shape).radius, 0.04);
  EXPECT_EQ(std::get<Cylinder>(a.visuals[0].shape).length, 0.5);
  EXPECT_EQ(a.visuals[0].material, "red");
  EXPECT_EQ(a.visuals[0].rgba, (Rgba{1, 0, 0, 0.5}));

  ASSERT_TRUE(std::holds_alternative<Sphere>(a.visuals[1].shape));
  EXPECT_EQ(std::get<Sphere>(a.visuals[1].shape).radius, 0.06);
  EXPECT_LE((a.visuals[1].X_LG.translation() - Eigen::Vector3d(0, 0, 0.25)).norm(), 1e-15);
  // No material: the documented default colour and no name.
  EXPECT_EQ(a.visuals[1].material, "");
  EXPECT_EQ(a.visuals[1].rgba, Geometry{}.rgba);

  ASSERT_TRUE(std::holds_alternative<Mesh>(a.visuals[2].shape));
  const Mesh& mesh = std::get<Mesh>(a.visuals[2].shape);
  EXPECT_EQ(fs::path(mesh.path), tmp.path() / "meshes" / "forearm.stl");  // relative to base_dir
  EXPECT_TRUE(fs::equivalent(mesh.path, tmp.path() / "meshes" / "forearm.stl"));
  EXPECT_EQ(mesh.scale, Eigen::Vector3d(0.001, 0.002, 0.003));
  EXPECT_LE((a.visuals[2].X_LG.translation() - Eigen::Vector3d(0.1, 0.2, 0.3)).norm(), 1e-15);
  EXPECT_LE((a.visuals[2].X_LG.linear() - rpy(0.1, 0.2, 0.3)).norm(), 1e-14);

  ASSERT_EQ(a.collisions.size(), 1u);
  ASSERT_TRUE(std::holds_alternative<Cylinder>(a.collisions[0].shape));
  EXPECT_EQ(std::get<Cylinder>(a.collisions[0].shape).radius, 0.05);
  EXPECT_EQ(std::get<Cylinder>(a.collisions[0].shape).length, 0.6);
  EXPECT_LE((a.collisions[0].X_LG.translation() - Eigen::Vector3d(0, 0, -0.1)).norm(), 1e-15);
}

TEST(UrdfModelParse, MeshPathsFromAFileAreRelativeToItsFolder) {
  const TempDir tmp;
  const fs::path mesh = tmp.path() / "robot" / "meshes" / "arm.obj";
  writeFileMakingFolders(mesh, "v 0 0 0\n");
  const fs::path file = tmp.path() / "robot" / "urdf" / "arm.urdf";
  writeFileMakingFolders(file, armWithLink(R"(
  <link name="arm">
    <inertial><mass value="1.5"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial>
    <visual><geometry><mesh filename="../meshes/arm.obj"/></geometry></visual>
  </link>)"));
  const UrdfModel m = parseUrdfFile(file);
  EXPECT_EQ(m.source, file.string());
  const auto& vis = m.links.at(static_cast<std::size_t>(m.linkIndex("arm"))).visuals;
  ASSERT_EQ(vis.size(), 1u);
  const Mesh& got = std::get<Mesh>(vis[0].shape);
  EXPECT_TRUE(fs::equivalent(got.path, mesh)) << got.path;
  EXPECT_EQ(got.scale, Eigen::Vector3d(1, 1, 1));  // URDF's default scale
}

TEST(UrdfModelParse, PackageAndAbsoluteMeshPaths) {
  const TempDir tmp;
  const fs::path assets = tmp.path() / "assets";
  writeFileMakingFolders(assets / "meshes" / "link.stl", "solid x\nendsolid x\n");
  const fs::path absolute_mesh = tmp.path() / "elsewhere" / "cam.stl";
  writeFileMakingFolders(absolute_mesh, "solid y\nendsolid y\n");
  const std::string xml = arm(std::string(R"(
  <link name="arm">
    <inertial><mass value="1.5"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial>
    <visual><geometry><mesh filename="package://my_robot/meshes/link.stl"/></geometry></visual>
    <visual><geometry><mesh filename=")") + absolute_mesh.string() + R"("/></geometry></visual>
    <visual><geometry><mesh filename="file://)" + absolute_mesh.string() + R"("/></geometry></visual>
  </link>)",
                              kGoodShoulder);
  // The model sits two folders below assets/: package://NAME/rest is <assets>/rest.
  const UrdfModel m = parseUrdfString(xml, "package.urdf", assets / "my_robot" / "urdf");
  const auto& vis = m.links.at(static_cast<std::size_t>(m.linkIndex("arm"))).visuals;
  ASSERT_EQ(vis.size(), 3u);
  EXPECT_TRUE(fs::equivalent(std::get<Mesh>(vis[0].shape).path, assets / "meshes" / "link.stl"));
  EXPECT_EQ(std::get<Mesh>(vis[1].shape).path, absolute_mesh.string());
  EXPECT_EQ(std::get<Mesh>(vis[2].shape).path, absolute_mesh.string());
}

TEST(UrdfModelParse, ProjectAssetsParse) {
  // The project's own models pass the same checks (meshes included).
  for (const char* rel : {"arm2/arm2.urdf", "arm3/arm3.urdf"}) {
    const fs::path file = fs::path(FBSIM_ASSETS_DIR) / rel;
    const UrdfModel m = parseUrdfFile(file);
    EXPECT_FALSE(m.links.empty()) << rel;
    EXPECT_EQ(m.joints.size() + 1, m.links.size()) << rel;
  }
}

}  // namespace
}  // namespace fbsim::engine
