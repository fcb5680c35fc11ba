#include "engine/cut_joint_constraint.hpp"

#include "engine/bullet_conversions.hpp"
#include "engine/island.hpp"

namespace fbsim::engine {

CutJointConstraint::CutJointConstraint(const LoopConstraint& joint)
    : btMultiBodyConstraint(joint.body_a, joint.body_b, joint.link_a, joint.link_b, rowCount(joint.kind), false,
                            MAX_MULTIBODY_CONSTRAINT_TYPE),  // a type of its own: no solver special-cases it
      joint_(joint) {
  m_data.resize(rowCount(joint.kind));  // the applied impulses, until finalizeMultiDof sizes the Jacobians
}

void CutJointConstraint::finalizeMultiDof() {
  allocateJacobiansMultiDof();
  m_numDofsFinalized = m_jacSizeBoth;
}

int CutJointConstraint::getIslandIdA() const { return islandOf(m_bodyA, m_linkA); }
int CutJointConstraint::getIslandIdB() const { return islandOf(m_bodyB, m_linkB); }

void CutJointConstraint::createConstraintRows(btMultiBodyConstraintArray& constraintRows, btMultiBodyJacobianData& data,
                                              const btContactSolverInfo& infoGlobal) {
  LoopConstraintRow rows[6];
  loopConstraintRows(joint_, rows);
  for (int i = 0; i < m_numRows; ++i) {
    btMultiBodySolverConstraint& row = constraintRows.expandNonInitializing();
    row.m_orgConstraint = this;
    row.m_orgDofIndex = i;
    row.m_relpos1CrossNormal.setValue(0, 0, 0);
    row.m_contactNormal1.setValue(0, 0, 0);
    row.m_relpos2CrossNormal.setValue(0, 0, 0);
    row.m_contactNormal2.setValue(0, 0, 0);
    row.m_angularComponentA.setValue(0, 0, 0);
    row.m_angularComponentB.setValue(0, 0, 0);
    row.m_solverBodyIdA = data.m_fixedBodyId;
    row.m_solverBodyIdB = data.m_fixedBodyId;
    const LoopConstraintRow& r = rows[i];
    const bool angular_only = r.n_lin.squaredNorm() == 0.0;
    fillMultiBodyConstraint(row, data, nullptr, nullptr, toBt(r.n_ang), toBt(r.n_lin), toBt(r.point_a), toBt(r.point_b),
                            r.error, infoGlobal, -m_maxAppliedImpulse, m_maxAppliedImpulse, angular_only);
  }
}

}  // namespace fbsim::engine
