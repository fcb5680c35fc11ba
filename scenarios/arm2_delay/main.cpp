// arm2_delay: the two-link arm with input delay under the energy-based adaptive L2
// disturbance-attenuation controller of Ren, Sun & Fu (2014), section 5, against the Bullet
// arm with a payload the controller does not know.
//
//   arm2_delay [--config FILE.json] [--set KEY=VALUE ...] [--t-end T] [--case NAME]
//              [--out DIR] [--print-config] [--plots] [--quiet] (scenarios/common/scenario_options.hpp)
//
// Outputs (staged: nothing is left half-written; a failed run keeps the previous outputs):
//   DIR/<case>/data.csv       t, q, q0, q', tau, u, thetahat, theta, w, z, H, V every output.csv_every steps
//   DIR/<case>/summary.json   final error, settling time, max |tau|, thetahat vs m_p, L2 ratio, (4.11)
//   DIR/summary.json          the paper's claims over the runs
//   DIR/config.json           the resolved configuration
//   DIR/.fbsim-output.json    the marker: fbsim wrote this folder (docs/reliability.md)
// Exit status (scenarios/common/cli.hpp): 0, 1 bad input / failure, 2 usage, 4 figures
// failed (results kept), 130 / 143 interrupted.
// The step rate (simulated steps per wall second, physics + controller + metrics) goes to
// stdout only, so two runs of one config write byte-identical files.
#include "scenarios/arm2_delay/arm2_delay_config.hpp"
#include "scenarios/arm2_delay/arm2_delay_run.hpp"
#include "scenarios/common/cli.hpp"
#include "scenarios/common/scenario_options.hpp"
#include "scenarios/common/config.hpp"
#include "scenarios/common/config_archive.hpp"
#include "scenarios/common/output.hpp"
#include "scenarios/common/plots.hpp"

#include "scenarios/common/render_options.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

namespace arm2 = fbsim::scenario::arm2;
namespace sc = fbsim::scenario;

int main(int argc, char** argv) {
  return sc::guardedMain("arm2_delay", [&]() -> int {
    CLI::App app{
        "Two-link arm with input delay under the energy-based adaptive L2-disturbance-attenuation controller "
        "(Ren, Sun & Fu 2014, section 5), simulated with Bullet. Defaults are the paper's numbers; see "
        "docs/arm2_delay.md."};
    sc::ScenarioOptions opt;
    opt.out_dir = "out/arm2_delay";
    std::string case_name;
    sc::addScenarioOptions(app, opt, "controller.law=pre_feedback", "simulated horizon per case [s] (default from config: 20)");
    app.add_option("--case", case_name, "run only the case with this name (default: all)");
    if (const auto rc = sc::parseCommandLine(app, argc, argv)) return *rc;

    const arm2::Arm2DelayConfig defaults;
    arm2::Arm2DelayConfig cfg = sc::resolveConfigStruct(defaults, opt.config_file, opt.settings);
    if (opt.t_end) cfg.t_end = *opt.t_end;
    if (!case_name.empty()) {
      std::vector<arm2::CaseConfig> picked;
      std::string names;
      for (const auto& c : cfg.cases) {
        names += (names.empty() ? "" : ", ") + c.name;
        if (c.name == case_name) picked.push_back(c);
      }
      if (picked.empty()) throw sc::ConfigError("--case: no case named '" + case_name + "' (cases: " + names + ")");
      cfg.cases = picked;
    }
    arm2::validateArm2DelayConfig(cfg);
    const sc::Json resolved(cfg);
    if (opt.print_config) {
      std::cout << resolved.dump(2) << '\n';
      return 0;
    }

    sc::StagedDirectory staged(opt.out_dir, "arm2_delay");  // refuses an unusable --out before the run
    std::vector<arm2::Arm2CaseResult> results;
    for (const auto& c : cfg.cases) {
      // CHOSEN: the arm moves in the x-z plane; look at it along +y from 5.5 m.
      fbsim::engine::Camera camera;
      camera.p_WC = Eigen::Vector3d(0.3, -5.5, 0.4);
      camera.p_WT = Eigen::Vector3d(0.3, 0.0, 0.3);
      camera.fov_y_deg = 40.0;
      auto recorder = sc::makeRunRecorder(opt.render, c.name, camera);
      results.push_back(arm2::runArm2Case(cfg, c, staged.path() / c.name, /*progress=*/!opt.quiet, recorder.get()));
      if (recorder) recorder->finish();
      const arm2::Arm2CaseResult& r = results.back();
      const sc::Json& s = r.summary;
      std::printf("%s: h = %g s, final |q - q0| = %.3g rad, settling %s s, thetahat %.4g kg (true %g), L2 ratio %s "
                  "(gamma %g), (4.11) integrated %s, sharp %s (max residual %.3g); %lld steps in %.3f s wall = %.0f steps/s (%.0f steps per CPU second)\n",
                  c.name.c_str(), c.delay, s["final_position_error_rad"]["max_abs"].get<double>(),
                  s["settling_time_s"]["value"].dump().c_str(), s["thetahat_kg"]["final"].get<double>(),
                  cfg.plant.payload_mass, s["l2_gain"]["ratio_sqrt_int_z2_over_int_w2"].dump().c_str(),
                  cfg.controller.gamma, r.max_weak_residual <= 0.0 ? "holds" : "VIOLATED",
                  r.max_sharp_residual <= 0.0 ? "holds" : "violated", r.max_sharp_residual,
                  static_cast<long long>(r.steps), r.loop_seconds, static_cast<double>(r.steps) / r.loop_seconds,
                  static_cast<double>(r.steps) / std::max(r.loop_cpu_seconds, 1e-9));
    }
    sc::writeJson(staged.path() / "summary.json", arm2::evaluateArm2Claims(cfg, cfg.cases, results));
    sc::writeJson(staged.path() / "config.json", resolved);
    const bool figures_ok = !opt.plots || sc::drawFiguresOrWarn("arm2_delay", "arm2_delay", staged.path());
    staged.commit();
    std::printf("arm2_delay: outputs in %s\n", staged.destination().string().c_str());
    return figures_ok ? sc::kExitSuccess : sc::kExitFiguresFailed;
  });
}
