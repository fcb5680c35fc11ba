#include "engine/loop_closure.hpp"

#include "engine/bullet_conversions.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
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

namespace {

// Bullet's scratch arrays for its kinematics routines (they resize them as needed).
struct Scratch {
  btAlignedObjectArray<btScalar> r;
  btAlignedObjectArray<btVector3> v;
  btAlignedObjectArray<btMatrix3x3> m;
};

Eigen::Vector3d pivotWorld(const btMultiBody& b, int link, const Eigen::Vector3d& pivot) {
  if (link < 0) return toEigen(b.getBaseWorldTransform() * toBt(pivot));
  return toEigen(b.localPosToWorld(link, toBt(pivot)));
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

}  // namespace

LoopClosure::LoopClosure(std::vector<LoopPointConstraint> constraints, LoopProjectionOptions options)
    : constraints_(std::move(constraints)), options_(options) {
  if (constraints_.empty()) throw std::invalid_argument("LoopClosure: no constraints");
  if (!(options_.position_tolerance > 0.0) || options_.max_iterations < 1 || !(options_.max_correctable_error > 0.0))
    throw std::invalid_argument("LoopClosure: invalid options");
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
  }
}

int LoopClosure::bodyIndex(const btMultiBody* b) const {
  for (std::size_t i = 0; i < bodies_.size(); ++i)
    if (bodies_[i].body == b) return static_cast<int>(i);
  return -1;
}

double LoopClosure::positionError() const {
  double worst = 0.0;
  for (const auto& c : constraints_)
    worst = std::max(worst, (pivotWorld(*c.body_a, c.link_a, c.pivot_a) - pivotWorld(*c.body_b, c.link_b, c.pivot_b)).norm());
  return worst;
}

double LoopClosure::velocityError() const {
  double worst = 0.0;
  for (const auto& c : constraints_) {
    const Eigen::Vector3d va = pivotVelocity(*c.body_a, c.link_a, pivotWorld(*c.body_a, c.link_a, c.pivot_a));
    const Eigen::Vector3d vb = pivotVelocity(*c.body_b, c.link_b, pivotWorld(*c.body_b, c.link_b, c.pivot_b));
    worst = std::max(worst, (va - vb).norm());
  }
  return worst;
}

Eigen::VectorXd LoopClosure::residual() const {
  Eigen::VectorXd phi(3 * static_cast<Eigen::Index>(constraints_.size()));
  for (std::size_t k = 0; k < constraints_.size(); ++k) {
    const auto& c = constraints_[k];
    phi.segment<3>(3 * static_cast<Eigen::Index>(k)) =
        pivotWorld(*c.body_a, c.link_a, c.pivot_a) - pivotWorld(*c.body_b, c.link_b, c.pivot_b);
  }
  return phi;
}

Eigen::MatrixXd LoopClosure::jacobian() const {
  const auto rows = 3 * static_cast<Eigen::Index>(constraints_.size());
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(rows, n_);
  Scratch s;
  std::vector<btScalar> row;
  for (std::size_t k = 0; k < constraints_.size(); ++k) {
    const auto& c = constraints_[k];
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
          J(3 * static_cast<Eigen::Index>(k) + axis, body.offset + j) += sign * row[static_cast<std::size_t>(body.bt_first + j)];
      }
    }
  }
  return J;
}

Eigen::VectorXd LoopClosure::velocities() const {
  Eigen::VectorXd v(n_);
  for (const auto& body : bodies_) {
    const btScalar* bv = body.body->getVelocityVector();
    for (int j = 0; j < body.size; ++j) v(body.offset + j) = bv[body.bt_first + j];
  }
  return v;
}

void LoopClosure::refreshInertias() {
  Scratch s;
  for (auto& body : bodies_) {
    // dt = 0: the articulated-body inertias at the current positions are computed and
    // cached for calcAccelerationDeltasMultiDof; velocities are not changed and the
    // accumulated forces are kept for the next step.
    body.body->computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, s.r, s.v, s.m, false, false, false);
  }
}

Eigen::MatrixXd LoopClosure::inverseMassTimesJacobianT(const Eigen::MatrixXd& J) {
  Eigen::MatrixXd MinvJt = Eigen::MatrixXd::Zero(n_, J.rows());
  Scratch s;
  std::vector<btScalar> force, accel;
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
  return MinvJt;
}

void LoopClosure::applyPositionStep(const Eigen::VectorXd& dx) {
  btAlignedObjectArray<btQuaternion> w2l;
  btAlignedObjectArray<btVector3> lo;
  for (const auto& body : bodies_) {
    btMultiBody& b = *body.body;
    if (!b.hasFixedBase()) {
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
    for (int l = 0; l < b.getNumLinks(); ++l) {
      if (b.getLink(l).m_dofCount != 1) continue;
      // Bullet's dof index among the joint coordinates -> stacked index.
      const int dof = b.getLink(l).m_dofOffset;
      b.setJointPos(l, b.getJointPos(l) + dx(body.offset + 6 + dof - body.bt_first));
    }
    b.forwardKinematics(w2l, lo);
    b.updateCollisionObjectWorldTransforms(w2l, lo);
  }
}

void LoopClosure::applyVelocityStep(const Eigen::VectorXd& dv) {
  std::vector<btScalar> delta;
  for (const auto& body : bodies_) {
    btMultiBody& b = *body.body;
    delta.assign(static_cast<std::size_t>(6 + b.getNumDofs()), 0.0);
    for (int j = 0; j < body.size; ++j) delta[static_cast<std::size_t>(body.bt_first + j)] = dv(body.offset + j);
    b.applyDeltaVeeMultiDof(delta.data(), 1.0);
  }
}

LoopProjectionReport LoopClosure::project(LoopProjection mode) {
  LoopProjectionReport report;
  report.position_error_before = positionError();
  report.position_error_after = report.position_error_before;
  if (mode == LoopProjection::kNone) {
    report.velocity_error_before = report.velocity_error_after = velocityError();
    return report;
  }
  if (!(report.position_error_before <= options_.max_correctable_error)) {
    std::ostringstream os;
    os << "loop closure: the chain has come apart (pivot distance " << report.position_error_before
       << " m exceeds the correctable " << options_.max_correctable_error << " m)";
    throw LoopClosureError(os.str());
  }
  refreshInertias();
  Eigen::MatrixXd J = jacobian();
  Eigen::MatrixXd MinvJt = inverseMassTimesJacobianT(J);
  auto factor = [&](const Eigen::MatrixXd& W) {
    Eigen::LDLT<Eigen::MatrixXd> ldlt(W);
    // J M^-1 J^T is positive definite exactly when the rows of J are independent.
    const double scale = W.diagonal().cwiseAbs().maxCoeff();
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-12 * scale))
      throw LoopClosureError("loop closure: the constraint Jacobian is rank deficient (redundant or degenerate loops)");
    return ldlt;
  };
  // Largest 3-vector norm of a stacked (3K) residual: the worst constraint.
  auto worst = [](const Eigen::VectorXd& r) {
    double w = 0.0;
    for (Eigen::Index k = 0; k < r.size() / 3; ++k) w = std::max(w, r.segment<3>(3 * k).norm());
    return w;
  };
  // Positions: simplified Gauss-Newton (the chord method). J and M^-1 J^T of the start
  // point are kept: the residual after one Bullet step is ~1e-4 m, so each iteration
  // shrinks it by about that factor relative to the chain's size and two iterations reach
  // rounding, without refilling the Jacobian in between.
  Eigen::VectorXd phi = residual();
  double err = report.position_error_before;
  if (err > options_.position_tolerance) {
    const auto ldlt = factor(J * MinvJt);
    while (err > options_.position_tolerance && report.iterations < options_.max_iterations) {
      applyPositionStep(-MinvJt * ldlt.solve(phi));
      ++report.iterations;
      phi = residual();
      err = worst(phi);
    }
    if (err > options_.position_tolerance * 10.0) {
      std::ostringstream os;
      os << "loop closure: the position projection did not converge (pivot distance " << err << " m after "
         << report.iterations << " iterations)";
      throw LoopClosureError(os.str());
    }
    // The velocity constraint is the one at the new positions.
    J = jacobian();
    MinvJt = inverseMassTimesJacobianT(J);
  }
  report.position_error_after = err;
  const Eigen::VectorXd Jv = J * velocities();
  report.velocity_error_before = report.velocity_error_after = worst(Jv);
  if (mode == LoopProjection::kPositionsAndVelocities) {
    const auto ldlt = factor(J * MinvJt);
    applyVelocityStep(-MinvJt * ldlt.solve(Jv));
    report.velocity_error_after = worst(J * velocities());
  }
  return report;
}

}  // namespace fbsim::engine
