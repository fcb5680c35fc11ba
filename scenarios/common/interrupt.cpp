#include "scenarios/common/interrupt.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>

#include <unistd.h>

namespace fbsim::scenario {
namespace {

struct Installed {
  int signal;
  bool active = false;
  struct sigaction previous {};
  char message[256] = {};
  std::size_t length = 0;
};

Installed g_int{SIGINT};
Installed g_term{SIGTERM};
int g_depth = 0;

// Async-signal-safe: one compare-exchange on a lock-free atomic and one write(2).
extern "C" void onInterruptSignal(int sig) {
  const int saved_errno = errno;
  int none = 0;
  detail::interrupt_signal.compare_exchange_strong(none, sig);
  const Installed& which = sig == SIGINT ? g_int : g_term;
  if (which.length > 0) {
    const ssize_t written = ::write(STDERR_FILENO, which.message, which.length);
    (void)written;
  }
  errno = saved_errno;
}

void install(Installed& s, bool announce) {
  struct sigaction current {};
  if (::sigaction(s.signal, nullptr, &current) != 0) return;
  if (current.sa_handler == SIG_IGN) return;  // ignored on purpose by whoever started us
  const int n = std::snprintf(
      s.message, sizeof(s.message), "\n%s: %s received: stopping, the unfinished outputs will be removed%s\n",
      detail::program_name, signalName(s.signal),
      s.signal == SIGINT ? " (Ctrl-C again stops at once, leaving them for the next run to remove)" : "");
  s.length = announce && n > 0 ? std::min(static_cast<std::size_t>(n), sizeof(s.message) - 1) : 0;
  struct sigaction action {};
  action.sa_handler = onInterruptSignal;
  sigemptyset(&action.sa_mask);
  // SA_RESETHAND: the second signal of a kind gets the default action (ends the process).
  // SA_RESTART: system calls in progress (writes of data.csv) resume instead of failing.
  action.sa_flags = SA_RESETHAND | SA_RESTART;
  if (::sigaction(s.signal, &action, &s.previous) == 0) s.active = true;
}

void restore(Installed& s) {
  if (!s.active) return;
  ::sigaction(s.signal, &s.previous, nullptr);
  s.active = false;
}

}  // namespace

InterruptHandlers::InterruptHandlers(bool announce) {
  if (g_depth++ > 0) return;
  install(g_int, announce);
  install(g_term, announce);
}

InterruptHandlers::~InterruptHandlers() {
  if (--g_depth > 0) return;
  restore(g_int);
  restore(g_term);
}

}  // namespace fbsim::scenario
