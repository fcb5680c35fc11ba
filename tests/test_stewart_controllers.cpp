// Tests of control/stewart_controllers: TCAC (17), AC (22), adaptive law (19)-(21),
// leg-force mapping tau = J_L^{-T} F, saturation, the bound (39), parameter validation
// and JSON. J_L and Y are hand-made matrices (identity, diagonal, triangular) so that the
// expected values are computed by hand; tanh(ln 2) = 0.6 exactly is used to make terms
// recognisable. The Lyapunov test differentiates V of (24) numerically along the closed
// loop of a decoupled toy plant and compares with the phitilde-free derivative.

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "control/saturation_functions.hpp"
#include "control/stewart_controllers.hpp"
#include "controller_step.hpp"
#include "scenarios/common/config_archive.hpp"
#include "test_support.hpp"

namespace fc = fbsim::control;
using fbsim::testing::stepController;
using fc::StewartMatrix6;
using fc::StewartParamVector;
using fc::StewartRegressor;
using fc::StewartVector6;
using fbsim::scenario::ConfigError;
using fbsim::scenario::Json;
using fbsim::scenario::readConfig;
using fbsim::scenario::toConfigJson;

namespace {

const double kLn2 = std::numbers::ln2;
// Results of a handful of flops on numbers of order 1e6: a few ulps of 1e6.
constexpr double kForceTol = 1e-8;

// Small gains, far from saturation, so that the terms are visible one by one.
fc::TcacParams smallTcac() {
  fc::TcacParams p;
  p.L_P1 = StewartVector6::Constant(10.0);
  p.L_P2 = StewartVector6::Constant(20.0);
  p.L_D = StewartVector6::Constant(30.0);
  p.K_P1.setOnes();
  p.K_P2.setOnes();
  p.K_D.setOnes();
  p.alpha = 0.5;
  p.adaptation.Gamma = StewartParamVector(1.0, 2.0, 4.0);
  p.adaptation.eps = 0.5;
  p.adaptation.phi_lo = StewartParamVector(1.0, 1.0, 1.0);
  p.adaptation.phi_hi = StewartParamVector(5.0, 5.0, 5.0);
  p.adaptation.phihat0 = StewartParamVector(2.0, 3.0, 4.0);
  return p;
}

fc::StewartControllerInput restInput() {
  fc::StewartControllerInput in;
  in.q.setZero();
  in.qdot.setZero();
  in.q_des.setZero();
  in.J_L_q.setIdentity();
  in.Y_q.setZero();
  return in;
}

// The message of the std::invalid_argument that fn() throws.
template <typename Fn>
std::string thrownMessage(Fn&& fn) {
  return fbsim::testing::thrownMessage<std::invalid_argument>(fn, "<no invalid_argument thrown>");
}

}  // namespace

// ---- defaults: Table 1 and section 4 ---------------------------------------------------

TEST(StewartParams, DefaultsAreThePapersNumbers) {
  const fc::TcacParams t;
  EXPECT_EQ(t.L_P1, StewartVector6::Constant(1e6));
  EXPECT_EQ(t.L_P2, StewartVector6::Constant(1e6));
  EXPECT_EQ(t.L_D, StewartVector6::Constant(4.5e4));
  EXPECT_EQ(t.K_P1, StewartVector6::Ones());
  EXPECT_EQ(t.K_P2, StewartVector6::Ones());
  EXPECT_EQ(t.K_D, StewartVector6::Ones());
  EXPECT_EQ(t.alpha, 0.6);
  EXPECT_EQ(t.adaptation.Gamma, StewartParamVector::Constant(5.0));
  EXPECT_EQ(t.adaptation.eps, 500.0);
  EXPECT_EQ(t.adaptation.phi_lo, StewartParamVector(1000.0, 62.0, 31.0));
  EXPECT_EQ(t.adaptation.phi_hi, StewartParamVector(1300.0, 108.0, 72.0));
  EXPECT_EQ(t.adaptation.phihat0, t.adaptation.phi_lo);
  EXPECT_EQ(t.actuator.tau_max, 5e5);
  const fc::AcParams a;
  EXPECT_EQ(a.L_P, StewartVector6::Constant(2e6));
  EXPECT_EQ(a.L_D, StewartVector6::Constant(4.5e4));
  EXPECT_EQ(a.adaptation.Gamma, StewartParamVector::Constant(5.0));
  EXPECT_EQ(a.adaptation.eps, 500.0);
  EXPECT_NO_THROW(t.validate());
  EXPECT_NO_THROW(a.validate());
}

// ---- the controller interface (control/controller.hpp) ----------------------------------

TEST(StewartAdaptiveController, ComputeOutputChangesNoStateAndAdvanceCommitsTheStep) {
  for (const bool tcac : {true, false}) {
    fc::AcParams ap;
    ap.adaptation = smallTcac().adaptation;
    fc::StewartAdaptiveController c = tcac ? fc::StewartAdaptiveController(smallTcac()) : fc::StewartAdaptiveController(ap);
    EXPECT_EQ(c.structure(), tcac ? fc::StewartLawStructure::kTcac : fc::StewartLawStructure::kAc);
    auto in = restInput();
    in.q[2] = 0.3;  // off the set point: Omega != 0, the estimate moves
    in.Y_q.setOnes();
    const auto first = c.computeOutput(in);
    const auto second = c.computeOutput(in);  // the same law at the same state
    EXPECT_EQ(first.F, second.F);
    EXPECT_EQ(first.tau, second.tau);
    EXPECT_EQ(c.state().steps, 0);
    EXPECT_EQ(c.state().phihat, c.gains().adaptation.phihat0);
    c.advance(1e-3);
    EXPECT_EQ(c.state().steps, 1);
    EXPECT_NE(c.state().phihat, c.gains().adaptation.phihat0);
    EXPECT_THROW(c.advance(1e-3), std::logic_error);  // no computeOutput since the last advance
  }
}

TEST(StewartAdaptiveController, AcIsTheLaw22) {
  // AC through the one class: F = Y phihat - L_P Tanh(dq) - L_D Tanh(q'), no L_P2 term.
  fc::AcParams p;
  p.L_P.setConstant(3.0);
  p.L_D.setConstant(2.0);
  p.adaptation = smallTcac().adaptation;
  fc::StewartAdaptiveController c(p);
  auto in = restInput();
  in.q = (StewartVector6() << 0.5, -1.0, 0.2, 0.0, 2.0, -0.1).finished();
  in.qdot = (StewartVector6() << 0.1, 0.0, -0.4, 1.0, 0.0, 0.3).finished();
  const auto& out = c.computeOutput(in);
  const StewartVector6 dq = in.q - in.q_des;
  const StewartVector6 expected =
      in.Y_q * p.adaptation.phihat0 - 3.0 * dq.array().tanh().matrix() - 2.0 * in.qdot.array().tanh().matrix();
  EXPECT_LT((out.F - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(out.F_P2, StewartVector6::Zero());
}

// ---- terms of (17) ----------------------------------------------------------------------

TEST(Tcac, GravityTermOnly) {
  // dq = 0, q' = 0: F = Y phihat(0). Y has one nonzero per row: F = [2*2, 0.5*3, 4*1.5, ...].
  fc::StewartAdaptiveController c(smallTcac());
  auto in = restInput();
  in.Y_q << 2.0, 0.0, 0.0,
            0.0, 0.5, 0.0,
            0.0, 0.0, 1.5,
            1.0, 1.0, 1.0,
            0.0, 0.0, 0.0,
           -1.0, 0.0, 2.0;
  const auto out = stepController(c, 0.0, 1e-3, in);
  const StewartVector6 expected = (StewartVector6() << 4.0, 1.5, 6.0, 9.0, 0.0, 6.0).finished();
  EXPECT_EQ(out.F_gravity, expected);
  EXPECT_EQ(out.F, expected);
  EXPECT_EQ(out.tau, expected);  // J_L = I
  EXPECT_EQ(out.phihat, StewartParamVector(2.0, 3.0, 4.0));
}

TEST(Tcac, ProportionalTermsWithGains) {
  // dq = q - qd with the axes chosen so that each tanh argument is +-ln 2 (tanh = +-0.6):
  //   P1 term: K_P1 dq = ln 2 on axis 0 (K = 1), on axis 1 with K_P1 = 2 and dq = ln2/2.
  //   P2 term: K_P2 sig(dq)^0.5 = ln 2 needs sig(dq)^0.5 = ln 2, i.e. dq = (ln 2)^2 on axis 2.
  auto p = smallTcac();
  p.K_P1[1] = 2.0;
  fc::StewartAdaptiveController c(p);
  auto in = restInput();
  in.q_des = (StewartVector6() << 1.0, 1.0, 1.0, 1.0, 1.0, 1.0).finished();
  const StewartVector6 dq = (StewartVector6() << kLn2, kLn2 / 2.0, kLn2 * kLn2, -kLn2 * kLn2, 0.0, -kLn2).finished();
  in.q = in.q_des + dq;
  const auto out = stepController(c, 0.0, 1e-3, in);
  // P1 = L_P1 tanh(K_P1 dq), L_P1 = 10.
  EXPECT_NEAR(out.F_P1[0], 10.0 * 0.6, 1e-14);
  EXPECT_NEAR(out.F_P1[1], 10.0 * 0.6, 1e-14);
  EXPECT_NEAR(out.F_P1[5], -10.0 * 0.6, 1e-14);
  EXPECT_EQ(out.F_P1[4], 0.0);
  // P2 = L_P2 tanh(K_P2 |dq|^0.5 sgn dq), L_P2 = 20.
  EXPECT_NEAR(out.F_P2[2], 20.0 * 0.6, 1e-13);
  EXPECT_NEAR(out.F_P2[3], -20.0 * 0.6, 1e-13);
  EXPECT_NEAR(out.F_P2[0], 20.0 * std::tanh(std::sqrt(kLn2)), 1e-13);
  EXPECT_EQ(out.F_P2[4], 0.0);
  // No rate: no damping; Y = 0: no gravity.
  EXPECT_EQ(out.F_D, StewartVector6::Zero());
  EXPECT_EQ(out.F_gravity, StewartVector6::Zero());
  // F = Y phihat - P1 - P2 - D.
  EXPECT_EQ(out.F, (-out.F_P1 - out.F_P2).eval());
}

TEST(Tcac, DampingTerm) {
  auto p = smallTcac();
  p.K_D[3] = 0.5;
  fc::StewartAdaptiveController c(p);
  auto in = restInput();
  in.qdot = (StewartVector6() << kLn2, -kLn2, 0.0, 2.0 * kLn2, 0.0, 0.0).finished();
  const auto out = stepController(c, 0.0, 1e-3, in);
  // D = L_D tanh(K_D q'), L_D = 30: 18, -18, 0, 18 (K_D = 0.5 on axis 3).
  EXPECT_NEAR(out.F_D[0], 18.0, 1e-13);
  EXPECT_NEAR(out.F_D[1], -18.0, 1e-13);
  EXPECT_EQ(out.F_D[2], 0.0);
  EXPECT_NEAR(out.F_D[3], 18.0, 1e-13);
  EXPECT_NEAR(out.F[0], -18.0, 1e-13);
}

// ---- J = J_L^T --------------------------------------------------------------------------

TEST(LegForces, DiagonalAndTriangularJacobian) {
  StewartVector6 F;
  F << 1.0, 2.0, 3.0, 4.0, 5.0, 6.0;
  // Diagonal J_L: tau_i = F_i / d_i.
  StewartMatrix6 D = StewartMatrix6::Zero();
  D.diagonal() << 2.0, 4.0, 0.5, 1.0, 8.0, -2.0;
  const StewartVector6 tau_d = fc::computeLegForces(D, F, 1e8);
  const StewartVector6 expected_d = (StewartVector6() << 0.5, 0.5, 6.0, 4.0, 0.625, -3.0).finished();
  EXPECT_TRUE(tau_d.isApprox(expected_d, 1e-15));
  // Non-symmetric J_L = I + e_0 e_1^T: J_L^T = I + e_1 e_0^T, so J_L^T tau = F gives
  // tau_0 = F_0, tau_1 = F_1 - F_0. (J_L^{-1} F would give tau_0 = F_0 - F_1 instead.)
  StewartMatrix6 T = StewartMatrix6::Identity();
  T(0, 1) = 1.0;
  const StewartVector6 tau_t = fc::computeLegForces(T, F, 1e8);
  const StewartVector6 expected_t = (StewartVector6() << 1.0, 1.0, 3.0, 4.0, 5.0, 6.0).finished();
  EXPECT_TRUE(tau_t.isApprox(expected_t, 1e-15)) << tau_t.transpose();
}

TEST(LegForces, VirtualPowerBalance) {
  // Independent physical check: the power the legs deliver, tau . L' = tau . (J_L q'),
  // equals the task-space power F . q' for any q' (J = J_L^T). Random well-conditioned
  // J_L (identity plus 0.3 x uniform noise); rounding in the 6x6 solve ~1e-14 relative.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    StewartMatrix6 J_L = StewartMatrix6::Identity();
    StewartVector6 F, qdot;
    for (int r = 0; r < 6; ++r) {
      for (int col = 0; col < 6; ++col) J_L(r, col) += 0.3 * u(rng);
      F[r] = 1e5 * u(rng);
      qdot[r] = u(rng);
    }
    const StewartVector6 tau = fc::computeLegForces(J_L, F, 1e8);
    EXPECT_NEAR(tau.dot(J_L * qdot), F.dot(qdot), 1e-9 * F.norm());
  }
}

TEST(LegForces, SingularJacobianThrows) {
  StewartVector6 F = StewartVector6::Ones();
  StewartMatrix6 J = StewartMatrix6::Identity();
  J.row(3).setZero();  // exactly singular
  EXPECT_THROW(fc::computeLegForces(J, F, 1e8), std::domain_error);
  StewartMatrix6 ill = StewartMatrix6::Identity();
  ill(5, 5) = 1e-9;  // cond = 1e9
  EXPECT_NEAR(fc::computeConditionNumber(ill), 1e9, 1e9 * 1e-12);
  EXPECT_THROW(fc::computeLegForces(ill, F, 1e8), std::domain_error);
  EXPECT_NO_THROW(fc::computeLegForces(ill, F, 1e10));
  // Through the controller: the configurable threshold is honoured.
  fc::StewartAdaptiveController c(smallTcac());
  auto in = restInput();
  in.J_L_q = ill;
  EXPECT_THROW(stepController(c, 0.0, 1e-3, in), std::domain_error);
  auto p = smallTcac();
  p.actuator.max_condition_number = 1e10;
  fc::StewartAdaptiveController c2(p);
  EXPECT_NO_THROW(stepController(c2, 0.0, 1e-3, in));
}

// ---- saturation ---------------------------------------------------------------------------

TEST(Saturation, ClampsCountsAndReports) {
  auto p = smallTcac();
  p.actuator.tau_max = 5.0;
  fc::StewartAdaptiveController c(p);
  auto in = restInput();
  // F = Y phihat(0) = [8, -8, 1, -1, 5, 0] with Y diagonal-ish; J_L = I so tau = F.
  in.Y_q.setZero();
  in.Y_q(0, 0) = 4.0;   // 4 * 2 = 8
  in.Y_q(1, 0) = -4.0;  // -8
  in.Y_q(2, 0) = 0.5;   // 1
  in.Y_q(3, 0) = -0.5;  // -1
  in.Y_q(4, 0) = 2.5;   // 5: exactly at the bound, not clamped
  for (int k = 0; k < 3; ++k) {
    const auto out = stepController(c, 0.001 * k, 1e-3, in);
    if (k == 0) {
      EXPECT_EQ(out.tau_unsaturated, (StewartVector6() << 8.0, -8.0, 1.0, -1.0, 5.0, 0.0).finished());
      EXPECT_EQ(out.tau, (StewartVector6() << 5.0, -5.0, 1.0, -1.0, 5.0, 0.0).finished());
      EXPECT_TRUE(out.saturated[0]);
      EXPECT_TRUE(out.saturated[1]);
      EXPECT_FALSE(out.saturated[2]);
      EXPECT_FALSE(out.saturated[4]);
      EXPECT_EQ(out.n_saturated, 2);
      EXPECT_EQ(out.F_applied, out.tau);  // J_L = I
      EXPECT_EQ(out.F, out.tau_unsaturated);
    }
  }
  const auto& s = c.state();
  EXPECT_EQ(s.steps, 3);
  EXPECT_EQ(s.saturation_count[0], 3);
  EXPECT_EQ(s.saturation_count[1], 3);
  EXPECT_EQ(s.saturation_count[2], 0);
  EXPECT_EQ(s.steps_with_saturation, 3);
  EXPECT_GE(s.max_abs_tau_unsaturated, 8.0);
  // saturate = false: the command passes unclamped, nothing counted.
  p.actuator.saturate = false;
  fc::StewartAdaptiveController c2(p);
  const auto out2 = stepController(c2, 0.0, 1e-3, in);
  EXPECT_EQ(out2.tau, out2.tau_unsaturated);
  EXPECT_EQ(out2.n_saturated, 0);
  EXPECT_EQ(c2.state().saturation_count[0], 0);
}

// ---- adaptive law sign and projection ------------------------------------------------------

TEST(AdaptiveLaw, SignMatchesTheLyapunovDerivation) {
  // q' = 0, dq > 0 on every axis, Y > 0 elementwise: Omega = -Gamma Y^T eps Tanh(K_P1 dq) < 0,
  // so the estimate decreases. Hand value with dq = ln 2 (tanh = 0.6), Y = all ones:
  // Y^T (eps 0.6 * ones) = 6 * 0.5 * 0.6 = 1.8 per parameter; Omega = -Gamma * 1.8.
  fc::StewartAdaptiveController c(smallTcac());
  auto in = restInput();
  in.q = StewartVector6::Constant(kLn2);
  in.Y_q.setOnes();
  const double dt = 0.01;
  const auto out = stepController(c, 0.0, dt, in);
  const StewartParamVector expected_omega = -1.8 * StewartParamVector(1.0, 2.0, 4.0);
  EXPECT_TRUE(out.omega.isApprox(expected_omega, 1e-14)) << out.omega.transpose();
  EXPECT_TRUE((out.omega.array() < 0.0).all());
  EXPECT_EQ(out.phihat_dot, out.omega);  // inside the box: projection inactive
  // Explicit Euler with the controller's dt.
  const StewartParamVector expected_next = StewartParamVector(2.0, 3.0, 4.0) + dt * expected_omega;
  EXPECT_TRUE(c.state().phihat.isApprox(expected_next, 1e-15));
  EXPECT_TRUE((c.state().phihat.array() < out.phihat.array()).all());
  // The rate term enters with the same sign: q' > 0 alone (dq = 0) also gives Omega < 0.
  fc::StewartAdaptiveController c2(smallTcac());
  auto in2 = restInput();
  in2.qdot = StewartVector6::Constant(0.25);
  in2.Y_q.setOnes();
  const auto out2 = stepController(c2, 0.0, dt, in2);
  EXPECT_TRUE(out2.omega.isApprox(-1.5 * StewartParamVector(1.0, 2.0, 4.0), 1e-14));
}

TEST(AdaptiveLaw, ProjectionInsideTheController) {
  auto p = smallTcac();
  p.adaptation.phihat0 = p.adaptation.phi_lo;  // start at the lower bound, as in section 4
  fc::StewartAdaptiveController c(p);
  auto in = restInput();
  in.Y_q.setOnes();
  in.q = StewartVector6::Constant(kLn2);  // Omega < 0: outward at the lower bound
  auto out = stepController(c, 0.0, 0.01, in);
  EXPECT_EQ(out.phihat_dot, StewartParamVector::Zero());
  EXPECT_EQ(c.state().phihat, p.adaptation.phi_lo);
  in.q = StewartVector6::Constant(-kLn2);  // Omega > 0: inward, released
  out = stepController(c, 0.01, 0.01, in);
  EXPECT_EQ(out.phihat_dot, out.omega);
  EXPECT_TRUE((c.state().phihat.array() > p.adaptation.phi_lo.array()).all());
  // A huge step is clamped to the upper bound, never beyond.
  for (int k = 0; k < 10; ++k) {
    stepController(c, 0.02 + k, 1.0, in);
  }
  EXPECT_EQ(c.state().phihat, p.adaptation.phi_hi);
}

// The projection counters and the unprojected estimate observe the adaptive law without
// changing it: phihat is exactly stepProjectedEuler's result, and the raw estimate is
// phihat0 + sum dt Omega.
TEST(AdaptiveLaw, ProjectionCountersAndRawEstimate) {
  auto p = smallTcac();
  p.adaptation.phihat0 = p.adaptation.phi_lo;  // [1, 1, 1], box [1, 5]^3
  fc::StewartAdaptiveController c(p);
  EXPECT_EQ(c.state().projection_count, (std::array<std::int64_t, 3>{0, 0, 0}));
  EXPECT_TRUE(std::isnan(c.state().first_projection_t[0]));
  EXPECT_EQ(c.state().phihat_raw, p.adaptation.phi_lo);
  auto in = restInput();
  in.Y_q.setOnes();
  const double dt = 0.01;
  // Outward at the lower bound: (21) freezes every parameter, three steps.
  in.q = StewartVector6::Constant(kLn2);  // Omega = -Gamma 1.8 = [-1.8, -3.6, -7.2]
  StewartParamVector raw = p.adaptation.phi_lo;
  for (int k = 0; k < 3; ++k) {
    const StewartParamVector before = c.state().phihat;
    const auto out = stepController(c, 0.5 + dt * k, dt, in);
    EXPECT_EQ(c.state().phihat, StewartParamVector(fc::stepProjectedEuler(before, out.omega, p.adaptation.box(), dt)));
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(out.projection_froze[static_cast<std::size_t>(i)]);
      EXPECT_FALSE(out.projection_clamped[static_cast<std::size_t>(i)]);
    }
    raw += dt * out.omega;
  }
  const auto& s = c.state();
  EXPECT_EQ(s.phihat, p.adaptation.phi_lo);  // held at the bound
  EXPECT_EQ(s.projection_freeze_count, (std::array<std::int64_t, 3>{3, 3, 3}));
  EXPECT_EQ(s.projection_clamp_count, (std::array<std::int64_t, 3>{0, 0, 0}));
  EXPECT_EQ(s.projection_count, (std::array<std::int64_t, 3>{3, 3, 3}));
  EXPECT_EQ(s.first_projection_t[0], 0.5);
  EXPECT_TRUE(s.max_abs_omega_projected.isApprox(1.8 * StewartParamVector(1.0, 2.0, 4.0), 1e-14));
  // The raw law would have gone below the bound by 3 dt |Omega|.
  EXPECT_TRUE(s.phihat_raw.isApprox(raw, 1e-15));
  EXPECT_TRUE(s.phihat_raw.isApprox(p.adaptation.phi_lo - 3 * dt * 1.8 * StewartParamVector(1.0, 2.0, 4.0), 1e-14));
  EXPECT_EQ(s.phihat_raw_min, s.phihat_raw);
  EXPECT_EQ(s.phihat_raw_max, p.adaptation.phi_lo);

  // Inward: released, the projection does not act.
  in.q = StewartVector6::Constant(-kLn2);  // Omega = +[1.8, 3.6, 7.2]
  auto out = stepController(c, 1.0, dt, in);
  EXPECT_EQ(out.phihat_dot, out.omega);
  EXPECT_EQ(c.state().projection_count, (std::array<std::int64_t, 3>{3, 3, 3}));
  // A step of 1.2 s from inside (phihat = [1.018, 1.036, 1.072]) overshoots the upper
  // bound 5 for parameters 1 and 2 (1.036 + 4.32, 1.072 + 8.64) but not for 0
  // (1.018 + 2.16): those two are clamped.
  const StewartParamVector before = c.state().phihat;
  out = stepController(c, 1.01, 1.2, in);
  EXPECT_EQ(c.state().phihat, StewartParamVector(fc::stepProjectedEuler(before, out.omega, p.adaptation.box(), 1.2)));
  EXPECT_FALSE(out.projection_clamped[0]);
  EXPECT_TRUE(out.projection_clamped[1]);
  EXPECT_TRUE(out.projection_clamped[2]);
  EXPECT_FALSE(out.projection_froze[1]);  // the step started inside: (21) itself did not act
  EXPECT_EQ(c.state().projection_clamp_count, (std::array<std::int64_t, 3>{0, 1, 1}));
  EXPECT_EQ(c.state().projection_count, (std::array<std::int64_t, 3>{3, 4, 4}));
  EXPECT_EQ(c.state().phihat[2], p.adaptation.phi_hi[2]);
  EXPECT_GT(c.state().phihat_raw_max[2], p.adaptation.phi_hi[2]);  // raw law beyond the upper bound
  c.reset();
  EXPECT_EQ(c.state().projection_count, (std::array<std::int64_t, 3>{0, 0, 0}));
  EXPECT_EQ(c.state().phihat_raw, p.adaptation.phi_lo);
  EXPECT_TRUE(std::isnan(c.state().first_projection_t[2]));
}

// Lyapunov function (24) for the decoupled toy plant M = m I, C = 0, J_L = I, Y constant.
double lyapunov24(const fc::TcacParams& p, double m, const StewartVector6& dq, const StewartVector6& qdot,
                  const StewartParamVector& phitilde) {
  const StewartVector6 T1 = fc::computeTanh(p.K_P1.cwiseProduct(dq));
  double V = 0.5 * m * qdot.squaredNorm() + p.adaptation.eps * m * T1.dot(qdot);
  for (int i = 0; i < 6; ++i) {
    V += p.L_P1[i] / p.K_P1[i] * fc::lnCosh(p.K_P1[i] * dq[i]);
    V += p.L_P2[i] * fc::integrateTanhSig(dq[i], p.K_P2[i], p.alpha);
  }
  for (int i = 0; i < 3; ++i) {
    V += 0.5 * phitilde[i] * phitilde[i] / p.adaptation.Gamma[i];
  }
  return V;
}

TEST(AdaptiveLaw, LyapunovDerivativeIsFreeOfTheParameterError) {
  // Toy plant m q'' = J tau - Y phi with M = m I, C = 0, J_L = I. Along the closed loop the
  // derivative of (24) must equal (see the derivation in stewart_controllers.hpp)
  //   W = -q'^T L_D TD - eps T1^T (L_P1 T1 + L_P2 T2 + L_D TD) + eps m sum_i K_P1,i sech^2(K_P1,i dq_i) q'_i^2,
  // for EVERY phihat: the adaptive law cancels the phitilde terms. With the opposite sign of
  // (20) they would add 2 phitilde^T Y^T (q' + eps T1) instead, and this test fails.
  auto p = smallTcac();
  p.K_P1 = (StewartVector6() << 1.0, 2.0, 0.5, 1.0, 1.5, 1.0).finished();
  p.K_P2 = (StewartVector6() << 1.0, 0.5, 2.0, 1.0, 1.0, 3.0).finished();
  p.K_D = (StewartVector6() << 1.0, 1.0, 2.0, 0.5, 1.0, 1.0).finished();
  p.alpha = 0.6;
  const double m = 2.0;
  StewartRegressor Y;
  Y << 0.3, 0.1, 0.0,
       0.0, 0.8, 0.2,
       1.0, 0.5, 0.5,
      -0.2, 0.0, 0.4,
       0.1, -0.3, 0.0,
       0.0, 0.2, 0.9;
  const StewartParamVector phi(2.5, 1.5, 3.0);
  StewartVector6 qd = (StewartVector6() << 0.3, 0.2, 0.6, 0.2, 0.5, 1.0).finished();
  StewartVector6 dq = (StewartVector6() << 0.3, -0.2, 0.6, 0.2, -0.5, 1.0).finished();
  StewartVector6 qdot = (StewartVector6() << -0.4, 0.1, 0.3, -0.2, 0.6, -0.1).finished();

  double V_dot_first = 0.0;
  for (int trial = 0; trial < 3; ++trial) {
    const StewartParamVector phihat = trial == 0 ? StewartParamVector(2.0, 3.0, 4.0)
                                    : trial == 1 ? StewartParamVector(1.2, 4.5, 1.1)
                                                 : StewartParamVector(4.9, 1.3, 2.6);
    p.adaptation.phihat0 = phihat;
    fc::StewartAdaptiveController c(p);
    fc::StewartControllerInput in;
    in.q = qd + dq;
    in.q_des = qd;
    in.qdot = qdot;
    in.J_L_q.setIdentity();
    in.Y_q = Y;
    const auto out = stepController(c, 0.0, 1e-3, in);
    ASSERT_EQ(out.phihat_dot, out.omega);  // interior: projection inactive
    const StewartVector6 qddot = (out.F_applied - Y * phi) / m;
    const StewartParamVector phitilde = phi - phihat;
    const StewartParamVector phitilde_dot = -out.phihat_dot;
    // Central difference of V along the flow (q', q'', phitilde'), h = 1e-5: truncation
    // ~h^2 |V'''| / 6 ~ 1e-9 here, roundoff ~1e-16 |V| / h ~ 1e-10; tolerance 1e-7.
    const double h = 1e-5;
    const double Vp = lyapunov24(p, m, dq + h * qdot, qdot + h * qddot, phitilde + h * phitilde_dot);
    const double Vm = lyapunov24(p, m, dq - h * qdot, qdot - h * qddot, phitilde - h * phitilde_dot);
    const double V_dot = (Vp - Vm) / (2.0 * h);

    const StewartVector6 T1 = fc::computeTanh(p.K_P1.cwiseProduct(dq));
    const StewartVector6 T2 = fc::computeTanh(p.K_P2.cwiseProduct(fc::computeSig(dq, p.alpha)));
    const StewartVector6 TD = fc::computeTanh(p.K_D.cwiseProduct(qdot));
    const StewartVector6 S1 = fc::computeSech2(p.K_P1.cwiseProduct(dq));
    double W = -qdot.dot(p.L_D.cwiseProduct(TD)) -
               p.adaptation.eps * T1.dot(p.L_P1.cwiseProduct(T1) + p.L_P2.cwiseProduct(T2) + p.L_D.cwiseProduct(TD));
    for (int i = 0; i < 6; ++i) {
      W += p.adaptation.eps * m * p.K_P1[i] * S1[i] * qdot[i] * qdot[i];
    }
    EXPECT_NEAR(V_dot, W, 1e-7) << "phihat = " << phihat.transpose();
    if (trial == 0) {
      V_dot_first = V_dot;
    } else {
      EXPECT_NEAR(V_dot, V_dot_first, 2e-7);  // independent of phihat
    }
  }
}

TEST(AdaptiveLaw, ClosedLoopToyConvergesWithEstimatesInBounds) {
  // Decoupled toy m q'' = tau - Y phi (J_L = I), gains satisfying Conditions 1 and 2 of
  // Theorem 1 with m_bar = m: m eps^2 = 0.5 <= L_P1/K_P1 = 20, eps = 0.5 <= L_P1/(K_D L_D) = 2.
  // Y is well conditioned (Y^T Y = 9 [[3,1,1],[1,3,1],[1,1,3]], eigenvalues 45, 18, 18), so
  // Y phihat = Y phi at rest forces phihat = phi. Semi-implicit Euler, dt = 1e-3, 30 s.
  // Checks: the estimates stay in the box at every step; V of (24) never increases from one
  // sample to the next (every 10 steps); the error and the parameter error shrink.
  // Measured (this toy): max|dq| = 1.5e-2 at 10 s, 9.5e-4 at 30 s; ||phitilde|| 0.44 -> 0.08.
  // The end phase is slow on purpose of the law, not of the test: near rest the P2 term
  // (|dq|^alpha) holds a parameter error with a tiny dq, and the adaptation signal scales
  // with eps Tanh(K_P1 dq), so phitilde decays algebraically, not exponentially.
  auto p = smallTcac();
  p.L_P1.setConstant(20.0);
  p.L_P2.setConstant(20.0);
  p.L_D.setConstant(10.0);
  p.alpha = 0.6;
  p.adaptation.Gamma.setConstant(2.0);
  p.adaptation.phihat0 = p.adaptation.phi_lo;
  const double m = 2.0;
  const auto conds = fc::evaluateTheorem1Conditions(p, m);
  ASSERT_TRUE(conds.condition1);
  ASSERT_TRUE(conds.condition2);
  StewartRegressor Y;
  Y << 3.0, 0.0, 0.0,
       0.0, 3.0, 0.0,
       0.0, 0.0, 3.0,
       3.0, 3.0, 0.0,
       0.0, 3.0, 3.0,
       3.0, 0.0, 3.0;
  const StewartParamVector phi(2.5, 1.5, 3.0);
  fc::StewartAdaptiveController c(p);
  fc::StewartControllerInput in;
  in.q_des = (StewartVector6() << 0.3, 0.2, 0.6, 0.2, 0.5, 1.0).finished();
  in.q = (StewartVector6() << 0.6, 0.4, 1.2, 0.4, 1.0, 2.0).finished();  // section 4's q(0)
  in.qdot.setZero();
  in.J_L_q.setIdentity();
  in.Y_q = Y;
  const double dt = 1e-3;
  double V_prev = std::numeric_limits<double>::infinity();
  double dq_10 = 0.0;
  double phitilde_10 = 0.0;
  for (int k = 0; k <= 30000; ++k) {
    const auto out = stepController(c, k * dt, dt, in);
    ASSERT_TRUE(p.adaptation.box().contains(c.state().phihat)) << "step " << k;
    // V at (q, q', phihat) of this step, every 10 steps (the quadrature in V dominates the
    // run time); rounding in V is ~1e-15 (terms of order 1-40).
    if (k % 10 == 0) {
      const double V = lyapunov24(p, m, in.q - in.q_des, in.qdot, phi - out.phihat);
      ASSERT_LE(V, V_prev + 1e-12) << "V increased at step " << k;
      V_prev = V;
    }
    if (k == 10000) {
      dq_10 = (in.q - in.q_des).cwiseAbs().maxCoeff();
      phitilde_10 = (phi - out.phihat).norm();
    }
    const StewartVector6 qddot = (out.F_applied - Y * phi) / m;
    in.qdot += dt * qddot;
    in.q += dt * in.qdot;
  }
  const double dq_30 = (in.q - in.q_des).cwiseAbs().maxCoeff();
  const double phitilde_30 = (phi - c.state().phihat).norm();
  EXPECT_LT(dq_30, 2e-3);
  EXPECT_LT(dq_30, 0.2 * dq_10);
  EXPECT_LT(phitilde_30, 0.5 * phitilde_10);
  EXPECT_LT(in.qdot.cwiseAbs().maxCoeff(), 1e-3);
}

// ---- AC and Remark 4 -----------------------------------------------------------------------

TEST(Ac, TermsAndAdaptiveLaw) {
  fc::AcParams p;
  p.L_P.setConstant(10.0);
  p.L_D.setConstant(30.0);
  p.adaptation = smallTcac().adaptation;
  fc::StewartAdaptiveController c(p);
  auto in = restInput();
  in.q = (StewartVector6() << kLn2, 0.0, 0.0, 0.0, 0.0, -kLn2).finished();
  in.qdot = (StewartVector6() << 0.0, kLn2, 0.0, 0.0, 0.0, 0.0).finished();
  in.Y_q.setOnes();
  const auto out = stepController(c, 0.0, 1e-3, in);
  // F = Y phihat - 10 Tanh(dq) - 30 Tanh(q'); Y phihat = 9 on every axis.
  EXPECT_NEAR(out.F[0], 9.0 - 6.0, 1e-13);
  EXPECT_NEAR(out.F[1], 9.0 - 18.0, 1e-13);
  EXPECT_NEAR(out.F[2], 9.0, 1e-13);
  EXPECT_NEAR(out.F[5], 9.0 + 6.0, 1e-13);
  EXPECT_EQ(out.F_P2, StewartVector6::Zero());
  // Omega = -Gamma Y^T (q' + eps Tanh(dq)) = -Gamma (ln2 + 0.5 (0.6 - 0.6)) = -Gamma ln 2.
  EXPECT_TRUE(out.omega.isApprox(-kLn2 * StewartParamVector(1.0, 2.0, 4.0), 1e-14));
}

TEST(Ac, TcacReducesToAcAsRemark4States) {
  // Remark 4: alpha = 1, K_P1 = K_P2 = K_D = I, L_P1 + L_P2 = L_P turns (17) into (22).
  // alpha must be < 1 for TCAC, so alpha = 1 - 1e-12: sig(x)^alpha differs from x by
  // ~1e-12 |x ln|x||, i.e. < 1e-11 relative here. Both laws also share the adaptive law.
  auto tp = smallTcac();
  tp.alpha = 1.0 - 1e-12;
  tp.L_P1.setConstant(7.0);
  tp.L_P2.setConstant(13.0);
  fc::AcParams ap;
  ap.L_P.setConstant(20.0);
  ap.L_D = tp.L_D;
  ap.adaptation = tp.adaptation;
  fc::StewartAdaptiveController tc(tp);
  fc::StewartAdaptiveController ac(ap);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 50; ++k) {
    fc::StewartControllerInput in;
    for (int i = 0; i < 6; ++i) {
      in.q[i] = 2.0 * u(rng);
      in.q_des[i] = u(rng);
      in.qdot[i] = u(rng);
      for (int j = 0; j < 6; ++j) in.J_L_q(i, j) = (i == j ? 1.0 : 0.0) + 0.2 * u(rng);
      for (int j = 0; j < 3; ++j) in.Y_q(i, j) = u(rng);
    }
    const auto o1 = stepController(tc, k * 1e-2, 1e-2, in);
    const auto o2 = stepController(ac, k * 1e-2, 1e-2, in);
    EXPECT_LT((o1.F - o2.F).norm(), 1e-9 * (1.0 + o2.F.norm()));
    EXPECT_LT((o1.tau - o2.tau).norm(), 1e-9 * (1.0 + o2.tau.norm()));
    EXPECT_LT((o1.omega - o2.omega).norm(), 1e-12 * (1.0 + o2.omega.norm()));
  }
  EXPECT_LT((tc.state().phihat - ac.state().phihat).norm(), 1e-10);
}

// ---- bound (39) ----------------------------------------------------------------------------

TEST(Bound39, NormsOfHandMadeMatrices) {
  // J_L = [[1,1,1],[0,1,0],[0,0,1]] (+) I3: J_L^{-T} = [[1,0,0],[-1,1,0],[-1,0,1]] (+) I3,
  // max row sum 2; J_L^{-1} would have 3, so this pins the transpose.
  StewartMatrix6 J = StewartMatrix6::Identity();
  J(0, 1) = 1.0;
  J(0, 2) = 1.0;
  EXPECT_NEAR(fc::computeInverseJacobianInfNorm(J), 2.0, 1e-15);
  StewartRegressor Y = StewartRegressor::Zero();
  Y(2, 0) = 9.81;
  Y(2, 1) = -6.0;
  Y(4, 2) = 20.0;
  EXPECT_EQ(fc::computeRegressorInfNorm(Y), 20.0);
  StewartMatrix6 S = StewartMatrix6::Identity();
  S(2, 2) = 0.0;
  EXPECT_THROW(fc::computeInverseJacobianInfNorm(S), std::domain_error);
}

TEST(Bound39, PapersNumbers) {
  // (39) with Table 1 and the section 4 bounds: ||phi_bar||_2 = sqrt(1300^2 + 108^2 + 72^2)
  // = sqrt(1706848); TCAC gains sum 1e6 + 1e6 + 4.5e4, AC 2e6 + 4.5e4 (equal by design).
  const double zeta_J = 0.2;
  const double zeta_Y = 10.0;
  const double phi_norm = std::sqrt(1706848.0);
  EXPECT_NEAR(fc::computeTauBound39(fc::TcacParams{}, zeta_J, zeta_Y),
              zeta_J * (zeta_Y * phi_norm + 2.045e6), 1e-6);
  EXPECT_NEAR(fc::computeTauBound39(fc::AcParams{}, zeta_J, zeta_Y),
              zeta_J * (zeta_Y * phi_norm + 2.045e6), 1e-6);
  EXPECT_THROW(fc::computeTauBound39(fc::TcacParams{}, -1.0, zeta_Y), std::invalid_argument);
}

TEST(Bound39, BoundsTheUnsaturatedCommand) {
  // The inequality itself: at random configurations (random well-conditioned J_L, random Y,
  // random states, random phihat in the box), max_i |tau_unsaturated_i| <= (39) evaluated
  // with zeta_J = ||J^{-1}||_inf and zeta_Y = ||Y||_inf at that configuration.
  fc::TcacParams p;
  p.actuator.saturate = false;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  double max_ratio = 0.0;
  for (int k = 0; k < 200; ++k) {
    p.adaptation.phihat0 = p.adaptation.phi_lo +
        (p.adaptation.phi_hi - p.adaptation.phi_lo).cwiseProduct(StewartParamVector(u01(rng), u01(rng), u01(rng)));
    fc::StewartAdaptiveController c(p);
    fc::StewartControllerInput in;
    for (int i = 0; i < 6; ++i) {
      in.q[i] = 3.0 * u(rng);
      in.q_des[i] = u(rng);
      in.qdot[i] = 3.0 * u(rng);
      for (int j = 0; j < 6; ++j) in.J_L_q(i, j) = (i == j ? 1.0 : 0.0) + 0.3 * u(rng);
      for (int j = 0; j < 3; ++j) in.Y_q(i, j) = 10.0 * u(rng);
    }
    const auto out = stepController(c, 0.0, 1e-3, in);
    const double bound = fc::computeTauBound39(p, fc::computeInverseJacobianInfNorm(in.J_L_q),
                                               fc::computeRegressorInfNorm(in.Y_q));
    const double peak = out.tau_unsaturated.cwiseAbs().maxCoeff();
    EXPECT_LE(peak, bound * (1.0 + 1e-12)) << "trial " << k;
    max_ratio = std::max(max_ratio, peak / bound);
  }
  // The bound is not vacuous: some trial comes within a factor 3 of it.
  EXPECT_GT(max_ratio, 1.0 / 3.0);
}

TEST(Theorem1, PapersGainsViolateConditions1And2) {
  // With Table 1 and m_bar = the platform mass 1216.9 kg (a lower bound on lambda_max(M)):
  // Condition 1: m_bar eps^2 = 1216.9 * 2.5e5 = 3.04225e8 > L_P1/K_P1 = 1e6.
  // Condition 2: eps = 500 > L_P1 / (K_D L_D) = 1e6 / 4.5e4 = 22.2.
  const auto c = fc::evaluateTheorem1Conditions(fc::TcacParams{}, 1216.9);
  EXPECT_NEAR(c.condition1_lhs, 3.04225e8, 1e-3);
  EXPECT_EQ(c.condition1_rhs, 1e6);
  EXPECT_FALSE(c.condition1);
  EXPECT_EQ(c.condition2_lhs, 500.0);
  EXPECT_NEAR(c.condition2_rhs, 1e6 / 4.5e4, 1e-9);
  EXPECT_FALSE(c.condition2);
}

// ---- validation ------------------------------------------------------------------------------

TEST(StewartParams, ValidationNamesTheField) {
  auto expectField = [](fc::TcacParams p, const std::string& field) {
    const std::string msg = thrownMessage([&] { p.validate(); });
    EXPECT_NE(msg.find(field), std::string::npos) << "message: " << msg;
  };
  fc::TcacParams p;
  p.L_P1[2] = 0.0;
  expectField(p, "L_P1[2]");
  p = {};
  p.L_D[0] = -1.0;
  expectField(p, "L_D[0]");
  p = {};
  p.K_P2[5] = std::numeric_limits<double>::quiet_NaN();
  expectField(p, "K_P2[5]");
  p = {};
  p.alpha = 1.0;
  expectField(p, "alpha");
  p = {};
  p.alpha = 0.0;
  expectField(p, "alpha");
  p = {};
  p.adaptation.Gamma[1] = 0.0;
  expectField(p, "Gamma[1]");
  p = {};
  p.adaptation.eps = 0.0;
  expectField(p, "eps");
  p = {};
  p.adaptation.phi_lo[2] = 72.0;
  expectField(p, "phi_lo[2]");
  p = {};
  p.adaptation.phihat0[0] = 1300.5;
  expectField(p, "phihat0[0]");
  p = {};
  p.actuator.tau_max = 0.0;
  expectField(p, "tau_max");
  p = {};
  p.actuator.max_condition_number = 0.5;
  expectField(p, "max_condition_number");
  // The constructor validates.
  p = {};
  p.alpha = 1.5;
  EXPECT_THROW(fc::StewartAdaptiveController{p}, std::invalid_argument);
  fc::AcParams a;
  a.L_P[4] = 0.0;
  const std::string msg = thrownMessage([&] { fc::StewartAdaptiveController{a}; });
  EXPECT_NE(msg.find("L_P[4]"), std::string::npos) << msg;
}

TEST(StewartControllers, StepArgumentValidation) {
  fc::StewartAdaptiveController c(smallTcac());
  auto in = restInput();
  EXPECT_THROW(stepController(c, 0.0, 0.0, in), std::invalid_argument);
  EXPECT_THROW(stepController(c, 0.0, -1e-3, in), std::invalid_argument);
  EXPECT_THROW(stepController(c, std::numeric_limits<double>::infinity(), 1e-3, in), std::invalid_argument);
  in.qdot[2] = std::numeric_limits<double>::quiet_NaN();
  const std::string msg = thrownMessage([&] { stepController(c, 0.0, 1e-3, in); });
  EXPECT_NE(msg.find("qdot"), std::string::npos) << msg;
  EXPECT_EQ(c.state().steps, 0);  // a rejected step changes nothing
}

TEST(StewartControllers, ResetRestoresInitialEstimate) {
  fc::StewartAdaptiveController c(smallTcac());
  auto in = restInput();
  in.q.setConstant(0.5);
  in.Y_q.setOnes();
  stepController(c, 0.0, 0.1, in);
  ASSERT_NE(c.state().phihat, smallTcac().adaptation.phihat0);
  c.reset();
  EXPECT_EQ(c.state().phihat, smallTcac().adaptation.phihat0);
  EXPECT_EQ(c.state().steps, 0);
}

// ---- config (control/model/serialize.hpp through scenarios/common/config_archive.hpp) -----------

TEST(StewartParamsConfig, RoundTripAndPartialOverride) {
  fc::TcacParams p = smallTcac();
  p.K_P1[3] = 2.5;
  const Json j = toConfigJson(p);
  fc::TcacParams back;  // Table 1 defaults, every key overwritten
  readConfig(j, back, "test");
  EXPECT_EQ(back.L_P1, p.L_P1);
  EXPECT_EQ(back.K_P1, p.K_P1);
  EXPECT_EQ(back.alpha, p.alpha);
  EXPECT_EQ(back.adaptation.Gamma, p.adaptation.Gamma);
  EXPECT_EQ(back.adaptation.phihat0, p.adaptation.phihat0);
  EXPECT_EQ(back.actuator.tau_max, p.actuator.tau_max);
  EXPECT_EQ(toConfigJson(back), j);

  // Partial override on top of the Table 1 defaults; a scalar gain means s * I.
  fc::TcacParams over;
  readConfig(Json::parse(R"({"alpha": 0.7, "L_P1": 2e6,
      "adaptation": {"Gamma": [1, 2, 3]}, "actuator": {"tau_max": 4e5}})"), over, "test");
  EXPECT_EQ(over.alpha, 0.7);
  EXPECT_EQ(over.L_P1, StewartVector6::Constant(2e6));
  EXPECT_EQ(over.L_P2, StewartVector6::Constant(1e6));  // untouched default
  EXPECT_EQ(over.adaptation.Gamma, StewartParamVector(1.0, 2.0, 3.0));
  EXPECT_EQ(over.adaptation.eps, 500.0);
  EXPECT_EQ(over.actuator.tau_max, 4e5);

  // phihat0 follows an overridden phi_lo unless given.
  fc::AcParams lo;
  readConfig(Json::parse(R"({"adaptation": {"phi_lo": [1100, 70, 40]}})"), lo, "test");
  EXPECT_EQ(lo.adaptation.phihat0, StewartParamVector(1100.0, 70.0, 40.0));
  EXPECT_EQ(lo.L_P, StewartVector6::Constant(2e6));
  fc::AcParams both;
  readConfig(Json::parse(R"({"adaptation": {"phi_lo": [1100, 70, 40], "phihat0": [1200, 80, 50]}})"), both, "test");
  EXPECT_EQ(both.adaptation.phihat0, StewartParamVector(1200.0, 80.0, 50.0));
}

TEST(StewartParamsConfig, RejectsBadInput) {
  // Keys and types: a ConfigError naming the dotted key, when read.
  const auto readError = [](const char* text) {
    fc::TcacParams p;
    return fbsim::testing::thrownMessage<ConfigError>([&] { readConfig(Json::parse(text), p, "test"); });
  };
  EXPECT_NE(readError(R"({"alpah": 0.6})").find("unknown key 'alpah'"), std::string::npos);
  EXPECT_NE(readError(R"({"adaptation": {"epsilon": 1}})").find("unknown key 'adaptation.epsilon'"), std::string::npos);
  EXPECT_NE(readError(R"({"L_D": [1, 2, 3]})").find("'L_D' must be a number s (for s*I) or an array of 6 numbers"),
            std::string::npos);
  EXPECT_NE(readError(R"({"alpha": "big"})").find("'alpha' must be a number"), std::string::npos);
  // Values: the parameters' validate() after reading, naming the field.
  const auto validateError = [](const char* text) {
    fc::TcacParams p;
    readConfig(Json::parse(text), p, "test");
    return thrownMessage([&] { p.validate(); });
  };
  EXPECT_NE(validateError(R"({"alpha": 1.2})").find("alpha"), std::string::npos);
  EXPECT_NE(validateError(R"({"adaptation": {"phihat0": [0, 62, 31]}})").find("phihat0"), std::string::npos);
}
