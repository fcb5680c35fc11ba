#include "control/projection.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fbsim::control {

namespace {

void checkFinite(const Eigen::Ref<const Eigen::VectorXd>& v, const char* where, const char* name) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      throw std::invalid_argument(std::string(where) + ": " + name + "[" + std::to_string(i) +
                                  "] is not finite");
    }
  }
}

void checkSizes(const Eigen::Ref<const Eigen::VectorXd>& phihat,
                const Eigen::Ref<const Eigen::VectorXd>& omega, const ParameterBox& box,
                const char* where) {
  box.validate(where);
  if (phihat.size() != box.lower.size() || omega.size() != box.lower.size()) {
    throw std::invalid_argument(std::string(where) + ": phihat has size " +
                                std::to_string(phihat.size()) + ", Omega has size " +
                                std::to_string(omega.size()) + ", the box has size " +
                                std::to_string(box.lower.size()));
  }
  checkFinite(phihat, where, "phihat");
  checkFinite(omega, where, "Omega");
  for (Eigen::Index i = 0; i < phihat.size(); ++i) {
    if (phihat[i] < box.lower[i] || phihat[i] > box.upper[i]) {
      throw std::invalid_argument(std::string(where) + ": phihat[" + std::to_string(i) + "] = " +
                                  std::to_string(phihat[i]) + " is outside its bounds [" +
                                  std::to_string(box.lower[i]) + ", " +
                                  std::to_string(box.upper[i]) + "]");
    }
  }
}

}  // namespace

void ParameterBox::validate(const char* name) const {
  if (lower.size() != upper.size()) {
    throw std::invalid_argument(std::string(name) + ": phi_lo has size " +
                                std::to_string(lower.size()) + " but phi_hi has size " +
                                std::to_string(upper.size()));
  }
  if (lower.size() == 0) {
    throw std::invalid_argument(std::string(name) + ": parameter bounds are empty");
  }
  checkFinite(lower, name, "phi_lo");
  checkFinite(upper, name, "phi_hi");
  for (Eigen::Index i = 0; i < lower.size(); ++i) {
    if (!(lower[i] < upper[i])) {
      throw std::invalid_argument(std::string(name) + ": phi_lo[" + std::to_string(i) + "] = " +
                                  std::to_string(lower[i]) + " must be < phi_hi[" +
                                  std::to_string(i) + "] = " + std::to_string(upper[i]));
    }
  }
}

bool ParameterBox::contains(const Eigen::Ref<const Eigen::VectorXd>& phi) const {
  if (phi.size() != lower.size() || phi.size() != upper.size()) {
    throw std::invalid_argument("ParameterBox::contains: phi has size " +
                                std::to_string(phi.size()) + ", the box has size " +
                                std::to_string(lower.size()));
  }
  return (phi.array() >= lower.array()).all() && (phi.array() <= upper.array()).all();
}

namespace {
// (21) for one parameter: the rate, or 0 where the estimate is at a bound and Omega points out.
double projectedRate(double phihat, double omega, double lower, double upper) {
  const bool at_lower_outward = phihat <= lower && omega < 0.0;
  const bool at_upper_outward = phihat >= upper && omega > 0.0;
  return at_lower_outward || at_upper_outward ? 0.0 : omega;
}

void checkOutputSize(Eigen::Index size, Eigen::Index expected, const char* where) {
  if (size != expected) {
    throw std::invalid_argument(std::string(where) + ": the output has size " + std::to_string(size) + ", expected " +
                                std::to_string(expected));
  }
}
}  // namespace

void computeProjectedRate(const Eigen::Ref<const Eigen::VectorXd>& phihat,
                          const Eigen::Ref<const Eigen::VectorXd>& omega, const ParameterBox& box,
                          Eigen::Ref<Eigen::VectorXd> rate) {
  checkSizes(phihat, omega, box, "computeProjectedRate");
  checkOutputSize(rate.size(), omega.size(), "computeProjectedRate");
  for (Eigen::Index i = 0; i < rate.size(); ++i) rate[i] = projectedRate(phihat[i], omega[i], box.lower[i], box.upper[i]);
}

Eigen::VectorXd computeProjectedRate(const Eigen::Ref<const Eigen::VectorXd>& phihat,
                                     const Eigen::Ref<const Eigen::VectorXd>& omega,
                                     const ParameterBox& box) {
  Eigen::VectorXd rate(omega.size());
  computeProjectedRate(phihat, omega, box, rate);
  return rate;
}

void stepProjectedEuler(const Eigen::Ref<const Eigen::VectorXd>& phihat, const Eigen::Ref<const Eigen::VectorXd>& omega,
                        const ParameterBox& box, double dt, Eigen::Ref<Eigen::VectorXd> next) {
  if (!std::isfinite(dt) || dt <= 0.0) {
    throw std::invalid_argument("stepProjectedEuler: dt must be finite and > 0, got " +
                                std::to_string(dt));
  }
  checkSizes(phihat, omega, box, "computeProjectedRate");  // the checks (and messages) of the rate
  checkOutputSize(next.size(), phihat.size(), "stepProjectedEuler");
  // clamp(phihat + dt proj{Omega}, lower, upper) entry by entry: the same operations as
  // the vector expression (max with the lower bound, then min with the upper).
  for (Eigen::Index i = 0; i < phihat.size(); ++i) {
    const double euler = phihat[i] + dt * projectedRate(phihat[i], omega[i], box.lower[i], box.upper[i]);
    next[i] = std::min(std::max(euler, box.lower[i]), box.upper[i]);
  }
}

Eigen::VectorXd stepProjectedEuler(const Eigen::Ref<const Eigen::VectorXd>& phihat,
                                   const Eigen::Ref<const Eigen::VectorXd>& omega,
                                   const ParameterBox& box, double dt) {
  Eigen::VectorXd next(phihat.size());
  stepProjectedEuler(phihat, omega, box, dt, next);
  return next;
}

}  // namespace fbsim::control
