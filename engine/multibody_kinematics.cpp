#include "engine/multibody_kinematics.hpp"

#include "engine/bullet_conversions.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <stdexcept>

namespace fbsim::engine {
namespace {

struct Scratch {
  btAlignedObjectArray<btScalar> r;
  btAlignedObjectArray<btVector3> v;
  btAlignedObjectArray<btMatrix3x3> m;
};

void requireFixedBase(const MultiBody& body, const char* what) {
  if (!body.bullet().hasFixedBase()) throw std::invalid_argument(std::string(what) + ": needs a fixed-base multibody");
}

}  // namespace

Eigen::MatrixXd computeInverseMassMatrix(MultiBody& body) {
  requireFixedBase(body, "computeInverseMassMatrix");
  btMultiBody& mb = body.bullet();
  const int n_all = mb.getNumDofs();
  Scratch s;
  mb.clearForcesAndTorques();
  // dt = 0: articulated inertias are computed and cached, velocities are left untouched.
  mb.computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, s.r, s.v, s.m, false, false, false);
  std::vector<btScalar> force(static_cast<std::size_t>(6 + n_all), 0.0);
  std::vector<btScalar> accel(static_cast<std::size_t>(6 + n_all), 0.0);
  // Bullet numbers dofs per link (dofOffset); map them to MultiBody's q order.
  const int n = body.numDofs();
  Eigen::MatrixXd Minv(n, n);
  for (int i = 0; i < n; ++i) {
    std::fill(force.begin(), force.end(), 0.0);
    force[static_cast<std::size_t>(6 + mb.getLink(body.dofLink(i)).m_dofOffset)] = 1.0;
    mb.calcAccelerationDeltasMultiDof(force.data(), accel.data(), s.r, s.v);
    for (int j = 0; j < n; ++j) Minv(j, i) = accel[static_cast<std::size_t>(6 + mb.getLink(body.dofLink(j)).m_dofOffset)];
  }
  return Minv;
}

Eigen::MatrixXd computeMassMatrix(MultiBody& body) {
  const Eigen::MatrixXd Minv = computeInverseMassMatrix(body);
  const Eigen::MatrixXd M = Minv.inverse();
  return 0.5 * (M + M.transpose());
}

Eigen::VectorXd computeForwardDynamics(MultiBody& body, const Eigen::VectorXd& tau, const Eigen::Vector3d& g_W) {
  requireFixedBase(body, "computeForwardDynamics");
  btMultiBody& mb = body.bullet();
  const int n = body.numDofs();
  if (tau.size() != n) throw std::invalid_argument("computeForwardDynamics: tau has the wrong size");
  const Eigen::VectorXd qd0 = body.qdot();
  mb.clearForcesAndTorques();
  for (int l = 0; l < mb.getNumLinks(); ++l) mb.addLinkForce(l, toBt(Eigen::Vector3d(mb.getLinkMass(l) * g_W)));
  body.addJointEfforts(tau);
  // With dt = 1 s Bullet adds q'' * 1 s to the rates: read q'' back as the change, then
  // restore the rates. Positions are not touched. Bullet clamps joint rates to its max
  // coordinate velocity (100 by default) when it adds them, which would clip large q'':
  // lift the clamp for the call.
  const btScalar max_velocity = mb.getMaxCoordinateVelocity();
  mb.setMaxCoordinateVelocity(BT_LARGE_FLOAT);
  Scratch s;
  mb.computeAccelerationsArticulatedBodyAlgorithmMultiDof(1.0, s.r, s.v, s.m, false, false, false);
  mb.setMaxCoordinateVelocity(max_velocity);
  const Eigen::VectorXd qdd = body.qdot() - qd0;
  for (int i = 0; i < n; ++i) mb.setJointVel(body.dofLink(i), qd0(i));
  mb.clearForcesAndTorques();
  return qdd;
}

Eigen::VectorXd computeBiasForces(MultiBody& body, const Eigen::Vector3d& g_W) {
  const Eigen::VectorXd qdd = computeForwardDynamics(body, Eigen::VectorXd::Zero(body.numDofs()), g_W);
  return -(computeMassMatrix(body) * qdd);
}

Eigen::MatrixXd computePointJacobian(MultiBody& body, int bt_link, const Eigen::Vector3d& p_W) {
  btMultiBody& mb = body.bullet();
  if (bt_link < -1 || bt_link >= mb.getNumLinks()) throw std::invalid_argument("computePointJacobian: no such link");
  const int n_all = mb.getNumDofs();
  const int n = body.numDofs();
  Scratch s;
  std::vector<btScalar> row(static_cast<std::size_t>(6 + n_all), 0.0);
  Eigen::MatrixXd J(3, n);
  for (int axis = 0; axis < 3; ++axis) {
    btVector3 normal(0, 0, 0);
    normal[axis] = 1.0;
    mb.fillContactJacobianMultiDof(bt_link, toBt(p_W), normal, row.data(), s.r, s.v, s.m);
    for (int j = 0; j < n; ++j) J(axis, j) = row[static_cast<std::size_t>(6 + mb.getLink(body.dofLink(j)).m_dofOffset)];
  }
  return J;
}

}  // namespace fbsim::engine
