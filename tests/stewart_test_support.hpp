#pragma once
// Stewart platform fixtures shared by the Stewart tests (entry point: test_support.hpp):
// the geometry presets of assets/stewart/ and random poses.

#include "control/model/stewart_geometry.hpp"
#include "control/model/stewart_kinematics.hpp"
#include "control/parsers/stewart_geometry_file.hpp"

#include <Eigen/Core>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace fbsim::testing {

/// The geometry preset `name` ("mathworks", "lebret36") from assets/stewart/.
inline control::StewartGeometry stewartPreset(const std::string& name) {
  return control::loadStewartGeometry(control::stewartPresetPath(FBSIM_ASSETS_DIR, name));
}

/// A pose (X, Y, Z, beta, gamma, delta) drawn uniformly from +-position [m] in X, Y, Z
/// and +-angle [rad] in each angle, in that order (six draws from `rng`).
inline control::StewartVector6 randomPose(std::mt19937& rng, double position = 0.3, double angle = 0.3) {
  std::uniform_real_distribution<double> lin(-position, position), ang(-angle, angle);
  control::StewartVector6 q;
  q << lin(rng), lin(rng), lin(rng), ang(rng), ang(rng), ang(rng);
  return q;
}

/// Where randomPoses draws from and what it keeps.
struct RandomPoseRange {
  double position = 0.5;  ///< [m] +- in X, Y, Z
  double angle = 0.6;     ///< [rad] +- in each angle
  double max_cond = 1e3;  ///< poses whose J_L has a larger condition number are drawn again
};

/// `count` random poses from a generator seeded with `seed`, kept if J_L is away from
/// singular (cond <= range.max_cond). With the default range about 99.8 % of the poses
/// have cond <= 1e3 and 96 % cond <= 30 for the mathworks preset.
inline std::vector<control::StewartVector6> randomPoses(const control::StewartGeometry& g, int count, unsigned seed,
                                                        const RandomPoseRange& range = {}) {
  std::mt19937 rng(seed);
  std::vector<control::StewartVector6> poses;
  while (static_cast<int>(poses.size()) < count) {
    const control::StewartVector6 q = randomPose(rng, range.position, range.angle);
    if (control::stewartConditionNumber(control::stewartLegJacobian(g, q)) <= range.max_cond) poses.push_back(q);
  }
  return poses;
}

/// The world position at pose q of the platform point p (platform frame), written
/// independently of control/ (elementary rotations by hand: Rz(delta), then Rx(beta),
/// then Ry(gamma), about the platform centre at (X, Y, neutral_height + Z)); templated so
/// that Eigen's AutoDiff can differentiate it.
template <typename S>
Eigen::Matrix<S, 3, 1> platformPointIndependent(const control::StewartGeometry& g, const Eigen::Matrix<S, 6, 1>& q,
                                                const Eigen::Matrix<S, 3, 1>& p) {
  using std::cos;
  using std::sin;
  using V3 = Eigen::Matrix<S, 3, 1>;
  const S b = q(3), c = q(4), d = q(5);
  const V3 a1(cos(d) * p(0) - sin(d) * p(1), sin(d) * p(0) + cos(d) * p(1), p(2));       // Rz(delta)
  const V3 a2(a1(0), cos(b) * a1(1) - sin(b) * a1(2), sin(b) * a1(1) + cos(b) * a1(2));  // Rx(beta)
  const V3 a3(cos(c) * a2(0) + sin(c) * a2(2), a2(1), -sin(c) * a2(0) + cos(c) * a2(2));  // Ry(gamma)
  return V3(q(0) + a3(0), q(1) + a3(1), S(g.neutral_height) + q(2) + a3(2));
}

}  // namespace fbsim::testing
