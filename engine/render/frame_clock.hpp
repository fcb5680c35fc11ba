#pragma once
// Decides when to take a video frame: at a fixed rate of simulated time, not every
// physics step.

#include <cstdint>

namespace fbsim::engine {

/// Frame k belongs to simulated time t_k = t0 + k / fps (k = 0, 1, ...). Each call of
/// framesDue(t) with a non-decreasing t says how many frame instants have been reached
/// since the last call (t_k <= t, up to a millionth of a frame period for the rounding of
/// t = n dt); normally 0 or 1, more when a step is longer than a frame period, in which
/// case the caller repeats the image so that frame k still shows time ~t_k.
class FrameClock {
 public:
  /// @throws std::invalid_argument if fps is not finite and positive, or t0 not finite.
  explicit FrameClock(double fps, double t0 = 0.0);

  /// Frames due at time t (and marks them taken). @throws std::invalid_argument if t is
  /// not finite or smaller than the time of the previous call.
  int framesDue(double t);
  /// Shorthand: framesDue(t) > 0 (the count is lost; use framesDue to repeat frames).
  bool shouldCapture(double t) { return framesDue(t) > 0; }

  [[nodiscard]] double fps() const { return fps_; }
  [[nodiscard]] std::int64_t nextIndex() const { return next_; }  ///< index of the next frame to take
  [[nodiscard]] double timeOf(std::int64_t index) const;          ///< t0 + index / fps

 private:
  double fps_;
  double t0_;
  std::int64_t next_ = 0;
  double last_t_;
};

}  // namespace fbsim::engine
