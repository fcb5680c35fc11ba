// Speed of the Stewart closed-chain scenario step (Bullet step and controller together)
// and the loop-closure error it leaves, per constraint-solver setting.
//
//   build/bench/bench_stewart                      all settings
//   build/bench/bench_stewart --benchmark_filter=Scenario
//
// Each benchmark iteration runs 0.5 s of simulated time (500 steps at dt = 1 ms) of
// TCAC driving the mathworks platform from q(0) towards qd with the proportional gains
// scaled to 1e5 N (the paper's 1e6 N throws the platform out of its workspace within
// 0.1 s, docs/stewart.md), so the motion is the kind the solver must handle. Counters:
// items_per_second = steps per CPU second, loop_error_max [m] over the run.

#include "control/stewart_controllers.hpp"
#include "control/model/stewart_gravity.hpp"
#include "control/model/stewart_kinematics.hpp"
#include "control/parsers/stewart_geometry_file.hpp"
#include "engine/stewart_model.hpp"
#include "engine/world.hpp"

#include <benchmark/benchmark.h>

namespace {

using namespace fbsim;
using control::StewartVector6;

struct Setting {
  engine::ConstraintSolverType solver;
  int iterations;
  double erp;
  double max_impulse;
  engine::LoopProjection projection;
  engine::LoopAlgebra algebra = engine::LoopAlgebra::kExplicit;
  engine::SolverRowAlgebra rows = engine::SolverRowAlgebra::kBullet;
};

double runOnce(const control::StewartGeometry& g, const Setting& s, int steps) {
  engine::WorldConfig wc;
  wc.solver = s.solver;
  wc.solver_iterations = s.iterations;
  wc.erp = s.erp;
  wc.max_applied_impulse = s.max_impulse;
  engine::World world(wc);
  engine::StewartModelOptions mo;
  mo.q_initial << 0.6, 0.4, 1.2, 0.4, 1.0, 2.0;
  mo.enforce_leg_limits = false;
  mo.loop_algebra = s.algebra;
  mo.solver_rows = s.rows;
  engine::StewartModel model(g, world, mo);
  control::TcacParams p;
  p.L_P1.setConstant(1e5);
  p.L_P2.setConstant(1e5);
  control::StewartAdaptiveController ctrl(p);
  StewartVector6 qd;
  qd << 0.3, 0.2, 0.6, 0.2, 0.5, 1.0;
  control::StewartKinematicsData kin;
  StewartVector6 q_prev = mo.q_initial;
  double loop = 0.0;
  for (int k = 0; k < steps; ++k) {
    const auto st = model.measureTask(&q_prev);
    q_prev = st.q;
    control::computeStewartLegJacobian(g, st.q, kin);
    const auto Y = control::computeStewartGravityRegressor(g, st.q, kin, 9.81);
    const auto& out = ctrl.computeOutput({world.time(), st.q, st.qdot, qd, kin.J_L_q, Y});
    model.addLegForces(out.tau);
    world.step();
    ctrl.advance(wc.dt);
    loop = std::max(loop, model.projectLoops(s.projection).position_error_before);
  }
  return loop;
}

void runScenarioStep(benchmark::State& state, engine::LoopAlgebra algebra,
                     engine::SolverRowAlgebra rows = engine::SolverRowAlgebra::kBullet) {
  const auto g = control::loadStewartGeometry(control::stewartPresetPath(FBSIM_ASSETS_DIR, "mathworks"));
  const Setting s{static_cast<engine::ConstraintSolverType>(state.range(0)), static_cast<int>(state.range(1)),
                  static_cast<double>(state.range(2)) / 10.0, static_cast<double>(state.range(3) == 0 ? 100.0 : 1e9),
                  static_cast<engine::LoopProjection>(state.range(4)), algebra, rows};
  constexpr int kSteps = 500;
  double loop = 0.0;
  for (auto _ : state) loop = std::max(loop, runOnce(g, s, kSteps));
  state.SetItemsProcessed(state.iterations() * kSteps);
  state.counters["loop_error_max"] = loop;
  state.SetLabel(engine::toString(s.solver) + " it=" + std::to_string(s.iterations) + " erp=" + std::to_string(s.erp).substr(0, 3) +
                 " max_impulse=" + (state.range(3) == 0 ? "100(Bullet default)" : "1e9") +
                 " projection=" + engine::toString(s.projection) +
                 (algebra == engine::LoopAlgebra::kBulletRows ? " algebra=bullet_rows" : "") +
                 (rows == engine::SolverRowAlgebra::kExplicit ? " solver_rows=explicit" : ""));
}

void BM_StewartScenarioStep(benchmark::State& state) { runScenarioStep(state, engine::LoopAlgebra::kExplicit); }
// The projection's algebra before issue 11 (J row by row, M^-1 J^T column by column through
// Bullet's articulated-body algorithm), same arguments.
void BM_StewartScenarioStepBulletRows(benchmark::State& state) { runScenarioStep(state, engine::LoopAlgebra::kBulletRows); }
// Bullet's solver rows with M^-1 J^T from the explicit algebra (ExplicitPointConstraint,
// StewartModelOptions::solver_rows), same arguments.
void BM_StewartScenarioStepExplicitRows(benchmark::State& state) {
  runScenarioStep(state, engine::LoopAlgebra::kExplicit, engine::SolverRowAlgebra::kExplicit);
}

constexpr int kSI = static_cast<int>(engine::ConstraintSolverType::kSequentialImpulse);
constexpr int kMLCP = static_cast<int>(engine::ConstraintSolverType::kMlcpDantzig);
constexpr int kDirect = static_cast<int>(engine::ConstraintSolverType::kDirect);

// (solver: 0 sequential impulse, 1 MLCP Dantzig, 2 direct (iterations unused), iterations, erp x 10, max impulse: 0 = Bullet's 100 N s, 1 = 1e9 N s,
//  projection: 0 none, 1 positions, 2 positions and velocities, both in the mass metric
//  (engine/loop_closure.hpp); the counter is the drift one Bullet step leaves, before
//  projection)
BENCHMARK(BM_StewartScenarioStep)
    ->Args({kSI, 10, 2, 1, 0})
    ->Args({kSI, 10, 8, 1, 0})
    ->Args({kSI, 10, 10, 1, 0})
    ->Args({kSI, 5, 8, 1, 0})
    ->Args({kSI, 3, 8, 1, 0})
    ->Args({kSI, 20, 8, 1, 0})
    ->Args({kSI, 10, 8, 0, 0})
    ->Args({kMLCP, 10, 2, 1, 0})
    ->Args({kMLCP, 10, 8, 1, 0})
    ->Args({kSI, 5, 8, 1, 1})
    ->Args({kSI, 10, 8, 1, 2})
    ->Args({kSI, 5, 8, 1, 2})
    ->Args({kMLCP, 10, 8, 1, 2})
    ->Args({kDirect, 1, 8, 1, 0})
    ->Args({kDirect, 1, 8, 1, 2})
    ->Unit(benchmark::kMillisecond);
// The scenario's setting (5 iterations, erp 0.8, positions and velocities) and 10
// iterations, with the projection's algebra before issue 11.
BENCHMARK(BM_StewartScenarioStepBulletRows)
    ->Args({kSI, 5, 8, 1, 2})
    ->Args({kSI, 10, 8, 1, 2})
    ->Unit(benchmark::kMillisecond);
// The scenario's setting (its default rows since the fourth pass), positions only, and 10
// iterations, with the explicit solver rows.
BENCHMARK(BM_StewartScenarioStepExplicitRows)
    ->Args({kSI, 5, 8, 1, 1})
    ->Args({kSI, 5, 8, 1, 2})
    ->Args({kSI, 10, 8, 1, 2})
    ->Args({kMLCP, 10, 8, 1, 2})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
