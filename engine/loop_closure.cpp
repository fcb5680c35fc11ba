#include "engine/loop_closure.hpp"

#include "engine/bullet_conversions.hpp"
#include "engine/multibody.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace fbsim::engine {

LoopProjection parseLoopProjection(const std::string& name) {
  if (name == "none") return LoopProjection::kNone;
  if (name == "positions") return LoopProjection::kPositions;
  if (name == "positions_and_velocities") return LoopProjection::kPositionsAndVelocities;
  throw std::invalid_argument("unknown loop projection '" + name + "' (none, positions, positions_and_velocities)");
}

std::string toString(LoopProjection mode) {
  switch (mode) {
    case LoopProjection::kNone: return "none";
    case LoopProjection::kPositions: return "positions";
    case LoopProjection::kPositionsAndVelocities: return "positions_and_velocities";
  }
  return "unknown";
}

std::string toString(LoopConstraintKind kind) {
  switch (kind) {
    case LoopConstraintKind::kPoint: return "point";
    case LoopConstraintKind::kRevolute: return "revolute";
    case LoopConstraintKind::kUniversal: return "universal";
    case LoopConstraintKind::kPrismatic: return "prismatic";
    case LoopConstraintKind::kFixed: return "fixed";
  }
  return "unknown";
}

int rowCount(LoopConstraintKind kind) {
  switch (kind) {
    case LoopConstraintKind::kPoint: return 3;
    case LoopConstraintKind::kRevolute: return 5;
    case LoopConstraintKind::kUniversal: return 4;
    case LoopConstraintKind::kPrismatic: return 5;
    case LoopConstraintKind::kFixed: return 6;
  }
  return 0;
}

namespace {

// Bullet's scratch arrays for its kinematics routines (they resize them as needed).
struct Scratch {
  btAlignedObjectArray<btScalar> r;
  btAlignedObjectArray<btVector3> v;
  btAlignedObjectArray<btMatrix3x3> m;
};

Eigen::Vector3d pivotWorld(const btMultiBody& b, int link, const Eigen::Vector3d& pivot) {
  if (link < 0) return toEigen(b.getBaseWorldTransform() * toBt(pivot));
  return toEigen(linkPointToWorld(b, link, toBt(pivot)));
}

// World velocity of a point fixed on a link, from Bullet's contact Jacobian (J v).
Eigen::Vector3d pivotVelocity(const btMultiBody& b, int link, const Eigen::Vector3d& p_W) {
  Scratch s;
  std::vector<btScalar> row(static_cast<std::size_t>(6 + b.getNumDofs()));
  const btScalar* v = b.getVelocityVector();
  Eigen::Vector3d out;
  for (int axis = 0; axis < 3; ++axis) {
    btVector3 n(0, 0, 0);
    n[axis] = 1.0;
    b.fillContactJacobianMultiDof(link, toBt(p_W), n, row.data(), s.r, s.v, s.m);
    double sum = 0.0;
    const int first = b.hasFixedBase() ? 6 : 0;
    for (int k = first; k < 6 + b.getNumDofs(); ++k) sum += row[static_cast<std::size_t>(k)] * v[k];
    out(axis) = sum;
  }
  return out;
}

// World orientation of a link's COM frame.
Eigen::Matrix3d frameWorld(const btMultiBody& b, int link) {
  if (link < 0) return toEigen(b.getBaseWorldTransform().getBasis());
  return toEigen(b.localFrameToWorld(link, btMatrix3x3::getIdentity()));
}

// Two unit vectors completing `a` (unit) to a right-handed orthonormal basis (u, v, a).
void perpendiculars(const Eigen::Vector3d& a, Eigen::Vector3d& u, Eigen::Vector3d& v) {
  const Eigen::Vector3d seed = std::abs(a.x()) < 0.6 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  u = (seed - seed.dot(a) * a).normalized();
  v = a.cross(u);
}

// Small-angle vector theta of R_e = R_A R_ab R_B^T (zero iff the frames agree; its rate at
// closure is omega_A - omega_B).
Eigen::Vector3d rotationError(const Eigen::Matrix3d& R_A, const Eigen::Matrix3d& R_ab, const Eigen::Matrix3d& R_B) {
  const Eigen::Matrix3d R_e = R_A * R_ab * R_B.transpose();
  return 0.5 * Eigen::Vector3d(R_e(2, 1) - R_e(1, 2), R_e(0, 2) - R_e(2, 0), R_e(1, 0) - R_e(0, 1));
}

}  // namespace

void loopConstraintRows(const LoopConstraint& c, LoopConstraintRow* rows) {
  const Eigen::Vector3d pA = pivotWorld(*c.body_a, c.link_a, c.pivot_a);
  const Eigen::Vector3d pB = pivotWorld(*c.body_b, c.link_b, c.pivot_b);
  const Eigen::Matrix3d R_A = frameWorld(*c.body_a, c.link_a);
  const Eigen::Matrix3d R_B = frameWorld(*c.body_b, c.link_b);
  int r = 0;
  auto linear = [&](const Eigen::Vector3d& n, const Eigen::Vector3d& at_a) {
    rows[r] = LoopConstraintRow{n.dot(pA - pB), Eigen::Vector3d::Zero(), n, at_a, pB};
    ++r;
  };
  auto angular = [&](double error, const Eigen::Vector3d& n) {
    rows[r] = LoopConstraintRow{error, n, Eigen::Vector3d::Zero(), pA, pB};
    ++r;
  };
  if (c.kind == LoopConstraintKind::kPrismatic) {
    // pB stays on A's line through pA: the two components of pA - pB across the axis.
    // Their rate is u . (v_A(pB) - v_B(pB)): A's material point at pB, hence point_a = pB.
    Eigen::Vector3d u, v;
    perpendiculars((R_A * c.axis_a).normalized(), u, v);
    linear(u, pB);
    linear(v, pB);
  } else {
    for (int k = 0; k < 3; ++k) linear(Eigen::Vector3d::Unit(k), pA);
  }
  switch (c.kind) {
    case LoopConstraintKind::kPoint: break;
    case LoopConstraintKind::kRevolute: {
      // u_k . a_B = 0 for the two u_k across A's axis; d/dt = (u_k x a_B) . (omega_A - omega_B).
      Eigen::Vector3d u, v;
      perpendiculars((R_A * c.axis_a).normalized(), u, v);
      const Eigen::Vector3d aB = R_B * c.axis_b;
      angular(u.dot(aB), u.cross(aB));
      angular(v.dot(aB), v.cross(aB));
      break;
    }
    case LoopConstraintKind::kUniversal: {
      const Eigen::Vector3d aA = R_A * c.axis_a;
      const Eigen::Vector3d aB = R_B * c.axis_b;
      angular(aA.dot(aB), aA.cross(aB));
      break;
    }
    case LoopConstraintKind::kPrismatic:
    case LoopConstraintKind::kFixed: {
      const Eigen::Vector3d theta = rotationError(R_A, c.R_ab, R_B);
      for (int k = 0; k < 3; ++k) angular(theta(k), Eigen::Vector3d::Unit(k));
      break;
    }
  }
}

namespace {

void checkOptions(const LoopProjectionOptions& o) {
  if (!(o.position_tolerance > 0.0) || o.max_iterations < 1 || !(o.max_correctable_error > 0.0))
    throw std::invalid_argument("LoopClosure: invalid options");
}

}  // namespace

LoopClosure::LoopClosure(std::vector<LoopConstraint> constraints, LoopProjectionOptions options)
    : constraints_(std::move(constraints)), options_(options) {
  if (constraints_.empty()) throw std::invalid_argument("LoopClosure: no constraints");
  checkOptions(options_);
  auto add = [&](btMultiBody* b, int link, const std::string& name) {
    if (!b) throw std::invalid_argument("LoopClosure: constraint '" + name + "' names no body");
    if (link < -1 || link >= b->getNumLinks())
      throw std::invalid_argument("LoopClosure: constraint '" + name + "' names link " + std::to_string(link) +
                                  " of a body with " + std::to_string(b->getNumLinks()) + " links");
    int index = bodyIndex(b);
    if (index >= 0) return index;
    for (int l = 0; l < b->getNumLinks(); ++l) {
      const auto type = b->getLink(l).m_jointType;
      if (type != btMultibodyLink::eRevolute && type != btMultibodyLink::ePrismatic && type != btMultibodyLink::eFixed)
        throw std::invalid_argument("LoopClosure: constraint '" + name +
                                    "' touches a body with a multi-DOF joint (only revolute, prismatic and fixed joints "
                                    "are supported)");
    }
    Body body;
    body.body = b;
    body.offset = n_;
    body.bt_first = b->hasFixedBase() ? 6 : 0;
    body.size = 6 + b->getNumDofs() - body.bt_first;
    body.fixed_base = b->hasFixedBase();
    for (int l = 0; l < b->getNumLinks(); ++l) {
      body.chain_begin.push_back(static_cast<int>(body.chain.size()));
      for (int j = l; j >= 0; j = b->getParent(j)) {
        const btMultibodyLink& L = b->getLink(j);
        if (L.m_dofCount != 1) continue;  // fixed joint
        body.chain.push_back(ChainJoint{j, 6 + L.m_dofOffset - body.bt_first, L.m_jointType == btMultibodyLink::eRevolute});
      }
    }
    body.chain_begin.push_back(static_cast<int>(body.chain.size()));
    for (int l = 0; l < b->getNumLinks(); ++l)
      if (b->getLink(l).m_dofCount == 1) body.dof_links.push_back(l);
    n_ += body.size;
    bodies_.push_back(body);
    return static_cast<int>(bodies_.size()) - 1;
  };
  for (const auto& c : constraints_) {
    if (c.body_a == c.body_b && c.link_a == c.link_b)
      throw std::invalid_argument("LoopClosure: constraint '" + c.name + "' joins a link to itself");
    const int a = add(c.body_a, c.link_a, c.name);
    const int b = add(c.body_b, c.link_b, c.name);
    constraint_bodies_.emplace_back(a, b);
    row_offset_.push_back(rows_);
    rows_ += rowCount(c.kind);
  }
  row_offset_.push_back(rows_);
  for (int r = 0; r < rows_; ++r) active_rows_.push_back(r);
  for (const auto& body : bodies_) {
    BodyFrames f;
    const auto links = static_cast<std::size_t>(body.body->getNumLinks());
    const auto size = static_cast<std::size_t>(body.size);
    f.R.assign(links, Eigen::Matrix3d::Identity());
    f.c.assign(links, Eigen::Vector3d::Zero());
    f.axis.assign(links, Eigen::Vector3d::Zero());
    f.pivot.assign(links, Eigen::Vector3d::Zero());
    f.M.assign(size * size, 0.0);
    f.Minv.assign(size * size, 0.0);
    f.jv.assign(size, Eigen::Vector3d::Zero());
    f.jw.assign(size, Eigen::Vector3d::Zero());
    f.mass_col.assign(size, 0);
    f.mass_v.assign(size, Eigen::Vector3d::Zero());
    f.mass_w.assign(size, Eigen::Vector3d::Zero());
    f.mass_turns.assign(size, 0);
    frames_.push_back(std::move(f));
  }
  for (std::size_t k = 0; k < constraints_.size(); ++k) {
    const auto [a, b] = constraint_bodies_[k];
    for (int r = row_offset_[k]; r < row_offset_[k + 1]; ++r) {
      frames_[static_cast<std::size_t>(a)].all_rows.push_back(r);
      if (b != a) frames_[static_cast<std::size_t>(b)].all_rows.push_back(r);
    }
  }
  updateBodyRows();
}

void LoopClosure::updateBodyRows() {
  for (auto& f : frames_) f.rows.clear();
  for (std::size_t i = 0; i < active_rows_.size(); ++i) {
    const int r = active_rows_[i];
    std::size_t k = 0;
    while (row_offset_[k + 1] <= r) ++k;
    const auto [a, b] = constraint_bodies_[k];
    frames_[static_cast<std::size_t>(a)].rows.push_back(static_cast<int>(i));
    if (b != a) frames_[static_cast<std::size_t>(b)].rows.push_back(static_cast<int>(i));
  }
  findStructure();
}

void LoopClosure::findStructure() {
  // The block-arrow shape of a parallel robot's rows: one hub body with 6 coordinates (a
  // floating platform), and every other body a leaf of 3 coordinates (a leg) touching 3
  // rows of its own (its point joint on the hub). Another shape: the dense solve.
  leaves_.clear();
  hub_ = -1;
  structured_ = false;
  const std::size_t m = active_rows_.size();
  if (bodies_.size() < 3) return;
  std::size_t hub = 0;
  for (std::size_t k = 1; k < bodies_.size(); ++k)
    if (frames_[k].rows.size() > frames_[hub].rows.size()) hub = k;
  if (bodies_[hub].size != 6 || frames_[hub].rows.size() != m || m <= 6) return;
  std::vector<int> owner(m, -1);
  std::vector<Leaf> leaves;
  for (std::size_t k = 0; k < bodies_.size(); ++k) {
    if (k == hub) continue;
    const auto& rows = frames_[k].rows;
    if (bodies_[k].size != 3 || rows.size() != 3) return;
    Leaf leaf;
    leaf.body = static_cast<int>(k);
    for (int a = 0; a < 3; ++a) {
      const auto r = static_cast<std::size_t>(rows[static_cast<std::size_t>(a)]);
      if (owner[r] >= 0) return;
      owner[r] = leaf.body;
      leaf.rows[a] = static_cast<int>(r);
    }
    leaves.push_back(leaf);
  }
  for (int o : owner)
    if (o < 0) return;
  leaves_ = std::move(leaves);
  hub_ = static_cast<int>(hub);
}

int LoopClosure::stackedIndex(const btMultiBody* body, int bt_dof) const {
  const int k = bodyIndex(body);
  if (k < 0) return -1;
  const Body& b = bodies_[static_cast<std::size_t>(k)];
  if (bt_dof < b.bt_first || bt_dof >= b.bt_first + b.size) return -1;
  return b.offset + bt_dof - b.bt_first;
}

double LoopClosure::worstOf(const Eigen::VectorXd& stacked) const {
  double w = 0.0;
  for (std::size_t k = 0; k < constraints_.size(); ++k)
    w = std::max(w, stacked.segment(row_offset_[k], row_offset_[k + 1] - row_offset_[k]).norm());
  return w;
}

Eigen::VectorXd LoopClosure::activeOf(const Eigen::VectorXd& stacked) const {
  if (all_active_) return stacked;
  Eigen::VectorXd out(static_cast<Eigen::Index>(active_rows_.size()));
  for (std::size_t i = 0; i < active_rows_.size(); ++i) out(static_cast<Eigen::Index>(i)) = stacked(active_rows_[i]);
  return out;
}

Eigen::MatrixXd LoopClosure::activeOf(const Eigen::MatrixXd& stacked) const {
  if (all_active_) return stacked;
  Eigen::MatrixXd out(static_cast<Eigen::Index>(active_rows_.size()), stacked.cols());
  for (std::size_t i = 0; i < active_rows_.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = stacked.row(active_rows_[i]);
  return out;
}

int LoopClosure::bodyIndex(const btMultiBody* b) const {
  for (std::size_t i = 0; i < bodies_.size(); ++i)
    if (bodies_[i].body == b) return static_cast<int>(i);
  return -1;
}

double LoopClosure::positionError() const {
  residualInto(phi_scratch_);
  return residualError(phi_scratch_);
}

double LoopClosure::residualError(const Eigen::VectorXd& phi) const {
  // The largest constraint's norm of residualInto's phi: a point constraint's pivot
  // distance, the root of the sum of its rows' squares for the other kinds.
  double worst = 0.0;
  for (std::size_t k = 0; k < constraints_.size(); ++k) {
    const auto& c = constraints_[k];
    if (c.kind == LoopConstraintKind::kPoint) {
      const Eigen::Vector3d d = phi.segment<3>(row_offset_[k]);
      worst = std::max(worst, d.norm());
      continue;
    }
    double sq = 0.0;
    for (int r = row_offset_[k]; r < row_offset_[k + 1]; ++r) sq += phi(r) * phi(r);
    worst = std::max(worst, std::sqrt(sq));
  }
  return worst;
}

double LoopClosure::velocityError() const {
  bool points_only = true;
  for (const auto& c : constraints_) points_only = points_only && c.kind == LoopConstraintKind::kPoint;
  if (!points_only) return worstOf(jacobian() * velocities());
  double worst = 0.0;
  for (const auto& c : constraints_) {
    const Eigen::Vector3d va = pivotVelocity(*c.body_a, c.link_a, pivotWorld(*c.body_a, c.link_a, c.pivot_a));
    const Eigen::Vector3d vb = pivotVelocity(*c.body_b, c.link_b, pivotWorld(*c.body_b, c.link_b, c.pivot_b));
    worst = std::max(worst, (va - vb).norm());
  }
  return worst;
}

Eigen::VectorXd LoopClosure::residual() const {
  Eigen::VectorXd phi(rows_);
  residualInto(phi);
  return phi;
}

void LoopClosure::residualInto(Eigen::VectorXd& phi) const {
  phi.resize(rows_);
  LoopConstraintRow rows[6];
  for (std::size_t k = 0; k < constraints_.size(); ++k) {
    const auto& c = constraints_[k];
    if (c.kind == LoopConstraintKind::kPoint) {
      phi.segment<3>(row_offset_[k]) = pivotWorld(*c.body_a, c.link_a, c.pivot_a) - pivotWorld(*c.body_b, c.link_b, c.pivot_b);
      continue;
    }
    loopConstraintRows(c, rows);
    for (int r = 0; r < rowCount(c.kind); ++r) phi(row_offset_[k] + r) = rows[r].error;
  }
}

void LoopClosure::residualFromFramesInto(Eigen::VectorXd& phi) const {
  for (const auto& c : constraints_)
    if (c.kind != LoopConstraintKind::kPoint) return residualInto(phi);
  phi.resize(rows_);
  for (std::size_t k = 0; k < constraints_.size(); ++k) {
    const auto& c = constraints_[k];
    const BodyFrames& fa = frames_[static_cast<std::size_t>(constraint_bodies_[k].first)];
    const BodyFrames& fb = frames_[static_cast<std::size_t>(constraint_bodies_[k].second)];
    phi.segment<3>(row_offset_[k]) = fa.pointWorld(c.link_a, c.pivot_a) - fb.pointWorld(c.link_b, c.pivot_b);
  }
}

Eigen::MatrixXd LoopClosure::jacobian() const {
  Eigen::MatrixXd J;
  jacobianInto(J);
  return J;
}

void LoopClosure::jacobianInto(Eigen::MatrixXd& J) const {
  J.setZero(rows_, n_);
  Workspace& s = ws_;
  std::vector<btScalar>& row = ws_.row;
  LoopConstraintRow rows[6];
  for (std::size_t k = 0; k < constraints_.size(); ++k) {
    const auto& c = constraints_[k];
    if (c.kind != LoopConstraintKind::kPoint) {
      loopConstraintRows(c, rows);
      for (int side = 0; side < 2; ++side) {
        const Body& body = bodies_[static_cast<std::size_t>(side == 0 ? constraint_bodies_[k].first : constraint_bodies_[k].second)];
        const btMultiBody& b = *body.body;
        const int link = side == 0 ? c.link_a : c.link_b;
        const double sign = side == 0 ? 1.0 : -1.0;
        row.assign(static_cast<std::size_t>(6 + b.getNumDofs()), 0.0);
        for (int r = 0; r < rowCount(c.kind); ++r) {
          const LoopConstraintRow& cr = rows[r];
          b.fillConstraintJacobianMultiDof(link, toBt(side == 0 ? cr.point_a : cr.point_b), toBt(cr.n_ang), toBt(cr.n_lin),
                                           row.data(), s.r, s.v, s.m);
          for (int j = 0; j < body.size; ++j)
            J(row_offset_[k] + r, body.offset + j) += sign * row[static_cast<std::size_t>(body.bt_first + j)];
        }
      }
      continue;
    }
    for (int side = 0; side < 2; ++side) {
      const Body& body = bodies_[static_cast<std::size_t>(side == 0 ? constraint_bodies_[k].first : constraint_bodies_[k].second)];
      const btMultiBody& b = *body.body;
      const int link = side == 0 ? c.link_a : c.link_b;
      const Eigen::Vector3d p_W = pivotWorld(b, link, side == 0 ? c.pivot_a : c.pivot_b);
      const double sign = side == 0 ? 1.0 : -1.0;
      row.assign(static_cast<std::size_t>(6 + b.getNumDofs()), 0.0);
      for (int axis = 0; axis < 3; ++axis) {
        btVector3 n(0, 0, 0);
        n[axis] = 1.0;
        b.fillContactJacobianMultiDof(link, toBt(p_W), n, row.data(), s.r, s.v, s.m);
        for (int j = 0; j < body.size; ++j)
          J(row_offset_[k] + axis, body.offset + j) += sign * row[static_cast<std::size_t>(body.bt_first + j)];
      }
    }
  }
}

Eigen::VectorXd LoopClosure::velocities() const {
  Eigen::VectorXd v(n_);
  velocitiesInto(v);
  return v;
}

void LoopClosure::velocitiesInto(Eigen::VectorXd& v) const {
  v.resize(n_);
  for (const auto& body : bodies_) {
    const btScalar* bv = body.body->getVelocityVector();
    for (int j = 0; j < body.size; ++j) v(body.offset + j) = bv[body.bt_first + j];
  }
}

void LoopClosure::refreshInertias() {
  Workspace& s = ws_;
  for (auto& body : bodies_) {
    // dt = 0: the articulated-body inertias at the current positions are computed and
    // cached for calcAccelerationDeltasMultiDof; velocities are not changed and the
    // accumulated forces are kept for the next step.
    body.body->computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, s.r, s.v, s.m, false, false, false);
  }
}

Eigen::MatrixXd LoopClosure::inverseMassTimesJacobianT(const Eigen::MatrixXd& J) {
  Eigen::MatrixXd MinvJt;
  inverseMassTimesJacobianTInto(J, MinvJt);
  return MinvJt;
}

void LoopClosure::inverseMassTimesJacobianTInto(const Eigen::MatrixXd& J, Eigen::MatrixXd& MinvJt) {
  MinvJt.setZero(n_, J.rows());
  Workspace& s = ws_;
  std::vector<btScalar>& force = ws_.force;
  std::vector<btScalar>& accel = ws_.accel;
  for (const auto& body : bodies_) {
    const btMultiBody& b = *body.body;
    const auto full = static_cast<std::size_t>(6 + b.getNumDofs());
    force.assign(full, 0.0);
    accel.assign(full, 0.0);
    for (Eigen::Index r = 0; r < J.rows(); ++r) {
      bool touches = false;
      for (int j = 0; j < body.size; ++j) touches = touches || J(r, body.offset + j) != 0.0;
      if (!touches) continue;
      std::fill(force.begin(), force.end(), 0.0);
      for (int j = 0; j < body.size; ++j) force[static_cast<std::size_t>(body.bt_first + j)] = J(r, body.offset + j);
      b.calcAccelerationDeltasMultiDof(force.data(), accel.data(), s.r, s.v);
      for (int j = 0; j < body.size; ++j) MinvJt(body.offset + j, r) = accel[static_cast<std::size_t>(body.bt_first + j)];
    }
  }
}

void LoopClosure::applyPositionStep(const Eigen::VectorXd& dx) {
  movePositions(dx);
  updateFrames();
}

void LoopClosure::updateFrames() {
  for (const auto& body : bodies_) {
    // Bullet's row algebra reads the parent-to-link rotations forwardKinematics caches
    // (calcAccelerationDeltasMultiDof after refreshInertias): its full pass for it.
    if (options_.algebra == LoopAlgebra::kBulletRows) body.body->forwardKinematics(ws_.w2l, ws_.lo);
    refreshWorldTransforms(*body.body, ws_.w2l, ws_.lo);
  }
}

void LoopClosure::movePositions(const Eigen::VectorXd& dx) {
  for (const auto& body : bodies_) {
    btMultiBody& b = *body.body;
    if (!body.fixed_base) {
      // Base: rotation vector dtheta (world) applied on the left, then the COM shift.
      const Eigen::Vector3d dtheta = dx.segment<3>(body.offset);
      const Eigen::Vector3d dp = dx.segment<3>(body.offset + 3);
      btTransform X = b.getBaseWorldTransform();
      const double angle = dtheta.norm();
      if (angle > 0.0) {
        const btQuaternion dq(toBt(Eigen::Vector3d(dtheta / angle)), angle);
        X.setRotation((dq * X.getRotation()).normalized());
      }
      X.setOrigin(X.getOrigin() + toBt(dp));
      b.setBaseWorldTransform(X);
    }
    for (int l : body.dof_links) {
      // Bullet's dof index among the joint coordinates -> stacked index.
      const int dof = b.getLink(l).m_dofOffset;
      setJointPosition(b, l, b.getLink(l).m_jointPos[0] + dx(body.offset + 6 + dof - body.bt_first));
    }
  }
}

void LoopClosure::applyVelocityStep(const Eigen::VectorXd& dv) {
  std::vector<btScalar>& delta = ws_.force;
  for (const auto& body : bodies_) {
    btMultiBody& b = *body.body;
    delta.assign(static_cast<std::size_t>(6 + b.getNumDofs()), 0.0);
    for (int j = 0; j < body.size; ++j) delta[static_cast<std::size_t>(body.bt_first + j)] = dv(body.offset + j);
    b.applyDeltaVeeMultiDof(delta.data(), 1.0);
  }
}

namespace {

// M^-1 (row-major s x s, into Minv) of a symmetric positive definite M given in C, which
// is overwritten by the Cholesky factor (M = C C^T, C lower) and then solved column by
// column; the size a template argument where it is a common one (S > 0) so the loops
// unroll. @return false when M is not positive definite.
template <int S>
bool choleskyInverse(double* C, double* Minv, int s_dyn) {
  const int s = S > 0 ? S : s_dyn;
  auto Cm = [&](int i, int j) -> double& { return C[i * s + j]; };
  // (Divisions are slow and serial: the reciprocals of the diagonal, once.)
  constexpr int kSmall = S > 0 ? S : 64;
  double inv_small[kSmall], y_small[kSmall];
  std::vector<double> inv_big, y_big;
  if (s > kSmall) {
    inv_big.resize(static_cast<std::size_t>(s));
    y_big.resize(static_cast<std::size_t>(s));
  }
  double* inv = s > kSmall ? inv_big.data() : inv_small;
  double* yy = s > kSmall ? y_big.data() : y_small;
  for (int j = 0; j < s; ++j) {
    double d = Cm(j, j);
    for (int q = 0; q < j; ++q) d -= Cm(j, q) * Cm(j, q);
    if (!(d > 0.0)) return false;
    d = std::sqrt(d);
    Cm(j, j) = d;
    inv[j] = 1.0 / d;
    for (int i = j + 1; i < s; ++i) {
      double x = Cm(i, j);
      for (int q = 0; q < j; ++q) x -= Cm(i, q) * Cm(j, q);
      Cm(i, j) = x * inv[j];
    }
  }
  // Columns of M^-1: C C^T x = e_c.
  for (int col = 0; col < s; ++col) {
    for (int i = 0; i < s; ++i) {
      double x = i == col ? 1.0 : 0.0;
      for (int q = 0; q < i; ++q) x -= Cm(i, q) * yy[q];
      yy[i] = x * inv[i];
    }
    for (int i = s - 1; i >= 0; --i) {
      double x = yy[i];
      for (int q = i + 1; q < s; ++q) x -= Cm(q, i) * yy[q];
      yy[i] = x * inv[i];
    }
    for (int i = 0; i < s; ++i) Minv[i * s + col] = yy[i];
  }
  return true;
}

}  // namespace

template <class Fn>
void LoopClosure::forEachColumnMoving(int k, int link, const Eigen::Vector3d& p, Fn&& fn) const {
  const Body& body = bodies_[static_cast<std::size_t>(k)];
  const BodyFrames& f = frames_[static_cast<std::size_t>(k)];
  if (!body.fixed_base) {
    // Base velocity [omega_W, v_W of the base COM]: v(p) = v + omega x (p - c).
    const Eigen::Vector3d r = p - f.c_base;
    for (int a = 0; a < 3; ++a) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(a);
      fn(a, Eigen::Vector3d(e.cross(r)), &e);
    }
    for (int a = 0; a < 3; ++a) fn(3 + a, Eigen::Vector3d(Eigen::Vector3d::Unit(a)), nullptr);
  }
  if (link < 0) return;
  const auto ulink = static_cast<std::size_t>(link);
  for (int e = body.chain_begin[ulink]; e < body.chain_begin[ulink + 1]; ++e) {
    const ChainJoint& joint = body.chain[static_cast<std::size_t>(e)];
    const auto ul = static_cast<std::size_t>(joint.link);
    if (joint.revolute) {
      fn(joint.col, Eigen::Vector3d(f.axis[ul].cross(p - f.pivot[ul])), &f.axis[ul]);
    } else {
      fn(joint.col, f.axis[ul], nullptr);
    }
  }
}

void LoopClosure::refreshExplicit(bool forward_kinematics, bool mass) {
  // The frames are about to be those of the current positions: the J, frames and link
  // transforms a projection kept for the next solver rows describe its final positions
  // only if nothing refreshes them elsewhere in between (project() sets this again).
  solver_J_kept_ = false;
  for (std::size_t k = 0; k < bodies_.size(); ++k) {
    const Body& body = bodies_[k];
    btMultiBody& b = *body.body;
    BodyFrames& f = frames_[k];
    if (forward_kinematics) refreshLinkTransforms(b, ws_.w2l, ws_.lo);
    const btTransform& X_base = b.getBaseWorldTransform();
    f.R_base = toEigen(X_base.getBasis());
    f.c_base = toEigen(X_base.getOrigin());
    for (int l = 0; l < b.getNumLinks(); ++l) {
      const btMultibodyLink& link = b.getLink(l);
      const auto ul = static_cast<std::size_t>(l);
      f.R[ul] = toEigen(link.m_cachedWorldTransform.getBasis());
      f.c[ul] = toEigen(link.m_cachedWorldTransform.getOrigin());
      if (link.m_jointType == btMultibodyLink::eRevolute) {
        f.axis[ul] = f.R[ul] * toEigen(link.getAxisTop(0));
        f.pivot[ul] = f.c[ul] - f.R[ul] * toEigen(link.m_dVector);
      } else if (link.m_jointType == btMultibodyLink::ePrismatic) {
        f.axis[ul] = f.R[ul] * toEigen(link.getAxisBottom(0));
      }
    }
  }
  if (mass) refreshMasses();
}

void LoopClosure::refreshMasses() {
  for (std::size_t k = 0; k < bodies_.size(); ++k) {
    const Body& body = bodies_[k];
    btMultiBody& b = *body.body;
    BodyFrames& f = frames_[k];
    if (!body.fixed_base && b.getNumLinks() == 0) {
      // A lone rigid body (a platform): M = blockdiag(I_W, m 1) in [omega_W, v_W], inverted
      // block by block, M^-1 = blockdiag(R diag(1/I) R^T, 1/m 1), without a Cholesky.
      const Eigen::Vector3d I = toEigen(b.getBaseInertia());
      const Eigen::Matrix3d I_W = f.R_base * I.asDiagonal() * f.R_base.transpose();
      const Eigen::Matrix3d I_W_inv = f.R_base * I.cwiseInverse().asDiagonal() * f.R_base.transpose();
      if (!(I.minCoeff() > 0.0) || !(b.getBaseMass() > 0.0))
        throw LoopClosureError("loop closure: a body's mass matrix is not positive definite");
      std::fill(f.Minv.begin(), f.Minv.end(), 0.0);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) f.Minv[static_cast<std::size_t>(i * 6 + j)] = I_W_inv(i, j);
      for (int i = 3; i < 6; ++i) f.Minv[static_cast<std::size_t>(i * 6 + i)] = 1.0 / b.getBaseMass();
      if (static_cast<int>(k) == hub_) {  // the structured solve needs M_hub itself
        f.Mfull.assign(36, 0.0);
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) f.Mfull[static_cast<std::size_t>(i * 6 + j)] = I_W(i, j);
        for (int i = 3; i < 6; ++i) f.Mfull[static_cast<std::size_t>(i * 6 + i)] = b.getBaseMass();
      }
      continue;
    }
    // M = sum over the body's parts of m J_c^T J_c + J_w^T (R I R^T) J_w (kinetic energy
    // 1/2 v^T M v), the floating base's own part included; upper triangle, then mirrored.
    const int s = body.size;
    std::fill(f.M.begin(), f.M.end(), 0.0);
    auto M = [&](int i, int j) -> double& { return f.M[static_cast<std::size_t>(i * s + j)]; };
    if (!body.fixed_base) {
      const Eigen::Matrix3d I_W = f.R_base * toEigen(b.getBaseInertia()).asDiagonal() * f.R_base.transpose();
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) M(i, j) = I_W(i, j);
      for (int i = 3; i < 6; ++i) M(i, i) = b.getBaseMass();
    }
    // Per link, only the columns that move it (the floating base's six, its chain's
    // joints): with v_p its COM's velocity and w_p its angular velocity in its own COM
    // frame per unit rate of column p, M(p, q) += m v_p . v_q + w_p^T diag(I) w_q.
    for (int l = 0; l < b.getNumLinks(); ++l) {
      const auto ul = static_cast<std::size_t>(l);
      const Eigen::Matrix3d& R = f.R[ul];
      const Eigen::Vector3d& c = f.c[ul];
      int n = 0;
      forEachColumnMoving(static_cast<int>(k), l, c,
                          [&](int col, const Eigen::Vector3d& v, const Eigen::Vector3d* omega) {
                            const auto un = static_cast<std::size_t>(n++);
                            f.mass_col[un] = col;
                            f.mass_v[un] = v;
                            f.mass_turns[un] = omega != nullptr;
                            if (omega) f.mass_w[un].noalias() = R.transpose() * *omega;
                          });
      const Eigen::Vector3d I = toEigen(b.getLink(l).m_inertiaLocal);
      const double m = b.getLink(l).m_mass;
      for (int p = 0; p < n; ++p) {
        const auto up = static_cast<std::size_t>(p);
        for (int q = p; q < n; ++q) {
          const auto uq = static_cast<std::size_t>(q);
          double x = m * f.mass_v[up].dot(f.mass_v[uq]);
          if (f.mass_turns[up] && f.mass_turns[uq]) {
            const Eigen::Vector3d& wp = f.mass_w[up];
            const Eigen::Vector3d& wq = f.mass_w[uq];
            x += I(0) * wp(0) * wq(0) + I(1) * wp(1) * wq(1) + I(2) * wp(2) * wq(2);
          }
          const int cp = f.mass_col[up], cq = f.mass_col[uq];
          M(std::min(cp, cq), std::max(cp, cq)) += x;
        }
      }
    }
    for (int i = 0; i < s; ++i)
      for (int j = 0; j < i; ++j) M(i, j) = M(j, i);
    // M^-1 by Cholesky (M = C C^T, C lower, in place of the lower triangle of a copy; M^-1
    // written over M, which is not needed afterwards).
    if (static_cast<int>(k) == hub_) f.Mfull = f.M;  // the structured solve needs M_hub itself
    f.Minv = f.M;  // C first
    bool positive = false;
    switch (s) {
      case 3: positive = choleskyInverse<3>(f.Minv.data(), f.M.data(), s); break;
      case 6: positive = choleskyInverse<6>(f.Minv.data(), f.M.data(), s); break;
      default: positive = choleskyInverse<0>(f.Minv.data(), f.M.data(), s); break;
    }
    if (!positive) throw LoopClosureError("loop closure: a body's mass matrix is not positive definite");
    std::swap(f.M, f.Minv);  // f.Minv = M^-1; f.M holds the factor (not used again)
  }
}

void LoopClosure::pointJacobian(int k, int link, const Eigen::Vector3d& p) const {
  const Body& body = bodies_[static_cast<std::size_t>(k)];
  const BodyFrames& f = frames_[static_cast<std::size_t>(k)];
  for (int j = 0; j < body.size; ++j) {
    f.jv[static_cast<std::size_t>(j)].setZero();
    f.jw[static_cast<std::size_t>(j)].setZero();
  }
  forEachColumnMoving(k, link, p, [&](int col, const Eigen::Vector3d& v, const Eigen::Vector3d* w) {
    const auto uc = static_cast<std::size_t>(col);
    f.jv[uc] = v;
    if (w) f.jw[uc] = *w;
  });
}

void LoopClosure::writePointColumns(int k, int link, const Eigen::Vector3d& p, double sign, int r0,
                                    Eigen::MatrixXd& J) const {
  // pointJacobian's translational columns written straight into J's three rows, only the
  // columns that move the point: the others stay the zeros J was sized with. Each entry
  // as sign * v + 0.0 (as 0 + x: -0 becomes 0).
  const int offset = bodies_[static_cast<std::size_t>(k)].offset;
  forEachColumnMoving(k, link, p, [&](int col, const Eigen::Vector3d& v, const Eigen::Vector3d*) {
    for (int a = 0; a < 3; ++a) J(r0 + a, offset + col) = sign * v(a) + 0.0;
  });
}

void LoopClosure::explicitJacobianInto(Eigen::MatrixXd& J) const {
  // Only a constraint's rows in its two bodies' columns are written below, and every writer
  // of J_ and J_all_ leaves the other entries zero, so the matrix is zeroed only when it is
  // sized. A constraint between two bodies writes each entry that can be nonzero once
  // (the value itself: the same bits as accumulating it from zero; the others keep their
  // zeros); one closing a loop within a body adds its two sides into a block zeroed first.
  const bool sized = J.rows() != rows_ || J.cols() != n_;
  if (sized) J.setZero(rows_, n_);
  LoopConstraintRow rows[6];
  for (std::size_t k = 0; k < constraints_.size(); ++k) {
    const auto& c = constraints_[k];
    const int r0 = row_offset_[k];
    const int sides[2] = {constraint_bodies_[k].first, constraint_bodies_[k].second};
    const bool shared = sides[0] == sides[1];
    if (shared && !sized) {
      const Body& body = bodies_[static_cast<std::size_t>(sides[0])];
      J.block(r0, body.offset, rowCount(c.kind), body.size).setZero();
    }
    if (c.kind == LoopConstraintKind::kPoint) {
      for (int side = 0; side < 2; ++side) {
        const int bi = sides[side];
        const Body& body = bodies_[static_cast<std::size_t>(bi)];
        const BodyFrames& f = frames_[static_cast<std::size_t>(bi)];
        const int link = side == 0 ? c.link_a : c.link_b;
        // The pivot from the frames just read (the same point as pivotWorld, one rotation
        // instead of Bullet's walk down the chain).
        const Eigen::Vector3d p = f.pointWorld(link, side == 0 ? c.pivot_a : c.pivot_b);
        const double sign = side == 0 ? 1.0 : -1.0;
        if (!shared) {
          writePointColumns(bi, link, p, sign, r0, J);
          continue;
        }
        pointJacobian(bi, link, p);
        for (int j = 0; j < body.size; ++j) {
          const Eigen::Vector3d& jv = f.jv[static_cast<std::size_t>(j)];
          for (int a = 0; a < 3; ++a) J(r0 + a, body.offset + j) += sign * jv(a);
        }
      }
      continue;
    }
    loopConstraintRows(c, rows);
    for (int r = 0; r < rowCount(c.kind); ++r) {
      const LoopConstraintRow& cr = rows[r];
      for (int side = 0; side < 2; ++side) {
        const int bi = sides[side];
        const Body& body = bodies_[static_cast<std::size_t>(bi)];
        const BodyFrames& f = frames_[static_cast<std::size_t>(bi)];
        pointJacobian(bi, side == 0 ? c.link_a : c.link_b, side == 0 ? cr.point_a : cr.point_b);
        const double sign = side == 0 ? 1.0 : -1.0;
        for (int j = 0; j < body.size; ++j) {
          const auto uj = static_cast<std::size_t>(j);
          const double x = sign * (cr.n_lin.dot(f.jv[uj]) + cr.n_ang.dot(f.jw[uj]));
          if (shared) {
            J(r0 + r, body.offset + j) += x;
          } else {
            J(r0 + r, body.offset + j) = x + 0.0;
          }
        }
      }
    }
  }
}

namespace {

// Ab = Jb M^-1 (row-major mb x s, M^-1 s x s) and W(R, R) += Jb Ab^T (upper triangle), the
// body size a template argument where it is a common one (S > 0) so the loops unroll.
template <int S>
void bodyMinvJt(const double* Minv, const double* Jb, double* Ab, int mb, int s_dyn) {
  const int s = S > 0 ? S : s_dyn;
  for (int a = 0; a < mb; ++a) {
    const double* Jrow = Jb + a * s;
    for (int i = 0; i < s; ++i) {
      const double* Mrow = Minv + i * s;
      double x = 0.0;
      for (int j = 0; j < s; ++j) x += Mrow[j] * Jrow[j];
      Ab[a * s + i] = x;
    }
  }
}

template <int S>
void bodyW(const double* Jb, const double* Ab, const int* rows, int mb, double* W, Eigen::Index m, int s_dyn) {
  const int s = S > 0 ? S : s_dyn;
  for (int a = 0; a < mb; ++a) {
    const Eigen::Index r1 = rows[a];
    const double* Ja = Jb + a * s;
    for (int c = a; c < mb; ++c) {  // rows ascending (updateBodyRows): r2 >= r1 from c = a on
      const Eigen::Index r2 = rows[c];
      const double* Ac = Ab + c * s;
      double x = 0.0;
      for (int i = 0; i < s; ++i) x += Ja[i] * Ac[i];
      W[r1 + r2 * m] += x;
    }
  }
}

}  // namespace

void LoopClosure::explicitMinvJt() { minvJtInto(J_, &BodyFrames::rows, MinvJt_); }

void LoopClosure::minvJtInto(const Eigen::MatrixXd& Jm, std::vector<int> BodyFrames::*body_rows,
                             Eigen::MatrixXd& out) {
  // Per body b with rows R_b and columns C_b: A_b = J(R_b, C_b) M_b^-1 (M_b^-1 applied from
  // the right as M^-1 J^T's transpose), and M^-1 J^T (C_b, R_b) = A_b^T; the rest is zero.
  const auto m = Jm.rows();
  // Every entry of M^-1 J^T in a body's columns and rows is written below and every other
  // one is zero: zeroed when sized (Bullet's row algebra, the other writer, zeroes too).
  if (out.rows() != n_ || out.cols() != m) out.setZero(n_, m);
  const double* J = Jm.data();
  double* MJ = out.data();
  for (std::size_t k = 0; k < bodies_.size(); ++k) {
    const Body& body = bodies_[k];
    BodyFrames& f = frames_[k];
    const std::vector<int>& rows = f.*body_rows;
    const int s = body.size, o = body.offset;
    const auto mb = static_cast<int>(rows.size());
    f.Jb.resize(static_cast<std::size_t>(mb * s));
    f.Ab.resize(static_cast<std::size_t>(mb * s));
    double* Jb = f.Jb.data();
    double* Ab = f.Ab.data();
    const double* Minv = f.Minv.data();
    for (int a = 0; a < mb; ++a) {
      const auto r = rows[static_cast<std::size_t>(a)];
      for (int j = 0; j < s; ++j) Jb[a * s + j] = J[r + (o + j) * m];
    }
    switch (s) {
      case 3: bodyMinvJt<3>(Minv, Jb, Ab, mb, s); break;
      case 6: bodyMinvJt<6>(Minv, Jb, Ab, mb, s); break;
      default: bodyMinvJt<0>(Minv, Jb, Ab, mb, s); break;
    }
    for (int a = 0; a < mb; ++a) {
      const auto r = rows[static_cast<std::size_t>(a)];
      for (int i = 0; i < s; ++i) MJ[(o + i) + r * n_] = Ab[a * s + i];
    }
  }
}

void LoopClosure::explicitW() {
  // W = sum over bodies of J(R_b, C_b) (M^-1 J^T)(C_b, R_b) = Jb_b Ab_b^T, upper triangle
  // accumulated, then mirrored. Needs explicitMinvJt of the same J_ first.
  const auto m = J_.rows();
  W_.setZero(m, m);
  double* W = W_.data();
  for (std::size_t k = 0; k < bodies_.size(); ++k) {
    const BodyFrames& f = frames_[k];
    const int s = bodies_[k].size;
    const auto mb = static_cast<int>(f.rows.size());
    switch (s) {
      case 3: bodyW<3>(f.Jb.data(), f.Ab.data(), f.rows.data(), mb, W, m, s); break;
      case 6: bodyW<6>(f.Jb.data(), f.Ab.data(), f.rows.data(), mb, W, m, s); break;
      default: bodyW<0>(f.Jb.data(), f.Ab.data(), f.rows.data(), mb, W, m, s); break;
    }
  }
  for (Eigen::Index j = 0; j < m; ++j)
    for (Eigen::Index i = j + 1; i < m; ++i) W[i + j * m] = W[j + i * m];
}

void LoopClosure::explicitFactor() {
  // W = L diag(d) L^T, L unit lower triangular, row by row (no pivoting: W is positive
  // definite exactly when the rows of J are independent, which the pivots d check).
  const auto m = static_cast<int>(W_.rows());
  const double* W = W_.data();  // symmetric: W(i, j) = W[i * m + j] too
  // Only L's strict lower triangle is read (explicitSolve), and all of it is written below.
  L_.resize(static_cast<std::size_t>(m * m));
  d_.resize(static_cast<std::size_t>(m));
  t_.resize(static_cast<std::size_t>(m));
  double* L = L_.data();
  double* d = d_.data();
  double* t = t_.data();
  const double scale = W_.diagonal().cwiseAbs().maxCoeff();
  for (int j = 0; j < m; ++j) {
    const double* Lj = L + j * m;
    double dj = W[j * m + j];
    for (int q = 0; q < j; ++q) {
      t[q] = Lj[q] * d[q];
      dj -= Lj[q] * t[q];
    }
    if (!(dj > 1e-12 * scale))
      throw LoopClosureError("loop closure: the constraint Jacobian is rank deficient (redundant or degenerate loops)");
    d[j] = dj;
    const double inv_dj = 1.0 / dj;  // one division per pivot (divisions are slow and serial)
    // Two rows at a time (each entry's products subtracted in the same order, q ascending,
    // as one row at a time: the same bits), so each t[q] is loaded once for both.
    int i = j + 1;
    for (; i + 1 < m; i += 2) {
      const double* Li0 = L + i * m;
      const double* Li1 = Li0 + m;
      double x0 = W[i * m + j];
      double x1 = W[(i + 1) * m + j];
      for (int q = 0; q < j; ++q) {
        const double tq = t[q];
        x0 -= Li0[q] * tq;
        x1 -= Li1[q] * tq;
      }
      L[i * m + j] = x0 * inv_dj;
      L[(i + 1) * m + j] = x1 * inv_dj;
    }
    for (; i < m; ++i) {
      const double* Li = L + i * m;
      double x = W[i * m + j];
      for (int q = 0; q < j; ++q) x -= Li[q] * t[q];
      L[i * m + j] = x * inv_dj;
    }
  }
}

void LoopClosure::explicitSolve(const Eigen::VectorXd& b, Eigen::VectorXd& x) const {
  const auto m = static_cast<int>(d_.size());
  const double* L = L_.data();
  x = b;
  double* y = x.data();
  for (int i = 0; i < m; ++i) {
    const double* Li = L + i * m;
    double v = y[i];
    for (int q = 0; q < i; ++q) v -= Li[q] * y[q];
    y[i] = v;
  }
  for (int i = 0; i < m; ++i) y[i] /= d_[static_cast<std::size_t>(i)];
  for (int i = m - 1; i >= 0; --i) {
    double v = y[i];
    for (int q = i + 1; q < m; ++q) v -= L[q * m + i] * y[q];
    y[i] = v;
  }
}

void LoopClosure::explicitJTimes(const Eigen::VectorXd& v, Eigen::VectorXd& out) const {
  out.setZero(J_.rows());
  for (std::size_t k = 0; k < bodies_.size(); ++k) {
    const Body& body = bodies_[k];
    for (int r : frames_[k].rows)
      for (int j = 0; j < body.size; ++j) out(r) += J_(r, body.offset + j) * v(body.offset + j);
  }
}

void LoopClosure::explicitMinvJtTimes(const Eigen::VectorXd& x, Eigen::VectorXd& out) const {
  out.setZero(n_);
  for (std::size_t k = 0; k < bodies_.size(); ++k) {
    const Body& body = bodies_[k];
    for (int i = 0; i < body.size; ++i) {
      double y = 0.0;
      for (int r : frames_[k].rows) y += MinvJt_(body.offset + i, r) * x(r);
      out(body.offset + i) = -y;
    }
  }
}

void LoopClosure::formFactors() {
  if (hub_ >= 0 && options_.structured_solve && formStructured()) return;
  structured_ = false;
  explicitMinvJt();
  explicitW();
  explicitFactor();
}

namespace {

// The inverse of a symmetric positive definite 3 x 3 D by its Cholesky factor D = L L^T:
// D^-1 = L^-T L^-1, L^-1 lower triangular in closed form (D's lower triangle is read;
// D^-1 is written whole). @return false when a pivot
// (L_ii^2) is not above rel_tol times D's largest diagonal entry.
bool symmetricInverse3(const Eigen::Matrix3d& D, double rel_tol, Eigen::Matrix3d& Dinv) {
  const double scale = std::max({std::abs(D(0, 0)), std::abs(D(1, 1)), std::abs(D(2, 2))});
  const double tol = rel_tol * scale;
  const double p0 = D(0, 0);
  if (!(p0 > tol)) return false;
  const double l00 = std::sqrt(p0);
  const double i00 = 1.0 / l00;
  const double l10 = D(1, 0) * i00, l20 = D(2, 0) * i00;
  const double p1 = D(1, 1) - l10 * l10;
  if (!(p1 > tol)) return false;
  const double l11 = std::sqrt(p1);
  const double i11 = 1.0 / l11;
  const double l21 = (D(2, 1) - l20 * l10) * i11;
  const double p2 = D(2, 2) - l20 * l20 - l21 * l21;
  if (!(p2 > tol)) return false;
  const double i22 = 1.0 / std::sqrt(p2);
  // A = L^-1 (lower): A_ii = 1 / L_ii, A_10 = -L_10 A_00 A_11, A_21 = -L_21 A_11 A_22,
  // A_20 = -(L_20 A_00 + L_21 A_10) A_22.
  const double a10 = -l10 * i00 * i11;
  const double a21 = -l21 * i11 * i22;
  const double a20 = -(l20 * i00 + l21 * a10) * i22;
  // D^-1 = A^T A: entry (i, j) sums A(k, i) A(k, j) over k >= max(i, j).
  Dinv(0, 0) = i00 * i00 + a10 * a10 + a20 * a20;
  Dinv(1, 1) = i11 * i11 + a21 * a21;
  Dinv(2, 2) = i22 * i22;
  Dinv(1, 0) = Dinv(0, 1) = a10 * i11 + a20 * a21;
  Dinv(2, 0) = Dinv(0, 2) = a20 * i22;
  Dinv(2, 1) = Dinv(1, 2) = a21 * i22;
  return true;
}

}  // namespace

bool LoopClosure::Cholesky6::compute(const Matrix6& K) {
  for (int j = 0; j < 6; ++j) {
    double p = K(j, j);
    for (int q = 0; q < j; ++q) p -= L(j, q) * L(j, q);
    if (!(p > 0.0)) return false;
    const double ljj = std::sqrt(p);
    L(j, j) = ljj;
    const double inv = 1.0 / ljj;
    inv_diag(j) = inv;
    for (int i = j + 1; i < 6; ++i) {
      double x = K(i, j);
      for (int q = 0; q < j; ++q) x -= L(i, q) * L(j, q);
      L(i, j) = x * inv;
    }
  }
  return true;
}

Eigen::Matrix<double, 6, 1> LoopClosure::Cholesky6::solve(const Eigen::Matrix<double, 6, 1>& z) const {
  Eigen::Matrix<double, 6, 1> y;
  for (int i = 0; i < 6; ++i) {  // L y = z
    double v = z(i);
    for (int q = 0; q < i; ++q) v -= L(i, q) * y(q);
    y(i) = v * inv_diag(i);
  }
  for (int i = 5; i >= 0; --i) {  // L^T x = y (in place)
    double v = y(i);
    for (int q = i + 1; q < 6; ++q) v -= L(q, i) * y(q);
    y(i) = v * inv_diag(i);
  }
  return y;
}

bool LoopClosure::formStructured() {
  // W = J M^-1 J^T = D + U M_h^-1 U^T, D = blockdiag over the legs of J_l M_l^-1 J_l^T
  // (3 x 3), U the hub's columns of J (3 x 6 per leg); Woodbury:
  // W^-1 = D^-1 - V K^-1 V^T with V = D^-1 U and K = M_h + U^T D^-1 U (6 x 6).
  structured_ = false;
  const auto h = static_cast<std::size_t>(hub_);
  const int oh = bodies_[h].offset;
  Matrix6 K = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(frames_[h].Mfull.data());
  for (Leaf& leaf : leaves_) {
    const auto k = static_cast<std::size_t>(leaf.body);
    const int o = bodies_[k].offset;
    for (int a = 0; a < 3; ++a) {
      for (int j = 0; j < 3; ++j) leaf.J(a, j) = J_(leaf.rows[a], o + j);
      for (int j = 0; j < 6; ++j) leaf.U(a, j) = J_(leaf.rows[a], oh + j);
    }
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Minv(frames_[k].Minv.data());
    const Eigen::Matrix3d A = leaf.J * Minv;
    // D = A J^T, symmetric: its lower triangle (all symmetricInverse3 reads).
    Eigen::Matrix3d D = Eigen::Matrix3d::Zero();
    for (int j = 0; j < 3; ++j)
      for (int i = j; i < 3; ++i) D(i, j) = A(i, 0) * leaf.J(j, 0) + A(i, 1) * leaf.J(j, 1) + A(i, 2) * leaf.J(j, 2);
    // A leg block near singular (the leg near its universal joint's lock, or its rows
    // dependent): the Woodbury form loses accuracy as D^-1 grows (W^-1 = D^-1 - V K^-1 V^T
    // cancels), so the dense LDL^T of W, which the platform's term keeps well conditioned,
    // decides (and reports a rank-deficient W if it is one). Measured on the Stewart leg
    // against the dense solve (test StructuredSolveFallsBackToTheDenseOneOnASingularLegBlock):
    // relative error 3e-15 at a smallest pivot ratio of order 1 (the workspace), 4e-15 at
    // 5e-3, 5e-14 at 4e-4, 4e-13 at 5e-5, 8e-11 at 5e-7, 5e-7 at 5e-11 (1e-7 rad from the
    // lock).
    constexpr double kLegPivotRatio = 1e-3;
    if (!symmetricInverse3(D, kLegPivotRatio, leaf.Dinv)) return false;
    leaf.V.noalias() = leaf.Dinv * leaf.U;
    // K += U^T V = U^T D^-1 U, symmetric: its lower triangle (all the Cholesky reads).
    for (int j = 0; j < 6; ++j)
      for (int i = j; i < 6; ++i) K(i, j) += leaf.U(0, i) * leaf.V(0, j) + leaf.U(1, i) * leaf.V(1, j) + leaf.U(2, i) * leaf.V(2, j);
  }
  if (!K_chol_.compute(K)) return false;
  structured_ = true;
  return true;
}

void LoopClosure::solveFactors(const Eigen::VectorXd& b, Eigen::VectorXd& x) const {
  if (!structured_) return explicitSolve(b, x);
  x.resize(J_.rows());
  // y = D^-1 b per leg (into x, the legs' rows being disjoint), z = U^T y, w = K^-1 z,
  // x = y - V w.
  Eigen::Matrix<double, 6, 1> z = Eigen::Matrix<double, 6, 1>::Zero();
  for (const Leaf& leaf : leaves_) {
    const Eigen::Vector3d bl(b(leaf.rows[0]), b(leaf.rows[1]), b(leaf.rows[2]));
    const Eigen::Vector3d y = leaf.Dinv * bl;
    z.noalias() += leaf.U.transpose() * y;
    for (int a = 0; a < 3; ++a) x(leaf.rows[a]) = y(a);
  }
  const Eigen::Matrix<double, 6, 1> w = K_chol_.solve(z);
  for (const Leaf& leaf : leaves_) {
    const Eigen::Vector3d y(x(leaf.rows[0]), x(leaf.rows[1]), x(leaf.rows[2]));
    const Eigen::Vector3d xl = y - leaf.V * w;
    for (int a = 0; a < 3; ++a) x(leaf.rows[a]) = xl(a);
  }
}

void LoopClosure::impulseFromFactors(const Eigen::VectorXd& x, Eigen::VectorXd& out) const {
  if (!structured_) return explicitMinvJtTimes(x, out);
  // out = -M^-1 J^T x body by body: a leg's J_l^T x_l, the hub's sum of U^T x_l.
  out.resize(n_);
  Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
  for (const Leaf& leaf : leaves_) {
    const auto k = static_cast<std::size_t>(leaf.body);
    const Eigen::Vector3d xl(x(leaf.rows[0]), x(leaf.rows[1]), x(leaf.rows[2]));
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Minv(frames_[k].Minv.data());
    out.segment<3>(bodies_[k].offset).noalias() = -(Minv * (leaf.J.transpose() * xl));
    g.noalias() += leaf.U.transpose() * xl;
  }
  const auto h = static_cast<std::size_t>(hub_);
  const Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> Minv_h(frames_[h].Minv.data());
  out.segment<6>(bodies_[h].offset).noalias() = -(Minv_h * g);
}

void LoopClosure::jacobianFor(Eigen::MatrixXd& J) {
  if (options_.algebra == LoopAlgebra::kExplicit) {
    if (all_active_) {
      explicitJacobianInto(J);
    } else {
      explicitJacobianInto(J_all_);
      J = activeOf(J_all_);
    }
    return;
  }
  if (all_active_) {
    jacobianInto(J);
  } else {
    J = activeOf(jacobian());
  }
}

Eigen::MatrixXd LoopClosure::explicitJacobian() {
  refreshExplicit(true, false);
  Eigen::MatrixXd J;
  explicitJacobianInto(J);
  return J;
}

Eigen::MatrixXd LoopClosure::explicitInverseMassMatrix() {
  refreshExplicit(true, true);
  Eigen::MatrixXd Minv = Eigen::MatrixXd::Zero(n_, n_);
  for (std::size_t k = 0; k < bodies_.size(); ++k) {
    const Body& body = bodies_[k];
    for (int i = 0; i < body.size; ++i)
      for (int j = 0; j < body.size; ++j)
        Minv(body.offset + i, body.offset + j) = frames_[k].Minv[static_cast<std::size_t>(i * body.size + j)];
  }
  return Minv;
}

void LoopClosure::updateSolverRows() {
  if (solver_valid_ && atPositions(solver_q_)) return;
  // The frames at the step start, with every body's M^-1. When the last projection left
  // the bodies where they are, the links' cached world transforms are the ones it set (a
  // world with kinematics on demand does not refresh them, World::setStepKinematicsOnDemand,
  // and Bullet's pass would give the same bits); otherwise forward kinematics here.
  const bool projected_here = solver_J_kept_ && atPositions(solver_J_q_);
  if (projected_here) {
    refreshMasses();  // the frames are the ones the projection read at these positions
  } else {
    refreshExplicit(true, true);
  }
  // refreshExplicit rewrote every body's M^-1: a factorisation kept by project() for the
  // next direct solve no longer has the matrices it was formed with.
  factor_valid_ = false;
  // J: the one the last projection left at these very positions (the same frames, so the
  // same numbers), else formed.
  if (!projected_here) explicitJacobianInto(solver_J_);
  // M^-1 J^T body by body over every row touching the body (active or not).
  minvJtInto(solver_J_, &BodyFrames::all_rows, solver_MinvJt_);
  positionsInto(solver_q_);
  solver_valid_ = true;
  ++solver_formations_;
}

void LoopClosure::positionsInto(std::vector<double>& q) const {
  q.clear();
  for (const auto& body : bodies_) {
    const btMultiBody& b = *body.body;
    if (!body.fixed_base) {
      const btVector3& p = b.getBasePos();
      const btQuaternion& r = b.getWorldToBaseRot();
      q.insert(q.end(), {p.x(), p.y(), p.z(), r.x(), r.y(), r.z(), r.w()});
    }
    for (int l : body.dof_links) q.push_back(b.getLink(l).m_jointPos[0]);
  }
}

bool LoopClosure::atPositions(const std::vector<double>& q) const {
  // positionsInto's layout, bit for bit, compared entry by entry without building the
  // vector (the kept matrices are those of exactly these coordinates).
  std::size_t i = 0;
  auto same = [&](double x) { return i < q.size() && std::memcmp(&x, &q[i++], sizeof(double)) == 0; };
  for (const auto& body : bodies_) {
    const btMultiBody& b = *body.body;
    if (!body.fixed_base) {
      const btVector3& p = b.getBasePos();
      const btQuaternion& r = b.getWorldToBaseRot();
      if (!same(p.x()) || !same(p.y()) || !same(p.z()) || !same(r.x()) || !same(r.y()) || !same(r.z()) || !same(r.w()))
        return false;
    }
    for (int l : body.dof_links)
      if (!same(b.getLink(l).m_jointPos[0])) return false;
  }
  return i == q.size();
}

bool LoopClosure::atFactorPositions() const { return factor_valid_ && atPositions(factor_q_); }

void LoopClosure::keepFactorisation() {
  positionsInto(factor_q_);
  phi_factor_ = phi_;
  factor_valid_ = true;
}

void LoopClosure::setOptions(const LoopProjectionOptions& options) {
  checkOptions(options);
  options_ = options;
  factor_valid_ = false;
}

void LoopClosure::solveVelocities(double dt, double erp) {
  if (options_.reuse_factorization && atFactorPositions()) {
    // project() left J, M^-1 J^T and W's factors of these very positions (and their
    // residual); forming them again from Bullet's frames gives the same numbers.
    phi_ = phi_factor_;
  } else {
    // The frames at the start of the step, by forward kinematics here: a world with
    // kinematics on demand (World::setStepKinematicsOnDemand) has not refreshed the links'
    // cached transforms since the bodies moved.
    refreshExplicit(true, true);
    if (all_active_) {
      explicitJacobianInto(J_);
    } else {
      explicitJacobianInto(J_all_);
      J_ = activeOf(J_all_);
    }
    residualInto(phi_);
    formFactors();
  }
  velocitiesInto(v_);
  // Target J v+ = -erp phi / dt (Bullet's Baumgarte rows, converged).
  explicitJTimes(v_, Jv_);
  if (all_active_) {
    Jv_ += (erp / dt) * phi_;
  } else {
    Jv_ += (erp / dt) * activeOf(phi_);
  }
  solveFactors(Jv_, lambda_);
  impulseFromFactors(lambda_, dx_);
  applyVelocityStep(dx_);
}

void LoopClosure::factor(const Eigen::MatrixXd& W) {
  ldlt_.compute(W);
  // J M^-1 J^T is positive definite exactly when the rows of J are independent.
  const double scale = W.diagonal().cwiseAbs().maxCoeff();
  if (ldlt_.info() != Eigen::Success || !(ldlt_.vectorD().minCoeff() > 1e-12 * scale))
    throw LoopClosureError("loop closure: the constraint Jacobian is rank deficient (redundant or degenerate loops)");
}

LoopProjectionReport LoopClosure::project(LoopProjection mode) {
  LoopProjectionReport report;
  if (mode == LoopProjection::kNone) {
    report.position_error_before = report.position_error_after = positionError();
    report.velocity_error_before = report.velocity_error_after = velocityError();
    return report;
  }
  const bool explicit_algebra = options_.algebra == LoopAlgebra::kExplicit;
  // J_, MinvJt_ and the factors are rewritten below: they describe the kept positions
  // again only when the velocity step has formed them at the final ones.
  factor_valid_ = false;
  // The residual once, positionError's value from it. The explicit algebra reads the
  // frames of Bullet's forward kinematics first and takes the pivots from them.
  if (explicit_algebra) {
    refreshExplicit(true, true);
    residualFromFramesInto(phi_);
  } else {
    residualInto(phi_);
  }
  report.position_error_before = residualError(phi_);
  report.position_error_after = report.position_error_before;
  if (!(report.position_error_before <= options_.max_correctable_error)) {
    std::ostringstream os;
    os << "loop closure: the chain has come apart (pivot distance " << report.position_error_before
       << " m exceeds the correctable " << options_.max_correctable_error << " m)";
    throw LoopClosureError(os.str());
  }
  // The algebra of either kind on J_ (the active rows: all of them unless
  // dropRedundantRows removed some), MinvJt_ and the factorisation of J M^-1 J^T.
  auto fillJacobian = [&]() { jacobianFor(J_); };
  // (kExplicit: M^-1 J^T, where the dense path needs it, is formed with the factors.)
  auto fillMinvJt = [&]() {
    if (!explicit_algebra) inverseMassTimesJacobianTInto(J_, MinvJt_);
  };
  auto factorW = [&]() {
    if (explicit_algebra) {
      formFactors();
    } else {
      W_.noalias() = J_ * MinvJt_;
      factor(W_);
    }
  };
  auto solveW = [&](const Eigen::VectorXd& rhs, Eigen::VectorXd& x) {
    if (explicit_algebra) {
      solveFactors(rhs, x);
    } else {
      x = ldlt_.solve(rhs);
    }
  };
  auto impulseStep = [&](const Eigen::VectorXd& x, Eigen::VectorXd& out) {  // out = -M^-1 J^T x
    if (explicit_algebra) {
      impulseFromFactors(x, out);
    } else {
      out.noalias() = -MinvJt_ * x;
    }
  };
  auto jTimes = [&](const Eigen::VectorXd& v, Eigen::VectorXd& out) {
    if (explicit_algebra) {
      explicitJTimes(v, out);
    } else {
      out.noalias() = J_ * v;
    }
  };
  auto active = [&](const Eigen::VectorXd& stacked) -> const Eigen::VectorXd& {
    if (all_active_) return stacked;
    dx_ = activeOf(stacked);  // dx_ is free here: it is written after this is used
    return dx_;
  };
  // kProjected: the velocity step's matrices are formed at the final positions, with
  // their M^-1, and kept for the next direct solve (no velocity step: nothing to keep).
  const bool keep = explicit_algebra && options_.velocity_metric == VelocityMetric::kProjected &&
                    mode == LoopProjection::kPositionsAndVelocities;
  if (!explicit_algebra) refreshInertias();  // (the explicit algebra's frames and M^-1: above)
  fillJacobian();
  fillMinvJt();
  // Largest per-constraint norm of a stacked residual (the unused rows of dropped,
  // redundant constraints are measured too: they follow the others).
  auto worst = [&](const Eigen::VectorXd& r) { return worstOf(r); };
  // Positions: simplified Gauss-Newton (the chord method). J and M^-1 J^T of the start
  // point are kept: the residual after one Bullet step is ~1e-4 m, so each iteration
  // shrinks it by about that factor relative to the chain's size and two iterations reach
  // rounding, without refilling the Jacobian in between. (phi_ is the start point's, above.)
  // (Iterating on the step's start matrices instead, which the direct solve has formed,
  // was measured: it tilts the correction by O(dt |v|) and moves the trajectories at the
  // order of the step's own error, docs/performance.md.)
  double err = report.position_error_before;
  if (err > options_.position_tolerance) {
    factorW();
    while (err > options_.position_tolerance && report.iterations < options_.max_iterations) {
      solveW(active(phi_), lambda_);
      impulseStep(lambda_, dx_);
      movePositions(dx_);  // the residual needs no forward kinematics: frames once after the loop
      ++report.iterations;
      residualInto(phi_);
      err = worst(phi_);
    }
    updateFrames();
    if (err > options_.position_tolerance * 10.0) {
      std::ostringstream os;
      os << "loop closure: the position projection did not converge (pivot distance " << err << " m after "
         << report.iterations << " iterations)";
      throw LoopClosureError(os.str());
    }
    // The velocity constraint is the one at the new positions. M^-1 stays the integrated
    // point's (kIntegrated; as the articulated inertias did for kBulletRows: a change of
    // O(dt^2) in the metric) or is the new positions' (kProjected).
    if (explicit_algebra) refreshExplicit(false, keep);  // updateFrames ran Bullet's forward kinematics
    fillJacobian();
    fillMinvJt();
  }
  report.position_error_after = err;
  // J_ now belongs to the final positions: the next step's solver rows (updateSolverRows)
  // take it instead of forming it again, if they are in use and the bodies do not move.
  solver_J_kept_ = explicit_algebra && all_active_ && solver_formations_ > 0;
  if (solver_J_kept_) {
    solver_J_ = J_;
    positionsInto(solver_J_q_);
  }
  if (all_active_) {
    velocitiesInto(v_);
    jTimes(v_, Jv_);
    report.velocity_error_before = report.velocity_error_after = worst(Jv_);
    if (mode == LoopProjection::kPositionsAndVelocities) {
      factorW();
      solveW(Jv_, lambda_);
      impulseStep(lambda_, dx_);
      applyVelocityStep(dx_);
      velocitiesInto(v_);
      jTimes(v_, Jv_);
      report.velocity_error_after = worst(Jv_);
      if (keep) keepFactorisation();  // phi_ is these positions' residual
    }
    return report;
  }
  Eigen::MatrixXd J_all;
  if (explicit_algebra) {
    explicitJacobianInto(J_all_);  // the frames are current (read above or after the position step)
    J_all = J_all_;
  } else {
    J_all = jacobian();
  }
  velocitiesInto(v_);
  report.velocity_error_before = report.velocity_error_after = worst(J_all * v_);
  if (mode == LoopProjection::kPositionsAndVelocities) {
    factorW();
    jTimes(v_, Jv_);
    solveW(Jv_, lambda_);
    impulseStep(lambda_, dx_);
    applyVelocityStep(dx_);
    velocitiesInto(v_);
    report.velocity_error_after = worst(J_all * v_);
    if (keep) keepFactorisation();
  }
  return report;
}

LoopAssemblyReport LoopClosure::assemble(const std::vector<int>& held, double tolerance, int max_iterations) {
  std::vector<bool> free(static_cast<std::size_t>(n_), true);
  for (int h : held) {
    if (h < 0 || h >= n_) throw std::invalid_argument("LoopClosure::assemble: held index out of range");
    free[static_cast<std::size_t>(h)] = false;
  }
  std::vector<int> cols;
  for (int i = 0; i < n_; ++i)
    if (free[static_cast<std::size_t>(i)]) cols.push_back(i);
  LoopAssemblyReport report;
  Eigen::VectorXd phi = residual();
  report.error_before = worstOf(phi);
  double err = report.error_before;
  while (err > tolerance && report.iterations < max_iterations) {
    const Eigen::MatrixXd J = jacobian();
    Eigen::MatrixXd Jf(J.rows(), static_cast<Eigen::Index>(cols.size()));
    for (std::size_t c = 0; c < cols.size(); ++c) Jf.col(static_cast<Eigen::Index>(c)) = J.col(cols[c]);
    // Minimum-norm least-squares step (a planar mechanism's rows are dependent), limited
    // to 0.2 (m or rad) per coordinate so a far start does not jump to another branch.
    const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(Jf);
    Eigen::VectorXd step = -cod.solve(phi);
    const double big = step.cwiseAbs().maxCoeff();
    if (big > 0.2) step *= 0.2 / big;
    Eigen::VectorXd dx = Eigen::VectorXd::Zero(n_);
    for (std::size_t c = 0; c < cols.size(); ++c) dx(cols[c]) = step(static_cast<Eigen::Index>(c));
    applyPositionStep(dx);
    ++report.iterations;
    phi = residual();
    err = worstOf(phi);
    if (!std::isfinite(err)) break;
  }
  report.error_after = err;
  if (!(err <= tolerance)) {
    std::size_t worst_k = 0;
    double worst_v = -1.0;
    for (std::size_t k = 0; k < constraints_.size(); ++k) {
      const double v = phi.segment(row_offset_[k], row_offset_[k + 1] - row_offset_[k]).norm();
      if (v > worst_v) {
        worst_v = v;
        worst_k = k;
      }
    }
    std::ostringstream os;
    os << "loop closure: cannot close the loop at '" << constraints_[worst_k].name << "' (residual " << worst_v
       << " after " << report.iterations << " Gauss-Newton iterations; largest residual allowed " << tolerance << ")";
    throw LoopClosureError(os.str());
  }
  return report;
}

std::vector<std::string> LoopClosure::dropRedundantRows(double rank_tolerance) {
  const Eigen::MatrixXd J = jacobian();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(J.transpose());
  qr.setThreshold(rank_tolerance);
  const auto rank = qr.rank();
  std::vector<bool> keep(static_cast<std::size_t>(rows_), false);
  for (Eigen::Index i = 0; i < rank; ++i) keep[static_cast<std::size_t>(qr.colsPermutation().indices()(i))] = true;
  active_rows_.clear();
  std::vector<std::string> dropped;
  for (int r = 0; r < rows_; ++r) {
    if (keep[static_cast<std::size_t>(r)]) {
      active_rows_.push_back(r);
      continue;
    }
    std::size_t k = 0;
    while (row_offset_[k + 1] <= r) ++k;
    dropped.push_back(constraints_[k].name + ": row " + std::to_string(r - row_offset_[k]));
  }
  all_active_ = dropped.empty();
  updateBodyRows();
  factor_valid_ = false;  // the kept matrices have the old rows
  return dropped;
}

}  // namespace fbsim::engine
