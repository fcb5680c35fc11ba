#include "scenarios/stewart/stewart_recovery.hpp"

#include "scenarios/common/metrics.hpp"
#include "scenarios/common/output.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fbsim::scenario {
namespace {

const char* const kAxes[6] = {"X", "Y", "Z", "beta", "gamma", "delta"};

// Sample times accumulate dt, so "at t_on" and "the same time in both runs" are tested with
// a tolerance [s] far below any step a run would use (1 ms by default); the window starts
// at the first sample at t_on, the sample of the first step the impulse acts in.
constexpr double kTimeTolerance = 1e-9;

void checkSeries(const StewartErrorSeries& s, const char* name) {
  if (s.t.empty()) throw std::invalid_argument(std::string("computeImpulseRecovery: ") + name + " has no samples");
  if (s.t.size() != s.e.size())
    throw std::invalid_argument(std::string("computeImpulseRecovery: ") + name + " has " + std::to_string(s.t.size()) +
                                " times but " + std::to_string(s.e.size()) + " errors");
}

std::string stoppedText(const StewartErrorSeries& s) {
  std::ostringstream os;
  os << "stopped at t = " << s.stopped_at_s << " s (" << s.stop_reason << ")";
  return os.str();
}

Json optionalNumber(const std::optional<double>& v) { return v ? Json(roundForOutput(*v)) : Json(nullptr); }

std::string numberText(double v) {
  std::ostringstream os;
  os.precision(4);
  os << v;
  return os.str();
}

}  // namespace

void RecoveryBand::validate(const std::string& key) const {
  require(std::isfinite(position_m) && position_m > 0.0, key + ".position_m", "be finite and > 0 m", position_m);
  require(std::isfinite(angle_rad) && angle_rad > 0.0, key + ".angle_rad", "be finite and > 0 rad", angle_rad);
}

const char* toString(ImpulseRecovery::Status status) {
  switch (status) {
    case ImpulseRecovery::Status::kRecovered: return "recovered";
    case ImpulseRecovery::Status::kNotRecoveredByEnd: return "not recovered by t_end";
    case ImpulseRecovery::Status::kStopped: return "stopped (no recovery)";
    case ImpulseRecovery::Status::kNotMeasured: return "not measured";
  }
  return "?";
}

ImpulseRecovery computeImpulseRecovery(const StewartErrorSeries& without_impulse,
                                       const StewartErrorSeries& with_impulse, double t_on,
                                       const RecoveryBand& band) {
  checkSeries(without_impulse, "the run without the impulse");
  checkSeries(with_impulse, "the run with the impulse");
  ImpulseRecovery r;
  r.t_on = t_on;
  r.band = band;
  const std::size_t n = std::min(without_impulse.t.size(), with_impulse.t.size());
  for (std::size_t k = 0; k < n; ++k) {
    if (std::abs(without_impulse.t[k] - with_impulse.t[k]) > kTimeTolerance)
      throw std::invalid_argument("computeImpulseRecovery: the runs' sample times differ at sample " +
                                  std::to_string(k) + " (" + std::to_string(without_impulse.t[k]) + " s vs " +
                                  std::to_string(with_impulse.t[k]) + " s): they must share dt");
  }
  if (!without_impulse.completed) {
    r.status = ImpulseRecovery::Status::kNotMeasured;
    r.reason = "the run without the impulse " + stoppedText(without_impulse) + ": no reference to recover to";
    return r;
  }
  // Samples before t_on: the two runs must agree (the same computation up to the impulse).
  std::size_t first = 0;
  while (first < n && with_impulse.t[first] < t_on - kTimeTolerance) {
    r.max_deviation_before_t_on =
        std::max(r.max_deviation_before_t_on,
                 (with_impulse.e[first] - without_impulse.e[first]).cwiseAbs().maxCoeff());
    ++first;
  }
  if (first >= n) {
    r.status = ImpulseRecovery::Status::kNotMeasured;
    r.reason = with_impulse.completed ? "no sample at or after t_on = " + numberText(t_on) + " s"
                                      : "the run with the impulse " + stoppedText(with_impulse) + " before t_on";
    return r;
  }
  // The window t_on <= t <= the last sample both runs have.
  std::vector<double> tw(with_impulse.t.begin() + static_cast<std::ptrdiff_t>(first),
                         with_impulse.t.begin() + static_cast<std::ptrdiff_t>(n));
  Eigen::MatrixXd D(static_cast<Eigen::Index>(tw.size()), 6);
  for (std::size_t k = first; k < n; ++k)
    D.row(static_cast<Eigen::Index>(k - first)) = (with_impulse.e[k] - without_impulse.e[k]).transpose();
  r.window_end_s = tw.back();
  const Eigen::MatrixXd A = D.cwiseAbs();
  for (int a = 0; a < 6; ++a) {
    Eigen::Index arg = 0;
    r.max_deviation[static_cast<std::size_t>(a)] = A.col(a).maxCoeff(&arg);
    r.t_of_max_deviation[static_cast<std::size_t>(a)] = tw[static_cast<std::size_t>(arg)];
  }
  r.max_deviation_overall = *std::max_element(r.max_deviation.begin(), r.max_deviation.end());
  if (tw.size() >= 2) {
    const Eigen::VectorXd iae = computeIae(tw, D);
    for (int a = 0; a < 6; ++a) r.iae_deviation[static_cast<std::size_t>(a)] = iae(a);
  }
  for (double v : r.iae_deviation) r.iae_deviation_overall += v;

  if (!with_impulse.completed) {
    r.status = ImpulseRecovery::Status::kStopped;
    r.reason = "the run with the impulse " + stoppedText(with_impulse) +
               ": it did not recover (deviation measured up to the stop)";
    return r;  // recovery times stay null
  }
  bool all = true;
  double latest = 0.0;
  for (int a = 0; a < 6; ++a) {
    const auto ts = computeSettlingTime(tw, D.col(a), band.forAxis(a));
    if (ts) {
      const double after = std::max(0.0, *ts - t_on);
      r.recovery_time_s[static_cast<std::size_t>(a)] = after;
      latest = std::max(latest, after);
    } else {
      all = false;
    }
  }
  if (all) {
    r.recovery_time_overall_s = latest;
    r.status = ImpulseRecovery::Status::kRecovered;
  } else {
    r.status = ImpulseRecovery::Status::kNotRecoveredByEnd;
    std::ostringstream os;
    os << "still outside the band at t_end = " << tw.back() << " s on";
    for (int a = 0; a < 6; ++a)
      if (!r.recovery_time_s[static_cast<std::size_t>(a)]) os << " " << kAxes[a];
    r.reason = os.str();
  }
  return r;
}

Json toJson(const ImpulseRecovery& r) {
  Json j;
  j["status"] = toString(r.status);
  j["reason"] = r.reason.empty() ? Json(nullptr) : Json(r.reason);
  j["t_on_s"] = roundForOutput(r.t_on);
  j["band"] = {{"position_m", roundForOutput(r.band.position_m)}, {"angle_rad", roundForOutput(r.band.angle_rad)}};
  if (!r.measured()) return j;
  j["window_end_s"] = roundForOutput(r.window_end_s);
  Json peak, when, iae, rec;
  for (int a = 0; a < 6; ++a) {
    const auto ua = static_cast<std::size_t>(a);
    peak[kAxes[a]] = roundForOutput(r.max_deviation[ua]);
    when[kAxes[a]] = roundForOutput(r.t_of_max_deviation[ua]);
    iae[kAxes[a]] = roundForOutput(r.iae_deviation[ua]);
    rec[kAxes[a]] = optionalNumber(r.recovery_time_s[ua]);
  }
  peak["overall"] = roundForOutput(r.max_deviation_overall);
  iae["overall"] = roundForOutput(r.iae_deviation_overall);
  rec["overall"] = optionalNumber(r.recovery_time_overall_s);
  j["max_deviation"] = peak;
  j["t_of_max_deviation_s"] = when;
  j["iae_deviation"] = iae;
  j["recovery_time_after_t_on_s"] = rec;
  j["max_deviation_before_t_on"] = roundForOutput(r.max_deviation_before_t_on);
  return j;
}

RecoveryVerdict judgeRecoveryClaim(const ImpulseRecovery& tcac, const ImpulseRecovery& ac) {
  using S = ImpulseRecovery::Status;
  RecoveryVerdict v;
  std::ostringstream ev;
  auto describe = [](const char* who, const ImpulseRecovery& r) {
    std::ostringstream os;
    os << who << ": ";
    if (!r.measured() || r.status == S::kStopped) {
      os << toString(r.status) << " (" << r.reason << ")";
      return os.str();
    }
    os << "largest deviation " << numberText(r.max_deviation_overall) << ", IAE of the deviation "
       << numberText(r.iae_deviation_overall) << ", back within the band after "
       << (r.recovery_time_overall_s ? numberText(*r.recovery_time_overall_s) + " s" : std::string("never (by t_end)"));
    return os.str();
  };
  ev << describe("TCAC", tcac) << "; " << describe("AC", ac);
  if (!tcac.measured() || !ac.measured()) {
    v.holds = std::nullopt;
    v.evidence = "not measured: " + ev.str();
    return v;
  }
  if (tcac.status == S::kStopped) {
    v.holds = false;
    v.evidence = "TCAC did not recover (its run with the impulse stopped); " + ev.str();
    return v;
  }
  if (ac.status == S::kStopped) {
    v.holds = tcac.status == S::kRecovered;
    v.evidence = std::string("AC did not recover (its run with the impulse stopped), TCAC ") +
                 (tcac.status == S::kRecovered ? "did" : "did not either by t_end") + "; " + ev.str();
    return v;
  }
  const bool peak = tcac.max_deviation_overall < ac.max_deviation_overall;
  const bool iae = tcac.iae_deviation_overall < ac.iae_deviation_overall;
  const bool time = tcac.recovery_time_overall_s &&
                    (!ac.recovery_time_overall_s || *tcac.recovery_time_overall_s < *ac.recovery_time_overall_s);
  v.holds = peak && iae && time;
  v.details["smaller_largest_deviation"] = peak;
  v.details["smaller_iae_of_deviation"] = iae;
  v.details["back_in_band_sooner"] = time;
  ev << "; TCAC better on: largest deviation " << (peak ? "yes" : "no") << ", IAE " << (iae ? "yes" : "no")
     << ", recovery time " << (time ? "yes" : "no") << " (the claim needs all three)";
  v.evidence = ev.str();
  return v;
}

}  // namespace fbsim::scenario
