#pragma once
// The Bullet Stewart platform under one loop-closure setting, stepped open loop under
// given leg forces: shared by the closed-chain dynamics tests and the measurement that
// fills the table in docs/stewart.md (bench/bench_stewart_closure.cpp).

#include "control/model/stewart_geometry.hpp"
#include "control/model/stewart_gravity.hpp"
#include "control/model/stewart_kinematics.hpp"
#include "engine/stewart_model.hpp"
#include "engine/world.hpp"
#include "scenarios/stewart/stewart_config.hpp"
#include "stewart_test_support.hpp"

#include <Eigen/Geometry>

#include <functional>
#include <memory>
#include <string>

namespace fbsim::testing {

/// How the loops are kept closed: Bullet's solver settings and the projection after
/// each step. kLegsKinematic is the old, non-physical projection (legs overwritten from
/// the platform), kept only to show what it does.
enum class Closure { kNone, kPositions, kPositionsAndVelocities, kLegsKinematic };

struct ChainSetting {
  std::string name;
  engine::ConstraintSolverType solver = engine::ConstraintSolverType::kSequentialImpulse;
  int iterations = 5;
  double erp = 0.8;
  Closure closure = Closure::kPositionsAndVelocities;
};

/// The scenario's defaults (scenarios/stewart/stewart_config.hpp).
inline ChainSetting scenarioDefaultSetting() {
  const scenario::StewartScenarioConfig c;
  ChainSetting s;
  s.name = "defaults";
  s.solver = c.solver;
  s.iterations = c.solver_iterations;
  s.erp = c.erp;
  switch (c.loop_projection) {
    case engine::LoopProjection::kNone: s.closure = Closure::kNone; break;
    case engine::LoopProjection::kPositions: s.closure = Closure::kPositions; break;
    case engine::LoopProjection::kPositionsAndVelocities: s.closure = Closure::kPositionsAndVelocities; break;
  }
  return s;
}

/// A world and a platform at (q, qdot), stepped with a chosen closure.
class StewartChain {
 public:
  StewartChain(const control::StewartGeometry& g, const ChainSetting& s, double dt,
               const control::StewartVector6& q0, const control::StewartVector6& qdot0, double gravity = 9.81)
      : setting_(s) {
    engine::WorldConfig wc;
    wc.dt = dt;
    wc.gravity = Eigen::Vector3d(0, 0, -gravity);
    wc.solver = s.solver;
    wc.solver_iterations = s.iterations;
    wc.erp = s.erp;
    world_ = std::make_unique<engine::World>(wc);
    engine::StewartModelOptions mo;
    mo.q_initial = q0;
    mo.enforce_leg_limits = false;
    model_ = std::make_unique<engine::StewartModel>(g, *world_, mo);
    model_->setTaskState(q0, qdot0);
    q_prev_ = q0;
  }

  engine::StewartModel& model() { return *model_; }
  engine::World& world() { return *world_; }
  double time() const { return world_->time(); }

  /// Task state read from Bullet (angles unwrapped against the previous read).
  engine::StewartTaskState measure() {
    const auto s = model_->measureTask(&q_prev_);
    q_prev_ = s.q;
    return s;
  }

  /// One step under leg forces tau [N], then the closure's projection. Returns the loop
  /// error the Bullet step left (before projection).
  double step(const control::StewartVector6& tau) {
    model_->addLegForces(tau);
    world_->step();
    switch (setting_.closure) {
      case Closure::kNone: return model_->loopClosureError();
      case Closure::kPositions: return model_->projectLoops(engine::LoopProjection::kPositions).position_error_before;
      case Closure::kPositionsAndVelocities:
        return model_->projectLoops(engine::LoopProjection::kPositionsAndVelocities).position_error_before;
      case Closure::kLegsKinematic: return model_->projectLegsKinematically();
    }
    return 0.0;
  }

 private:
  ChainSetting setting_;
  std::unique_ptr<engine::World> world_;
  std::unique_ptr<engine::StewartModel> model_;
  control::StewartVector6 q_prev_ = control::StewartVector6::Zero();
};

/// Leg forces that hold the platform still at q: tau = J_L^-T G(q).
inline control::StewartVector6 staticLegForces(const control::StewartGeometry& g, const control::StewartVector6& q,
                                               double gravity = 9.81) {
  return control::stewartLegJacobian(g, q).transpose().fullPivLu().solve(control::stewartGravityVector(g, q, gravity));
}

/// Largest drift of the platform from its initial pose over `t_end` under the static
/// forces of the neutral pose: position [m] and rotation angle [rad].
struct HoldDrift {
  double position = 0.0;
  double rotation = 0.0;
};

inline HoldDrift measureStaticHold(const control::StewartGeometry& g, const ChainSetting& s, double dt, double t_end) {
  const control::StewartVector6 q0 = control::StewartVector6::Zero();
  StewartChain chain(g, s, dt, q0, control::StewartVector6::Zero());
  const control::StewartVector6 tau = staticLegForces(g, q0);
  const Eigen::Matrix3d R0 = control::stewartRotation(q0.tail<3>());
  HoldDrift d;
  const long n = std::lround(t_end / dt);
  for (long k = 0; k < n; ++k) {
    chain.step(tau);
    const auto st = chain.measure();
    d.position = std::max(d.position, st.q.head<3>().norm());
    const Eigen::AngleAxisd aa(R0.transpose() * control::stewartRotation(st.q.tail<3>()));
    d.rotation = std::max(d.rotation, std::abs(aa.angle()));
  }
  return d;
}

}  // namespace fbsim::testing
