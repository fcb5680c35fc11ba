// stewart: paper 002's Stewart platform (Zhao et al.) under TCAC (17) and the AC baseline
// (22), simulated in Bullet as a closed chain, for every gain set (default: Table 1's and
// the scaled one, side by side). Defaults: the paper's section 4 and Table 1
// (scenarios/stewart/stewart_config.hpp). Outputs under --out: <set>/<run>/data.csv and
// summary.json; at the top: comparison.json (the paper's claims checked per gain set),
// config.json (the resolved config), timing.json (speed; the only file that is not
// byte-identical between two runs of one config), .fbsim-output.json (the marker).
// Exit status (scenarios/common/cli.hpp): 0, 1 bad input / failure, 2 usage, 3 --strict
// stop, 4 figures failed (results kept), 130 / 143 interrupted.

#include "scenarios/common/cli.hpp"
#include "scenarios/common/scenario_options.hpp"
#include "scenarios/common/config.hpp"
#include "scenarios/common/output.hpp"
#include "scenarios/common/plots.hpp"
#include "scenarios/common/render_options.hpp"
#include "scenarios/stewart/stewart_run.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <optional>

int main(int argc, char** argv) {
  using namespace fbsim::scenario;
  return guardedMain("stewart", [&]() -> int {
    CLI::App app{"Stewart platform (paper 002): TCAC vs AC in Bullet, closed kinematic chain"};
    ScenarioOptions opt;
    opt.out_dir = "out/stewart";
    std::vector<std::string> runs, gain_sets;
    bool keep_failed = false, strict = false;
    addScenarioOptions(app, opt, "erp=0.5 --set tcac.alpha=0.7 --set gain_set_overrides.scaled.tcac.L_D=2e4",
                       "simulated time per run [s] (default from config: 5)");
    app.add_option("--run", runs, "runs to make in every gain set: tcac, ac, tcac_impulse, ac_impulse (default: all)");
    app.add_option("--gain-set", gain_sets,
                   "gain sets to run, names from gain_set_overrides (default: table1 scaled)");
    app.add_flag("--strict", strict, "exit with status 3 when a run was stopped (diverged, left the workspace)");
    app.add_flag("--keep-failed", keep_failed, "if a run fails, keep what it wrote in <out>.failed for diagnosis");
    if (const auto rc = parseCommandLine(app, argc, argv)) return *rc;

    Json config_json = resolveStewartConfig(opt.config_file, opt.settings);
    if (opt.t_end) config_json["t_end"] = *opt.t_end;
    if (!runs.empty()) config_json["runs"] = runs;
    if (!gain_sets.empty()) config_json["gain_sets"] = gain_sets;
    const StewartScenarioConfig config = stewartConfigFromJson(config_json);
    if (opt.print_config) {
      std::cout << toJson(config).dump(2) << "\n";
      return 0;
    }

    StagedDirectory staging(opt.out_dir, "stewart");  // refuses an unusable --out before the run
    staging.keepOnFailure(keep_failed);
    const auto result = runStewartScenario(
        config, staging.path(),
        [&](const std::string& run) {
          // Frames per run in <frames>/<set>_<run> (one folder level, like the video name).
          std::string flat = run;
          std::replace(flat.begin(), flat.end(), '/', '_');
          return makeRunRecorder(opt.render, flat, config.camera);
        },
        !opt.quiet);
    std::fputs(formatStewartReport(result).c_str(), stdout);
    int stopped_runs = 0;
    for (const auto& r : result.runs) {
      if (!r.series.completed) ++stopped_runs;
      const Json& cond = r.summary["condition_number_J_L"];
      if (cond["near_singularity"].get<bool>())
        std::printf("warning: %s passed near a singularity of J_L (cond up to %.3g at t = %.3f s)\n", r.name.c_str(),
                    cond["max"].get<double>(), cond["t_of_max_s"].get<double>());
    }
    for (const auto& [name, t] : result.timing.items())
      std::printf("%-20s %ld steps, %.0f steps/s (timing.json)\n", name.c_str(), t["steps"].get<long>(),
                  t["steps_per_second"].get<double>());
    const bool figures_ok = !opt.plots || drawFiguresOrWarn("stewart", "stewart", staging.path());
    staging.commit();
    std::printf("outputs in %s\n", staging.destination().c_str());
    std::fflush(stdout);
    int status = kExitSuccess;
    if (stopped_runs > 0) {
      // A stopped run is a result of the experiment (the outputs hold it), not a failure
      // of the program; --strict turns it into an exit status for scripts.
      std::fprintf(stderr, "stewart: warning: %d run(s) diverged or left the valid range; their data up to the stop "
                   "and the reason are in the outputs (summary.json: outcome, stop_reason)\n", stopped_runs);
      if (strict) status = kExitStrictStop;
    }
    if (!figures_ok && status == kExitSuccess) status = kExitFiguresFailed;  // --strict's 3 comes first
    return status;
  });
}
