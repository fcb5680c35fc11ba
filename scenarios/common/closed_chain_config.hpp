#pragma once
// The settings every closed-chain scenario (stewart, parallel_robot) gives Bullet's world
// and the loop projection, read and written in one place. Each scenario declares the
// fields itself, with the values it chose and why (stewart_config.hpp,
// parallel_robot_config.hpp); these helpers only require their names:
//   dt [s], gravity [m/s^2, along -z], solver, solver_iterations, erp,
//   max_applied_impulse [N s], loop_projection.

#include "control/model/serialize.hpp"
#include "engine/loop_closure.hpp"
#include "engine/world.hpp"

#include <Eigen/Core>

#include <string>

namespace fbsim::scenario {

/// The config archive's entries of the solver and projection fields, in the order the
/// configs print them.
template <class A, class Config>
void visitClosedChainSolver(A& a, Config& c) {
  namespace sp = control::spec;
  a.visitEnum("solver", c.solver, [](engine::ConstraintSolverType t) { return engine::toString(t); },
              [](const std::string& s) { return engine::parseConstraintSolver(s); });
  a.visit("solver_iterations", c.solver_iterations, sp::inRange(1, 10000, "be in [1, 10000]"));
  a.visit("erp", c.erp, sp::inRange(0.0, 1.0, "be in [0, 1]"));
  a.visit("max_applied_impulse", c.max_applied_impulse, sp::positive());
  a.visitEnum("loop_projection", c.loop_projection, [](engine::LoopProjection p) { return engine::toString(p); },
              [](const std::string& s) { return engine::parseLoopProjection(s); });
}

/// Bullet's world for the config.
template <class Config>
engine::WorldConfig closedChainWorldConfig(const Config& c) {
  engine::WorldConfig wc;
  wc.dt = c.dt;
  wc.gravity = Eigen::Vector3d(0, 0, -c.gravity);
  wc.solver = c.solver;
  wc.solver_iterations = c.solver_iterations;
  wc.erp = c.erp;
  wc.max_applied_impulse = c.max_applied_impulse;
  return wc;
}

}  // namespace fbsim::scenario
