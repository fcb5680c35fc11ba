#include "control/model/delay_line.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace fbsim::control {

DelayLine::DelayLine(Eigen::Index dim, double dt, double delay, InitialFunction phi)
    : dim_(dim), dt_(dt), delay_(delay), phi_(std::move(phi)) {
  if (dim < 1) {
    throw std::invalid_argument("DelayLine: dimension must be >= 1, got " + std::to_string(dim));
  }
  if (!std::isfinite(dt) || dt <= 0.0) {
    throw std::invalid_argument("DelayLine: dt must be positive and finite, got " + std::to_string(dt));
  }
  if (!std::isfinite(delay) || delay < 0.0) {
    throw std::invalid_argument("DelayLine: delay h must be >= 0 and finite, got " + std::to_string(delay));
  }
  if (!phi_) {
    throw std::invalid_argument("DelayLine: the initial function phi is empty");
  }
  ratio_ = delay_ / dt_;
  const double rounded = std::round(ratio_);
  whole_steps_ = std::abs(ratio_ - rounded) <= 1e-9 * std::max(1.0, ratio_);
  delay_steps_ = static_cast<std::int64_t>(rounded);
  // Interpolation reads samples j and j + 1 with j >= k - ceil(h/dt) - 1.
  capacity_ = static_cast<std::int64_t>(std::ceil(ratio_)) + 2;
  buffer_.assign(static_cast<std::size_t>(capacity_ * dim_), 0.0);
  if (delay_ > 0.0) {
    const Eigen::VectorXd probe = phi_(-delay_);
    if (probe.size() != dim_) {
      throw std::invalid_argument("DelayLine: phi(-h) has size " + std::to_string(probe.size()) +
                                  ", expected " + std::to_string(dim_));
    }
  }
}

DelayLine DelayLine::withConstantHistory(const Eigen::VectorXd& x_init, double dt, double delay) {
  DelayLine line(x_init.size(), dt, delay, [x_init](double) { return x_init; });
  line.constant_ = x_init;
  line.has_constant_ = true;
  return line;
}

DelayLine DelayLine::withInitialFunctionInto(Eigen::Index dim, double dt, double delay, InitialFunctionInto phi) {
  if (!phi) throw std::invalid_argument("DelayLine: the initial function phi is empty");
  InitialFunction by_value = [phi, dim](double s) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(std::max<Eigen::Index>(dim, 1));
    phi(s, v);
    return v;
  };
  DelayLine line(dim, dt, delay, std::move(by_value));
  line.phi_into_ = std::move(phi);
  return line;
}

void DelayLine::push(const Eigen::Ref<const Eigen::VectorXd>& x) {
  if (x.size() != dim_) {
    throw std::invalid_argument("DelayLine::push: sample has size " + std::to_string(x.size()) + ", expected " +
                                std::to_string(dim_));
  }
  double* slot = buffer_.data() + next_slot_ * dim_;
  for (Eigen::Index i = 0; i < dim_; ++i) slot[i] = x(i);
  ++pushed_;
  if (++next_slot_ == capacity_) next_slot_ = 0;
}

const double* DelayLine::sample(std::int64_t k) const {
  // Slot k mod capacity_ for a stored k (pushed_ - capacity_ <= k < pushed_), counted back
  // from the next slot.
  std::int64_t slot = next_slot_ - (pushed_ - k);
  if (slot < 0) slot += capacity_;
  return buffer_.data() + slot * dim_;
}

void DelayLine::evaluatePhi(double s, Eigen::Ref<Eigen::VectorXd> out) const {
  if (has_constant_) {
    out = constant_;
    return;
  }
  if (phi_into_) {
    phi_into_(s, out);
    return;
  }
  const Eigen::VectorXd value = phi_(s);
  if (value.size() != dim_) {
    throw std::invalid_argument("DelayLine: phi(" + std::to_string(s) + ") has size " +
                                std::to_string(value.size()) + ", expected " + std::to_string(dim_));
  }
  out = value;
}

void DelayLine::delayed(Eigen::Ref<Eigen::VectorXd> out) const {
  if (pushed_ == 0) {
    throw std::logic_error("DelayLine::delayed: no sample has been pushed yet");
  }
  if (out.size() != dim_) {
    throw std::invalid_argument("DelayLine::delayed: output has size " + std::to_string(out.size()) +
                                ", expected " + std::to_string(dim_));
  }
  const std::int64_t k = pushed_ - 1;  // latest sample, t_k = k dt
  if (whole_steps_) {
    const std::int64_t j = k - delay_steps_;
    if (j < 0) {
      evaluatePhi(static_cast<double>(j) * dt_, out);
    } else {
      out = Eigen::Map<const Eigen::VectorXd>(sample(j), dim_);
    }
    return;
  }
  const double s_over_dt = static_cast<double>(k) - ratio_;  // s / dt, s = t_k - h
  if (s_over_dt < 0.0) {
    evaluatePhi(s_over_dt * dt_, out);
    return;
  }
  const double floor_s = std::floor(s_over_dt);
  const auto j = static_cast<std::int64_t>(floor_s);
  const double a = s_over_dt - floor_s;
  const Eigen::Map<const Eigen::VectorXd> x_j(sample(j), dim_);
  if (a == 0.0 || j + 1 > k) {
    out = x_j;
    return;
  }
  const Eigen::Map<const Eigen::VectorXd> x_j1(sample(j + 1), dim_);
  out = (1.0 - a) * x_j + a * x_j1;
}

Eigen::VectorXd DelayLine::delayed() const {
  Eigen::VectorXd out(dim_);
  delayed(out);
  return out;
}

void DelayLine::reset() {
  pushed_ = 0;
  next_slot_ = 0;
}

}  // namespace fbsim::control
