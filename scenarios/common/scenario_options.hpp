#pragma once
// The command-line options every scenario binary has, registered in one place:
//   --config FILE      JSON overriding the defaults key by key (keys as in --print-config)
//   --set KEY=VALUE    one key (repeatable), applied after --config
//   --out DIR          the output folder (staged, replaced only if fbsim wrote it)
//   --t-end T          the simulated horizon; every given value goes to the config, whose
//                      validate() refuses 0, -1, -0 and nan like a value from a file
//   --print-config     the resolved config as JSON (fed back as --config it reproduces the run)
//   --plots            figures into <out>/figures (scripts/plot.py)
//   --quiet            no progress line
// and the frame / video options of render_options.hpp. A scenario adds its own options
// (--case, --controller, --run, --gain-set, --strict, ...) next to them.

#include "engine/render/frame_recorder.hpp"
#include "scenarios/common/render_options.hpp"

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

namespace fbsim::scenario {

struct ScenarioOptions {
  std::string config_file;
  std::vector<std::string> settings;
  std::string out_dir;  ///< set to the scenario's default before addScenarioOptions
  std::optional<double> t_end;
  bool print_config = false;
  bool plots = false;
  bool quiet = false;
  engine::RenderOptions render;
};

/// Registers the common options on `app`. `set_example`: a --set example in the scenario's
/// own keys; `t_end_help`: what the horizon is and its default.
inline void addScenarioOptions(CLI::App& app, ScenarioOptions& options, const std::string& set_example,
                               const std::string& t_end_help) {
  app.add_option("--config", options.config_file, "JSON file overriding the defaults key by key (keys as in --print-config)")
      ->check(CLI::ExistingFile);
  app.add_option("--set", options.settings, "override one key (repeatable), e.g. --set " + set_example);
  app.add_option("--out", options.out_dir,
                 "output folder: new, empty, or one fbsim wrote (replaced only when every run succeeds; "
                 "anything else is refused)")
      ->capture_default_str();
  app.add_option("--t-end", options.t_end, t_end_help);
  app.add_flag("--print-config", options.print_config, "print the resolved config as JSON and exit");
  app.add_flag("--plots", options.plots, "draw the figures (scripts/plot.py) into <out>/figures");
  app.add_flag("--quiet", options.quiet, "no progress line");
  addRenderOptions(app, options.render);
}

}  // namespace fbsim::scenario
