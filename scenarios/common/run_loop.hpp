#pragma once
// The one lockstep run loop of the scenarios: one plant (a Bullet world with a joint-space
// arm or the closed-chain platform), one controller (control/controller.hpp), one step
// order for every robot. Step k, t_k:
//
//   t = run.time(k)
//   keep_going = run.measure(k, t)          read the plant, sample k's checks and metrics;
//                                           false: the run stops here (the run says why)
//   frames: run.appendVisuals(scene) -> FrameRecorder::maybeCapture(t, scene)
//   k == steps: run.finish(k, t), end       the last sample has no control step
//   out = controller.computeOutput(run.input(k, t))
//                                           a controller exception goes to
//                                           run.controllerFailed(e, t): false rethrows it,
//                                           true ends the run as stopped
//   keep_going = run.act(k, t, out)         command (+ disturbance), plant step (and loop
//                                           closure), sample k's record (CSV row, metrics)
//   controller.advance(dt)                  the controller's state to t_k + dt (also when
//                                           act() reports a stop after the plant step)
//   run.advance(k, t)                       the scenario's own integrators (reference
//                                           filters, uncertainty states) to t_k + dt
//   progress, SIGINT / SIGTERM (throwIfInterrupted)
//
// The run object `R` is each scenario's: it owns (or refers to) its plant, its recorder
// (CSV columns, running metrics) and its stop rules; the loop owns the order. What a run
// keeps is summarised afterwards by the scenario's pure summarize() functions.

#include "control/controller.hpp"
#include "engine/geometry.hpp"
#include "engine/render/frame_recorder.hpp"
#include "scenarios/common/interrupt.hpp"
#include "scenarios/common/progress.hpp"

#include <concepts>
#include <cstdint>
#include <exception>
#include <vector>

namespace fbsim::scenario {

/// A scenario's side of the loop for controller C (see the top of this file).
template <class R, class C>
concept LockstepRun = control::Controller<C> &&
    requires(R& run, std::int64_t k, double t, const typename C::Output& out, const std::exception& e,
             std::vector<engine::PlacedGeometry>& scene) {
      { run.time(k) } -> std::convertible_to<double>;
      { run.measure(k, t) } -> std::same_as<bool>;
      { run.appendVisuals(scene) };
      { run.finish(k, t) };
      { run.input(k, t) } -> std::convertible_to<typename C::Input>;
      { run.controllerFailed(e, t) } -> std::same_as<bool>;
      { run.act(k, t, out) } -> std::same_as<bool>;
      { run.advance(k, t) };
    };

struct RunLoopOptions {
  std::int64_t steps = 0;                   ///< control steps to the horizon (samples: steps + 1)
  double dt = 0.0;                          ///< [s] the lockstep period of plant and controller
  engine::FrameRecorder* frames = nullptr;  ///< --frames, or nullptr
  Progress* progress = nullptr;             ///< a terminal progress line, or nullptr
};

/// Runs the loop; returns k of the last sample taken (steps when the horizon was reached).
/// Exceptions of the run's hooks (and of the controller, unless controllerFailed takes
/// them) propagate; so does Interrupted.
template <class C, class R>
  requires LockstepRun<R, C>
std::int64_t runLockstep(C& controller, R& run, const RunLoopOptions& options) {
  std::vector<engine::PlacedGeometry> scene;
  std::int64_t k = 0;
  for (;; ++k) {
    const double t = run.time(k);
    if (!run.measure(k, t)) break;
    if (options.frames) {
      scene.clear();
      run.appendVisuals(scene);
      options.frames->maybeCapture(t, scene);
    }
    if (k == options.steps) {
      run.finish(k, t);
      break;
    }
    const typename C::Output* out = nullptr;
    try {
      out = &controller.computeOutput(run.input(k, t));
    } catch (const std::exception& e) {
      if (!run.controllerFailed(e, t)) throw;
      break;
    }
    const bool keep_going = run.act(k, t, *out);
    controller.advance(options.dt);
    if (!keep_going) break;
    run.advance(k, t);
    if (options.progress) options.progress->update(run.time(k + 1), static_cast<long>(k + 1));
    throwIfInterrupted();  // SIGINT / SIGTERM: stop at this step (scenarios/common/interrupt.hpp)
  }
  if (options.progress) options.progress->finish();
  return k;
}

}  // namespace fbsim::scenario
