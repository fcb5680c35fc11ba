#pragma once
// A delay line for a vector signal sampled at a fixed step: it returns x(t - h) where t is
// the time of the latest sample, with an initial function phi on [-h, 0) for the times
// before the first sample, as in X(t) = phi(t), t in [-h, 0] of (3.4) in Ren, Sun & Fu (2014).
//
// Sampling: the k-th pushed sample (k = 0, 1, ...) is x(t_k), t_k = k dt. The query
// delayed() returns x(s) at s = t_k - h for the latest k:
// - s < 0: phi(s) evaluated exactly (the initial function is the signal there);
// - s >= 0 and h a whole number N of steps (|h/dt - N| <= 1e-9 max(1, h/dt)): the stored
//   sample k - N, bit for bit;
// - s >= 0 otherwise: linear interpolation between the two stored samples that bracket s,
//   x = (1 - a) x_j + a x_{j+1}, j = floor(s/dt), a = s/dt - j. The samples are at the
//   controller's rate, so this is exact for signals linear between samples (e.g. a
//   trapezoid-integrated quantity) and second-order accurate otherwise.
// At s = 0 the stored sample x_0 is used, not phi(0); the two should agree (continuity of
// the initial function with the initial state), which this class does not enforce.

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <vector>

namespace fbsim::control {

class DelayLine {
 public:
  /// phi(s) for s in [-h, 0): must return a vector of the line's dimension.
  using InitialFunction = std::function<Eigen::VectorXd(double s)>;

  /// @param dim   signal dimension (>= 1)
  /// @param dt    sampling step [s] (> 0, finite)
  /// @param delay h [s] (>= 0, finite; h = 0 returns the latest sample)
  /// @param phi   initial function on [-h, 0)
  /// @throws std::invalid_argument on a non-positive dim or dt, a negative or non-finite
  ///         delay, an empty phi, or a phi whose value at -h has the wrong size.
  DelayLine(Eigen::Index dim, double dt, double delay, InitialFunction phi);

  /// Convenience: constant initial function phi(s) = x_init (read without a call or an
  /// allocation while t_k - h < 0).
  static DelayLine withConstantHistory(const Eigen::VectorXd& x_init, double dt, double delay);

  /// phi(s) written into `out` (sized dim): the same as InitialFunction, without
  /// allocating a vector per call while t_k - h < 0 (for the step path).
  using InitialFunctionInto = std::function<void(double s, Eigen::Ref<Eigen::VectorXd> out)>;
  /// As the constructor, with phi given as InitialFunctionInto. @throws as the constructor.
  static DelayLine withInitialFunctionInto(Eigen::Index dim, double dt, double delay, InitialFunctionInto phi);

  /// Stores the sample x(t_k), k = samplesPushed() before the call.
  /// @throws std::invalid_argument if x has the wrong size.
  void push(const Eigen::Ref<const Eigen::VectorXd>& x);

  /// Writes x(t_k - h) for the latest pushed sample k into out (no allocation once phi
  /// is no longer needed).
  /// @throws std::logic_error if nothing was pushed yet; std::invalid_argument on a
  ///         wrong-size out or a phi returning the wrong size.
  void delayed(Eigen::Ref<Eigen::VectorXd> out) const;

  /// Same as delayed(out), returning a new vector.
  Eigen::VectorXd delayed() const;

  /// Forgets all samples (the next push is k = 0 again).
  void reset();

  Eigen::Index dimension() const { return dim_; }
  double dt() const { return dt_; }
  double delay() const { return delay_; }
  /// True when h is a whole number of steps and delayed() returns stored samples exactly.
  bool isWholeSteps() const { return whole_steps_; }
  /// h/dt rounded, meaningful when isWholeSteps().
  std::int64_t delaySteps() const { return delay_steps_; }
  std::int64_t samplesPushed() const { return pushed_; }

 private:
  const double* sample(std::int64_t k) const;  // stored sample k (must be in the buffer)
  void evaluatePhi(double s, Eigen::Ref<Eigen::VectorXd> out) const;

  Eigen::Index dim_;
  double dt_;
  double delay_;
  double ratio_;  // h / dt
  bool whole_steps_;
  std::int64_t delay_steps_;
  InitialFunction phi_;
  InitialFunctionInto phi_into_;  // when set, used instead of phi_ on the step path
  Eigen::VectorXd constant_;      // withConstantHistory's value
  bool has_constant_ = false;
  std::int64_t capacity_;  // samples kept
  std::vector<double> buffer_;  // capacity_ x dim_, sample k at slot k mod capacity_
  std::int64_t pushed_ = 0;
  std::int64_t next_slot_ = 0;  // pushed_ mod capacity_, kept by wrapping (no division per sample)
};

}  // namespace fbsim::control
