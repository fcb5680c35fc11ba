// sweep: runs a parameter sweep of one scenario (docs/sweeps.md).
//
//   sweep FILE.json [--out DIR] [--jobs N] [--resume] [--summaries] [--plots] [--quiet]
//         [--progress] [--check]
//   mpirun -n R sweep_mpi FILE.json ...       the same over R ranks (OpenMPI), rank 0 writes
//
// The sweep file names the scenario, a base config and the parameters to vary (keys as for
// --set); every point's config is checked before anything runs. Points run in-process, each
// with its own Bullet world and controller, on N threads (default: the number of cores;
// under MPI default 1 per rank). A point that fails or diverges is a row with its reason.
// Outputs (staged, as every binary's): DIR/results.csv, sweep.json, timing.json,
// points/<i>/.../summary.json (--summaries), figures/ (--plots). Finished points go to a
// journal beside DIR at once; after an interruption (or a kill) `--resume` runs only the
// points that are missing. Exit status as the scenarios (scenarios/common/cli.hpp): 0,
// 1 bad input / failure, 2 usage, 4 figures failed, 130 / 143 interrupted.
#include "scenarios/common/cli.hpp"
#include "scenarios/common/output.hpp"
#include "scenarios/common/plots.hpp"
#include "scenarios/sweep/sweep_runner.hpp"
#include "scenarios/sweep/sweep_spec.hpp"
#ifdef FBSIM_SWEEP_MPI
#include "scenarios/sweep/sweep_mpi.hpp"
#endif

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace sc = fbsim::scenario;
namespace sw = fbsim::scenario::sweep;

namespace {

struct Options {
  std::string file;
  std::string out;
  int jobs = -1;  // -1: default
  bool resume = false;
  bool summaries = false;
  bool plots = false;
  bool quiet = false;
  bool progress = false;
  bool check = false;
};

void addOptions(CLI::App& app, Options& o) {
  app.add_option("sweep", o.file, "the sweep file (JSON): scenario, base config, parameters (docs/sweeps.md)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--out", o.out, "output folder (default: out/sweep_<file name>): new, empty, or one fbsim wrote");
  app.add_option("--jobs,-j", o.jobs, "points run at once on this machine (default: the number of cores; sweep_mpi: 1 per rank)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--resume", o.resume, "continue an interrupted sweep from its journal (only the missing points run)");
  app.add_flag("--summaries", o.summaries, "also write every run's summary.json to <out>/points/<index>/");
  app.add_flag("--plots", o.plots, "draw the figures (scripts/plot_sweep.py) into <out>/figures");
  app.add_flag("--quiet", o.quiet, "no progress line and no report");
  app.add_flag("--progress", o.progress, "show the progress line also when stderr is not a terminal");
  app.add_flag("--check", o.check, "check the sweep file and every point's config, print the point count, run nothing");
}

std::string defaultOut(const std::string& file) {
  std::string stem = std::filesystem::path(file).stem().string();
  return "out/sweep_" + (stem.empty() ? std::string("sweep") : stem);
}

[[maybe_unused]] int defaultJobs() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

/// --plots: scripts/plot_sweep.py into dir/figures; false (and a warning) on failure.
bool drawSweepFigures(const std::filesystem::path& dir) {
  try {
    const std::filesystem::path python = "/usr/bin/python3";
    const std::filesystem::path script = std::filesystem::path(FBSIM_SCRIPTS_DIR) / "plot_sweep.py";
    if (!std::filesystem::exists(python)) throw std::runtime_error(python.string() + " not found (install python3-matplotlib)");
    // --quiet: the figures are drawn in the staging folder; the final one is named after the commit.
    const std::string cmd = "'" + python.string() + "' '" + script.string() + "' '" + dir.string() + "' --quiet";
    const int rc = std::system(cmd.c_str());
    sc::throwIfInterrupted();
    if (rc != 0) throw std::runtime_error("plot script failed (status " + std::to_string(rc) + ")");
    return true;
  } catch (const std::runtime_error& e) {
    std::error_code ec;
    std::filesystem::remove_all(dir / "figures", ec);
    std::fprintf(stderr, "sweep: warning: --plots failed: %s; the results are complete without figures\n", e.what());
    return false;
  }
}

void report(const sw::PreparedSweep& sweep, const sw::SweepJournal& journal, const std::filesystem::path& out,
            const sw::SweepTiming& timing) {
  std::size_t failed = 0, stopped = 0;
  for (const auto& [i, r] : journal.results()) {
    (void)i;
    failed += r.outcome == "failed";
    stopped += r.outcome == "stopped";
  }
  std::printf("sweep: %zu points of %s (%zu run now, %zu resumed): %zu completed, %zu stopped, %zu failed; "
              "%.3g points/s with %d workers; outputs in %s\n",
              sweep.points.size(), sweep.spec.scenario.c_str(), timing.points_run, sweep.points.size() - timing.points_run,
              sweep.points.size() - failed - stopped, stopped, failed,
              timing.wall_seconds > 0 ? static_cast<double>(timing.points_run) / timing.wall_seconds : 0.0,
              timing.workers, out.string().c_str());
}

/// Everything of rank 0 (or the only process) after the sweep was prepared.
/// `remote`: the MPI ranks, or nullptr; `ranks` for timing.json.
int runCoordinator(const Options& o, const sw::PreparedSweep& sweep, sc::StagedDirectory& staged,
                   sw::SweepJournal& journal, int jobs, int ranks, sw::RemoteWorkers* remote,
                   const std::function<void()>& after_points) {
  std::vector<std::int64_t> pending;
  for (const auto& p : sweep.points)
    if (!journal.results().count(p.index)) pending.push_back(p.index);
  if (!o.quiet && journal.resumed() > 0)
    std::fprintf(stderr, "sweep: resuming: %zu of %zu points are done (journal %s)%s, %zu to run\n", journal.resumed(),
                 sweep.points.size(), journal.dir().c_str(),
                 journal.droppedTornLines() ? ", a torn last line was dropped" : "", pending.size());
  sw::SweepProgress progress(sweep.points.size(), journal.results().size(),
                             !o.quiet && (o.progress || isatty(STDERR_FILENO) == 1));
  sw::SweepTiming timing;
  timing.ranks = ranks;
  timing.jobs_per_rank = jobs;
  timing.workers = jobs + (ranks - 1);
  const auto start = std::chrono::steady_clock::now();
  try {
    sw::runPoints(sweep, pending, jobs, o.summaries, [&](sw::PointResult r) { journal.append(std::move(r)); }, remote,
                  &progress);
  } catch (const sc::Interrupted&) {
    progress.finish();
    std::fprintf(stderr, "sweep: stopped: %zu of %zu points are done and kept in the journal %s; run the same command "
                 "with --resume to finish\n", journal.results().size(), sweep.points.size(), journal.dir().c_str());
    throw;
  }
  if (after_points) after_points();
  timing.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  timing.points_run = pending.size();
  sw::writeSweepOutputs(staged.path(), sweep, journal.results(), timing, o.summaries);
  const bool figures_ok = !o.plots || drawSweepFigures(staged.path());
  staged.commit();
  journal.remove();
  if (!o.quiet) {
    report(sweep, journal, staged.destination(), timing);
    if (o.plots && figures_ok) std::printf("sweep: figures in %s\n", (staged.destination() / "figures").string().c_str());
  }
  return figures_ok ? sc::kExitSuccess : sc::kExitFiguresFailed;
}

}  // namespace

#ifndef FBSIM_SWEEP_MPI

int main(int argc, char** argv) {
  return sc::guardedMain("sweep", [&]() -> int {
    CLI::App app{"Parameter sweep of one scenario: every point in-process, on a thread pool (docs/sweeps.md)"};
    Options o;
    addOptions(app, o);
    if (const auto rc = sc::parseCommandLine(app, argc, argv)) return *rc;
    const sw::PreparedSweep sweep = sw::prepareSweep(sw::loadSweepFile(o.file));  // every point checked
    if (o.check) {
      std::printf("sweep: %s: %zu points of %s, every config valid\n", o.file.c_str(), sweep.points.size(),
                  sweep.spec.scenario.c_str());
      return sc::kExitSuccess;
    }
    const int jobs = o.jobs < 0 ? defaultJobs() : o.jobs;
    if (jobs == 0) throw sc::ConfigError("--jobs 0: no worker would run the points (0 is for sweep_mpi's rank 0)");
    const std::string out = o.out.empty() ? defaultOut(o.file) : o.out;
    sc::StagedDirectory staged(out, "sweep");  // refuses an unusable --out, takes the lock
    sw::SweepJournal journal(sw::SweepJournal::pathFor(out), sweep, o.resume);
    return runCoordinator(o, sweep, staged, journal, jobs, 1, nullptr, {});
  });
}

#else

int main(int argc, char** argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (rank > 0) {
    // Workers: the same command line and sweep file (every rank prepares the points the
    // same way), no files written, no messages (rank 0 speaks for all).
    int status = 0;
    const sc::InterruptHandlers handlers(/*announce=*/false);
    std::unique_ptr<sw::PreparedSweep> sweep;
    Options o;
    try {
      CLI::App app;
      addOptions(app, o);
      app.parse(argc, argv);
      sweep = std::make_unique<sw::PreparedSweep>(sw::prepareSweep(sw::loadSweepFile(o.file)));
    } catch (...) {
      sweep.reset();
    }
    int go = 0;
    MPI_Bcast(&go, 1, MPI_INT, 0, MPI_COMM_WORLD);  // rank 0: 1 when its side is ready
    if (go == 1) {
      if (!sweep) {
        std::fprintf(stderr, "sweep_mpi: error: rank %d could not read the sweep that rank 0 read\n", rank);
        MPI_Abort(MPI_COMM_WORLD, 1);
      }
      try {
        if (const int sig = sw::mpi::workerLoop(*sweep, o.summaries)) status = 128 + sig;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "sweep_mpi: error: rank %d: %s\n", rank, e.what());
        MPI_Abort(MPI_COMM_WORLD, 1);
      }
    }
    MPI_Finalize();
    return status;
  }
  bool broadcast = false;  // whether the workers were told (go / no go)
  bool working = false;    // whether points were handed out (a failure then aborts all ranks)
  auto tell = [&](int go) {
    if (!broadcast) {
      MPI_Bcast(&go, 1, MPI_INT, 0, MPI_COMM_WORLD);
      broadcast = true;
    }
  };
  const int rc = sc::guardedMain("sweep_mpi", [&]() -> int {
    CLI::App app{"Parameter sweep of one scenario over MPI ranks (mpirun -n R sweep_mpi FILE); rank 0 writes (docs/sweeps.md)"};
    Options o;
    addOptions(app, o);
    if (const auto prc = sc::parseCommandLine(app, argc, argv)) return *prc;
    const sw::PreparedSweep sweep = sw::prepareSweep(sw::loadSweepFile(o.file));
    if (o.check) {
      std::printf("sweep_mpi: %s: %zu points of %s, every config valid\n", o.file.c_str(), sweep.points.size(),
                  sweep.spec.scenario.c_str());
      return sc::kExitSuccess;
    }
    const int jobs = o.jobs < 0 ? 1 : o.jobs;
    if (jobs == 0 && size == 1) throw sc::ConfigError("--jobs 0 with one rank: no worker would run the points");
    const std::string out = o.out.empty() ? defaultOut(o.file) : o.out;
    sc::StagedDirectory staged(out, "sweep");
    sw::SweepJournal journal(sw::SweepJournal::pathFor(out), sweep, o.resume);
    sw::mpi::MpiRemoteWorkers remote(size, sweep.scenario->metricNames().size());
    tell(1);
    working = true;
    return runCoordinator(o, sweep, staged, journal, jobs, size, &remote, [&] { remote.finish(); });
  });
  tell(0);  // refused before any point: the workers end without work
  if (working && rc != sc::kExitSuccess && rc != sc::kExitFiguresFailed) {
    // Failed or interrupted while ranks may still run points: the outputs are cleaned up
    // (the staging folder is gone, the journal kept), then every rank ends.
    MPI_Abort(MPI_COMM_WORLD, rc);
  }
  MPI_Finalize();
  return rc;
}

#endif
