// Speed of the arm3_coupled scenario (paper 001): simulated steps per wall second of the
// scenario's loop for each controller, against the bare Bullet step of the same arm.
//
//   build/bench/bench_arm3
//   build/bench/bench_arm3 --benchmark_filter='Scenario|Bare'
//
// - Scenario/<controller>: runArm3Coupled's lockstep loop (Bullet step through
//   JointLockstep, the coupled uncertainty chi and eta of (54), the disturbance, the
//   pre-filter, the controller, the run's records), 2 s of the default config, no files.
//   Manual time = the loop only (URDF parse and world construction outside);
//   items_per_second = steps per second.
// - BareBulletStep: addJointEfforts + World::step of the same URDF arm in the same world
//   configuration, constant efforts, nothing else: the floor under the scenario's loop.

#include "engine/multibody.hpp"
#include "engine/urdf_model.hpp"
#include "engine/world.hpp"
#include "scenarios/arm3_coupled/arm3_coupled_config.hpp"
#include "scenarios/arm3_coupled/arm3_coupled_run.hpp"

#include <benchmark/benchmark.h>

#include <filesystem>

namespace {

using namespace fbsim;

void BM_Arm3Scenario(benchmark::State& state, control::Arm3ControllerKind kind) {
  scenario::Arm3CoupledConfig config;
  config.simulation.t_end = 2.0;
  std::int64_t steps = 0;
  for (auto _ : state) {
    const scenario::Arm3RunResult r = scenario::runArm3Coupled(config, kind, std::nullopt);
    state.SetIterationTime(r.loop_seconds);
    steps += r.steps;
    benchmark::DoNotOptimize(r.e1.data());
  }
  state.SetItemsProcessed(steps);
}
BENCHMARK_CAPTURE(BM_Arm3Scenario, nnac_cuc, control::Arm3ControllerKind::kNnacCuc)
    ->UseManualTime()->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK_CAPTURE(BM_Arm3Scenario, nnac, control::Arm3ControllerKind::kNnacNoCuc)
    ->UseManualTime()->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK_CAPTURE(BM_Arm3Scenario, ac, control::Arm3ControllerKind::kAdaptive)
    ->UseManualTime()->Unit(benchmark::kMillisecond)->MinTime(1.0);

void BM_Arm3BareBulletStep(benchmark::State& state) {
  const scenario::Arm3CoupledConfig config;
  engine::WorldConfig wc;
  wc.dt = config.simulation.dt;
  wc.gravity = config.simulation.gravity;
  engine::World world(wc);
  const engine::UrdfModel urdf =
      engine::parseUrdfFile(std::filesystem::path(FBSIM_ASSETS_DIR) / config.simulation.urdf);
  engine::MultiBody body = engine::buildMultiBody(urdf, world);
  world.setStepKinematicsOnDemand(true);  // as the scenario's world
  body.setState(config.initial.q, config.initial.qd);
  const Eigen::VectorXd tau = Eigen::VectorXd::Constant(3, 1.0);
  for (auto _ : state) {
    body.addJointEfforts(tau);
    world.step();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Arm3BareBulletStep)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
