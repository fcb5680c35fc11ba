// Stewart geometry loader, presets, rotation convention and angular-velocity map.
#include "control/model/stewart_geometry.hpp"
#include "control/parsers/stewart_geometry_file.hpp"
#include "control/model/stewart_kinematics.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "stewart_test_support.hpp"
#include "test_support.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <random>
#include <string>

namespace fc = fbsim::control;
using nlohmann::json;

namespace {

const std::string kAssets = FBSIM_ASSETS_DIR;
using fbsim::testing::stewartPreset;
constexpr double kPi = std::numbers::pi;

json readJson(const std::string& path) {
  std::ifstream in(path);
  json j;
  in >> j;
  return j;
}

json mathworksJson() { return readJson(fc::stewartPresetPath(kAssets, "mathworks")); }

// Expects stewartGeometryFromJson to throw a StewartGeometryError whose message names the
// source and `field_substring`.
void expectRejected(const json& j, const std::string& field_substring) {
  try {
    (void)fc::stewartGeometryFromJson(j, "inline.json");
    ADD_FAILURE() << "accepted a geometry that should fail on '" << field_substring << "'";
  } catch (const fc::StewartGeometryError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("inline.json"), std::string::npos) << msg;
    EXPECT_NE(msg.find(field_substring), std::string::npos) << msg;
  }
}

// Elementary rotations written out by hand: an independent path to R = Ry Rx Rz.
Eigen::Matrix3d Rx(double t) {
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t);
  return R;
}
Eigen::Matrix3d Ry(double t) {
  Eigen::Matrix3d R;
  R << std::cos(t), 0, std::sin(t), 0, 1, 0, -std::sin(t), 0, std::cos(t);
  return R;
}
Eigen::Matrix3d Rz(double t) {
  Eigen::Matrix3d R;
  R << std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t), 0, 0, 0, 1;
  return R;
}

}  // namespace

TEST(StewartGeometry, MathworksPresetMatchesIssueNumbers) {
  const fc::StewartGeometry g = stewartPreset("mathworks");
  EXPECT_EQ(g.name, "mathworks");
  EXPECT_FALSE(g.notes.empty());
  EXPECT_FALSE(g.lebret36.has_value());
  const double base_deg[6] = {-2.5, 2.5, 117.5, 122.5, -122.5, -117.5};
  const double plat_deg[6] = {-50, 50, 70, 170, -170, -70};
  for (int i = 0; i < 6; ++i) {
    // 1e-15: the loader computes r cos, r sin of the same angles; only rounding differs.
    EXPECT_NEAR(g.p_WB(0, i), 3.0 * std::cos(base_deg[i] * kPi / 180), 1e-14);
    EXPECT_NEAR(g.p_WB(1, i), 3.0 * std::sin(base_deg[i] * kPi / 180), 1e-14);
    EXPECT_EQ(g.p_WB(2, i), 0.0);
    EXPECT_NEAR(g.p_PT(0, i), std::cos(plat_deg[i] * kPi / 180), 1e-15);
    EXPECT_NEAR(g.p_PT(1, i), std::sin(plat_deg[i] * kPi / 180), 1e-15);
    EXPECT_EQ(g.p_PT(2, i), 0.0);
  }
  EXPECT_DOUBLE_EQ(g.neutral_height, 2.0);
  // Paper section 4.
  EXPECT_DOUBLE_EQ(g.platform_mass, 1216.9);
  EXPECT_TRUE(g.platform_inertia_principal.isApprox(Eigen::Vector3d(304.48, 304.48, 608.46)));
  EXPECT_DOUBLE_EQ(g.leg_upper.mass, 51.81);
  EXPECT_TRUE(g.leg_upper.inertia_principal.isApprox(Eigen::Vector3d(24.17, 24.17, 0.023)));
  EXPECT_DOUBLE_EQ(g.leg_lower.mass, 92.11);
  EXPECT_TRUE(g.leg_lower.inertia_principal.isApprox(Eigen::Vector3d(43.02, 43.02, 0.156)));
  EXPECT_TRUE(g.p_PC.isZero());
  EXPECT_TRUE(fc::stewartMassParameters(g).isApprox(Eigen::Vector3d(1216.9, 51.81, 92.11)));
}

TEST(StewartGeometry, MathworksEveryLegIs3p1538AtHome) {
  const fc::StewartGeometry g = stewartPreset("mathworks");
  const fc::StewartPoints p_WT = fc::stewartPlatformJointsWorld(g, fc::StewartVector6::Zero());
  for (int i = 0; i < 6; ++i) {
    // The issue quotes 3.1538 m (4 decimals): allow half a unit in the last place.
    EXPECT_NEAR((p_WT.col(i) - g.p_WB.col(i)).norm(), 3.1538, 5e-5) << "leg " << i + 1;
  }
  // Hand computation for leg 1: B = 3 (cos -2.5deg, sin -2.5deg, 0), T = (cos -50deg, sin -50deg, 2).
  const double dx = std::cos(-50 * kPi / 180) - 3 * std::cos(-2.5 * kPi / 180);
  const double dy = std::sin(-50 * kPi / 180) - 3 * std::sin(-2.5 * kPi / 180);
  EXPECT_NEAR((p_WT.col(0) - g.p_WB.col(0)).norm(), std::sqrt(dx * dx + dy * dy + 4.0), 1e-14);
}

TEST(StewartGeometry, PartLengthsAreThoseOfSolidCylindersWithTheGivenInertia) {
  // Recorded choice (notes field): l = sqrt((12 I_t - 6 I_a) / m), COM at l / 2.
  for (const char* name : {"mathworks", "lebret36"}) {
    const fc::StewartGeometry g = stewartPreset(name);
    for (const fc::StewartLegPart* part : {&g.leg_lower, &g.leg_upper}) {
      const Eigen::Vector3d& I = part->inertia_principal;
      const double l = std::sqrt((12 * I(0) - 6 * I(2)) / part->mass);
      // The files store 7 significant digits: 1e-6 m.
      EXPECT_NEAR(part->length, l, 1e-6) << name;
      EXPECT_NEAR(part->com_from_joint, part->length / 2, 1e-9) << name;
    }
    // Telescope limits: [upper length, lower + upper length], stored rounded inwards to 0.1 mm.
    EXPECT_GE(g.leg_length_min, g.leg_upper.length);
    EXPECT_NEAR(g.leg_length_min, g.leg_upper.length, 1e-4);
    EXPECT_LE(g.leg_length_max, g.leg_upper.length + g.leg_lower.length);
    EXPECT_NEAR(g.leg_length_max, g.leg_upper.length + g.leg_lower.length, 1e-4);
  }
}

TEST(StewartGeometry, Lebret36PresetHasTheAppendixShape) {
  const fc::StewartGeometry g = stewartPreset("lebret36");
  ASSERT_TRUE(g.lebret36.has_value());
  const double a = g.lebret36->a, b = g.lebret36->b, d = g.lebret36->d;
  const double R = std::sqrt((b * b + b * d + d * d) / 3.0);
  for (int i = 0; i < 6; ++i) {
    // 1e-14: rounding in sums of a few O(1) terms.
    EXPECT_NEAR(g.p_WB.col(i).norm(), R, 1e-14) << "base joint " << i + 1 << " on the circle";
    EXPECT_NEAR(g.p_PT.col(i).norm(), a / std::sqrt(3.0), 1e-14);
    // sides alternate b (1-2, 3-4, 5-6) and d (2-3, 4-5, 6-1)
    const double side = (g.p_WB.col((i + 1) % 6) - g.p_WB.col(i)).norm();
    EXPECT_NEAR(side, i % 2 == 0 ? b : d, 1e-14) << "base side " << i + 1 << "-" << (i + 1) % 6 + 1;
  }
  // legs 1-2, 3-4, 5-6 share a platform vertex; vertices form a triangle of side a
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(g.p_PT.col(2 * k).isApprox(g.p_PT.col(2 * k + 1)));
    EXPECT_NEAR((g.p_PT.col(2 * k) - g.p_PT.col((2 * k + 2) % 6)).norm(), a, 1e-14);
  }
  // vertex 1 at angle pi/3, vertex 2 at pi, vertex 3 at -pi/3
  EXPECT_NEAR(std::atan2(g.p_PT(1, 0), g.p_PT(0, 0)), kPi / 3, 1e-14);
  EXPECT_NEAR(std::abs(std::atan2(g.p_PT(1, 2), g.p_PT(0, 2))), kPi, 1e-14);
  EXPECT_NEAR(std::atan2(g.p_PT(1, 4), g.p_PT(0, 4)), -kPi / 3, 1e-14);
  // Threefold symmetry: rotating the base by 120 deg maps leg i to leg i+2.
  const Eigen::Matrix3d R120 = Rz(2 * kPi / 3);
  for (int i = 0; i < 6; ++i)
    EXPECT_TRUE((R120 * g.p_WB.col(i) - g.p_WB.col((i + 2) % 6)).norm() < 1e-13) << "leg " << i + 1;
}

TEST(StewartGeometry, PresetPathResolution) {
  EXPECT_TRUE(std::filesystem::exists(fc::stewartPresetPath(kAssets, "mathworks")));
  EXPECT_THROW((void)fc::stewartPresetPath(kAssets, "no_such_preset"), fc::StewartGeometryError);
  EXPECT_THROW((void)fc::stewartPresetPath(kAssets, ""), fc::StewartGeometryError);
  EXPECT_THROW((void)fc::stewartPresetPath(kAssets, "../stewart/mathworks"), fc::StewartGeometryError);
  EXPECT_THROW((void)fc::stewartPresetPath("/nonexistent_dir", "mathworks"), fc::StewartGeometryError);
}

TEST(StewartGeometry, MissingFileAndBadJsonNameTheFile) {
  const std::string missing = "/nonexistent_dir/geometry.json";
  try {
    (void)fc::loadStewartGeometry(missing);
    FAIL() << "no exception";
  } catch (const fc::StewartGeometryError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const std::string bad = (std::filesystem::temp_directory_path() / "fbsim_stewart_bad_geometry.json").string();
  {
    std::ofstream out(bad);
    out << "{ \"name\": \"x\", ";  // truncated
  }
  try {
    (void)fc::loadStewartGeometry(bad);
    FAIL() << "no exception";
  } catch (const fc::StewartGeometryError& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("JSON"), std::string::npos) << e.what();
  }
  std::filesystem::remove(bad);
}

TEST(StewartGeometry, MalformedFieldsAreRejectedByName) {
  json j;
  j = mathworksJson(); j.erase("neutral_height"); expectRejected(j, "neutral_height");
  j = mathworksJson(); j["neutral_height"] = -1.0; expectRejected(j, "neutral_height");
  j = mathworksJson(); j["neutral_height"] = "2"; expectRejected(j, "neutral_height");
  j = mathworksJson(); j["nuetral_height"] = 2.0; expectRejected(j, "nuetral_height");
  j = mathworksJson(); j.erase("notes"); expectRejected(j, "notes");
  j = mathworksJson(); j["platform"]["mass"] = 0.0; expectRejected(j, "platform.mass");
  j = mathworksJson(); j["platform"].erase("com_P"); expectRejected(j, "platform.com_P");
  j = mathworksJson(); j["platform"]["inertia_principal"] = {1.0, 1.0}; expectRejected(j, "platform.inertia_principal");
  j = mathworksJson(); j["platform"]["inertia_principal"] = {1.0, 1.0, 3.0}; expectRejected(j, "triangle");
  j = mathworksJson(); j["leg_upper"]["mass"] = -51.81; expectRejected(j, "leg_upper.mass");
  j = mathworksJson(); j["leg_lower"]["inertia_principal"] = {43.02, 0.0, 0.156}; expectRejected(j, "leg_lower.inertia_principal");
  j = mathworksJson(); j["leg_lower"]["com_from_joint"] = 3.0; expectRejected(j, "leg_lower.com_from_joint");
  j = mathworksJson(); j["leg_upper"]["length"] = 0.0; expectRejected(j, "leg_upper.length");
  j = mathworksJson(); j["base_joints_W"]["angles_deg"] = {0, 1, 2, 3, 4}; expectRejected(j, "base_joints_W.angles_deg");
  j = mathworksJson(); j["base_joints_W"]["radius"] = 0.0; expectRejected(j, "base_joints_W.radius");
  j = mathworksJson(); j["platform_joints_P"] = json::array({{1, 0, 0}, {0, 1, 0}}); expectRejected(j, "platform_joints_P");
  j = mathworksJson();
  j["base_joints_W"] = json::array({{3, 0, 0}, {0, 3, 0}, {-3, 0, 0}, {0, -3, 0}, {2, 2, 0.5}, {2, -2, 0}});
  expectRejected(j, "base_joints_W[4]");
  j = mathworksJson(); j["leg_length_limits"]["max"] = 1.0; expectRejected(j, "leg_length_limits");
  j = mathworksJson(); j["leg_length_limits"]["min"] = 3.2; expectRejected(j, "leg_length_limits");  // home legs 3.15 m
  j = mathworksJson(); j["appendix_3_6"] = {{"a", 2.0}, {"b", 5.0}, {"d", 0.5}}; expectRejected(j, "appendix_3_6");
  j = readJson(fc::stewartPresetPath(kAssets, "lebret36")); j["appendix_3_6"]["d"] = -0.5; expectRejected(j, "appendix_3_6");
  expectRejected(json::array({1, 2}), "top level");
}

TEST(StewartGeometry, ExplicitPointListEqualsCircleForm) {
  json j = mathworksJson();
  const fc::StewartGeometry g0 = fc::stewartGeometryFromJson(j, "circle");
  json pts = json::array();
  for (int i = 0; i < 6; ++i) pts.push_back({g0.p_WB(0, i), g0.p_WB(1, i), 0.0});
  j["base_joints_W"] = pts;
  const fc::StewartGeometry g1 = fc::stewartGeometryFromJson(j, "points");
  EXPECT_EQ(g0.p_WB, g1.p_WB);  // doubles round-trip exactly through JSON
}

TEST(StewartGeometry, RotationIsRyRxRz) {
  std::mt19937 rng(20240613);
  std::uniform_real_distribution<double> U(-3.0, 3.0);
  for (int n = 0; n < 100; ++n) {
    const Eigen::Vector3d ang(U(rng), U(rng), U(rng));
    const Eigen::Matrix3d R = fc::stewartRotation(ang);
    // 1e-14: a product of three rotation matrices, entries O(1).
    EXPECT_LT((R - Ry(ang(1)) * Rx(ang(0)) * Rz(ang(2))).norm(), 1e-14);
  }
}

TEST(StewartGeometry, AngularVelocityMapMatchesFiniteDifferenceOfRotation) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.2, 1.2);
  const double h = 1e-6;
  for (int n = 0; n < 100; ++n) {
    const Eigen::Vector3d ang(U(rng), U(rng), U(rng));
    const Eigen::Vector3d rate(U(rng), U(rng), U(rng));
    // [omega]x = R' R^T with R' by central differences along the angle rate.
    const Eigen::Matrix3d dR = (fc::stewartRotation(ang + h * rate) - fc::stewartRotation(ang - h * rate)) / (2 * h);
    const Eigen::Matrix3d W = dR * fc::stewartRotation(ang).transpose();
    const Eigen::Vector3d omega_fd(W(2, 1), W(0, 2), W(1, 0));
    // Central difference error ~ h^2 |R'''| + eps/h ~ 1e-12 + 1e-10: tolerance 1e-8.
    EXPECT_LT((fc::stewartAngularVelocityMap(ang) * rate - omega_fd).norm(), 1e-8);
    EXPECT_LT((W + W.transpose()).norm(), 1e-8);  // skew up to the same error
    const Eigen::Matrix3d I = fc::stewartAngularVelocityMap(ang) * fc::stewartInverseAngularVelocityMap(ang);
    EXPECT_LT((I - Eigen::Matrix3d::Identity()).norm(), 1e-13 / std::abs(std::cos(ang(0))));
    EXPECT_NEAR(fc::stewartAngularVelocityMap(ang).determinant(), std::cos(ang(0)), 1e-14);
  }
}

TEST(StewartGeometry, InverseAngularVelocityMapThrowsAtBetaHalfPi) {
  EXPECT_THROW((void)fc::stewartInverseAngularVelocityMap(Eigen::Vector3d(kPi / 2, 0.3, 0.1)), fc::StewartSingularityError);
  EXPECT_THROW((void)fc::stewartInverseAngularVelocityMap(Eigen::Vector3d(-kPi / 2, 0.0, 0.0)), fc::StewartSingularityError);
  EXPECT_NO_THROW((void)fc::stewartInverseAngularVelocityMap(Eigen::Vector3d(kPi / 2 - 1e-3, 0.0, 0.0)));
  EXPECT_THROW((void)fc::stewartInverseAngularVelocityMap(Eigen::Vector3d(kPi / 2 - 1e-3, 0.0, 0.0), 1e-2),
               fc::StewartSingularityError);
}

TEST(StewartGeometry, PlatformJointsAtHomeAreLiftedByNeutralHeight) {
  const fc::StewartGeometry g = stewartPreset("mathworks");
  const fc::StewartPoints p_WT = fc::stewartPlatformJointsWorld(g, fc::StewartVector6::Zero());
  for (int i = 0; i < 6; ++i)
    EXPECT_TRUE(p_WT.col(i).isApprox(g.p_PT.col(i) + Eigen::Vector3d(0, 0, g.neutral_height)));
  // A pure translation moves every joint by [X, Y, Z].
  fc::StewartVector6 q;
  q << 0.3, -0.2, 0.5, 0, 0, 0;
  const fc::StewartPoints moved = fc::stewartPlatformJointsWorld(g, q);
  for (int i = 0; i < 6; ++i) EXPECT_LT((moved.col(i) - p_WT.col(i) - q.head<3>()).norm(), 1e-15);
}

// ---------------------------------------------------------------------------------------
// Hostile input (issue 13, items 8 and 10; docs/reliability.md, "Parsers").

namespace {

using TempFolder = fbsim::testing::TempDir;

std::string write(const std::filesystem::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
  return file.string();
}

// The message of the StewartGeometryError that loading `path` throws.
std::string loadError(const std::string& path) {
  try {
    (void)fc::loadStewartGeometry(path);
  } catch (const fc::StewartGeometryError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected StewartGeometryError, got: " << e.what();
    return {};
  }
  ADD_FAILURE() << "accepted " << path;
  return {};
}

std::string rejection(const json& j) {
  try {
    (void)fc::stewartGeometryFromJson(j, "inline.json");
  } catch (const fc::StewartGeometryError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted";
  return {};
}

}  // namespace

TEST(StewartGeometryDegenerate, SixCoincidentBaseJointsAreRefused) {
  // Was accepted (cond J_L = 4.5e17): all legs start at one point, the platform turns about it.
  json j = mathworksJson();
  j["base_joints_W"] = {{"radius", 3.0}, {"angles_deg", {10, 10, 10, 10, 10, 10}}};
  const std::string msg = rejection(j);
  EXPECT_CONTAINS(msg, "inline.json");
  EXPECT_CONTAINS(msg, "field 'base_joints_W'");
  EXPECT_CONTAINS(msg, "all six joints are at one point");
}

TEST(StewartGeometryDegenerate, JointsOnTwoPointsOrOneLineAreRefused) {
  json j = mathworksJson();
  j["base_joints_W"] = {{"radius", 3.0}, {"angles_deg", {0, 0, 0, 120, 120, 120}}};
  std::string msg = rejection(j);
  EXPECT_CONTAINS(msg, "field 'base_joints_W'");
  EXPECT_CONTAINS(msg, "only 2 distinct points");
  j = mathworksJson();
  j["platform_joints_P"] = json::array({{-1, 0, 0}, {-0.6, 0, 0}, {-0.2, 0, 0}, {0.2, 0, 0}, {0.6, 0, 0}, {1, 0, 0}});
  msg = rejection(j);
  EXPECT_CONTAINS(msg, "field 'platform_joints_P'");
  EXPECT_CONTAINS(msg, "on one line");
}

TEST(StewartGeometryDegenerate, TheSameLegTwiceIsRefused) {
  json j = mathworksJson();
  // Leg 2 = leg 1: same base angle, same platform angle.
  j["base_joints_W"]["angles_deg"][1] = j["base_joints_W"]["angles_deg"][0];
  j["platform_joints_P"]["angles_deg"][1] = j["platform_joints_P"]["angles_deg"][0];
  const std::string msg = rejection(j);
  EXPECT_CONTAINS(msg, "legs 1 and 2 join the same base and platform points");
}

TEST(StewartGeometryDegenerate, SingularHomePoseIsRefusedByTheConditionNumber) {
  // Platform joints straight above the base joints: six vertical legs, the platform can
  // slide sideways at no change in leg length (J_L's X and Y columns are zero). Joints
  // are distinct and spread, so only the condition-number check can see it.
  json j = mathworksJson();
  j["platform_joints_P"] = j["base_joints_W"];
  j["neutral_height"] = 3.0;
  j["leg_length_limits"] = {{"min", 2.5}, {"max", 4.7}};
  const std::string msg = rejection(j);
  EXPECT_CONTAINS(msg, "inline.json");
  EXPECT_CONTAINS(msg, "nearly) singular at the home pose");
  EXPECT_CONTAINS(msg, "above the limit 1000000");
}

TEST(StewartGeometryDegenerate, ConditionLimitLeavesRoomForRealDesigns) {
  for (const char* name : {"mathworks", "lebret36"}) {
    const fc::StewartGeometry g = stewartPreset(name);
    EXPECT_LT(fc::stewartConditionNumber(fc::stewartLegJacobian(g, fc::StewartVector6::Zero())), 2.0) << name;
  }
  // The mathworks platform scaled down 100 times (a 1 cm platform): accepted.
  json j = mathworksJson();
  j["base_joints_W"]["radius"] = 0.03;
  j["platform_joints_P"]["radius"] = 0.01;
  j["neutral_height"] = 0.02;
  j["leg_length_limits"] = {{"min", 0.01}, {"max", 0.05}};
  EXPECT_NO_THROW((void)fc::stewartGeometryFromJson(j, "small.json"));
}

TEST(StewartGeometryFiles, FolderGivenAsGeometryIsNamed) {
  // Was "basic_filebuf::underflow error reading the file: Is a directory".
  const TempFolder tmp;
  const std::string msg = loadError(tmp.path().string());
  EXPECT_CONTAINS(msg, tmp.path().string());
  EXPECT_CONTAINS(msg, "is a folder, not a geometry file");
}

TEST(StewartGeometryFiles, NumberBeyondADoubleNamesTheFile) {
  const TempFolder tmp;
  std::string text = mathworksJson().dump(1);
  const auto at = text.find("\"neutral_height\": 2.0");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 21, "\"neutral_height\": 1e400");
  const std::string path = write(tmp.path() / "huge.json", text);
  const std::string msg = loadError(path);
  EXPECT_CONTAINS(msg, path);
  EXPECT_CONTAINS(msg, "out of the range of a double");
  EXPECT_CONTAINS(msg, "1e400");
}

TEST(StewartGeometryFiles, DeepNestingIsRefusedNamingFileAndLine) {
  const TempFolder tmp;
  const std::string path =
      write(tmp.path() / "deep.json", "{\n\"name\": " + std::string(100000, '[') + std::string(100000, ']') + "}");
  const std::string msg = loadError(path);
  EXPECT_CONTAINS(msg, path);
  EXPECT_CONTAINS(msg, "line 2");
  EXPECT_CONTAINS(msg, "nested deeper than 16 levels");
}

TEST(StewartGeometryFiles, FileLargerThanTheLimitIsRefused) {
  const TempFolder tmp;
  const std::string path = write(tmp.path() / "big.json", "{}");
  std::filesystem::resize_file(path, fc::kStewartMaxFileBytes + 1);
  const std::string msg = loadError(path);
  EXPECT_CONTAINS(msg, path);
  EXPECT_CONTAINS(msg, "more than the limit of 1048576 bytes");
}

TEST(StewartGeometryFiles, FromTextEqualsFromFile) {
  const std::string path = fc::stewartPresetPath(kAssets, "lebret36");
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(fc::stewartGeometryFromText(text, "text").p_WB, fc::loadStewartGeometry(path).p_WB);
}
