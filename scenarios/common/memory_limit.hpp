#pragma once
// The memory a scenario run may keep, checked by each scenario's config validation before
// anything runs (docs/reliability.md, "Numeric inputs and robot checks, per scenario").
//
// What grows with the inputs: the time series kept for the metrics (one sample per step,
// for every run the binary keeps until it writes its comparison) and the delay lines (one
// sample per step of delay). Each scenario estimates those bytes from its config, counting
// every stored sample and the temporaries its metrics make, and refuses a config whose
// estimate is above kRunMemoryLimitBytes, with the estimate, the limit and what to change.
// The CSV files are streamed to disk and do not count.

#include "scenarios/common/config.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace fbsim::scenario {

/// CHOSEN: 2 GiB. The default runs need 1.5-6 MB by these estimates (arm2_delay 1.5 MB,
/// arm3_coupled 6.1 MB, stewart 2.6 MB), so the limit leaves three orders of magnitude for
/// longer horizons and finer steps (arm3_coupled: 7e6 steps of its three controllers, ~2 h
/// at dt = 1 ms; stewart: 4e6 steps of its eight runs) while a run stays well below what a
/// laptop holds; a run that would need more is almost always a typo (t_end = 1e5 for 1e1,
/// dt = 1e-9 for 1e-3, a delay of 1e308 s). The estimates are upper bounds: the peak
/// resident memory measured over long runs grows by 0.7-0.9 times the estimate (arm2_delay
/// 15 MB for 21.5 MB estimated over 3e5 extra steps, arm3_coupled 42 for 60, stewart 7.5
/// for 8.3).
inline constexpr double kRunMemoryLimitBytes = 2.0 * 1024.0 * 1024.0 * 1024.0;

/// "1.23 GiB", "456 MiB", "789 kiB", "12 bytes"; "inf bytes" / "nan bytes" spelled out.
inline std::string formatBytes(double bytes) {
  char buf[64];
  if (!std::isfinite(bytes)) {
    std::snprintf(buf, sizeof buf, "%g bytes", bytes);
  } else if (bytes >= 1024.0 * 1024.0 * 1024.0) {
    std::snprintf(buf, sizeof buf, "%.3g GiB", bytes / (1024.0 * 1024.0 * 1024.0));
  } else if (bytes >= 1024.0 * 1024.0) {
    std::snprintf(buf, sizeof buf, "%.3g MiB", bytes / (1024.0 * 1024.0));
  } else if (bytes >= 1024.0) {
    std::snprintf(buf, sizeof buf, "%.3g kiB", bytes / 1024.0);
  } else {
    std::snprintf(buf, sizeof buf, "%.0f bytes", bytes);
  }
  return buf;
}

/// @throws ConfigError("config: <subject>: the run would keep about <estimate> in memory
///   (<breakdown>), above the limit of 2 GiB (...); <remedy>") unless bytes <= limit. A
///   non-finite estimate (a step count beyond double's range) is refused as well.
///   `subject` names the keys with their values, e.g. "'t_end' = 100000 s with 'dt' = 0.001 s".
inline void requireWithinMemoryLimit(double bytes, const std::string& subject, const std::string& breakdown,
                                     const std::string& remedy, double limit = kRunMemoryLimitBytes) {
  if (bytes <= limit) return;  // false for NaN
  throw ConfigError("config: " + subject + ": the run would keep about " + formatBytes(bytes) + " in memory (" +
                    breakdown + "), above the limit of " + formatBytes(limit) +
                    " (kRunMemoryLimitBytes, docs/reliability.md); " + remedy);
}

/// "'key' = value" for requireWithinMemoryLimit's subject (6 significant digits).
inline std::string keyValue(const std::string& key, double value, const char* unit = "s") {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", value);
  return "'" + key + "' = " + buf + (unit[0] != '\0' ? std::string(" ") + unit : std::string());
}

/// Samples a run of `horizon` seconds at step `dt` stores (steps + 1), in double so that
/// it cannot overflow: inf for a ratio beyond double's range.
inline double samplesOf(double horizon, double dt) { return std::round(horizon / dt) + 1.0; }

}  // namespace fbsim::scenario
