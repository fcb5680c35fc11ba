#include "engine/render/frame_clock.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fbsim::engine {

namespace {
// A step that lands a hair before a frame instant (t = n dt accumulates rounding of
// ~1e-16 relative) still takes the frame: tolerance of a millionth of a frame period.
constexpr double kPeriodFraction = 1e-6;
}  // namespace

FrameClock::FrameClock(double fps, double t0)
    : fps_(fps), t0_(t0), last_t_(-std::numeric_limits<double>::infinity()) {
  if (!std::isfinite(fps) || fps <= 0.0) {
    throw std::invalid_argument("FrameClock: fps must be finite and positive, got " + std::to_string(fps));
  }
  if (!std::isfinite(t0)) throw std::invalid_argument("FrameClock: start time t0 must be finite");
}

double FrameClock::timeOf(std::int64_t index) const { return t0_ + static_cast<double>(index) / fps_; }

int FrameClock::framesDue(double t) {
  if (!std::isfinite(t)) throw std::invalid_argument("FrameClock: time is not finite");
  if (t < last_t_) {
    throw std::invalid_argument("FrameClock: time went back from " + std::to_string(last_t_) + " s to " +
                                std::to_string(t) + " s");
  }
  last_t_ = t;
  const double position = (t - t0_) * fps_ + kPeriodFraction;  // in frame periods since t0
  if (position < 0.0) return 0;
  const auto last_due = static_cast<std::int64_t>(std::floor(position));
  if (last_due < next_) return 0;
  const std::int64_t due = last_due - next_ + 1;
  next_ = last_due + 1;
  return due > std::numeric_limits<int>::max() ? std::numeric_limits<int>::max() : static_cast<int>(due);
}

}  // namespace fbsim::engine
