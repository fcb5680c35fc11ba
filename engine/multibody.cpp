#include "engine/multibody.hpp"

#include "engine/bullet_conversions.hpp"
#include "engine/errors.hpp"
#include "engine/world.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <Eigen/Eigenvalues>

#include <stdexcept>

namespace fbsim::engine {

MultiBody::MultiBody(btMultiBody* body, std::vector<LinkInfo> links, std::vector<std::string> joint_names,
                     std::vector<int> dof_links)
    : body_(body), links_(std::move(links)), joint_names_(std::move(joint_names)), dof_links_(std::move(dof_links)) {
  if (static_cast<int>(links_.size()) != body_->getNumLinks() + 1)
    throw std::invalid_argument("MultiBody: link table does not match the btMultiBody");
  if (joint_names_.size() != dof_links_.size()) throw std::invalid_argument("MultiBody: one name per dof expected");
  for (int l : dof_links_) {
    if (l < 0 || l >= body_->getNumLinks() || body_->getLink(l).m_dofCount != 1)
      throw std::invalid_argument("MultiBody: dof link " + std::to_string(l) + " is not a 1-dof joint");
  }
}

int MultiBody::btLinkOf(const std::string& name) const {
  for (const auto& l : links_) {
    if (l.name == name) return l.bt_link;
  }
  throw ModelError("multibody: no link named '" + name + "'");
}

Eigen::VectorXd MultiBody::q() const {
  Eigen::VectorXd out(numDofs());
  for (int i = 0; i < numDofs(); ++i) out(i) = body_->getJointPos(dof_links_[static_cast<std::size_t>(i)]);
  return out;
}

Eigen::VectorXd MultiBody::qdot() const {
  Eigen::VectorXd out(numDofs());
  for (int i = 0; i < numDofs(); ++i) out(i) = body_->getJointVel(dof_links_[static_cast<std::size_t>(i)]);
  return out;
}

void MultiBody::readState(Eigen::VectorXd& q, Eigen::VectorXd& qdot) const {
  q.resize(numDofs());
  qdot.resize(numDofs());
  for (int i = 0; i < numDofs(); ++i) {
    q(i) = body_->getJointPos(dof_links_[static_cast<std::size_t>(i)]);
    qdot(i) = body_->getJointVel(dof_links_[static_cast<std::size_t>(i)]);
  }
}

void MultiBody::setState(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) {
  if (q.size() != numDofs() || qdot.size() != numDofs())
    throw std::invalid_argument("MultiBody::setState: expected " + std::to_string(numDofs()) + " joint values, got q " +
                                std::to_string(q.size()) + ", qdot " + std::to_string(qdot.size()));
  if (!q.allFinite() || !qdot.allFinite()) throw std::invalid_argument("MultiBody::setState: non-finite state");
  for (int i = 0; i < numDofs(); ++i) {
    body_->setJointPos(dof_links_[static_cast<std::size_t>(i)], q(i));
    body_->setJointVel(dof_links_[static_cast<std::size_t>(i)], qdot(i));
  }
  refreshWorldTransforms();
}

void refreshWorldTransforms(btMultiBody& body, btAlignedObjectArray<btQuaternion>& world_to_local,
                            btAlignedObjectArray<btVector3>& local_origin) {
  // Bullet's collider pass and the link transforms forwardKinematics caches, from one walk
  // down the chain: each transform's rotation the inverse of world-to-link, its origin the
  // link's COM, set as Bullet sets them.
  refreshLinkTransforms(body, world_to_local, local_origin);
  if (btMultiBodyLinkCollider* col = body.getBaseCollider()) {
    const btTransform X(world_to_local[0].inverse(), local_origin[0]);
    col->setWorldTransform(X);
    col->setInterpolationWorldTransform(X);
  }
  for (int link = 0; link < body.getNumLinks(); ++link) {
    const btMultibodyLink& L = body.getLink(link);
    if (L.m_collider) {
      L.m_collider->setWorldTransform(L.m_cachedWorldTransform);
      L.m_collider->setInterpolationWorldTransform(L.m_cachedWorldTransform);
    }
  }
}

void refreshLinkTransforms(btMultiBody& body, btAlignedObjectArray<btQuaternion>& world_to_local,
                           btAlignedObjectArray<btVector3>& local_origin) {
  // The chain walk of Bullet's forwardKinematics and updateCollisionObjectWorldTransforms
  // (the same arithmetic, so the same bits): each link's world-to-link rotation and its
  // COM in world, from its parent's and the link's cached parent-to-link rotation and
  // offset (links are stored parents first).
  const int n = body.getNumLinks();
  world_to_local.resize(n + 1);
  local_origin.resize(n + 1);
  world_to_local[0] = body.getWorldToBaseRot();
  local_origin[0] = body.getBasePos();
  for (int k = 0; k < n; ++k) {
    btMultibodyLink& L = body.getLink(k);
    const int parent = L.m_parent;
    world_to_local[k + 1] = L.m_cachedRotParentToThis * world_to_local[parent + 1];
    local_origin[k + 1] = local_origin[parent + 1] + quatRotate(world_to_local[k + 1].inverse(), L.m_cachedRVector);
    L.m_cachedWorldTransform = btTransform(world_to_local[k + 1].inverse(), local_origin[k + 1]);
  }
}

btVector3 linkPointToWorld(const btMultiBody& body, int link, const btVector3& p) {
  btVector3 x = p;
  for (int i = link; i != -1;) {
    // x in link i's frame -> its parent's: the offset, then the rotation back.
    const btMultibodyLink& L = body.getLink(i);
    x += L.m_cachedRVector;
    x = quatRotate(L.m_cachedRotParentToThis.inverse(), x);
    i = L.m_parent;
  }
  x = quatRotate(body.getWorldToBaseRot().inverse(), x);
  x += body.getBasePos();
  return x;
}

void setJointPosition(btMultiBody& body, int link, double q) {
  btMultibodyLink& L = body.getLink(link);
  L.m_jointPos[0] = q;
  L.updateCacheMultiDof();
}

void MultiBody::refreshWorldTransforms() {
  engine::refreshWorldTransforms(*body_, scratch_world_to_local_, scratch_local_origin_);
}

void MultiBody::addJointEfforts(const Eigen::VectorXd& tau) {
  if (tau.size() != numDofs())
    throw std::invalid_argument("MultiBody::addJointEfforts: expected " + std::to_string(numDofs()) + " efforts, got " +
                                std::to_string(tau.size()));
  for (int i = 0; i < numDofs(); ++i) body_->addJointTorque(dof_links_[static_cast<std::size_t>(i)], tau(i));
}

Eigen::Isometry3d MultiBody::comPose(int bt_link) const {
  if (bt_link < 0) return toEigen(body_->getBaseWorldTransform());
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = toEigen(body_->localPosToWorld(bt_link, btVector3(0, 0, 0)));
  X.linear() = toEigen(body_->localFrameToWorld(bt_link, btMatrix3x3::getIdentity()));
  return X;
}

void MultiBody::appendPlacedVisuals(std::vector<PlacedGeometry>& out) const {
  for (const auto& link : links_) {
    if (link.visuals.empty()) continue;
    const Eigen::Isometry3d X_WL = linkPose(link.bt_link);
    for (const auto& g : link.visuals) out.push_back(PlacedGeometry{&g, X_WL * g.X_LG});
  }
}

void principalAxes(const Eigen::Matrix3d& I_I, Eigen::Matrix3d& R_IC, Eigen::Vector3d& moments) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (I_I + I_I.transpose()));
  moments = eig.eigenvalues();
  R_IC = eig.eigenvectors();
  if (R_IC.determinant() < 0.0) R_IC.col(2) = -R_IC.col(2);
  // Keep an already diagonal inertia on its own axes (eigen-solvers may permute them).
  if ((I_I - Eigen::Matrix3d(I_I.diagonal().asDiagonal())).norm() <= 1e-15 * I_I.norm()) {
    R_IC.setIdentity();
    moments = I_I.diagonal();
  }
}

namespace {

// COM frame C of a link in its link frame L: X_LC = X_LI * R_IC.
Eigen::Isometry3d comFrameInLink(const UrdfInertial& in, Eigen::Vector3d& moments) {
  Eigen::Matrix3d R_IC;
  principalAxes(in.I_I, R_IC, moments);
  Eigen::Isometry3d X_IC = Eigen::Isometry3d::Identity();
  X_IC.linear() = R_IC;
  return in.X_LI * X_IC;
}

}  // namespace

MultiBody buildMultiBody(const UrdfModel& model, World& world, const BuildOptions& options) {
  const int n_links = static_cast<int>(model.links.size()) - 1;
  const UrdfLink& root = model.links.front();
  if (!options.fixed_base && !root.inertial)
    throw ModelError(model.source + ": floating base needs an <inertial> on root link '" + root.name + "'");

  std::vector<Eigen::Isometry3d> X_LC(model.links.size(), Eigen::Isometry3d::Identity());
  std::vector<Eigen::Vector3d> moments(model.links.size(), Eigen::Vector3d::Zero());
  std::vector<double> masses(model.links.size(), 0.0);
  for (std::size_t k = 0; k < model.links.size(); ++k) {
    if (model.links[k].inertial) {
      X_LC[k] = comFrameInLink(*model.links[k].inertial, moments[k]);
      masses[k] = model.links[k].inertial->mass;
    }
  }

  auto body = std::make_unique<btMultiBody>(n_links, masses[0], toBt(moments[0]), options.fixed_base, false);
  body->setBaseWorldTransform(toBt(options.X_W_root * X_LC[0]));

  std::vector<std::string> joint_names;
  std::vector<int> dof_links;
  for (int k = 1; k <= n_links; ++k) {
    const UrdfJoint& j = model.joints[static_cast<std::size_t>(k - 1)];
    const int bt_link = k - 1;
    const int bt_parent = j.parent - 1;  // link order == Bullet order, base is -1
    // Parent COM frame -> joint frame -> child COM frame, at q = 0.
    const Eigen::Isometry3d X_PcJ = X_LC[static_cast<std::size_t>(j.parent)].inverse() * j.X_PJ;  // joint in parent COM
    const Eigen::Isometry3d X_CJ = X_LC[static_cast<std::size_t>(k)].inverse();                 // joint (= child L) in child COM
    const Eigen::Matrix3d R_child_parent = X_CJ.linear() * X_PcJ.linear().transpose();           // parent COM -> child COM
    const btQuaternion rot_parent_to_this = toBtQuat(R_child_parent);
    const btVector3 parent_com_to_pivot = toBt(X_PcJ.translation());  // in parent COM frame
    // Pivot -> COM in the child COM frame C: the COM is C's origin and the pivot sits at
    // X_CJ.translation(), so the offset is its negative.
    const btVector3 pivot_to_com_C = toBt(Eigen::Vector3d(-X_CJ.translation()));
    const btVector3 axis_C = toBt(Eigen::Vector3d(X_CJ.linear() * j.axis_J));
    const double m = masses[static_cast<std::size_t>(k)];
    const btVector3 I = toBt(moments[static_cast<std::size_t>(k)]);
    switch (j.type) {
      case JointType::kRevolute:
      case JointType::kContinuous:
        body->setupRevolute(bt_link, m, I, bt_parent, rot_parent_to_this, axis_C, parent_com_to_pivot, pivot_to_com_C, true);
        break;
      case JointType::kPrismatic:
        body->setupPrismatic(bt_link, m, I, bt_parent, rot_parent_to_this, axis_C, parent_com_to_pivot, pivot_to_com_C, true);
        break;
      case JointType::kFixed:
        body->setupFixed(bt_link, m, I, bt_parent, rot_parent_to_this, parent_com_to_pivot, pivot_to_com_C, true);
        break;
    }
    if (j.movable()) {
      joint_names.push_back(j.name);
      dof_links.push_back(bt_link);
    }
  }

  btMultiBody* raw = world.addMultiBody(std::move(body));
  std::vector<LinkInfo> links;
  for (std::size_t k = 0; k < model.links.size(); ++k) {
    LinkInfo info;
    info.name = model.links[k].name;
    info.bt_link = static_cast<int>(k) - 1;
    info.X_CL = X_LC[k].inverse();
    info.mass = masses[k];
    info.visuals = model.links[k].visuals;
    links.push_back(std::move(info));
  }
  MultiBody mb(raw, std::move(links), std::move(joint_names), std::move(dof_links));
  mb.setState(Eigen::VectorXd::Zero(mb.numDofs()), Eigen::VectorXd::Zero(mb.numDofs()));
  if (options.island_colliders) {
    for (int l = -1; l < n_links; ++l) world.addIslandCollider(raw, l);
  }
  return mb;
}

}  // namespace fbsim::engine
