// arm3_coupled: the NNAC paper's 3-DOF arm under input and structural coupled
// uncertainties (IEEE Access, section IV) in Bullet, driven by NNAC with coupling-
// uncertainty compensation and by the two baselines (NNAC without CUC, AC without CUC) on
// the same desired signal, uncertainty and disturbance. Defaults: the paper's numbers and
// the documented choices (scenarios/arm3_coupled/arm3_coupled_config.hpp).
// Outputs under --out: <controller>/data.csv, <controller>/summary.json, comparison.json,
// config.json (the resolved config), .fbsim-output.json (the marker); with --plots,
// figures/*.png. The folder is replaced only when every run succeeds. Exit status
// (scenarios/common/cli.hpp): 0, 1 bad input / failure, 2 usage, 4 figures failed
// (results kept), 130 / 143 interrupted.

#include "scenarios/arm3_coupled/arm3_coupled_config.hpp"
#include "scenarios/arm3_coupled/arm3_coupled_run.hpp"
#include "scenarios/common/cli.hpp"
#include "scenarios/common/scenario_options.hpp"
#include "scenarios/common/config.hpp"
#include "scenarios/common/config_archive.hpp"
#include "scenarios/common/output.hpp"
#include "scenarios/common/plots.hpp"

#include "scenarios/common/render_options.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <optional>

int main(int argc, char** argv) {
  using namespace fbsim::scenario;
  return guardedMain("arm3_coupled", [&]() -> int {
    CLI::App app{"3-DOF arm (paper 001): NNAC with CUC vs NNAC without CUC vs AC, in Bullet"};
    ScenarioOptions opt;
    opt.out_dir = "out/arm3_coupled";
    std::string controller;
    addScenarioOptions(app, opt, "controller.eps_v=0.05", "simulated time per controller [s] (default from config: 20)");
    app.add_option("--controller", controller, "run only this controller: nnac_cuc, nnac or ac (default: all three)");
    if (const auto rc = parseCommandLine(app, argc, argv)) return *rc;

    const Arm3CoupledConfig defaults;
    Arm3CoupledConfig config = resolveConfigStruct(defaults, opt.config_file, opt.settings);
    if (opt.t_end) config.simulation.t_end = *opt.t_end;
    if (!controller.empty()) config.evaluation.controllers = {controller};
    config.validate();
    const Json config_json = toConfigJson(config);
    if (opt.print_config) {
      std::cout << config_json.dump(2) << "\n";
      return 0;
    }

    StagedDirectory staging(opt.out_dir, "arm3_coupled");  // refuses an unusable --out before the run
    writeJson(staging.path() / "config.json", config_json);
    std::vector<Arm3RunResult> results;
    for (const std::string& name : config.evaluation.controllers) {
      const auto kind = fbsim::control::parseArm3ControllerKind(name);
      // CHOSEN: the arm moves in the horizontal x-y plane; look down on it from above the side.
      fbsim::engine::Camera camera;
      camera.p_WC = Eigen::Vector3d(2.0, -7.5, 8.5);
      camera.p_WT = Eigen::Vector3d(2.0, 1.0, 0.0);
      camera.fov_y_deg = 55.0;
      auto recorder = makeRunRecorder(opt.render, name, camera);
      results.push_back(runArm3Coupled(config, kind, staging.path() / name, !opt.quiet, recorder.get()));
      if (recorder) recorder->finish();
      std::fprintf(stderr, "%-9s %ld steps in %.2f s wall\n", name.c_str(), results.back().steps,
                   results.back().wall_seconds);
    }
    const Json comparison = compareArm3Runs(config, results);
    writeJson(staging.path() / "comparison.json", comparison);
    const bool figures_ok = !opt.plots || drawFiguresOrWarn("arm3_coupled", "arm3_coupled", staging.path());
    staging.commit();
    std::cout << describeArm3Comparison(comparison) << "outputs in " << staging.destination().string() << "\n";
    if (opt.plots && figures_ok) std::cout << "figures in " << (staging.destination() / "figures").string() << "\n";
    return figures_ok ? kExitSuccess : kExitFiguresFailed;
  });
}
