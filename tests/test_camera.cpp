// Camera: view and projection against the pinhole model worked by hand, framing, the config keys.

#include "engine/render/camera.hpp"
#include "scenarios/common/config_archive.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace fbsim::engine {
namespace {

constexpr double kTol = 1e-12;  // double rounding of a handful of operations on O(1) numbers

TEST(Camera, ViewPutsTheEyeAtTheOriginLookingAlongMinusZ) {
  Camera c;
  c.p_WC = {1.0, 2.0, 3.0};
  c.p_WT = {1.0, 2.0 + 4.0, 3.0};  // looking along +y of W, 4 m away
  const Eigen::Isometry3d X_CW = computeX_CW(c);
  EXPECT_NEAR((X_CW * c.p_WC).norm(), 0.0, kTol);
  EXPECT_NEAR((X_CW * c.p_WT - Eigen::Vector3d(0, 0, -4)).norm(), 0.0, kTol);
  // Up (+z of W) is +y of C; right is +x of C, here +x of W (looking along +y with z up).
  EXPECT_NEAR((X_CW.linear() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitY()).norm(), 0.0, kTol);
  EXPECT_NEAR((X_CW.linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX()).norm(), 0.0, kTol);
}

TEST(Camera, ProjectionMatchesThePinholeModel) {
  Camera c;
  c.fov_y_deg = 90.0;  // tan 45 deg = 1: f = height / 2
  c.width = 400;
  c.height = 200;
  const Eigen::Matrix4d P = computeProjection(c);
  // A point at depth 5 with x = 2, y = 1 in C lands at NDC (x / (aspect z), y / z).
  const Eigen::Vector4d clip = P * Eigen::Vector4d(2.0, 1.0, -5.0, 1.0);
  EXPECT_NEAR(clip.x() / clip.w(), 2.0 / 5.0 / 2.0, kTol);
  EXPECT_NEAR(clip.y() / clip.w(), 1.0 / 5.0, kTol);
  // Near and far planes map to depth -1 and +1.
  const Eigen::Vector4d near_p = P * Eigen::Vector4d(0, 0, -c.z_near, 1);
  const Eigen::Vector4d far_p = P * Eigen::Vector4d(0, 0, -c.z_far, 1);
  EXPECT_NEAR(near_p.z() / near_p.w(), -1.0, 1e-9);
  EXPECT_NEAR(far_p.z() / far_p.w(), 1.0, 1e-9);
}

TEST(Camera, FramingSeesEveryCornerOfTheBox) {
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-1, -2, 0), Eigen::Vector3d(3, 1, 2.5));
  Camera base;
  base.width = 320;
  base.height = 480;  // portrait: the horizontal field of view is the narrower one
  const Camera c = computeCameraFraming(box, Eigen::Vector3d(1, -1, 0.5), base);
  EXPECT_NEAR((c.p_WT - box.center()).norm(), 0.0, kTol);
  const double tan_half_y = std::tan(0.5 * c.fov_y_deg * std::numbers::pi / 180.0);
  const double tan_half_x = tan_half_y * c.width / c.height;
  const Eigen::Isometry3d X_CW = computeX_CW(c);
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d p_C = X_CW * box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k));
    ASSERT_LT(p_C.z(), -c.z_near);
    EXPECT_LE(std::abs(p_C.x() / -p_C.z()), tan_half_x) << k;
    EXPECT_LE(std::abs(p_C.y() / -p_C.z()), tan_half_y) << k;
  }
  EXPECT_THROW((void)computeCameraFraming(Eigen::AlignedBox3d(), Eigen::Vector3d(1, 0, 0)), std::invalid_argument);
  EXPECT_THROW((void)computeCameraFraming(box, Eigen::Vector3d(0, 0, 1)), std::invalid_argument);  // along up
}

TEST(Camera, ConfigRoundTripAndPartialConfig) {
  Camera c;
  c.p_WC = {1, 2, 3};
  c.fov_y_deg = 30.0;
  c.width = 800;
  c.height = 600;
  const scenario::Json j = scenario::toConfigJson(c);
  Camera back;
  scenario::readConfig(j, back, "test");
  EXPECT_EQ(back.p_WC, c.p_WC);
  EXPECT_EQ(back.p_WT, c.p_WT);
  EXPECT_EQ(back.fov_y_deg, 30.0);
  EXPECT_EQ(back.width, 800);
  EXPECT_EQ(back.height, 600);
  // Only some keys: the rest keep the defaults.
  Camera partial;
  scenario::readConfig(scenario::Json::parse(R"({"position": [4, 0, 1]})"), partial, "test");
  EXPECT_EQ(partial.p_WC, Eigen::Vector3d(4, 0, 1));
  EXPECT_EQ(partial.p_WT, Camera{}.p_WT);
  EXPECT_EQ(partial.width, Camera{}.width);
}

// The message of reading `text` onto the default camera and checking it: a ConfigError for
// a key or a type, validateCamera's std::invalid_argument for a value.
std::string configError(const char* text) {
  try {
    Camera c;
    scenario::readConfig(scenario::Json::parse(text), c, "camera");
    validateCamera(c);
  } catch (const scenario::ConfigError& e) {
    return e.what();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no exception";
}

TEST(Camera, BadConfigNamesTheField) {
  EXPECT_NE(configError(R"({"fov": 40})").find("unknown key 'fov'"), std::string::npos);
  EXPECT_NE(configError(R"({"fov_y_deg": 180})").find("fov_y_deg"), std::string::npos);
  EXPECT_NE(configError(R"({"width": 0})").find("image size"), std::string::npos);
  EXPECT_NE(configError(R"({"width": 64.5})").find("'width' must be an integer"), std::string::npos);
  EXPECT_NE(configError(R"({"position": [1, 2]})").find("'position' must be an array of 3"), std::string::npos);
  EXPECT_NE(configError(R"({"position": [0, 0, 0.5]})").find("coincide"), std::string::npos);  // = default target
  EXPECT_NE(configError(R"({"position": [0, 0, 5]})").find("parallel"), std::string::npos);    // straight down, z up
  EXPECT_NE(configError(R"({"near": 0})").find("near"), std::string::npos);
  EXPECT_NE(configError("[1, 2]").find("JSON object"), std::string::npos);
}

}  // namespace
}  // namespace fbsim::engine
