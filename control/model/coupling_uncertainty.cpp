#include "control/model/coupling_uncertainty.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace fbsim::control {

void validateCouplingUncertaintyModel(const CouplingUncertaintyModel& model) {
  if (!std::isfinite(model.eta_decay) || model.eta_decay <= 0.0) {
    throw std::invalid_argument("CouplingUncertaintyModel: eta_decay = " + std::to_string(model.eta_decay) +
                                " must be positive (eta of (54) must be stable)");
  }
  if (!std::isfinite(model.chi_q_gain)) {
    throw std::invalid_argument("CouplingUncertaintyModel: chi_q_gain must be finite");
  }
  if (!std::isfinite(model.chi_tau_gain) || std::abs(model.chi_tau_gain) >= 1.0) {
    throw std::invalid_argument("CouplingUncertaintyModel: chi_tau_gain = " + std::to_string(model.chi_tau_gain) +
                                " must satisfy |chi_tau_gain| < 1 (p_tau in (-1, 1), Assumption 1)");
  }
}

double computeEtaRate(const CouplingUncertaintyModel& model, double eta, const Eigen::Vector3d& q,
                      const Eigen::Vector3d& qd) {
  return -model.eta_decay * eta + q.prod() + qd.prod();
}

double stepEta(const CouplingUncertaintyModel& model, double eta, const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
               double dt) {
  if (!std::isfinite(dt) || dt <= 0.0) {
    throw std::invalid_argument("stepEta: dt = " + std::to_string(dt) + " must be positive");
  }
  const double a = model.eta_decay;
  const double decay = std::exp(-a * dt);
  // (1 - e^{-a dt}) / a, written with expm1 so that it keeps its digits for small a dt.
  const double gain = -std::expm1(-a * dt) / a;
  return decay * eta + gain * (q.prod() + qd.prod());
}

Eigen::Vector3d computeCouplingUncertainty(const CouplingUncertaintyModel& model, double t, double eta,
                                           const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                                           const Eigen::Vector3d& tau) {
  return model.chi_q_gain * std::sin(t) * q + eta * (q + qd) - model.chi_tau_gain * std::sin(eta) * tau;
}

void validateDisturbanceModel(const DisturbanceModel& model) {
  if (!model.offset.allFinite() || !model.amplitude.allFinite() || !model.omega.allFinite() ||
      !model.phase.allFinite()) {
    throw std::invalid_argument("DisturbanceModel: offset, amplitude, omega and phase must be finite");
  }
}

Eigen::Vector3d computeDisturbance(const DisturbanceModel& model, double t) {
  Eigen::Vector3d d;
  for (int i = 0; i < 3; ++i) {
    d(i) = model.offset(i) + model.amplitude(i) * std::sin(model.omega(i) * t + model.phase(i));
  }
  return d;
}

}  // namespace fbsim::control
