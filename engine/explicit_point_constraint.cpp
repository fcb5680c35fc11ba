#include "engine/explicit_point_constraint.hpp"

#include "engine/bullet_conversions.hpp"
#include "engine/island.hpp"
#include "engine/multibody.hpp"

#include <stdexcept>
#include <string>
#include <utility>

namespace fbsim::engine {
namespace {

const LoopConstraint& checkedConstraint(const LoopClosure* loops, int index) {
  if (!loops) throw std::invalid_argument("ExplicitPointConstraint: no loop closure");
  if (index < 0 || index >= static_cast<int>(loops->constraints().size()))
    throw std::invalid_argument("ExplicitPointConstraint: the loop closure has no constraint " + std::to_string(index));
  const LoopConstraint& c = loops->constraints()[static_cast<std::size_t>(index)];
  if (c.kind != LoopConstraintKind::kPoint)
    throw std::invalid_argument("ExplicitPointConstraint: constraint '" + c.name + "' is not a point constraint");
  // Bullet's fill adds cross terms when both sides are one body; the rows here do not.
  if (c.body_a == c.body_b)
    throw std::invalid_argument("ExplicitPointConstraint: constraint '" + c.name + "' joins a body to itself");
  return c;
}

// The row's slot in Bullet's accumulated velocity changes of body b, allotted on first
// use in this solve (the solver resets every companion id to -1 before creating rows).
int deltaVelocityIndex(btMultiBody* b, btMultiBodyJacobianData& data, int ndof) {
  int index = b->getCompanionId();
  if (index < 0) {
    index = data.m_deltaVelocities.size();
    b->setCompanionId(index);
    data.m_deltaVelocities.resize(index + ndof);
  }
  return index;
}

}  // namespace

SolverRowAlgebra parseSolverRowAlgebra(const std::string& name) {
  if (name == "bullet") return SolverRowAlgebra::kBullet;
  if (name == "explicit") return SolverRowAlgebra::kExplicit;
  throw std::invalid_argument("solver rows '" + name + "': expected bullet or explicit");
}

std::string toString(SolverRowAlgebra algebra) { return algebra == SolverRowAlgebra::kExplicit ? "explicit" : "bullet"; }

ExplicitPointConstraint::ExplicitPointConstraint(std::shared_ptr<LoopClosure> loops, int index)
    : ExplicitPointConstraint(loops, index, checkedConstraint(loops.get(), index)) {}

ExplicitPointConstraint::ExplicitPointConstraint(std::shared_ptr<LoopClosure> loops, int index, const LoopConstraint& c)
    : btMultiBodyConstraint(c.body_a, c.body_b, c.link_a, c.link_b, 3, false,
                            MAX_MULTIBODY_CONSTRAINT_TYPE),  // a type of its own: no code casts it to Bullet's class
      loops_(std::move(loops)),
      index_(index),
      pivot_a_(toBt(c.pivot_a)),
      pivot_b_(toBt(c.pivot_b)),
      first_a_(c.body_a->hasFixedBase() ? 6 : 0),
      first_b_(c.body_b->hasFixedBase() ? 6 : 0) {
  offset_a_ = loops_->stackedIndex(m_bodyA, first_a_);
  offset_b_ = loops_->stackedIndex(m_bodyB, first_b_);
  if (offset_a_ < 0 || offset_b_ < 0)
    throw std::invalid_argument("ExplicitPointConstraint: constraint '" + c.name + "' touches a body without velocities");
  m_data.resize(3);  // the applied impulses (Bullet's warm start reads them); no Jacobians kept here
}

void ExplicitPointConstraint::finalizeMultiDof() {
  updateJacobianSizes();
  m_numDofsFinalized = m_jacSizeBoth;
}

int ExplicitPointConstraint::getIslandIdA() const { return islandOf(m_bodyA, m_linkA); }
int ExplicitPointConstraint::getIslandIdB() const { return islandOf(m_bodyB, m_linkB); }

void ExplicitPointConstraint::createConstraintRows(btMultiBodyConstraintArray& constraintRows,
                                                   btMultiBodyJacobianData& data, const btContactSolverInfo& infoGlobal) {
  LoopClosure& loops = *loops_;
  loops.updateSolverRows();  // once per step: the first of the constraints forms, the others reuse
  const Eigen::MatrixXd& J = loops.solverJacobian();
  const Eigen::MatrixXd& MinvJt = loops.solverInverseMassTimesJacobianT();
  const int r0 = loops.rowOffset(index_);
  // The pivots as Bullet's point-to-point rows place them (its walk down each chain), so
  // the position error is Bullet's to the bit; the lever arms from the constrained
  // links' COMs (m_relpos*CrossNormal, which the multibody solver does not read).
  const btVector3 p_a = linkPointToWorld(*m_bodyA, m_linkA, pivot_a_);
  const btVector3 p_b = linkPointToWorld(*m_bodyB, m_linkB, pivot_b_);
  const btVector3 rel_a =
      p_a - (m_linkA < 0 ? m_bodyA->getBasePos() : m_bodyA->getLink(m_linkA).m_cachedWorldTransform.getOrigin());
  const btVector3 rel_b =
      p_b - (m_linkB < 0 ? m_bodyB->getBasePos() : m_bodyB->getLink(m_linkB).m_cachedWorldTransform.getOrigin());
  const int ndof_a = 6 + m_bodyA->getNumDofs();
  const int ndof_b = 6 + m_bodyB->getNumDofs();
  const btScalar* v_a = m_bodyA->getVelocityVector();
  const btScalar* v_b = m_bodyB->getVelocityVector();
  for (int i = 0; i < 3; ++i) {
    btMultiBodySolverConstraint& row = constraintRows.expandNonInitializing();
    row.m_orgConstraint = this;
    row.m_orgDofIndex = i;
    row.m_angularComponentA.setValue(0, 0, 0);
    row.m_angularComponentB.setValue(0, 0, 0);
    row.m_solverBodyIdA = data.m_fixedBodyId;
    row.m_solverBodyIdB = data.m_fixedBodyId;
    row.m_multiBodyA = m_bodyA;
    row.m_multiBodyB = m_bodyB;
    row.m_linkA = m_linkA;
    row.m_linkB = m_linkB;
    btVector3 normal(0, 0, 0);
    normal[i] = -1;
    const btScalar position_error = (p_a - p_b).dot(normal);
    const int r = r0 + i;
    // Each side's Jacobian (Bullet's layout [omega, v, joint rates]) and its unit-impulse
    // response M^-1 jac: Bullet's row is the negated loop-closure row on both sides
    // (normal -e_i on A, +e_i on B, phi = p_a - p_b). A fixed base's six entries are
    // written as Bullet writes them (the base's rigid-motion coefficients, though the base
    // cannot move) with a zero response, as its articulated-body pass gives.
    auto fillSide = [&](btMultiBody* b, int ndof, int first, int offset, const btVector3& p, const btVector3& n,
                        int& jac_index, int& delta_index) {
      delta_index = deltaVelocityIndex(b, data, ndof);
      jac_index = data.m_jacobians.size();
      data.m_jacobians.resize(jac_index + ndof);
      data.m_deltaVelocitiesUnitImpulse.resize(jac_index + ndof);
      btScalar* jac = &data.m_jacobians[jac_index];
      btScalar* delta = &data.m_deltaVelocitiesUnitImpulse[jac_index];
      if (first > 0) {
        const btVector3 w = (p - b->getBasePos()).cross(n);
        for (int a = 0; a < 3; ++a) {
          jac[a] = w[a];
          jac[3 + a] = n[a];
        }
        for (int j = 0; j < first; ++j) delta[j] = 0.0;
      }
      for (int j = first; j < ndof; ++j) {
        jac[j] = -J(r, offset + j - first);
        delta[j] = -MinvJt(offset + j - first, r);
      }
    };
    fillSide(m_bodyA, ndof_a, first_a_, offset_a_, p_a, normal, row.m_jacAindex, row.m_deltaVelAindex);
    row.m_relpos1CrossNormal = rel_a.cross(normal);
    row.m_contactNormal1 = normal;
    fillSide(m_bodyB, ndof_b, first_b_, offset_b_, p_b, -normal, row.m_jacBindex, row.m_deltaVelBindex);
    row.m_relpos2CrossNormal = -rel_b.cross(normal);
    row.m_contactNormal2 = -normal;
    // (Pointers after both resizes: the arrays may have moved.)
    const btScalar* jac_a = &data.m_jacobians[row.m_jacAindex];
    const btScalar* jac_b = &data.m_jacobians[row.m_jacBindex];
    const btScalar* delta_a = &data.m_deltaVelocitiesUnitImpulse[row.m_jacAindex];
    const btScalar* delta_b = &data.m_deltaVelocitiesUnitImpulse[row.m_jacBindex];
    // The effective mass J M^-1 J^T summed as Bullet sums it (A's side, then B's), and
    // its inverse; a degenerate row is switched off (0) as Bullet switches it off.
    // (A fixed base's responses are the zeros written above: their products are +-0, which
    // leave a sum that starts at +0 at +0, so the sums start after them, to the same bits.)
    btScalar denom_a = 0.0, denom_b = 0.0;
    for (int j = first_a_; j < ndof_a; ++j) denom_a += jac_a[j] * delta_a[j];
    for (int j = first_b_; j < ndof_b; ++j) denom_b += jac_b[j] * delta_b[j];
    const btScalar d = denom_a + denom_b;
    row.m_jacDiagABInv = d > SIMD_EPSILON ? btScalar(1.0) / d : btScalar(0.0);
    // The relative velocity along the row from the velocities after the articulated-body
    // pass (the applied forces' v*), then Bullet's Baumgarte right-hand side, in impulse.
    btScalar rel_vel = 0.0;
    for (int j = 0; j < ndof_a; ++j) rel_vel += v_a[j] * jac_a[j];
    for (int j = 0; j < ndof_b; ++j) rel_vel += v_b[j] * jac_b[j];
    row.m_friction = 0.0;
    row.m_appliedImpulse = 0.0;  // the solver's warm start (if on) sets it from m_data afterwards
    row.m_appliedPushImpulse = 0.0;
    const btScalar velocity_error = -rel_vel;
    const btScalar positional_error = -position_error * infoGlobal.m_erp / infoGlobal.m_timeStep;
    row.m_rhs = positional_error * row.m_jacDiagABInv + velocity_error * row.m_jacDiagABInv;
    row.m_rhsPenetration = 0.0;
    row.m_cfm = 0.0;
    row.m_lowerLimit = -m_maxAppliedImpulse;
    row.m_upperLimit = m_maxAppliedImpulse;
  }
}

}  // namespace fbsim::engine
