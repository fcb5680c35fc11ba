#pragma once
// SIGINT / SIGTERM during a run: the handler only records the signal (and writes one line
// to stderr with write(2)); the run stops at its next poll, by the exception Interrupted,
// and the staged output folder is removed by StagedDirectory's destructor while the stack
// unwinds. Polls: every CsvWriter::row, writeJson and StagedDirectory::commit
// (scenarios/common/output.hpp), and throwIfInterrupted() wherever a loop wants one.
// A second signal of the same kind ends the process at once (SA_RESETHAND): what it
// leaves behind is a marked staging folder, which the next run on the same --out removes.
//
// The state is header-inline, so a binary that only uses guardedMain (cli.hpp) needs no
// library; installing the handlers (InterruptHandlers, in interrupt.cpp) does.

#include <atomic>
#include <csignal>

namespace fbsim::scenario {

/// Thrown when a run is stopped by SIGINT or SIGTERM. Deliberately not a std::exception:
/// a `catch (const std::exception&)` in a run loop (which turns errors into a "stopped
/// run" result) must not swallow it.
class Interrupted {
 public:
  explicit Interrupted(int signal) : signal_(signal) {}
  [[nodiscard]] int signal() const { return signal_; }
  /// 128 + signal: 130 for SIGINT, 143 for SIGTERM.
  [[nodiscard]] int exitStatus() const { return 128 + signal_; }

 private:
  int signal_;
};

namespace detail {
static_assert(std::atomic<int>::is_always_lock_free, "the signal flag must be lock-free (async-signal-safe)");
inline std::atomic<int> interrupt_signal{0};
inline const char* program_name = "fbsim";
}  // namespace detail

/// The signal (SIGINT, SIGTERM) received while the handlers were installed, or 0.
inline int interruptSignal() noexcept { return detail::interrupt_signal.load(std::memory_order_relaxed); }
/// True once SIGINT or SIGTERM arrived: a run loop may poll this and stop early.
inline bool interruptRequested() noexcept { return interruptSignal() != 0; }
/// @throws Interrupted when SIGINT or SIGTERM arrived.
inline void throwIfInterrupted() {
  if (const int sig = interruptSignal()) throw Interrupted(sig);
}
/// "SIGINT", "SIGTERM", else "a signal" (static storage).
inline const char* signalName(int sig) {
  if (sig == SIGINT) return "SIGINT";
  if (sig == SIGTERM) return "SIGTERM";
  return "a signal";
}
/// The name the handler's message starts with (guardedMain sets it).
inline void setProgramName(const char* name) { detail::program_name = name; }
/// Records `sig` as if this process had received it: a signal that reached another
/// process of the same run (an MPI rank), so that this one stops the same way.
inline void noteInterrupt(int sig) noexcept {
  int none = 0;
  detail::interrupt_signal.compare_exchange_strong(none, sig);
}
/// Forgets a received signal (tests only).
inline void resetInterrupt() noexcept { detail::interrupt_signal.store(0); }

/// While at least one InterruptHandlers object lives, SIGINT and SIGTERM are recorded
/// instead of ending the process; the previous dispositions come back when the last one
/// goes. A signal that was ignored when the first one was made (a background job of a
/// shell without job control, nohup) stays ignored. Not thread-safe (main thread only).
/// `announce` false: no line on stderr (an MPI rank > 0, for which rank 0 speaks); the
/// first object made decides.
class InterruptHandlers {
 public:
  explicit InterruptHandlers(bool announce = true);
  ~InterruptHandlers();
  InterruptHandlers(const InterruptHandlers&) = delete;
  InterruptHandlers& operator=(const InterruptHandlers&) = delete;
};

}  // namespace fbsim::scenario
