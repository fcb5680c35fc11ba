#pragma once
// A point (ball) constraint between two multibodies whose solver rows are Bullet's
// btMultiBodyPoint2Point rows, with the unit-impulse responses M^-1 J^T taken from the
// loop closure's explicit algebra instead of one articulated-body pass per row side.
//
// Why. btMultiBodyPoint2Point::createConstraintRows fills each of its three rows through
// btMultiBodyConstraint::fillMultiBodyConstraint, which runs the articulated-body
// algorithm (calcAccelerationDeltasMultiDof) once per row and body to get M^-1 J^T: on the
// Stewart platform 36 passes per step, a quarter of the step's instructions. The loop
// closure forms J and every body's M^-1 explicitly (LoopClosure::updateSolverRows, once
// for all constraints of a step); this class writes the same fields of
// btMultiBodySolverConstraint Bullet's fill writes, with the same arithmetic (Baumgarte
// rhs, 1 / (J M^-1 J^T), no cfm, the impulse cap as limits), so that Bullet's solvers
// (sequential impulse, MLCP) then iterate on the same rows unchanged.
//
// Rows: three, along -x, -y, -z of the world as Bullet's point-to-point rows (normal
// -e_i, position error (p_A - p_B) . (-e_i)); row i's Jacobian on A is -(row i of the
// pivot's point Jacobian), on B +(row i), i.e. -(the loop closure's row). The applied
// impulses (m_data[0..2]) are kept as Bullet keeps them, for its warm start.

#include "engine/loop_closure.hpp"

#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>

#include <memory>
#include <string>

namespace fbsim::engine {

/// How the rows Bullet's solvers iterate on are formed for a model's point constraints.
enum class SolverRowAlgebra {
  kBullet,    ///< btMultiBodyPoint2Point: Bullet's fill, one articulated-body pass per row and side
  kExplicit,  ///< ExplicitPointConstraint: the same rows from the loop closure's explicit J and M^-1
};

/// Parses "bullet" / "explicit". @throws std::invalid_argument naming the accepted values otherwise.
SolverRowAlgebra parseSolverRowAlgebra(const std::string& name);
std::string toString(SolverRowAlgebra algebra);

class ExplicitPointConstraint : public btMultiBodyConstraint {
 public:
  /// Constraint `index` of `loops`: a kPoint constraint between two different bodies. The
  /// bodies need island colliders on the constrained links (World::addIslandCollider).
  /// @throws std::invalid_argument otherwise.
  ExplicitPointConstraint(std::shared_ptr<LoopClosure> loops, int index);

  void finalizeMultiDof() override;
  [[nodiscard]] int getIslandIdA() const override;
  [[nodiscard]] int getIslandIdB() const override;
  void createConstraintRows(btMultiBodyConstraintArray& constraintRows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& infoGlobal) override;
  void debugDraw(class btIDebugDraw*) override {}

 private:
  ExplicitPointConstraint(std::shared_ptr<LoopClosure> loops, int index, const LoopConstraint& c);

  std::shared_ptr<LoopClosure> loops_;
  int index_ = 0;
  btVector3 pivot_a_{0, 0, 0};  // in the COM frames of link A and link B
  btVector3 pivot_b_{0, 0, 0};
  int first_a_ = 0;   // first Bullet dof in the stacked vector (6 for a fixed base, else 0)
  int first_b_ = 0;
  int offset_a_ = 0;  // stacked column of A's Bullet dof first_a_, likewise B
  int offset_b_ = 0;
};

}  // namespace fbsim::engine
