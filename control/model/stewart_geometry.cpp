#include "control/model/stewart_geometry.hpp"

#include "control/model/stewart_kinematics.hpp"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace fbsim::control {
namespace {

[[noreturn]] void fail(const std::string& source, const std::string& field, const std::string& problem) {
  throwStewartGeometryFieldError(source, field, problem);
}

std::string num(double v) { return stewartGeometryNumber(v); }

void checkInertia(const Eigen::Vector3d& I, const std::string& source, const std::string& name) {
  for (int k = 0; k < 3; ++k)
    if (!(I(k) > 0.0)) fail(source, name, "principal moments must be > 0 (entry " + std::to_string(k) + " is " + num(I(k)) + ")");
  // Triangle inequality of principal moments of a real body (tolerance: relative 1e-12 for rounding).
  for (int k = 0; k < 3; ++k) {
    const double others = I((k + 1) % 3) + I((k + 2) % 3);
    if (I(k) > others * (1.0 + 1e-12))
      fail(source, name, "violates the triangle inequality: I" + std::to_string(k) + " = " + num(I(k)) +
                             " > sum of the other two = " + num(others));
  }
}

void checkLegPart(const StewartLegPart& part, const std::string& source, const std::string& name) {
  if (!std::isfinite(part.mass) || !(part.mass > 0.0)) fail(source, name + ".mass", "must be > 0 (got " + num(part.mass) + ")");
  checkInertia(part.inertia_principal, source, name + ".inertia_principal");
  if (!std::isfinite(part.length) || !(part.length > 0.0))
    fail(source, name + ".length", "must be > 0 (got " + num(part.length) + ")");
  if (!std::isfinite(part.com_from_joint) || part.com_from_joint < 0.0 || part.com_from_joint > part.length)
    fail(source, name + ".com_from_joint",
         "must lie in [0, length = " + num(part.length) + "] (got " + num(part.com_from_joint) + ")");
}

// Six joint points must not collapse: with all of them on fewer than three distinct
// points, or all on one line, the platform turns freely about that line whatever the leg
// lengths (J_L is exactly singular). `tol` is relative to the points' spread.
void checkJointSpread(const StewartPoints& p, const std::string& source, const std::string& name) {
  double spread = 0.0;
  for (int i = 0; i < 6; ++i)
    for (int j = i + 1; j < 6; ++j) spread = std::max(spread, (p.col(i) - p.col(j)).norm());
  if (!(spread > 0.0)) fail(source, name, "all six joints are at one point (" + num(p(0, 0)) + ", " + num(p(1, 0)) + ", " + num(p(2, 0)) + ")");
  const double tol = kStewartJointCoincidenceTolerance * spread;
  int distinct = 0;
  for (int i = 0; i < 6; ++i) {
    bool seen = false;
    for (int j = 0; j < i && !seen; ++j) seen = (p.col(i) - p.col(j)).norm() <= tol;
    distinct += seen ? 0 : 1;
  }
  if (distinct < 3)
    fail(source, name, "the six joints are at only " + std::to_string(distinct) +
                           " distinct points (at least 3 not on one line are needed, else the platform turns freely)");
  const Eigen::Matrix<double, 3, 6> centred = p.colwise() - p.rowwise().mean();
  const Eigen::JacobiSVD<Eigen::Matrix<double, 3, 6>> svd(centred);
  const Eigen::Vector3d s = svd.singularValues();
  if (!(s(1) > kStewartJointCoincidenceTolerance * s(0)))
    fail(source, name, "all six joints lie on one line (the platform turns freely about it)");
}

}  // namespace

void throwStewartGeometryFieldError(const std::string& source, const std::string& field, const std::string& problem) {
  throw StewartGeometryError("stewart geometry '" + source + "': field '" + field + "': " + problem);
}

std::string stewartGeometryNumber(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

StewartPoints lebret36BaseJoints(const Lebret36Parameters& p) {
  const double s3 = std::sqrt(3.0);
  const double b = p.b, d = p.d;
  StewartPoints B;
  // Read off (A1)-(A6): L_i = |T - B_i| with T the vertex of leg i, so B_i is what is
  // subtracted from X_T, Y_T (note "d/2sqrt3" is read as d/(2 sqrt3): only then do the six
  // points lie on one circle with sides alternating b, d and threefold symmetry).
  B.col(0) << d / (2 * s3) + b / s3, d / 2, 0.0;              // (A1)
  B.col(1) << d / (2 * s3) - b / (2 * s3), d / 2 + b / 2, 0.0;  // (A2)
  B.col(2) << -d / s3 - b / (2 * s3), b / 2, 0.0;           // (A3)
  B.col(3) << -d / s3 - b / (2 * s3), -b / 2, 0.0;          // (A4)
  B.col(4) << d / (2 * s3) - b / (2 * s3), -b / 2 - d / 2, 0.0;  // (A5)
  B.col(5) << d / (2 * s3) + b / s3, -d / 2, 0.0;             // (A6)
  return B;
}

StewartPoints lebret36PlatformJoints(const Lebret36Parameters& p) {
  const double r = p.a / std::sqrt(3.0);
  const double pi = std::numbers::pi;
  const double vertex_angle[3] = {pi / 3, pi, -pi / 3};  // (A7)-(A9), (A10)-(A12), (A13)-(A15)
  StewartPoints T;
  for (int i = 0; i < 6; ++i) {
    const double th = vertex_angle[i / 2];
    T.col(i) << r * std::cos(th), r * std::sin(th), 0.0;
  }
  return T;
}

Eigen::Vector3d stewartMassParameters(const StewartGeometry& g) {
  return {g.platform_mass, g.leg_upper.mass, g.leg_lower.mass};
}

void validateStewartGeometry(const StewartGeometry& g, const std::string& source) {
  if (!g.p_WB.allFinite()) fail(source, "base_joints_W", "must be finite");
  if (!g.p_PT.allFinite()) fail(source, "platform_joints_P", "must be finite");
  for (int i = 0; i < 6; ++i)
    if (std::abs(g.p_WB(2, i)) > 1e-9)
      fail(source, "base_joints_W[" + std::to_string(i) + "]",
           "z must be 0 (the base joint plane is z = 0), got " + num(g.p_WB(2, i)));
  if (!std::isfinite(g.neutral_height) || !(g.neutral_height > 0.0))
    fail(source, "neutral_height", "must be > 0 (got " + num(g.neutral_height) + ")");
  if (!std::isfinite(g.platform_mass) || !(g.platform_mass > 0.0))
    fail(source, "platform.mass", "must be > 0 (got " + num(g.platform_mass) + ")");
  checkInertia(g.platform_inertia_principal, source, "platform.inertia_principal");
  if (!g.p_PC.allFinite()) fail(source, "platform.com_P", "must be finite");
  checkLegPart(g.leg_lower, source, "leg_lower");
  checkLegPart(g.leg_upper, source, "leg_upper");
  if (!std::isfinite(g.leg_length_min) || !std::isfinite(g.leg_length_max) || !(g.leg_length_min > 0.0) ||
      !(g.leg_length_max > g.leg_length_min))
    fail(source, "leg_length_limits", "need 0 < min < max (got min " + num(g.leg_length_min) + ", max " +
                                          num(g.leg_length_max) + ")");
  if (g.lebret36) {
    const Lebret36Parameters& p = *g.lebret36;
    if (!(p.a > 0.0) || !(p.b > 0.0) || !(p.d > 0.0) || !std::isfinite(p.a + p.b + p.d))
      fail(source, "appendix_3_6", "a, b, d must be finite and > 0 (got " + num(p.a) + ", " + num(p.b) + ", " +
                                       num(p.d) + ")");
  }
  // Degenerate joint layouts (coincident or collinear joints, the same leg twice).
  checkJointSpread(g.p_WB, source, "base_joints_W");
  checkJointSpread(g.p_PT, source, "platform_joints_P");
  {
    double base_spread = 0.0, platform_spread = 0.0;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) {
        base_spread = std::max(base_spread, (g.p_WB.col(i) - g.p_WB.col(j)).norm());
        platform_spread = std::max(platform_spread, (g.p_PT.col(i) - g.p_PT.col(j)).norm());
      }
    for (int i = 0; i < 6; ++i)
      for (int j = i + 1; j < 6; ++j)
        if ((g.p_WB.col(i) - g.p_WB.col(j)).norm() <= kStewartJointCoincidenceTolerance * base_spread &&
            (g.p_PT.col(i) - g.p_PT.col(j)).norm() <= kStewartJointCoincidenceTolerance * platform_spread)
          fail(source, "base_joints_W, platform_joints_P",
               "legs " + std::to_string(i + 1) + " and " + std::to_string(j + 1) +
                   " join the same base and platform points (the same leg twice: J_L is singular)");
  }
  // Every leg must be inside its limits at the home pose.
  const StewartPoints p_WT = stewartPlatformJointsWorld(g, StewartVector6::Zero());
  for (int i = 0; i < 6; ++i) {
    const double L = (p_WT.col(i) - g.p_WB.col(i)).norm();
    if (L < g.leg_length_min || L > g.leg_length_max)
      fail(source, "leg_length_limits", "leg " + std::to_string(i + 1) + " is " + num(L) +
                                            " m at the home pose, outside [" + num(g.leg_length_min) + ", " +
                                            num(g.leg_length_max) + "]");
  }
  // The home pose must be well away from a singularity: cond(J_L(0)) against a limit.
  double cond = 0.0;
  try {
    cond = stewartConditionNumber(stewartLegJacobian(g, StewartVector6::Zero()));
  } catch (const StewartSingularityError& e) {
    fail(source, "base_joints_W, platform_joints_P, neutral_height", std::string("home pose is singular: ") + e.what());
  }
  if (!(cond <= kStewartMaxHomeConditionNumber))
    fail(source, "base_joints_W, platform_joints_P, neutral_height",
         "the leg Jacobian J_L is (nearly) singular at the home pose: condition number " + num(cond) +
             " is above the limit " + num(kStewartMaxHomeConditionNumber));
}

Eigen::Matrix3d stewartRotation(const Eigen::Vector3d& angles) {
  const double beta = angles(0), gamma = angles(1), delta = angles(2);
  return (Eigen::AngleAxisd(gamma, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(beta, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(delta, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

Eigen::Matrix3d stewartAngularVelocityMap(const Eigen::Vector3d& angles) {
  const double sb = std::sin(angles(0)), cb = std::cos(angles(0));
  const double sg = std::sin(angles(1)), cg = std::cos(angles(1));
  Eigen::Matrix3d E;
  // columns: Ry(gamma) e_x (beta'), e_y (gamma'), Ry(gamma) Rx(beta) e_z (delta')
  E << cg, 0.0, sg * cb,  //
      0.0, 1.0, -sb,      //
      -sg, 0.0, cg * cb;
  return E;
}

Eigen::Matrix3d stewartInverseAngularVelocityMap(const Eigen::Vector3d& angles, double min_abs_cos_beta) {
  const double sb = std::sin(angles(0)), cb = std::cos(angles(0));
  const double sg = std::sin(angles(1)), cg = std::cos(angles(1));
  if (!(std::abs(cb) >= min_abs_cos_beta))
    throw StewartSingularityError("stewartInverseAngularVelocityMap: beta = " + num(angles(0)) +
                                  " rad is at the singularity of R = Ry(gamma) Rx(beta) Rz(delta) (|cos beta| = " +
                                  num(std::abs(cb)) + " < " + num(min_abs_cos_beta) + ")");
  Eigen::Matrix3d Einv;
  // Inverse of E above (det E = cos beta), checked against E * Einv = I in the tests.
  Einv << cg, 0.0, -sg,                 //
      sg * sb / cb, 1.0, cg * sb / cb,  //
      sg / cb, 0.0, cg / cb;
  return Einv;
}

Eigen::Vector3d stewartPlatformCentre(const StewartGeometry& g, const StewartVector6& q) {
  return {q(0), q(1), g.neutral_height + q(2)};
}

StewartPoints stewartPlatformJointsWorld(const StewartGeometry& g, const StewartVector6& q) {
  const Eigen::Matrix3d R_WP = stewartRotation(q.tail<3>());
  return (R_WP * g.p_PT).colwise() + stewartPlatformCentre(g, q);
}

}  // namespace fbsim::control
