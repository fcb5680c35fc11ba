#pragma once
// Impulse recovery (paper 002, section 4: "TCAC recovers from the impulse better than
// AC"), measured so that it can fail: each controller's run WITH the impulse is compared
// with ITS OWN run WITHOUT it, from the moment the impulse starts. Before t_on the two runs
// are the same computation (same config, same steps), so the difference
//   d(t) = e_imp(t) - e_noimp(t),   e = q - qd   [m, m, m, rad, rad, rad]
// is what the impulse did, free of the initial convergence that dominates a whole-run IAE.
//
// Measures over the window t_on <= t <= t_end (samples of both runs, matched by index):
//   - max_deviation[i] = max |d_i(t)|, and when; overall = max over the axes (the infinity
//     norm; 1 mm and 1 mrad are the same number in SI units, as in the band below);
//   - iae_deviation[i] = int |d_i| dt (trapezoid, metrics.hpp); overall = sum over the axes
//     [m s + rad s, like the scenario's IAE sum];
//   - recovery_time_s[i] = (earliest time after which |d_i| stays within the band until
//     t_end, linearly interpolated as computeSettlingTime) - t_on; 0 if |d_i| never left the
//     band; null if |d_i| is outside the band at t_end; overall = the latest axis (null if
//     any axis is null).
// Band: RecoveryBand, CHOSEN 1 mm on X, Y, Z and 1 mrad on the angles, the same band as the
// scenario's tight convergence time.
//
// A stopped run has no recovery:
//   - the run WITHOUT the impulse stopped: there is no reference, status kNotMeasured;
//   - the run WITH the impulse stopped (the reference completed): status kStopped, the
//     deviation is measured up to the stop, recovery_time is null (it did not recover).

#include "control/model/serialize.hpp"
#include "control/stewart_controllers.hpp"
#include "scenarios/common/config.hpp"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace fbsim::scenario {

/// The task error of one run at every control step.
struct StewartErrorSeries {
  std::vector<double> t;                   ///< sample times [s], strictly increasing
  std::vector<control::StewartVector6> e;  ///< e = q - qd at t [m, m, m, rad, rad, rad]
  bool completed = true;                   ///< false: the run was stopped (diverged, left the workspace)
  double stopped_at_s = 0.0;               ///< when it was stopped [s] (completed = false)
  std::string stop_reason;                 ///< why (completed = false)
};

/// CHOSEN: "back to the run without the impulse" means within 1 mm (X, Y, Z) and 1 mrad
/// (beta, gamma, delta), the scenario's tight convergence band.
struct RecoveryBand {
  double position_m = 1e-3;  ///< [m]
  double angle_rad = 1e-3;   ///< [rad]
  /// @throws ConfigError naming "<key>.position_m" / "<key>.angle_rad" unless finite and > 0.
  void validate(const std::string& key = "recovery_band") const;
  [[nodiscard]] double forAxis(int axis) const { return axis < 3 ? position_m : angle_rad; }

  /// The config keys, in the order they are written (control/model/serialize.hpp).
  template <class Archive>
  void serialize(Archive& a) {
    a.visit("position_m", position_m, control::spec::inRange(0.0, 1e300, "be finite and > 0 m", true));
    a.visit("angle_rad", angle_rad, control::spec::inRange(0.0, 1e300, "be finite and > 0 rad", true));
  }
};

struct ImpulseRecovery {
  enum class Status {
    kRecovered,           ///< both runs completed, every axis back within the band by t_end
    kNotRecoveredByEnd,   ///< both runs completed, some axis still outside the band at t_end
    kStopped,             ///< the run with the impulse stopped (the reference completed)
    kNotMeasured,         ///< no reference: the run without the impulse stopped, or no sample after t_on
  };
  Status status = Status::kNotMeasured;
  std::string reason;  ///< why, for every status but kRecovered
  double t_on = 0.0;            ///< [s]
  double window_end_s = 0.0;    ///< last sample used [s]
  std::array<double, 6> max_deviation{};       ///< max |d_i| over the window [m or rad]
  std::array<double, 6> t_of_max_deviation{};  ///< [s]
  double max_deviation_overall = 0.0;          ///< max over the axes
  std::array<double, 6> iae_deviation{};       ///< int |d_i| dt over the window [m s or rad s]
  double iae_deviation_overall = 0.0;          ///< sum over the axes
  std::array<std::optional<double>, 6> recovery_time_s{};  ///< after t_on [s]; null: not back in the band
  std::optional<double> recovery_time_overall_s;           ///< latest axis
  /// max_i,t |d_i| over the samples BEFORE t_on: 0 when the two runs are the same
  /// computation up to the impulse (a check of the comparison itself).
  double max_deviation_before_t_on = 0.0;
  RecoveryBand band;

  [[nodiscard]] bool measured() const { return status != Status::kNotMeasured; }
};

const char* toString(ImpulseRecovery::Status status);

/// The measures above from the runs without and with the impulse of ONE controller.
/// @throws std::invalid_argument if a series is empty, t and e differ in length, or the two
///         runs' sample times differ where both have samples (they must share dt).
ImpulseRecovery computeImpulseRecovery(const StewartErrorSeries& without_impulse,
                                       const StewartErrorSeries& with_impulse, double t_on,
                                       const RecoveryBand& band);

/// The record as written to comparison.json (axes named X, Y, Z, beta, gamma, delta).
Json toJson(const ImpulseRecovery& r);

/// Verdict on "TCAC recovers from the impulse better than AC".
struct RecoveryVerdict {
  std::optional<bool> holds;  ///< nullopt: not measured (evidence says why)
  std::string evidence;
  Json details;  ///< per measure: TCAC's and AC's numbers and which is better
};

/// The claim holds when TCAC is better on all three overall measures: a smaller largest
/// deviation, a smaller IAE of the deviation, and it is back within the band sooner (AC
/// not back by t_end counts as later). A controller whose impulse run stopped did not
/// recover: TCAC stopped -> false; AC stopped and TCAC recovered -> true (TCAC stopped or
/// not recovered by t_end -> false). Not measured (nullopt) when either reference is missing.
RecoveryVerdict judgeRecoveryClaim(const ImpulseRecovery& tcac, const ImpulseRecovery& ac);

}  // namespace fbsim::scenario
