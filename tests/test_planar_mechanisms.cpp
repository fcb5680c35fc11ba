// The three planar closed-chain robots of the model layer (control/model/four_bar.hpp,
// five_bar.hpp, planar_3rpr.hpp) and their SDF descriptions (tools/robot_sdf/planar_robots_sdf.hpp):
// inverse and forward kinematics in every working / assembly mode, the loop equations,
// the velocity Jacobians against central differences, the singularity measures at
// constructed singular configurations, parameter validation, and the map between the
// models' coordinates and the SDF joint positions / task coordinates (checked against
// forward kinematics of the SDF tree itself, written here independently of the models).
#include "control/model/five_bar.hpp"
#include "control/model/four_bar.hpp"
#include "control/model/planar_3rpr.hpp"
#include "test_support.hpp"
#include "tools/robot_sdf/planar_robots_sdf.hpp"
#include "tools/robot_sdf/sdf_text.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace fc = fbsim::control;
namespace ft = fbsim::tools;

namespace {

using fbsim::testing::report;
using fbsim::testing::requiredMessage;

constexpr double kPi = std::numbers::pi;
constexpr int kRandomPoses = 200;

double angleError(double a, double b) { return std::abs(fc::wrapAngle(a - b)); }

// ---------------------------------------------------------------------------------------
// Forward kinematics of an SDF tree (independent of the models): every joint not marked
// cut moves its child, and everything below it, about / along its axis through its drawn
// position (all in the model frame, as sdf_text.hpp writes them).

Eigen::Isometry3d linkPose(const ft::SdfPose& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p.xyz;
  X.linear() = (Eigen::AngleAxisd(p.rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(p.rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(p.rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return X;
}

Eigen::Isometry3d jointMotion(const ft::SdfJoint& j, double q) {
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  if (j.type == "prismatic") {
    M.translation() = q * j.axis.normalized();
  } else {
    M.linear() = Eigen::AngleAxisd(q, j.axis.normalized()).toRotationMatrix();
    M.translation() = j.position - M.linear() * j.position;
  }
  return M;
}

/// The motion (model frame) of `link` from its drawn pose at joint positions `q`.
Eigen::Isometry3d treeMotion(const ft::SdfModel& m, const std::string& link, const std::map<std::string, double>& q) {
  if (link == "world") return Eigen::Isometry3d::Identity();
  for (const ft::SdfJoint& j : m.joints) {
    if (j.cut || j.child != link) continue;
    const auto it = q.find(j.name);
    const double value = it == q.end() ? 0.0 : it->second;
    const Eigen::Isometry3d M = treeMotion(m, j.parent, q) * jointMotion(j, value);
    return M;
  }
  ADD_FAILURE() << "link " << link << " has no tree joint";
  return Eigen::Isometry3d::Identity();
}

const ft::SdfLink& findLink(const ft::SdfModel& m, const std::string& name) {
  for (const ft::SdfLink& l : m.links)
    if (l.name == name) return l;
  throw std::runtime_error("no link " + name);
}

const ft::SdfJoint& findJoint(const ft::SdfModel& m, const std::string& name) {
  for (const ft::SdfJoint& j : m.joints)
    if (j.name == name) return j;
  throw std::runtime_error("no joint " + name);
}

/// The task coordinates of the SDF's task frame at joint positions q, as the engine side
/// reads them (origin in world, orientation as SDFormat rpy).
Eigen::VectorXd sdfTask(const ft::SdfModel& m, const std::map<std::string, double>& q) {
  const ft::SdfLink& L = findLink(m, m.task.link);
  const Eigen::Isometry3d X_WT = treeMotion(m, L.name, q) * linkPose(L.pose) * linkPose(m.task.pose);
  const Eigen::Vector3d rpy = fbsim::control::rpyFromRotation(X_WT.linear());
  std::vector<double> out;
  std::string c;
  for (std::size_t k = 0; k <= m.task.coordinates.size(); ++k) {
    const char ch = k < m.task.coordinates.size() ? m.task.coordinates[k] : ' ';
    if (ch != ' ') {
      c += ch;
      continue;
    }
    if (c == "x") out.push_back(X_WT.translation().x());
    if (c == "y") out.push_back(X_WT.translation().y());
    if (c == "z") out.push_back(X_WT.translation().z());
    if (c == "roll") out.push_back(rpy.x());
    if (c == "pitch") out.push_back(rpy.y());
    if (c == "yaw") out.push_back(rpy.z());
    c.clear();
  }
  return Eigen::Map<Eigen::VectorXd>(out.data(), static_cast<Eigen::Index>(out.size()));
}

/// Largest gap [m] between the two sides of each cut joint at joint positions q.
double cutJointGap(const ft::SdfModel& m, const std::map<std::string, double>& q) {
  double gap = 0.0;
  for (const ft::SdfJoint& j : m.joints) {
    if (!j.cut) continue;
    const Eigen::Vector3d a = treeMotion(m, j.parent, q) * j.position;
    const Eigen::Vector3d b = treeMotion(m, j.child, q) * j.position;
    gap = std::max(gap, (a - b).norm());
  }
  return gap;
}

std::map<std::string, double> asMap(const std::vector<fc::PlanarJointValue>& v) {
  std::map<std::string, double> q;
  for (const fc::PlanarJointValue& j : v) q[j.name] = j.position;
  return q;
}

/// Local coordinates of a joint's drawn position in a link's drawn frame.
Eigen::Vector3d inLink(const ft::SdfModel& m, const std::string& link, const std::string& joint) {
  const Eigen::Vector3d p = linkPose(findLink(m, link).pose).inverse() * findJoint(m, joint).position;
  return p;
}

}  // namespace

// =========================================================================================
// Shared pieces

TEST(PlanarMechanism, CircleIntersectionBranchIsTheSignOfTheCrossProduct) {
  const Eigen::Vector2d c1(0.1, -0.2), c2(0.5, 0.3);
  for (fc::PlanarBranch b : {fc::PlanarBranch::kPositive, fc::PlanarBranch::kNegative}) {
    const Eigen::Vector2d p = fc::circleIntersection(c1, 0.4, c2, 0.35, b, "test");
    EXPECT_NEAR((p - c1).norm(), 0.4, 1e-15);
    EXPECT_NEAR((p - c2).norm(), 0.35, 1e-15);
    EXPECT_EQ(fc::branchOf(fc::cross2(c2 - c1, p - c1)), b);
  }
  EXPECT_THROW(fc::circleIntersection(c1, 0.1, c2, 0.1, fc::PlanarBranch::kPositive, "test"), fc::PlanarKinematicsError);
  EXPECT_NEAR(fc::wrapAngle(3 * kPi), kPi, 1e-15);
  EXPECT_NEAR(fc::wrapAngle(-kPi), kPi, 1e-15);
  EXPECT_NEAR(fc::wrapAngle(-0.5), -0.5, 0.0);
}

TEST(PlanarMechanism, CoordinateMapRoundTripsAndFlipsJacobianSigns) {
  fc::PlanarSdfMap m;
  m.actuated.push_back({"j", 0.7, 0.0, 1.0});
  m.task.push_back({"pitch", 1.2, 0.0, -1.0});
  Eigen::VectorXd q(1);
  q << 0.9;
  EXPECT_NEAR(m.actuatedToSdf(q)(0), 0.2, 1e-15);
  EXPECT_NEAR(m.actuatedToNatural(m.actuatedToSdf(q))(0), 0.9, 1e-15);
  Eigen::VectorXd t(1);
  t << 1.0;
  EXPECT_NEAR(m.taskToSdf(t)(0), 0.2, 1e-15);
  Eigen::MatrixXd J(1, 1);
  J << 3.0;
  EXPECT_EQ(m.taskJacobianToSdf(J)(0, 0), -3.0);
  EXPECT_THROW(m.taskToSdf(Eigen::VectorXd(2)), std::invalid_argument);
  // Square but mixed signs: the two directions apply the signs on different sides.
  fc::PlanarSdfMap m2;
  m2.actuated = {{"a", 0.0, 0.0, 1.0}, {"b", 0.0, 0.0, -1.0}};
  m2.task = {{"x", 0.0, 0.0, 1.0}, {"pitch", 0.0, 0.0, -1.0}};
  Eigen::MatrixXd J2(2, 2);
  J2 << 1, 2, 3, 4;
  Eigen::MatrixXd expected(2, 2);
  expected << 1, -2, -3, 4;
  EXPECT_EQ(m2.taskJacobianToSdf(J2), expected);
  EXPECT_EQ(m2.actuatedJacobianToSdf(J2), expected);
  m2.task[1].sign = 1.0;
  Eigen::MatrixXd t_q(2, 2), q_t(2, 2);
  t_q << 1, -2, 3, -4;  // columns (actuated) b flipped
  q_t << 1, 2, -3, -4;  // rows (actuated) b flipped
  EXPECT_EQ(m2.taskJacobianToSdf(J2), t_q);
  EXPECT_EQ(m2.actuatedJacobianToSdf(J2), q_t);
}

// =========================================================================================
// Four-bar

TEST(FourBar, DefaultsAreAValidGrashofCrankRocker) {
  const fc::FourBarParameters p;
  EXPECT_NO_THROW(fc::validateFourBarParameters(p));
  EXPECT_TRUE(fc::fourBarIsCrankRocker(p));
  fc::FourBarParameters q = p;
  q.crank = 0.2;  // the rocker (0.1) is now the shortest link: still Grashof (0.1 + 0.35 <= 0.2 + 0.3),
  q.rocker = 0.1;  // but the input link no longer turns fully: not a crank-rocker
  EXPECT_FALSE(fc::fourBarIsCrankRocker(q));
}

TEST(FourBar, BadParametersAreRefusedNamingTheField) {
  using E = fc::PlanarParameterError;
  fc::FourBarParameters p;
  p.crank = 0.0;
  EXPECT_CONTAINS(requiredMessage<E>([&] { fc::validateFourBarParameters(p); }, "PlanarParameterError"), "field 'crank'");
  p = {};
  p.coupler = std::nan("");
  EXPECT_CONTAINS(requiredMessage<E>([&] { fc::validateFourBarParameters(p); }, "PlanarParameterError"), "field 'coupler'");
  p = {};
  p.rocker = 1.0;  // longer than the other three together
  EXPECT_CONTAINS(requiredMessage<E>([&] { fc::validateFourBarParameters(p); }, "PlanarParameterError"),
                  "field 'rocker': must be shorter than the sum");
  p = {};
  p.section.density = -1.0;
  EXPECT_CONTAINS(requiredMessage<E>([&] { fc::validateFourBarParameters(p); }, "PlanarParameterError"),
                  "field 'section.density'");
}

TEST(FourBar, ForwardThenInverseReturnsTheCrankInEveryAssemblyMode) {
  const fc::FourBarParameters p;
  std::mt19937 rng(101);
  std::uniform_real_distribution<double> crank(-kPi, kPi);
  double worst_angle = 0.0, worst_loop = 0.0;
  int solutions = 0;
  for (int k = 0; k < kRandomPoses; ++k) {
    const double theta = crank(rng);
    const std::vector<fc::FourBarSolution> all = fc::fourBarForwardAll(p, theta);
    ASSERT_EQ(all.size(), 2u) << "a crank-rocker assembles at every crank angle";
    for (const fc::FourBarSolution& s : all) {
      ++solutions;
      EXPECT_EQ(fc::fourBarAssemblyOf(p, s.configuration), s.assembly);
      worst_loop = std::max(worst_loop, fc::fourBarLoopResidual(p, s.configuration).norm() / p.coupler);
      const fc::FourBarConfiguration back = fc::fourBarInverse(p, s.configuration.rocker, s.working);
      worst_angle = std::max({worst_angle, angleError(back.crank, theta), angleError(back.coupler, s.configuration.coupler)});
    }
  }
  report("four_bar_ik_of_fk_worst_angle_rad", worst_angle);
  report("four_bar_fk_loop_residual_worst_rel", worst_loop);
  EXPECT_EQ(solutions, 2 * kRandomPoses);
  EXPECT_LT(worst_angle, 1e-9);
  EXPECT_LT(worst_loop, 1e-14);
}

TEST(FourBar, InverseThenForwardReturnsTheRockerInEveryWorkingMode) {
  const fc::FourBarParameters p;
  std::mt19937 rng(102);
  double worst = 0.0, worst_loop = 0.0;
  for (fc::PlanarBranch assembly : {fc::PlanarBranch::kPositive, fc::PlanarBranch::kNegative}) {
    const std::array<double, 2> range = fc::fourBarRockerRange(p, assembly);
    // Stay 1e-6 rad inside the swing: at its ends (Type I) the two working modes meet.
    std::uniform_real_distribution<double> rocker(range[0] + 1e-6, range[1] - 1e-6);
    for (int k = 0; k < kRandomPoses / 2; ++k) {
      const double psi = rocker(rng);
      const std::vector<fc::FourBarSolution> all = fc::fourBarInverseAll(p, psi);
      ASSERT_EQ(all.size(), 2u);
      for (const fc::FourBarSolution& s : all) {
        EXPECT_EQ(s.assembly, assembly) << "each rocker angle of a mode's swing is reached twice in that mode";
        EXPECT_EQ(fc::fourBarWorkingOf(p, s.configuration), s.working);
        worst_loop = std::max(worst_loop, fc::fourBarLoopResidual(p, s.configuration).norm() / p.coupler);
        const fc::FourBarConfiguration fwd = fc::fourBarForward(p, s.configuration.crank, s.assembly);
        worst = std::max({worst, angleError(fwd.rocker, psi), angleError(fwd.coupler, s.configuration.coupler)});
      }
    }
  }
  report("four_bar_fk_of_ik_worst_angle_rad", worst);
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(worst_loop, 1e-14);
  // Outside the swing there is no solution.
  const std::array<double, 2> range = fc::fourBarRockerRange(p, fc::PlanarBranch::kPositive);
  EXPECT_TRUE(fc::fourBarInverseAll(p, range[1] + 0.01).empty());
  EXPECT_THROW(fc::fourBarInverse(p, range[0] - 0.01, fc::PlanarBranch::kPositive), fc::PlanarKinematicsError);
}

TEST(FourBar, RockerRangeAgreesWithADenseSweepOfTheCrank) {
  const fc::FourBarParameters p;
  for (fc::PlanarBranch assembly : {fc::PlanarBranch::kPositive, fc::PlanarBranch::kNegative}) {
    const std::array<double, 2> range = fc::fourBarRockerRange(p, assembly);
    const double mid = 0.5 * (range[0] + range[1]);
    double lo = 1e9, hi = -1e9;
    const int n = 200000;
    for (int k = 0; k < n; ++k) {
      const double psi = fc::fourBarForward(p, -kPi + 2 * kPi * k / n, assembly).rocker;
      const double rel = mid + fc::wrapAngle(psi - mid);
      lo = std::min(lo, rel);
      hi = std::max(hi, rel);
    }
    // Grid step 3e-5 rad; psi is quadratic in theta at its extremes: error ~1e-9.
    EXPECT_NEAR(lo, range[0], 1e-7);
    EXPECT_NEAR(hi, range[1], 1e-7);
    EXPECT_GE(lo, range[0] - 1e-12);
    EXPECT_LE(hi, range[1] + 1e-12);
    report(std::string("four_bar_rocker_swing_deg_") + fc::toString(assembly), (range[1] - range[0]) * 180 / kPi);
  }
}

TEST(FourBar, JacobiansAgreeWithCentralDifferences) {
  const fc::FourBarParameters p;
  std::mt19937 rng(103);
  std::uniform_real_distribution<double> crank(-kPi, kPi);
  const double h = 1e-6;
  double worst_task = 0.0, worst_act = 0.0;
  int checked = 0;
  for (int k = 0; k < kRandomPoses; ++k) {
    const double theta = crank(rng);
    for (fc::PlanarBranch m : {fc::PlanarBranch::kPositive, fc::PlanarBranch::kNegative}) {
      const fc::FourBarConfiguration c = fc::fourBarForward(p, theta, m);
      const double fd_task =
          fc::wrapAngle(fc::fourBarForward(p, theta + h, m).rocker - fc::fourBarForward(p, theta - h, m).rocker) / (2 * h);
      const double J = fc::fourBarTaskJacobian(p, c);
      worst_task = std::max(worst_task, std::abs(J - fd_task) / std::max(1.0, std::abs(J)));
      // d theta / d psi blows up at the rocker's extremes (Type I), and the differences'
      // truncation error with it; skip where the crank-coupler sine is below 0.2.
      if (fc::fourBarSingularity(p, c).type1_normalized < 0.2) continue;
      const fc::PlanarBranch w = fc::fourBarWorkingOf(p, c);
      const double fd_act = fc::wrapAngle(fc::fourBarInverse(p, c.rocker + h, w).crank -
                                          fc::fourBarInverse(p, c.rocker - h, w).crank) / (2 * h);
      const double Ji = fc::fourBarActuatedJacobian(p, c);
      worst_act = std::max(worst_act, std::abs(Ji - fd_act) / std::max(1.0, std::abs(Ji)));
      EXPECT_NEAR(J * Ji, 1.0, 1e-12);
      ++checked;
    }
  }
  report("four_bar_task_jacobian_vs_fd_worst_rel", worst_task);
  report("four_bar_actuated_jacobian_vs_fd_worst_rel", worst_act);
  EXPECT_GT(checked, kRandomPoses);
  EXPECT_LT(worst_task, 1e-7);
  EXPECT_LT(worst_act, 1e-7);
}

TEST(FourBar, JacobianCheckDetectsAWrongSign) {
  // The check above must be able to fail: the negated Jacobian (e.g. a crank axis of the
  // wrong sign) is far from the differences.
  const fc::FourBarParameters p;
  const fc::FourBarConfiguration c = fc::fourBarForward(p, 0.3, fc::PlanarBranch::kPositive);
  const double h = 1e-6;
  const double fd = (fc::fourBarForward(p, 0.3 + h, fc::PlanarBranch::kPositive).rocker -
                     fc::fourBarForward(p, 0.3 - h, fc::PlanarBranch::kPositive).rocker) / (2 * h);
  const double J = fc::fourBarTaskJacobian(p, c);
  EXPECT_GT(std::abs(fd), 0.1);
  EXPECT_LT(std::abs(J - fd), 1e-7);
  EXPECT_GT(std::abs(-J - fd), 0.1);
}

TEST(FourBar, TypeOneMeasureVanishesAtTheRockerExtremes) {
  const fc::FourBarParameters p;
  const std::array<double, 2> range = fc::fourBarRockerRange(p, fc::PlanarBranch::kPositive);
  for (double psi : range) {
    const std::vector<fc::FourBarSolution> all = fc::fourBarInverseAll(p, psi);
    ASSERT_FALSE(all.empty());
    const fc::FourBarConfiguration& c = all.front().configuration;
    const fc::PlanarSingularityMeasures m = fc::fourBarSingularity(p, c);
    EXPECT_LT(m.type1_normalized, 1e-7) << "crank and coupler aligned";
    EXPECT_LT(m.type1_rcond, 1e-7);
    EXPECT_GT(m.type2_normalized, 0.5) << "the transmission angle stays good";
    EXPECT_LT(fc::fourBarLoopResidual(p, c).norm(), 1e-12);
  }
  // Approaching the extreme the measure goes to zero like sqrt(distance).
  const double m1 = fc::fourBarSingularity(p, fc::fourBarInverse(p, range[1] - 1e-4, fc::PlanarBranch::kPositive)).type1_normalized;
  const double m2 = fc::fourBarSingularity(p, fc::fourBarInverse(p, range[1] - 1e-6, fc::PlanarBranch::kPositive)).type1_normalized;
  EXPECT_NEAR(m1 / m2, 10.0, 0.1);
  // At the extreme exactly the inverse rate map is refused.
  fc::FourBarConfiguration c;
  c.rocker = range[1];
  const Eigen::Vector2d C = Eigen::Vector2d(p.ground, 0.0) + p.rocker * fc::planarDirection(range[1]);
  // A, B, C collinear: extended (|AC| = coupler + crank) or folded (coupler - crank).
  const double extended = std::abs(C.norm() - (p.coupler + p.crank)) < 1e-9 ? 1.0 : -1.0;
  const Eigen::Vector2d B = extended * p.crank * C.normalized();
  c.crank = fc::planarAngle(B);
  c.coupler = fc::planarAngle(C - B);
  EXPECT_LT(fc::fourBarLoopResidual(p, c).norm(), 1e-14);
  EXPECT_LT(fc::fourBarSingularity(p, c).type1_normalized, 1e-12);
  EXPECT_THROW(fc::fourBarActuatedJacobian(p, c), fc::PlanarKinematicsError);
}

TEST(FourBar, TypeTwoMeasureVanishesWhenCouplerAndRockerAlign) {
  // A linkage built around a dead point: B, C, D collinear (C between D and B).
  fc::FourBarParameters p;
  const double psi = 1.8;
  const Eigen::Vector2d D(p.ground, 0.0);
  const Eigen::Vector2d C = D + p.rocker * fc::planarDirection(psi);
  const Eigen::Vector2d B = C + p.coupler * fc::planarDirection(psi);
  p.crank = B.norm();
  ASSERT_NO_THROW(fc::validateFourBarParameters(p));
  fc::FourBarConfiguration c;
  c.crank = fc::planarAngle(B);
  c.coupler = fc::wrapAngle(psi + kPi);
  c.rocker = psi;
  EXPECT_LT(fc::fourBarLoopResidual(p, c).norm(), 1e-15);
  const fc::PlanarSingularityMeasures m = fc::fourBarSingularity(p, c);
  EXPECT_LT(m.type2_normalized, 1e-12);
  EXPECT_LT(std::abs(m.type2_det), 1e-12);
  EXPECT_GT(m.type1_normalized, 0.01);
  EXPECT_THROW(fc::fourBarTaskJacobian(p, c), fc::PlanarKinematicsError);
  // The two assembly modes meet there.
  const std::vector<fc::FourBarSolution> all = fc::fourBarForwardAll(p, c.crank);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_LT(angleError(all[0].configuration.rocker, all[1].configuration.rocker), 1e-6);
}

// =========================================================================================
// Five-bar

TEST(FiveBar, BadParametersAreRefusedNamingTheField) {
  using E = fc::PlanarParameterError;
  fc::FiveBarParameters p;
  EXPECT_NO_THROW(fc::validateFiveBarParameters(p));
  p.proximal1 = -0.2;
  EXPECT_CONTAINS(requiredMessage<E>([&] { fc::validateFiveBarParameters(p); }, "PlanarParameterError"), "field 'proximal1'");
  p = {};
  p.distal2 = 0.0;
  EXPECT_CONTAINS(requiredMessage<E>([&] { fc::validateFiveBarParameters(p); }, "PlanarParameterError"), "field 'distal2'");
  p = {};
  p.base2 = p.base1;
  EXPECT_CONTAINS(requiredMessage<E>([&] { fc::validateFiveBarParameters(p); }, "PlanarParameterError"), "field 'base2'");
  p = {};
  p.drawn_point = Eigen::Vector2d(0.0, 0.9);
  EXPECT_CONTAINS(requiredMessage<E>([&] { fc::validateFiveBarParameters(p); }, "PlanarParameterError"),
                  "field 'drawn_point'");
  p = {};
  p.section.width = std::numeric_limits<double>::infinity();
  EXPECT_CONTAINS(requiredMessage<E>([&] { fc::validateFiveBarParameters(p); }, "PlanarParameterError"),
                  "field 'section.width'");
}

namespace {

// Random end-effector points reachable by both legs, away from the workspace boundary
// (Type I) by a margin, and with the distal links away from alignment in every mode kept.
std::vector<Eigen::Vector2d> fiveBarRandomPoints(const fc::FiveBarParameters& p, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(-0.45, 0.45), z(-0.5, 0.5);
  std::vector<Eigen::Vector2d> out;
  while (static_cast<int>(out.size()) < n) {
    const Eigen::Vector2d C(x(rng), z(rng));
    bool ok = true;
    for (const auto& [A, l1, l2] : {std::tuple{p.base1, p.proximal1, p.distal1}, std::tuple{p.base2, p.proximal2, p.distal2}}) {
      const double d = (C - A).norm();
      ok = ok && d > std::abs(l1 - l2) + 0.01 && d < l1 + l2 - 0.01;
    }
    if (ok) out.push_back(C);
  }
  return out;
}

}  // namespace

TEST(FiveBar, InverseThenForwardReturnsThePointInAllFourWorkingModes) {
  const fc::FiveBarParameters p;
  double worst = 0.0, worst_loop = 0.0;
  int modes = 0;
  for (const Eigen::Vector2d& C : fiveBarRandomPoints(p, kRandomPoses, 201)) {
    const std::vector<fc::FiveBarSolution> all = fc::fiveBarInverseAll(p, C);
    ASSERT_EQ(all.size(), 4u);
    for (const fc::FiveBarSolution& s : all) {
      EXPECT_TRUE(fc::fiveBarWorkingOf(p, s.configuration) == s.working) << fc::toString(s.working);
      worst_loop = std::max(worst_loop, fc::fiveBarLoopResidual(p, s.configuration).cwiseAbs().maxCoeff());
      // Distal links (nearly) aligned: forward kinematics ill-conditioned there; skipped.
      if (fc::fiveBarSingularity(p, s.configuration).type2_normalized < 1e-3) continue;
      const fc::FiveBarConfiguration fwd = fc::fiveBarForward(p, s.configuration.theta, s.assembly);
      worst = std::max(worst, (fwd.point - C).norm() / p.distal1);
      ++modes;
    }
  }
  report("five_bar_fk_of_ik_worst_rel", worst);
  report("five_bar_ik_loop_residual_worst_m", worst_loop);
  EXPECT_GT(modes, 3 * kRandomPoses);
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(worst_loop, 1e-15);
}

TEST(FiveBar, ForwardThenInverseReturnsTheActuatedAnglesInBothAssemblyModes) {
  const fc::FiveBarParameters p;
  std::mt19937 rng(202);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  double worst = 0.0, worst_loop = 0.0;
  int tried = 0, assembled = 0;
  while (assembled < kRandomPoses) {
    ++tried;
    const Eigen::Vector2d theta(angle(rng), angle(rng));
    const std::vector<fc::FiveBarSolution> all = fc::fiveBarForwardAll(p, theta);
    if (all.empty()) continue;
    ++assembled;
    ASSERT_EQ(all.size(), 2u);
    for (const fc::FiveBarSolution& s : all) {
      EXPECT_EQ(fc::fiveBarAssemblyOf(p, s.configuration), s.assembly);
      worst_loop = std::max(worst_loop, fc::fiveBarLoopResidual(p, s.configuration).cwiseAbs().maxCoeff());
      if (fc::fiveBarSingularity(p, s.configuration).type1_normalized < 1e-3) continue;  // leg stretched: IK ill-conditioned
      const fc::FiveBarConfiguration back = fc::fiveBarInverse(p, s.configuration.point, s.working);
      worst = std::max({worst, angleError(back.theta(0), theta(0)), angleError(back.theta(1), theta(1))});
    }
  }
  report("five_bar_ik_of_fk_worst_angle_rad", worst);
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(worst_loop, 1e-15);
  report("five_bar_actuated_pairs_tried", tried);
}

TEST(FiveBar, JacobiansAgreeWithCentralDifferences) {
  const fc::FiveBarParameters p;
  const double h = 1e-6;
  double worst_task = 0.0, worst_act = 0.0;
  for (const Eigen::Vector2d& C : fiveBarRandomPoints(p, kRandomPoses, 203)) {
    for (const fc::FiveBarSolution& s : fc::fiveBarInverseAll(p, C)) {
      const fc::FiveBarConfiguration& c = s.configuration;
      if (fc::fiveBarSingularity(p, c).type2_normalized < 0.05) continue;
      Eigen::Matrix2d fd_act, fd_task;
      for (int k = 0; k < 2; ++k) {
        const Eigen::Vector2d d = h * Eigen::Vector2d::Unit(k);
        const fc::FiveBarConfiguration plus = fc::fiveBarInverse(p, C + d, s.working);
        const fc::FiveBarConfiguration minus = fc::fiveBarInverse(p, C - d, s.working);
        for (int i = 0; i < 2; ++i) fd_act(i, k) = fc::wrapAngle(plus.theta(i) - minus.theta(i)) / (2 * h);
        const fc::FiveBarConfiguration fp = fc::fiveBarForward(p, c.theta + d, s.assembly);
        const fc::FiveBarConfiguration fm = fc::fiveBarForward(p, c.theta - d, s.assembly);
        fd_task.col(k) = (fp.point - fm.point) / (2 * h);
      }
      const Eigen::Matrix2d Ja = fc::fiveBarActuatedJacobian(p, c);
      const Eigen::Matrix2d Jt = fc::fiveBarTaskJacobian(p, c);
      worst_act = std::max(worst_act, (Ja - fd_act).norm() / std::max(1.0, Ja.norm()));
      worst_task = std::max(worst_task, (Jt - fd_task).norm() / std::max(1.0, Jt.norm()));
      const Eigen::Matrix2d I = Ja * Jt;
      EXPECT_LT((I - Eigen::Matrix2d::Identity()).norm(), 1e-10);
    }
  }
  report("five_bar_actuated_jacobian_vs_fd_worst_rel", worst_act);
  report("five_bar_task_jacobian_vs_fd_worst_rel", worst_task);
  EXPECT_LT(worst_act, 1e-7);
  EXPECT_LT(worst_task, 1e-7);
}

TEST(FiveBar, TypeOneMeasureVanishesWithALegStretched) {
  const fc::FiveBarParameters p;
  // C at full reach of leg 1, reachable by leg 2.
  const Eigen::Vector2d C = p.base1 + (p.proximal1 + p.distal1) * fc::planarDirection(1.2);
  const std::vector<fc::FiveBarSolution> all = fc::fiveBarInverseAll(p, C);
  ASSERT_EQ(all.size(), 4u);
  for (const fc::FiveBarSolution& s : all) {
    const fc::PlanarSingularityMeasures m = fc::fiveBarSingularity(p, s.configuration);
    EXPECT_LT(m.type1_normalized, 1e-7);
    EXPECT_LT(m.type1_rcond, 1e-7);
    EXPECT_LT(fc::fiveBarLoopResidual(p, s.configuration).norm(), 1e-15);
  }
  fc::FiveBarConfiguration c = all.front().configuration;
  c.theta(0) = 1.2;
  c.phi(0) = 1.2;  // exactly stretched
  EXPECT_LT(fc::fiveBarLoopResidual(p, c).norm(), 1e-15);
  EXPECT_THROW(fc::fiveBarActuatedJacobian(p, c), fc::PlanarKinematicsError);
}

TEST(FiveBar, TypeTwoMeasureVanishesWithTheDistalLinksAligned) {
  // Built around the singular configuration: B_1, C, B_2 on one line.
  fc::FiveBarParameters p;
  const Eigen::Vector2d C(0.02, 0.33);
  const double along = 0.4;
  const Eigen::Vector2d B1 = C - p.distal1 * fc::planarDirection(along);
  const Eigen::Vector2d B2 = C + p.distal2 * fc::planarDirection(along);
  p.base1 = B1 - p.proximal1 * fc::planarDirection(-1.9);
  p.base2 = B2 - p.proximal2 * fc::planarDirection(-1.2);
  fc::FiveBarConfiguration c;
  c.point = C;
  c.theta(0) = fc::planarAngle(B1 - p.base1);
  c.theta(1) = fc::planarAngle(B2 - p.base2);
  c.phi = Eigen::Vector2d(along, fc::wrapAngle(along + kPi));
  p.drawn_point = C;
  ASSERT_NO_THROW(fc::validateFiveBarParameters(p));
  EXPECT_LT(fc::fiveBarLoopResidual(p, c).norm(), 1e-15);
  const fc::PlanarSingularityMeasures m = fc::fiveBarSingularity(p, c);
  EXPECT_LT(m.type2_normalized, 1e-12);
  EXPECT_LT(m.type2_rcond, 1e-12);
  EXPECT_GT(m.type1_normalized, 0.01);
  EXPECT_THROW(fc::fiveBarTaskJacobian(p, c), fc::PlanarKinematicsError);
  // Both assembly modes meet there (tangent circles).
  const std::vector<fc::FiveBarSolution> all = fc::fiveBarForwardAll(p, c.theta);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_LT((all[0].configuration.point - all[1].configuration.point).norm(), 1e-6);
}

// =========================================================================================
// Planar 3-RPR

TEST(Planar3Rpr, BadParametersAreRefusedNamingTheField) {
  using E = fc::PlanarParameterError;
  fc::Planar3RprParameters p;
  EXPECT_NO_THROW(fc::validatePlanar3RprParameters(p));
  p.base.col(2) = 0.5 * (p.base.col(0) + p.base.col(1));
  EXPECT_CONTAINS(requiredMessage<E>([&] { fc::validatePlanar3RprParameters(p); }, "PlanarParameterError"),
                  "field 'base': the three joints lie on one line");
  p = {};
  p.platform.col(1) = p.platform.col(0);
  EXPECT_CONTAINS(requiredMessage<E>([&] { fc::validatePlanar3RprParameters(p); }, "PlanarParameterError"), "field 'platform'");
  p = {};
  p.leg_max = 0.3;
  EXPECT_CONTAINS(requiredMessage<E>([&] { fc::validatePlanar3RprParameters(p); }, "PlanarParameterError"), "field 'leg_max'");
  p = {};
  p.rod.mass = 0.0;
  EXPECT_CONTAINS(requiredMessage<E>([&] { fc::validatePlanar3RprParameters(p); }, "PlanarParameterError"), "field 'rod.mass'");
  p = {};
  p.drawn_pose(0) = 1.5;
  EXPECT_CONTAINS(requiredMessage<E>([&] { fc::validatePlanar3RprParameters(p); }, "PlanarParameterError"),
                  "field 'drawn_pose': leg");
}

namespace {

std::vector<fc::Planar3RprVector> planar3RprRandomPoses(const fc::Planar3RprParameters& p, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<fc::Planar3RprVector> out;
  while (static_cast<int>(out.size()) < n) {
    const fc::Planar3RprVector t = p.drawn_pose + fc::Planar3RprVector(0.08 * u(rng), 0.08 * u(rng), 0.4 * u(rng));
    // Keep away from the Type II set (forward kinematics ill-conditioned there).
    if (fc::planar3RprSingularity(p, t).type2_normalized > 0.05) out.push_back(t);
  }
  return out;
}

}  // namespace

TEST(Planar3Rpr, ForwardKinematicsFindsThePoseAmongAllAssemblyModes) {
  const fc::Planar3RprParameters p;
  double worst_pose = 0.0, worst_loop = 0.0;
  std::map<std::size_t, int> counts;
  for (const fc::Planar3RprVector& t : planar3RprRandomPoses(p, kRandomPoses, 301)) {
    const fc::Planar3RprVector rho = fc::planar3RprInverse(p, t);
    const std::vector<fc::Planar3RprSolution> all = fc::planar3RprForwardAll(p, rho);
    ++counts[all.size()];
    ASSERT_FALSE(all.empty());
    EXPECT_EQ(all.size() % 2, 0u) << "real solutions of the sextic come in even numbers (generic case)";
    EXPECT_LE(all.size(), 6u);
    double nearest = 1e9;
    for (const fc::Planar3RprSolution& s : all) {
      // Every assembly mode closes the three loops: IK of it gives the legs back.
      worst_loop = std::max(worst_loop, fc::planar3RprLoopResidual(p, s.pose, rho).cwiseAbs().maxCoeff());
      EXPECT_EQ(fc::branchOf(fc::planar3RprVelocityRelation(p, s.pose).A.determinant()), s.side);
      nearest = std::min(nearest, fc::planar3RprPoseDistance(p, s.pose, t));
    }
    worst_pose = std::max(worst_pose, nearest);
    const fc::Planar3RprSolution chosen = fc::planar3RprForwardNearest(p, rho, t);
    EXPECT_LT(fc::planar3RprPoseDistance(p, chosen.pose, t), 1e-9);
  }
  for (const auto& [n, count] : counts) report("planar_3rpr_poses_with_" + std::to_string(n) + "_assembly_modes", count);
  report("planar_3rpr_fk_of_ik_worst_pose_distance_m", worst_pose);
  report("planar_3rpr_fk_loop_residual_worst_m", worst_loop);
  EXPECT_LT(worst_pose, 1e-9);
  EXPECT_LT(worst_loop, 1e-12);
}

TEST(Planar3Rpr, DrawnLegLengthsHaveSixAssemblyModesAndNewtonFindsNoOther) {
  const fc::Planar3RprParameters p;
  const fc::Planar3RprVector rho = fc::planar3RprInverse(p, p.drawn_pose);
  const std::vector<fc::Planar3RprSolution> all = fc::planar3RprForwardAll(p, rho);
  ASSERT_EQ(all.size(), 6u);
  int found_drawn = 0;
  for (const fc::Planar3RprSolution& s : all) found_drawn += fc::planar3RprPoseDistance(p, s.pose, p.drawn_pose) < 1e-10;
  EXPECT_EQ(found_drawn, 1);
  // Newton's method from many starts converges only to solutions of the scan.
  std::mt19937 rng(302);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int converged = 0;
  std::vector<int> hits(all.size(), 0);
  for (int k = 0; k < 500; ++k) {
    const fc::Planar3RprVector start(0.3 + 0.6 * u(rng), 0.25 + 0.6 * u(rng), kPi * u(rng));
    try {
      const fc::Planar3RprSolution s = fc::planar3RprForwardNewton(p, rho, start);
      ++converged;
      double best = 1e9;
      std::size_t which = 0;
      for (std::size_t i = 0; i < all.size(); ++i) {
        const double d = fc::planar3RprPoseDistance(p, s.pose, all[i].pose);
        if (d < best) {
          best = d;
          which = i;
        }
      }
      EXPECT_LT(best, 1e-9) << "Newton found a solution the scan missed";
      ++hits[which];
    } catch (const fc::PlanarKinematicsError&) {
    }
  }
  report("planar_3rpr_newton_converged_of_500", converged);
  EXPECT_GT(converged, 100);
  for (std::size_t i = 0; i < all.size(); ++i) EXPECT_GT(hits[i], 0) << "solution " << i << " never reached";
}

TEST(Planar3Rpr, NearestSelectionFollowsTheDrawnBranchAlongAPath) {
  // Explicit mode selection by continuity: step the legs from the drawn lengths and keep
  // the solution nearest to the previous one; the pose stays on the drawn path.
  const fc::Planar3RprParameters p;
  fc::Planar3RprVector previous = p.drawn_pose;
  double worst = 0.0;
  for (int k = 1; k <= 50; ++k) {
    const double s = 0.002 * k;
    const fc::Planar3RprVector target = p.drawn_pose + fc::Planar3RprVector(0.5 * s, -s, 2.0 * s);
    const fc::Planar3RprSolution sol = fc::planar3RprForwardNearest(p, fc::planar3RprInverse(p, target), previous);
    worst = std::max(worst, fc::planar3RprPoseDistance(p, sol.pose, target));
    previous = sol.pose;
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(Planar3Rpr, JacobiansAgreeWithCentralDifferences) {
  const fc::Planar3RprParameters p;
  const double h = 1e-6;
  double worst_act = 0.0, worst_task = 0.0;
  for (const fc::Planar3RprVector& t : planar3RprRandomPoses(p, kRandomPoses, 303)) {
    const fc::Planar3RprVector rho = fc::planar3RprInverse(p, t);
    fc::Planar3RprMatrix fd_act, fd_task;
    for (int k = 0; k < 3; ++k) {
      const fc::Planar3RprVector d = h * fc::Planar3RprVector::Unit(k);
      fd_act.col(k) = (fc::planar3RprInverse(p, t + d) - fc::planar3RprInverse(p, t - d)) / (2 * h);
      fc::Planar3RprForwardOptions o;
      o.tolerance = 1e-15;
      const fc::Planar3RprVector tp = fc::planar3RprForwardNewton(p, rho + d, t, o).pose;
      const fc::Planar3RprVector tm = fc::planar3RprForwardNewton(p, rho - d, t, o).pose;
      fd_task.col(k) = (tp - tm) / (2 * h);
      fd_task(2, k) = fc::wrapAngle(tp(2) - tm(2)) / (2 * h);
    }
    const fc::Planar3RprMatrix Ja = fc::planar3RprActuatedJacobian(p, t);
    const fc::Planar3RprMatrix Jt = fc::planar3RprTaskJacobian(p, t);
    worst_act = std::max(worst_act, (Ja - fd_act).norm() / std::max(1.0, Ja.norm()));
    worst_task = std::max(worst_task, (Jt - fd_task).norm() / std::max(1.0, Jt.norm()));
    const fc::Planar3RprMatrix I = Ja * Jt;
    EXPECT_LT((I - fc::Planar3RprMatrix::Identity()).norm(), 1e-9);
  }
  report("planar_3rpr_actuated_jacobian_vs_fd_worst_rel", worst_act);
  report("planar_3rpr_task_jacobian_vs_fd_worst_rel", worst_task);
  EXPECT_LT(worst_act, 1e-7);
  EXPECT_LT(worst_task, 1e-6);
}

TEST(Planar3Rpr, TypeTwoMeasureVanishesWhenTheLegLinesMeetInAPoint) {
  // Equilateral base and platform, concentric, phi = 0: the three legs are radial.
  fc::Planar3RprParameters p;
  for (int i = 0; i < 3; ++i) {
    p.base.col(i) = 0.4 * fc::planarDirection(kPi / 2 + 2 * kPi * i / 3);
    p.platform.col(i) = 0.1 * fc::planarDirection(kPi / 2 + 2 * kPi * i / 3);
  }
  p.leg_min = 0.2;
  p.leg_max = 0.4;
  p.drawn_pose = fc::Planar3RprVector(0.0, 0.0, 0.5);
  ASSERT_NO_THROW(fc::validatePlanar3RprParameters(p));
  const fc::Planar3RprVector singular(0.0, 0.0, 0.0);
  const fc::PlanarSingularityMeasures m = fc::planar3RprSingularity(p, singular);
  EXPECT_LT(m.type2_normalized, 1e-14);
  EXPECT_LT(m.type2_rcond, 1e-14);
  EXPECT_GT(m.type1_rcond, 0.99);
  EXPECT_THROW(fc::planar3RprTaskJacobian(p, singular), fc::PlanarKinematicsError);
  // ... and grows away from it (here linearly in phi).
  const double m1 = fc::planar3RprSingularity(p, fc::Planar3RprVector(0, 0, 1e-3)).type2_normalized;
  const double m2 = fc::planar3RprSingularity(p, fc::Planar3RprVector(0, 0, 1e-5)).type2_normalized;
  EXPECT_NEAR(m1 / m2, 100.0, 1.0);
}

TEST(Planar3Rpr, TypeOneMeasureVanishesWithALegOfZeroLength) {
  const fc::Planar3RprParameters p;
  // Put platform joint 1 on base joint 1.
  fc::Planar3RprVector t = p.drawn_pose;
  t.head<2>() = p.base.col(0) - fc::planarRotation(t(2)) * p.platform.col(0);
  const fc::PlanarSingularityMeasures m = fc::planar3RprSingularity(p, t);
  EXPECT_EQ(m.type1_det, 0.0);
  EXPECT_EQ(m.type1_rcond, 0.0);
  EXPECT_EQ(m.type1_normalized, 0.0);
  EXPECT_THROW(fc::planar3RprActuatedJacobian(p, t), fc::PlanarKinematicsError);
}

TEST(Planar3Rpr, MassPropertiesOfThePlatformMatchATriangleByHand) {
  fc::Planar3RprParameters p;
  // Right triangle (0,0), (0.3,0), (0,0.3) about its centroid: area 0.045 m^2.
  p.platform << 0.0, 0.3, 0.0, 0.0, 0.0, 0.3;
  const double m = fc::planar3RprPlatformMass(p);
  EXPECT_NEAR(m, 2700.0 * 0.045 * 0.01, 1e-12);
  const Eigen::Matrix3d I = fc::planar3RprPlatformInertia(p);
  // Second moments about the centroid: int x^2 dm / m = 0.3^2 / 18, int x z dm / m = -0.3^2 / 36.
  const double Sxx = 0.09 / 18.0, Sxz = -0.09 / 36.0, Syy = 0.01 * 0.01 / 12.0;
  EXPECT_NEAR(I(1, 1), m * (Sxx + Sxx), 1e-15);  // about y (the plane's normal)
  EXPECT_NEAR(I(0, 0), m * (Syy + Sxx), 1e-15);
  EXPECT_NEAR(I(0, 2), -m * Sxz, 1e-15);
}

TEST(PlanarMechanism, DrawnConfigurationsAreFarFromSingularities) {
  const fc::FourBarParameters p4;
  const fc::PlanarSingularityMeasures m4 = fc::fourBarSingularity(p4, fc::fourBarDrawnConfiguration(p4));
  const fc::FiveBarParameters p5;
  const fc::PlanarSingularityMeasures m5 = fc::fiveBarSingularity(p5, fc::fiveBarDrawnConfiguration(p5));
  const fc::Planar3RprParameters p3;
  const fc::PlanarSingularityMeasures m3 = fc::planar3RprSingularity(p3, p3.drawn_pose);
  for (const auto& [name, m] : {std::pair{"four_bar", m4}, std::pair{"five_bar", m5}, std::pair{"planar_3rpr", m3}}) {
    report(std::string(name) + "_drawn_type1_normalized", m.type1_normalized);
    report(std::string(name) + "_drawn_type1_rcond", m.type1_rcond);
    report(std::string(name) + "_drawn_type2_normalized", m.type2_normalized);
    report(std::string(name) + "_drawn_type2_rcond", m.type2_rcond);
    EXPECT_GT(m.type1_normalized, 0.3) << name;
    EXPECT_GT(m.type2_normalized, 0.3) << name;
  }
}

// =========================================================================================
// The SDF files: drawn closed, joint positions and task coordinates consistent with the
// models' maps (through forward kinematics of the SDF tree written above).

TEST(PlanarSdf, FourBarDrawnConfigurationMatchesTheParameters) {
  const fc::FourBarParameters p;
  const ft::SdfModel m = ft::planar::fourBarModel(p);
  EXPECT_LT(inLink(m, "crank", fc::kFourBarCrankJoint).norm(), 1e-15);
  EXPECT_LT((inLink(m, "crank", fc::kFourBarCouplerJoint) - Eigen::Vector3d(p.crank, 0, 0)).norm(), 1e-15);
  EXPECT_LT(inLink(m, "coupler", fc::kFourBarCouplerJoint).norm(), 1e-15);
  EXPECT_LT((inLink(m, "coupler", fc::kFourBarRockerTipJoint) - Eigen::Vector3d(p.coupler, 0, 0)).norm(), 1e-15);
  EXPECT_LT(inLink(m, "rocker", fc::kFourBarRockerJoint).norm(), 1e-15);
  EXPECT_LT((inLink(m, "rocker", fc::kFourBarRockerTipJoint) - Eigen::Vector3d(p.rocker, 0, 0)).norm(), 1e-15);
  // One actuated joint, one cut, the cut passive and not next to the actuator.
  int actuated = 0, cut = 0;
  for (const ft::SdfJoint& j : m.joints) {
    actuated += j.actuated;
    cut += j.cut;
    EXPECT_FALSE(j.cut && j.actuated);
  }
  EXPECT_EQ(actuated, 1);
  EXPECT_EQ(cut, 1);
  EXPECT_TRUE(findJoint(m, fc::kFourBarRockerTipJoint).cut);
  EXPECT_NEAR(sdfTask(m, {})(0), 0.0, 1e-15) << "task pitch is 0 when drawn";
}

TEST(PlanarSdf, FourBarJointPositionsAndTaskAgreeWithTheSdfTree) {
  const fc::FourBarParameters p;
  const ft::SdfModel m = ft::planar::fourBarModel(p);
  const fc::PlanarSdfMap map = fc::fourBarSdfMap(p);
  for (const fc::PlanarJointValue& j : fc::fourBarSdfJointPositions(p, fc::fourBarDrawnConfiguration(p)))
    EXPECT_NEAR(j.position, 0.0, 1e-15) << j.name;
  std::mt19937 rng(401);
  std::uniform_real_distribution<double> crank(-kPi, kPi);
  double worst_task = 0.0, worst_gap = 0.0;
  for (int k = 0; k < kRandomPoses; ++k) {
    const fc::FourBarConfiguration c = fc::fourBarForward(p, crank(rng), p.drawn_assembly);
    const std::map<std::string, double> q = asMap(fc::fourBarSdfJointPositions(p, c));
    worst_gap = std::max(worst_gap, cutJointGap(m, q));
    // The engine side's comparison: SDF actuated positions -> natural -> FK -> SDF task.
    Eigen::VectorXd q_act(1);
    q_act << q.at(fc::kFourBarCrankJoint);
    const double theta = map.actuatedToNatural(q_act)(0);
    Eigen::VectorXd psi(1);
    psi << fc::fourBarForward(p, theta, p.drawn_assembly).rocker;
    const Eigen::VectorXd t_model = map.taskToSdf(psi);
    const Eigen::VectorXd t_sdf = sdfTask(m, q);
    worst_task = std::max(worst_task, angleError(t_model(0), t_sdf(0)));
  }
  report("four_bar_sdf_tree_vs_model_task_worst_rad", worst_task);
  report("four_bar_sdf_cut_gap_worst_m", worst_gap);
  EXPECT_LT(worst_task, 1e-12);
  EXPECT_LT(worst_gap, 1e-14);
}

TEST(PlanarSdf, WrongSignInTheMapIsDetected) {
  // The comparison above must be able to fail: flip the actuated sign of the map.
  const fc::FourBarParameters p;
  const ft::SdfModel m = ft::planar::fourBarModel(p);
  fc::PlanarSdfMap map = fc::fourBarSdfMap(p);
  map.actuated[0].sign = -1.0;
  const fc::FourBarConfiguration c = fc::fourBarForward(p, 0.4, p.drawn_assembly);
  const std::map<std::string, double> q = asMap(fc::fourBarSdfJointPositions(p, c));
  Eigen::VectorXd q_act(1);
  q_act << q.at(fc::kFourBarCrankJoint);
  Eigen::VectorXd psi(1);
  psi << fc::fourBarForward(p, map.actuatedToNatural(q_act)(0), p.drawn_assembly).rocker;
  EXPECT_GT(angleError(map.taskToSdf(psi)(0), sdfTask(m, q)(0)), 1e-3);
  // And a revolute axis of the other sign in the file: the cut joint no longer closes.
  ft::SdfModel flipped = m;
  for (ft::SdfJoint& j : flipped.joints)
    if (j.name == fc::kFourBarCrankJoint) j.axis = -j.axis;
  EXPECT_GT(cutJointGap(flipped, q), 1e-3);
}

TEST(PlanarSdf, FiveBarJointPositionsAndTaskAgreeWithTheSdfTree) {
  const fc::FiveBarParameters p;
  const ft::SdfModel m = ft::planar::fiveBarModel(p);
  const fc::PlanarSdfMap map = fc::fiveBarSdfMap(p);
  EXPECT_LT((inLink(m, "distal_1", fc::kFiveBarEndJoint) - Eigen::Vector3d(p.distal1, 0, 0)).norm(), 1e-15);
  EXPECT_LT((inLink(m, "distal_2", fc::kFiveBarEndJoint) - Eigen::Vector3d(p.distal2, 0, 0)).norm(), 1e-15);
  EXPECT_LT((inLink(m, "proximal_2", fc::kFiveBarElbowJoint2) - Eigen::Vector3d(p.proximal2, 0, 0)).norm(), 1e-15);
  EXPECT_LT((sdfTask(m, {}) - Eigen::Vector2d(p.drawn_point)).norm(), 1e-15);
  for (const fc::PlanarJointValue& j : fc::fiveBarSdfJointPositions(p, fc::fiveBarDrawnConfiguration(p)))
    EXPECT_NEAR(j.position, 0.0, 1e-15) << j.name;
  const fc::PlanarBranch drawn_assembly = fc::fiveBarAssemblyOf(p, fc::fiveBarDrawnConfiguration(p));
  double worst_task = 0.0, worst_gap = 0.0;
  for (const Eigen::Vector2d& C : fiveBarRandomPoints(p, kRandomPoses, 402)) {
    const fc::FiveBarConfiguration c = fc::fiveBarInverse(p, C, p.drawn_working);
    if (fc::fiveBarAssemblyOf(p, c) != drawn_assembly) continue;
    const std::map<std::string, double> q = asMap(fc::fiveBarSdfJointPositions(p, c));
    worst_gap = std::max(worst_gap, cutJointGap(m, q));
    Eigen::VectorXd q_act(2);
    q_act << q.at(fc::kFiveBarBaseJoint1), q.at(fc::kFiveBarBaseJoint2);
    const fc::FiveBarConfiguration fwd = fc::fiveBarForward(p, map.actuatedToNatural(q_act), drawn_assembly);
    const Eigen::VectorXd t_model = map.taskToSdf(Eigen::VectorXd(fwd.point));
    worst_task = std::max(worst_task, (t_model - sdfTask(m, q)).norm());
  }
  report("five_bar_sdf_tree_vs_model_task_worst_m", worst_task);
  report("five_bar_sdf_cut_gap_worst_m", worst_gap);
  EXPECT_LT(worst_task, 1e-12);
  EXPECT_LT(worst_gap, 1e-14);
}

TEST(PlanarSdf, Planar3RprJointPositionsAndTaskAgreeWithTheSdfTree) {
  const fc::Planar3RprParameters p;
  const ft::SdfModel m = ft::planar::planar3RprModel(p);
  const fc::PlanarSdfMap map = fc::planar3RprSdfMap(p);
  const fc::Planar3RprVector rho0 = fc::planar3RprInverse(p, p.drawn_pose);
  for (int i = 0; i < 3; ++i) {
    const std::string n = std::to_string(i + 1);
    EXPECT_LT((inLink(m, "lower_" + n, fc::planar3RprLegJoint(i + 1)) - Eigen::Vector3d(rho0(i), 0, 0)).norm(), 1e-15);
    EXPECT_LT(inLink(m, "upper_" + n, fc::planar3RprPlatformJoint(i + 1)).norm(), 1e-15);
    const Eigen::Vector3d pi(p.platform(0, i), 0.0, p.platform(1, i));
    EXPECT_LT((inLink(m, "platform", fc::planar3RprPlatformJoint(i + 1)) - pi).norm(), 1e-15);
    EXPECT_EQ(findJoint(m, fc::planar3RprPlatformJoint(i + 1)).cut, i > 0);
    EXPECT_TRUE(findJoint(m, fc::planar3RprLegJoint(i + 1)).actuated);
  }
  for (const fc::PlanarJointValue& j : fc::planar3RprSdfJointPositions(p, p.drawn_pose))
    EXPECT_NEAR(j.position, 0.0, 1e-15) << j.name;
  double worst_task = 0.0, worst_gap = 0.0;
  for (const fc::Planar3RprVector& t : planar3RprRandomPoses(p, kRandomPoses, 403)) {
    const std::map<std::string, double> q = asMap(fc::planar3RprSdfJointPositions(p, t));
    worst_gap = std::max(worst_gap, cutJointGap(m, q));
    Eigen::VectorXd q_act(3);
    for (int i = 0; i < 3; ++i) q_act(i) = q.at(fc::planar3RprLegJoint(i + 1));
    const fc::Planar3RprVector rho = map.actuatedToNatural(q_act);
    // Assembly mode chosen by continuity from the pose being compared.
    const fc::Planar3RprSolution s = fc::planar3RprForwardNearest(p, rho, t);
    const Eigen::VectorXd t_model = map.taskToSdf(Eigen::VectorXd(s.pose));
    worst_task = std::max(worst_task, (t_model - sdfTask(m, q)).cwiseAbs().maxCoeff());
  }
  report("planar_3rpr_sdf_tree_vs_model_task_worst", worst_task);
  report("planar_3rpr_sdf_cut_gap_worst_m", worst_gap);
  EXPECT_LT(worst_task, 1e-12);
  EXPECT_LT(worst_gap, 1e-14);
}

TEST(PlanarSdf, Planar3RprJacobiansInSdfCoordinatesAgreeWithTheSdfTree) {
  // d(SDF task)/d(SDF leg joints) by central differences through the SDF tree, against the
  // model's Jacobian carried over by the map (the pitch row changes sign).
  const fc::Planar3RprParameters p;
  const ft::SdfModel m = ft::planar::planar3RprModel(p);
  const fc::PlanarSdfMap map = fc::planar3RprSdfMap(p);
  const double h = 1e-6;
  double worst = 0.0;
  for (const fc::Planar3RprVector& t : planar3RprRandomPoses(p, 20, 404)) {
    const fc::Planar3RprVector rho = fc::planar3RprInverse(p, t);
    Eigen::Matrix3d fd;
    for (int k = 0; k < 3; ++k) {
      const fc::Planar3RprVector d = h * fc::Planar3RprVector::Unit(k);  // SDF leg positions move as rho (sign +1)
      fc::Planar3RprForwardOptions o;
      o.tolerance = 1e-15;
      const fc::Planar3RprVector tp = fc::planar3RprForwardNewton(p, rho + d, t, o).pose;
      const fc::Planar3RprVector tm = fc::planar3RprForwardNewton(p, rho - d, t, o).pose;
      const Eigen::VectorXd sp = sdfTask(m, asMap(fc::planar3RprSdfJointPositions(p, tp)));
      const Eigen::VectorXd sm = sdfTask(m, asMap(fc::planar3RprSdfJointPositions(p, tm)));
      fd.col(k) = (sp - sm) / (2 * h);
    }
    const Eigen::MatrixXd J = map.taskJacobianToSdf(fc::planar3RprTaskJacobian(p, t));
    worst = std::max(worst, (J - fd).norm() / std::max(1.0, J.norm()));
    const Eigen::MatrixXd Ji = map.actuatedJacobianToSdf(fc::planar3RprActuatedJacobian(p, t));
    EXPECT_LT((Ji * J - Eigen::Matrix3d::Identity()).norm(), 1e-9);
    EXPECT_GT((fc::planar3RprTaskJacobian(p, t) - fd).norm(), 1e-3) << "without the map the pitch row has the wrong sign";
  }
  report("planar_3rpr_sdf_jacobian_vs_tree_fd_worst_rel", worst);
  EXPECT_LT(worst, 1e-6);
}
