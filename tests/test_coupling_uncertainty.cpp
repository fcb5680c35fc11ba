// The coupled uncertainty (54)-(55) and the disturbance d(t) (control/coupling_uncertainty)
// against hand-computed values and the closed-form solution of (54) for a held input.

#include "control/model/coupling_uncertainty.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace fbsim::control {
namespace {

CouplingUncertaintyModel paperUncertainty() { return {3.0, 0.5, 0.2}; }  // (54), (55)

TEST(CouplingUncertainty, EtaRateHandValue) {
  // eta = 1, q = (1, 2, 3), q' = (0.5, -1, 2): -3 + 6 + (-1) = 2.
  EXPECT_DOUBLE_EQ(computeEtaRate(paperUncertainty(), 1.0, Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0.5, -1, 2)),
                   2.0);
}

TEST(CouplingUncertainty, StepEtaIsExactForAHeldInput) {
  // With q, q' held, (54) is eta' = -3 eta + u, u = q1 q2 q3 + q1' q2' q3' = 0.3 - 0.1 = 0.2:
  // eta(t) = u/3 + (eta0 - u/3) e^{-3 t}. The step is exact, so after 2000 steps of 1 ms
  // only round-off remains: 1e-13.
  const CouplingUncertaintyModel m = paperUncertainty();
  const Eigen::Vector3d q(0.5, 1.0, 0.6), qd(-0.5, 0.4, 0.5);
  const double u = 0.3 - 0.1, dt = 1e-3;
  double eta = 1.0;
  for (int k = 0; k < 2000; ++k) eta = stepEta(m, eta, q, qd, dt);
  EXPECT_NEAR(eta, u / 3.0 + (1.0 - u / 3.0) * std::exp(-3.0 * 2.0), 1e-13);
  // Consistency of one step with the rate: (eta1 - eta0)/dt -> eta'(0) as dt -> 0, error
  // O(dt) = 3 * 1e-6 * |eta'| ~ 1e-5.
  const double eta1 = stepEta(m, 1.0, q, qd, 1e-6);
  EXPECT_NEAR((eta1 - 1.0) / 1e-6, computeEtaRate(m, 1.0, q, qd), 1e-5);
  EXPECT_THROW(stepEta(m, 1.0, q, qd, 0.0), std::invalid_argument);
}

TEST(CouplingUncertainty, ChiHandValue) {
  // t = pi/2 (sin t = 1), eta = 0.5, q = (1, -1, 2), q' = (0, 1, -1), tau = (10, 0, -5):
  // chi = 0.5 q + 0.5 (q + q') - 0.2 sin(0.5) tau
  //     = (0.5, -0.5, 1) + (0.5, 0, 0.5) - 0.2 sin(0.5) (10, 0, -5).
  const double s = std::sin(0.5);
  const Eigen::Vector3d expected(1.0 - 2.0 * s, -0.5, 1.5 + 1.0 * s);
  const Eigen::Vector3d chi = computeCouplingUncertainty(paperUncertainty(), M_PI / 2, 0.5, Eigen::Vector3d(1, -1, 2),
                                                         Eigen::Vector3d(0, 1, -1), Eigen::Vector3d(10, 0, -5));
  EXPECT_LT((chi - expected).norm(), 1e-15);
}

TEST(CouplingUncertainty, DisturbanceHandValue) {
  DisturbanceModel d;
  d.offset = Eigen::Vector3d(0.1, 0.0, -0.2);
  d.amplitude = Eigen::Vector3d(1.0, 2.0, 0.5);
  d.omega = Eigen::Vector3d(2.0, 1.0, 0.0);
  d.phase = Eigen::Vector3d(0.0, M_PI / 2, M_PI / 6);
  // t = pi/4: (0.1 + sin(pi/2), 2 sin(pi/4 + pi/2), -0.2 + 0.5 sin(pi/6)) = (1.1, sqrt 2, 0.05).
  const Eigen::Vector3d v = computeDisturbance(d, M_PI / 4);
  EXPECT_NEAR(v(0), 1.1, 1e-15);
  EXPECT_NEAR(v(1), std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(v(2), 0.05, 1e-15);
  d.phase(0) = INFINITY;
  EXPECT_THROW(validateDisturbanceModel(d), std::invalid_argument);
}

TEST(CouplingUncertainty, Validation) {
  EXPECT_NO_THROW(validateCouplingUncertaintyModel(paperUncertainty()));
  EXPECT_THROW(validateCouplingUncertaintyModel({0.0, 0.5, 0.2}), std::invalid_argument);
  EXPECT_THROW(validateCouplingUncertaintyModel({3.0, 0.5, 1.0}), std::invalid_argument);
  EXPECT_THROW(validateCouplingUncertaintyModel({3.0, NAN, 0.2}), std::invalid_argument);
}

}  // namespace
}  // namespace fbsim::control
