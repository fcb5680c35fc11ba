#pragma once
// The input and structural coupled uncertainty of the NNAC paper's simulation (section IV)
// and the external disturbance d(t), i.e. what the plant does that the controller's nominal
// model H(q) q'' + C q' = tau does not know:
//
//   plant:  H(q) q'' + C(q, q') q' = tau + d(t) + chi(q, q', tau, eta)        (4)
//   (54)    eta' = -a_eta eta + q1 q2 q3 + q1' q2' q3',        eta(0) = 1
//   (55)    chi  = c_q q sin(t) + eta (q + q') - c_tau sin(eta) tau
//
// with a_eta = 3, c_q = 0.5, c_tau = 0.2 in the paper. chi depends on the applied control
// torque tau, so it is evaluated after the controller has acted. d(t) is not given in the
// paper; it is a sum of sinusoids chosen in the scenario config.
//
// eta is integrated alongside the arm: stepEta advances (54) over one step with its input
// (the products of q and q') held at the start-of-step values, exactly for the linear part
// (eta_{k+1} = e^{-a dt} eta_k + (1 - e^{-a dt}) / a * u_k).

#include <Eigen/Core>

namespace fbsim::control {

struct CouplingUncertaintyModel {
  double eta_decay = 0.0;     ///< a_eta of (54) [1/s], > 0
  double chi_q_gain = 0.0;    ///< c_q of (55) [N m / rad]
  double chi_tau_gain = 0.0;  ///< c_tau of (55) [-]; |c_tau| < 1 so that p_tau in (8) is in (-1, 1)
};

/// @throws std::invalid_argument naming the field if eta_decay <= 0, |chi_tau_gain| >= 1
///         or a value is not finite.
void validateCouplingUncertaintyModel(const CouplingUncertaintyModel& model);

/// Right-hand side of (54) [1/s].
double computeEtaRate(const CouplingUncertaintyModel& model, double eta, const Eigen::Vector3d& q,
                      const Eigen::Vector3d& qd);

/// eta after one step of dt from (eta, q, q') at the start of the step (see above).
/// @throws std::invalid_argument if dt <= 0.
double stepEta(const CouplingUncertaintyModel& model, double eta, const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
               double dt);

/// chi of (55) [N m] at time t [s] for applied control torque tau [N m].
Eigen::Vector3d computeCouplingUncertainty(const CouplingUncertaintyModel& model, double t, double eta,
                                           const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                                           const Eigen::Vector3d& tau);

/// External disturbance d(t) = offset + amplitude .* sin(omega .* t + phase), per joint [N m].
struct DisturbanceModel {
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();     ///< [N m]
  Eigen::Vector3d amplitude = Eigen::Vector3d::Zero();  ///< [N m]
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();      ///< [rad/s]
  Eigen::Vector3d phase = Eigen::Vector3d::Zero();      ///< [rad]
};

/// @throws std::invalid_argument if a value is not finite.
void validateDisturbanceModel(const DisturbanceModel& model);

/// d(t) [N m].
Eigen::Vector3d computeDisturbance(const DisturbanceModel& model, double t);

}  // namespace fbsim::control
