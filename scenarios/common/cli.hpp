#pragma once
// Common shape of a binary's main(): parse the command line (parseCommandLine), run the
// body under guardedMain, which turns every exception into "<binary>: error: <message>"
// on stderr and exit status 1, and a stop by SIGINT / SIGTERM into 130 / 143.
//
// Exit status, the same in every binary (README.md, docs/reliability.md):
//   0    everything ran and the outputs are complete (--help too)
//   1    bad input or a failure, with a message naming the input; nothing written
//   2    command-line usage error (unknown option, missing or malformed value), from CLI11
//   3    stewart --strict: a run was stopped (diverged, left the workspace); outputs kept
//   4    --plots: the results are complete and committed, the figures failed
//   130  interrupted by SIGINT (128 + 2), 143 by SIGTERM (128 + 15); nothing written
//
// Header-only except drawFiguresOrWarn (cli.cpp, library fbsim_scenario), so a binary
// that does not link fbsim_scenario (stewart_jacobian) can use the rest.

#include "scenarios/common/interrupt.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

namespace fbsim::scenario {

inline constexpr int kExitSuccess = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitStrictStop = 3;
inline constexpr int kExitFiguresFailed = 4;

/// Parses the command line. std::nullopt: go on; otherwise the exit status to return at
/// once: 0 after --help (printed), 2 after a usage error (CLI11's message printed; CLI11's
/// own codes 101-120 are all mapped to 2).
inline std::optional<int> parseCommandLine(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitSuccess : kExitUsage;
  }
  return std::nullopt;
}

/// Runs `body` and returns its exit status; an exception becomes "<binary>: error: ..."
/// and 1, Interrupted (or any failure after SIGINT / SIGTERM) 128 + signal.
inline int guardedMain(const char* binary, const std::function<int()>& body) {
  setProgramName(binary);
  int rc = kExitFailure;
  try {
    rc = body();
  } catch (const Interrupted& e) {
    std::fprintf(stderr, "%s: interrupted by %s: the unfinished outputs were removed, the output folder is as it was\n",
                 binary, signalName(e.signal()));
    return e.exitStatus();
  } catch (const std::exception& e) {
    if (const int sig = interruptSignal()) {
      // A write cut short by the signal, say: the signal is the cause, not the input.
      std::fprintf(stderr, "%s: interrupted by %s (%s): the unfinished outputs were removed\n", binary,
                   signalName(sig), e.what());
      return 128 + sig;
    }
    std::fprintf(stderr, "%s: error: %s\n", binary, e.what());
    return kExitFailure;
  } catch (...) {
    std::fprintf(stderr, "%s: error: unknown exception\n", binary);
    return kExitFailure;
  }
  if (const int sig = interruptSignal()) {
    std::fprintf(stderr, "%s: interrupted by %s after the outputs were complete (they are kept)\n", binary,
                 signalName(sig));
    return 128 + sig;
  }
  return rc;
}

/// --plots: draws `scenario`'s figures (scripts/plot.py) into dir/figures. On failure
/// prints "<binary>: warning: --plots failed: ..." to stderr, removes the incomplete
/// dir/figures and returns false (the caller commits the results and exits with 4).
/// Interrupted passes through.
bool drawFiguresOrWarn(const char* binary, const std::string& scenario, const std::filesystem::path& dir);

}  // namespace fbsim::scenario
