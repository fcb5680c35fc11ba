// The generic closed-chain kinematics (engine/mechanism.hpp, built from the robots' SDF
// files in assets/) against each robot's closed forms in the model layer, at random poses:
// forward kinematics (assembly from the actuated joints) and the forward and inverse
// velocity Jacobians, to 1e-9 relative. The closed forms speak in natural coordinates; the
// robots' ActuatedJointMap gives the SDFormat joint positions the files use.

#include "control/model/delta_robot.hpp"
#include "control/model/rotary_hexapod.hpp"
#include "engine/mechanism.hpp"
#include "engine/sdf_model.hpp"
#include "engine/world.hpp"
#include "tests/test_support.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <random>
#include <string>

namespace fbsim::engine {
namespace {

std::string asset(const std::string& rel) { return std::string(FBSIM_ASSETS_DIR) + "/" + rel; }

double relative(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / std::max(1.0, b.norm()); }

/// A robot's closed forms in its natural coordinates, the file they are checked against,
/// and where to draw task poses (near its home).
template <int N>
struct ClosedForms {
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;
  std::string name;  ///< in the [measured] lines
  std::string file;  ///< under assets/
  control::ActuatedJointMap<N> map;
  std::function<Vector(std::mt19937&)> draw;                       ///< a task pose
  std::function<Vector(const Vector&)> inverse_kinematics;         ///< pose -> natural actuated
  std::function<Matrix(const Vector&, const Vector&)> forward;     ///< (pose, actuated) -> d pose / d actuated
  std::function<Matrix(const Vector&, const Vector&)> inverse;     ///< (pose, actuated) -> d actuated / d pose
};

/// At 120 drawn poses: assembly from the closed-form IK closes the loops and lands on the
/// pose (FK), and the generic forward and inverse Jacobians equal the closed forms; at 100
/// more: the generic IK equals the closed form. All to 1e-9 (relative for FK and J).
template <int N>
void checkAgainstClosedForms(const ClosedForms<N>& r, unsigned seed) {
  World world(WorldConfig{});
  Mechanism mech(parseSdfFile(asset(r.file)), world);
  ASSERT_EQ(mech.actuatedNames(), std::vector<std::string>(r.map.sdf_joint.begin(), r.map.sdf_joint.end()));
  std::mt19937 rng(seed);
  double worst_fk = 0.0, worst_fwd = 0.0, worst_inv = 0.0;
  for (int k = 0; k < 120; ++k) {
    const typename ClosedForms<N>::Vector pose = r.draw(rng);
    const typename ClosedForms<N>::Vector natural = r.inverse_kinematics(pose);
    mech.assemble(r.map.sdfFromNatural(natural));
    ASSERT_LT(mech.loopClosureError(), 1e-12);
    worst_fk = std::max(worst_fk, (mech.taskCoordinates() - pose).norm() / pose.norm());
    const MechanismVelocityJacobians J = mech.velocityJacobians();
    ASSERT_EQ(J.inverse.rows(), N);
    worst_fwd = std::max(worst_fwd, relative(J.forward, r.map.template forwardJacobianInSdfRates<N>(r.forward(pose, natural))));
    worst_inv = std::max(worst_inv, relative(J.inverse, r.map.template inverseJacobianInSdfRates<N>(r.inverse(pose, natural))));
  }
  double worst_ik = 0.0;
  for (int k = 0; k < 100; ++k) {
    const typename ClosedForms<N>::Vector pose = r.draw(rng);
    const Eigen::VectorXd q = mech.assembleAtTaskPose(pose);
    ASSERT_LT(mech.loopClosureError(), 1e-12);
    worst_ik = std::max(worst_ik, (q - r.map.sdfFromNatural(r.inverse_kinematics(pose))).norm());
  }
  testing::report(r.name + " IK generic vs closed form [rad]", worst_ik);
  testing::report(r.name + " FK generic vs closed form (relative)", worst_fk);
  testing::report(r.name + " forward Jacobian generic vs closed form", worst_fwd);
  testing::report(r.name + " inverse Jacobian generic vs closed form", worst_inv);
  EXPECT_LT(worst_ik, 1e-9);
  EXPECT_LT(worst_fk, 1e-9);
  EXPECT_LT(worst_fwd, 1e-9);
  EXPECT_LT(worst_inv, 1e-9);
}

TEST(ClosedFormVsGeneric, DeltaRobot) {
  const control::DeltaParameters p;
  ClosedForms<3> r{"delta", "delta/delta.sdf", control::deltaActuatedJointMap(p), {}, {}, {}, {}};
  r.draw = [&p](std::mt19937& rng) {
    std::uniform_real_distribution<double> lateral(-0.12, 0.12), vertical(-0.1, 0.1);
    Eigen::Vector3d x = p.home_position;
    x.x() += lateral(rng);
    x.y() += lateral(rng);
    x.z() += vertical(rng);
    return x;
  };
  r.inverse_kinematics = [&p](const Eigen::Vector3d& x) { return control::deltaInverseKinematics(p, x); };
  r.forward = [&p](const Eigen::Vector3d& x, const Eigen::Vector3d& theta) { return control::deltaForwardJacobian(p, x, theta); };
  r.inverse = [&p](const Eigen::Vector3d& x, const Eigen::Vector3d& theta) { return control::deltaInverseJacobian(p, x, theta); };
  checkAgainstClosedForms(r, 2026);
}

TEST(ClosedFormVsGeneric, RotaryHexapod) {
  using V6 = control::RotaryHexapodVector6;
  const control::RotaryHexapodParameters p;
  const V6 home = control::rotaryHexapodHomePose(p);
  ClosedForms<6> r{"rotary hexapod", "rotary_hexapod/rotary_hexapod.sdf", control::rotaryHexapodActuatedJointMap(p), {}, {}, {}, {}};
  r.draw = [home](std::mt19937& rng) {
    std::uniform_real_distribution<double> shift(-0.03, 0.03), turn(-0.08, 0.08);
    V6 pose = home;
    for (int i = 0; i < 3; ++i) pose(i) += shift(rng);
    for (int i = 3; i < 6; ++i) pose(i) += turn(rng);
    return pose;
  };
  r.inverse_kinematics = [&p](const V6& pose) { return control::rotaryHexapodInverseKinematics(p, pose); };
  r.forward = [&p](const V6& pose, const V6& alpha) { return control::rotaryHexapodForwardJacobian(p, pose, alpha); };
  r.inverse = [&p](const V6& pose, const V6& alpha) { return control::rotaryHexapodInverseJacobian(p, pose, alpha); };
  checkAgainstClosedForms(r, 2027);
}

}  // namespace
}  // namespace fbsim::engine
