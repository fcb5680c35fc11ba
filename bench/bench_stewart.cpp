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

#include <memory>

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

// One scenario run: the world, the platform and TCAC, built at q(0) (ScenarioRun) and
// stepped (ScenarioRun::runSteps, returning the largest loop error a Bullet step left).
class ScenarioRun {
 public:
  ScenarioRun(const control::StewartGeometry& g, const Setting& s)
      : g_(g), s_(s), world_(worldConfig(s)), model_(g, world_, modelOptions(s)), ctrl_(tcacParams()) {
    qd_ << 0.3, 0.2, 0.6, 0.2, 0.5, 1.0;
    q_prev_ = modelOptions(s).q_initial;
  }

  [[gnu::noinline]] double runSteps(int steps) {  // (not inlined: callgrind can toggle on it)
    double loop = 0.0;
    for (int k = 0; k < steps; ++k) {
      const auto st = model_.measureTask(&q_prev_);
      q_prev_ = st.q;
      control::computeStewartLegJacobian(g_, st.q, kin_);
      const auto Y = control::computeStewartGravityRegressor(g_, st.q, kin_, 9.81);
      const auto& out = ctrl_.computeOutput({world_.time(), st.q, st.qdot, qd_, kin_.J_L_q, Y});
      model_.addLegForces(out.tau);
      world_.step();
      ctrl_.advance(world_.config().dt);
      loop = std::max(loop, model_.projectLoops(s_.projection).position_error_before);
    }
    return loop;
  }

 private:
  static engine::WorldConfig worldConfig(const Setting& s) {
    engine::WorldConfig wc;
    wc.solver = s.solver;
    wc.solver_iterations = s.iterations;
    wc.erp = s.erp;
    wc.max_applied_impulse = s.max_impulse;
    return wc;
  }
  static engine::StewartModelOptions modelOptions(const Setting& s) {
    engine::StewartModelOptions mo;
    mo.q_initial << 0.6, 0.4, 1.2, 0.4, 1.0, 2.0;
    mo.enforce_leg_limits = false;
    mo.loop_algebra = s.algebra;
    mo.solver_rows = s.rows;
    return mo;
  }
  static control::TcacParams tcacParams() {
    control::TcacParams p;
    p.L_P1.setConstant(1e5);
    p.L_P2.setConstant(1e5);
    return p;
  }

  const control::StewartGeometry& g_;
  Setting s_;
  engine::World world_;
  engine::StewartModel model_;
  control::StewartAdaptiveController ctrl_;
  StewartVector6 qd_;
  StewartVector6 q_prev_;
  control::StewartKinematicsData kin_;
};

double runOnce(const control::StewartGeometry& g, const Setting& s, int steps) {
  ScenarioRun run(g, s);
  return run.runSteps(steps);
}

// The setting a benchmark's arguments name (the list above BENCHMARK(BM_StewartScenarioStep)).
Setting settingOf(const benchmark::State& state, engine::LoopAlgebra algebra, engine::SolverRowAlgebra rows) {
  return Setting{static_cast<engine::ConstraintSolverType>(state.range(0)), static_cast<int>(state.range(1)),
                 static_cast<double>(state.range(2)) / 10.0, static_cast<double>(state.range(3) == 0 ? 100.0 : 1e9),
                 static_cast<engine::LoopProjection>(state.range(4)), algebra, rows};
}

void runScenarioStep(benchmark::State& state, engine::LoopAlgebra algebra,
                     engine::SolverRowAlgebra rows = engine::SolverRowAlgebra::kBullet) {
  const auto g = control::loadStewartGeometry(control::stewartPresetPath(FBSIM_ASSETS_DIR, "mathworks"));
  const Setting s = settingOf(state, algebra, rows);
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
// The same steps with the world's construction outside the timing (BM_StewartScenarioStep
// times building the world and the platform too, 3-4 % of its time): the step's rate.
void BM_StewartScenarioStepOnly(benchmark::State& state) {
  const auto g = control::loadStewartGeometry(control::stewartPresetPath(FBSIM_ASSETS_DIR, "mathworks"));
  const Setting s = settingOf(state, engine::LoopAlgebra::kExplicit, engine::SolverRowAlgebra::kExplicit);  // (the scenario's rows)
  constexpr int kSteps = 500;
  double loop = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    auto run = std::make_unique<ScenarioRun>(g, s);
    state.ResumeTiming();
    loop = std::max(loop, run->runSteps(kSteps));
    state.PauseTiming();
    run.reset();
    state.ResumeTiming();
  }
  state.SetItemsProcessed(state.iterations() * kSteps);
  state.counters["loop_error_max"] = loop;
  state.SetLabel(engine::toString(s.solver) + " projection=" + engine::toString(s.projection) + " (construction not timed)");
}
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
    ->Args({kDirect, 1, 8, 1, 1})
    ->Args({kDirect, 1, 8, 1, 2})
    ->Unit(benchmark::kMillisecond);
// The default (direct) and Bullet's sequential impulses, positions (the row) and
// positions and velocities (the scenario's projection); max impulse 1e9.
BENCHMARK(BM_StewartScenarioStepOnly)
    ->Args({kDirect, 1, 8, 1, 1})
    ->Args({kDirect, 1, 8, 1, 2})
    ->Args({kSI, 5, 8, 1, 2})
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
