// Computed-torque controller for the Stewart platform (control/stewart_computed_torque.hpp).
// Closed loop on the analytic plant (control/model/stewart_dynamics.hpp, classical RK4 at
// h = 1e-3 s, the law evaluated at every RK4 stage with the exact stage state, i.e. the
// continuous-time law): with the exact model the error follows e'' + K_D e' + K_P e = 0
// (compared with the closed-form critically damped solution) and a sinusoid is tracked;
// with a 10 % error in the platform mass or a leg-part inertia it does not (the check can
// fail). Saturation per leg, refusal of bad parameters / inputs / singular J_L, the config keys.
#include "control/stewart_computed_torque.hpp"

#include "control/model/stewart_dynamics.hpp"
#include "control/model/stewart_gravity.hpp"
#include "control/model/stewart_kinematics.hpp"
#include "control/parsers/stewart_geometry_file.hpp"
#include "controller_step.hpp"
#include "scenarios/common/config_archive.hpp"
#include "stewart_test_support.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace fc = fbsim::control;
using fbsim::testing::stepController;

namespace {

using fbsim::testing::report;
using fbsim::testing::stewartPreset;

constexpr double kH = 1e-3;  // [s] RK4 step
constexpr double kOmegaN = 10.0;  // [rad/s] of the default gains

fc::StewartVector6 vec6(double a, double b, double c, double d, double e, double f) {
  fc::StewartVector6 v;
  v << a, b, c, d, e, f;
  return v;
}

// Controller input at (q, q') from the PLANT's geometry (as the scenario builds it).
fc::StewartControllerInput plantInput(const fc::StewartGeometry& plant, const fc::StewartVector6& q,
                                      const fc::StewartVector6& qdot, const fc::StewartVector6& qd) {
  fc::StewartKinematicsData kin;
  fc::StewartControllerInput in;
  in.q = q;
  in.qdot = qdot;
  in.q_des = qd;
  in.Y_q = fc::computeStewartGravityRegressor(plant, q, kin);  // also fills kin.J_L_q
  in.J_L_q = kin.J_L_q;
  return in;
}

// Closed loop: the analytic plant under the controller, the law at every RK4 stage.
fc::StewartRk4Result runClosedLoop(const fc::StewartGeometry& plant, fc::StewartComputedTorqueController& ctl,
                                   const fc::StewartVector6& q0, const fc::StewartVector6& qdot0,
                                   const fc::StewartVector6& q_set, double t_end) {
  const auto tau = [&](double t, const fc::StewartVector6& q, const fc::StewartVector6& qdot) {
    return stepController(ctl, t, kH, plantInput(plant, q, qdot, q_set)).tau;
  };
  return fc::integrateStewartRk4(plant, q0, qdot0, tau, t_end, kH, {}, 1);
}

// Closed-form solution of e'' + 2 w e' + w^2 e = 0: e(t) = (e0 + (e0' + w e0) t) exp(-w t).
fc::StewartVector6 criticallyDamped(const fc::StewartVector6& e0, const fc::StewartVector6& edot0, double w,
                                    double t) {
  return ((e0 + (edot0 + w * e0) * t) * std::exp(-w * t)).eval();
}

// max over the samples of ||e(t) - e_lin(t)||_inf / ||e0||_inf.
double deviationFromLinear(const fc::StewartRk4Result& r, const std::function<fc::StewartVector6(double)>& q_des,
                           const fc::StewartVector6& e0, const fc::StewartVector6& edot0) {
  double worst = 0.0;
  for (const auto& s : r.samples) {
    const fc::StewartVector6 e = s.q - q_des(s.t);
    worst = std::max(worst, (e - criticallyDamped(e0, edot0, kOmegaN, s.t)).cwiseAbs().maxCoeff());
  }
  return worst / e0.cwiseAbs().maxCoeff();
}

// The same error dynamics integrated by the same RK4 at the same step, per axis on
// [e, e'] (for a set point the closed loop's stage accelerations are exactly
// -K_D e' - K_P e of the stage states, so in exact arithmetic RK4 on the plant and RK4 on
// the linear system produce the same e_n: what is left is rounding and model error).
std::vector<fc::StewartVector6> discreteLinear(const fc::StewartVector6& e0, const fc::StewartVector6& edot0, double w,
                                               int steps) {
  const double kp = w * w, kd = 2.0 * w;
  std::vector<fc::StewartVector6> out{e0};
  fc::StewartVector6 e = e0, v = edot0;
  const auto acc = [&](const fc::StewartVector6& x, const fc::StewartVector6& xd) {
    return (-kd * xd - kp * x).eval();
  };
  for (int n = 0; n < steps; ++n) {
    const fc::StewartVector6 k1e = v, k1v = acc(e, v);
    const fc::StewartVector6 k2e = v + 0.5 * kH * k1v, k2v = acc(e + 0.5 * kH * k1e, k2e);
    const fc::StewartVector6 k3e = v + 0.5 * kH * k2v, k3v = acc(e + 0.5 * kH * k2e, k3e);
    const fc::StewartVector6 k4e = v + kH * k3v, k4v = acc(e + kH * k3e, k4e);
    e += kH / 6.0 * (k1e + 2.0 * k2e + 2.0 * k3e + k4e);
    v += kH / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    out.push_back(e);
  }
  return out;
}

// Set-point task of the exact-model / perturbed-model checks.
const fc::StewartVector6 kQSet = vec6(0.02, -0.01, 0.03, 0.02, -0.03, 0.01);
const fc::StewartVector6 kE0 = vec6(0.01, -0.02, 0.015, 0.02, -0.01, 0.03);
const fc::StewartVector6 kEdot0 = vec6(0.05, 0.0, -0.05, 0.0, 0.1, -0.02);

struct SetPointResult {
  double closed_form = 0.0;  ///< max ||e - e_closed_form||_inf / ||e0||_inf
  double discrete = 0.0;     ///< max ||e - e_RK4_linear||_inf / ||e0||_inf
  fc::StewartControllerState state;
};

SetPointResult setPointRun(const fc::StewartGeometry& plant, const fc::StewartGeometry& model, double t_end) {
  fc::StewartComputedTorqueController ctl({}, model);
  const auto r = runClosedLoop(plant, ctl, kQSet + kE0, kEdot0, kQSet, t_end);
  SetPointResult res;
  res.state = ctl.state();
  res.closed_form = deviationFromLinear(r, [](double) { return kQSet; }, kE0, kEdot0);
  const auto lin = discreteLinear(kE0, kEdot0, kOmegaN, r.steps);
  EXPECT_EQ(r.samples.size(), lin.size());
  for (std::size_t n = 0; n < std::min(lin.size(), r.samples.size()); ++n)
    res.discrete = std::max(res.discrete, (r.samples[n].q - kQSet - lin[n]).cwiseAbs().maxCoeff());
  res.discrete /= kE0.cwiseAbs().maxCoeff();
  return res;
}

template <typename Exception, typename F>
void expectThrowWith(F&& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one mentioning '" << needle << "'";
  } catch (const Exception& err) {
    EXPECT_NE(std::string(err.what()).find(needle), std::string::npos)
        << "message '" << err.what() << "' does not mention '" << needle << "'";
  }
}

}  // namespace

// ---- defaults and the law at one state ------------------------------------------------------

TEST(StewartComputedTorque, DefaultsAreCriticallyDampedAtTenRadPerSecond) {
  const fc::StewartComputedTorqueParams p;
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(p.K_P[i], kOmegaN * kOmegaN);
    EXPECT_EQ(p.K_D[i], 2.0 * kOmegaN);
    EXPECT_EQ(p.K_D[i] * p.K_D[i], 4.0 * p.K_P[i]);  // zeta = 1
  }
  EXPECT_EQ(p.actuator.tau_max, fc::StewartActuatorParams{}.tau_max);
  EXPECT_EQ(p.actuator.max_condition_number, fc::StewartActuatorParams{}.max_condition_number);
  EXPECT_TRUE(p.actuator.saturate);
  EXPECT_EQ(p.gravity, fc::kStewartGravity);
  EXPECT_NO_THROW(p.validate());
}

TEST(StewartComputedTorque, OneStepIsTheInverseDynamicsOfTheCommandedAcceleration) {
  for (const std::string name : {"mathworks", "lebret36"}) {
    SCOPED_TRACE(name);
    const fc::StewartGeometry g = stewartPreset(name);
    fc::StewartComputedTorqueController ctl({}, g);
    const fc::StewartVector6 q = vec6(0.05, -0.04, 0.03, 0.06, -0.05, 0.08);
    const fc::StewartVector6 qdot = vec6(0.2, -0.1, 0.15, -0.2, 0.1, 0.3);
    fc::StewartDesiredMotion des;
    des.q = vec6(0.01, 0.02, -0.03, 0.0, 0.04, -0.02);
    des.qdot = vec6(-0.1, 0.05, 0.0, 0.1, 0.0, -0.05);
    des.qddot = vec6(0.5, -0.3, 0.2, -0.4, 0.6, 0.1);
    const auto in = plantInput(g, q, qdot, fc::StewartVector6::Zero());
    const auto out = stepController(ctl, 0.1, kH, in, des);

    const fc::StewartVector6 e = q - des.q, edot = qdot - des.qdot;
    const fc::StewartVector6 v = des.qddot - 20.0 * edot - 100.0 * e;
    const auto dyn = fc::computeStewartDynamics(g, q, qdot);
    const fc::StewartVector6 F = dyn.M * v + dyn.C * qdot + dyn.G;
    const double Fscale = F.cwiseAbs().maxCoeff();
    EXPECT_LE((out.F - F).cwiseAbs().maxCoeff(), 1e-12 * Fscale);
    EXPECT_LE((out.F - (out.F_gravity - out.F_P1 - out.F_P2 - out.F_D)).cwiseAbs().maxCoeff(), 1e-12 * Fscale);
    EXPECT_LE((out.F_gravity - dyn.G).cwiseAbs().maxCoeff(), 1e-12 * Fscale);
    EXPECT_LE((in.J_L_q.transpose() * out.tau_unsaturated - F).cwiseAbs().maxCoeff(), 1e-10 * Fscale);
    EXPECT_EQ(out.n_saturated, 0);
    EXPECT_EQ(out.tau, out.tau_unsaturated);
    EXPECT_LE((out.F_applied - F).cwiseAbs().maxCoeff(), 1e-10 * Fscale);
    // The exact plant driven by tau accelerates as commanded.
    const fc::StewartVector6 qddot = fc::stewartForwardDynamics(g, q, qdot, out.tau);
    EXPECT_LE((qddot - v).cwiseAbs().maxCoeff(), 1e-9 * v.cwiseAbs().maxCoeff());
    EXPECT_EQ(out.phihat, fc::stewartMassParameters(g));
    EXPECT_EQ(out.condition_number_J_L, fc::computeConditionNumber(in.J_L_q));
    EXPECT_EQ(ctl.lastTerms().v, v);
    EXPECT_EQ(ctl.lastTerms().e, e);
    EXPECT_EQ(ctl.state().steps, 1);
    EXPECT_EQ(ctl.state().last_t, 0.1);
  }
}

TEST(StewartComputedTorque, SetPointUsesInputQdWithZeroDesiredRatesAndTrajectorySetterMatchesOverload) {
  const fc::StewartGeometry g = stewartPreset("mathworks");
  const fc::StewartVector6 q = vec6(0.05, -0.04, 0.03, 0.06, -0.05, 0.08);
  const fc::StewartVector6 qdot = vec6(0.2, -0.1, 0.15, -0.2, 0.1, 0.3);
  const auto in = plantInput(g, q, qdot, kQSet);

  fc::StewartComputedTorqueController a({}, g), b({}, g), c({}, g);
  fc::StewartDesiredMotion set_point;
  set_point.q = kQSet;
  EXPECT_EQ(stepController(a, 0.0, kH, in).tau, stepController(b, 0.0, kH, in, set_point).tau);

  const auto traj = [](double t) {
    fc::StewartDesiredMotion d;
    d.q = fc::StewartVector6::Constant(0.01 * std::sin(t));
    d.qdot = fc::StewartVector6::Constant(0.01 * std::cos(t));
    d.qddot = fc::StewartVector6::Constant(-0.01 * std::sin(t));
    return d;
  };
  c.setDesiredTrajectory(traj);
  EXPECT_TRUE(c.hasDesiredTrajectory());
  const auto via_setter = stepController(c, 0.7, kH, in);  // in.q_des ignored
  const auto via_overload = stepController(b, 0.7, kH, in, traj(0.7));
  EXPECT_EQ(via_setter.tau, via_overload.tau);
  EXPECT_EQ(c.lastTerms().desired.qddot, traj(0.7).qddot);
  c.clearDesiredTrajectory();
  EXPECT_FALSE(c.hasDesiredTrajectory());
  EXPECT_EQ(stepController(c, 0.0, kH, in).tau, stepController(a, 0.0, kH, in).tau);
}

// ---- closed loop on the analytic plant ------------------------------------------------------

TEST(StewartComputedTorque, ExactModelSetPointFollowsTheLinearErrorDynamics) {
  // mathworks (the paper's platform) over 1 s = 10 / omega_n, lebret36 over 0.5 s.
  for (const auto& [name, t_end] : {std::pair<std::string, double>{"mathworks", 1.0}, {"lebret36", 0.5}}) {
    SCOPED_TRACE(name);
    const fc::StewartGeometry g = stewartPreset(name);
    const SetPointResult res = setPointRun(g, g, t_end);
    report("exact_setpoint_deviation_closed_form_rel_" + name, res.closed_form);
    report("exact_setpoint_deviation_rk4_linear_rel_" + name, res.discrete);
    EXPECT_LE(res.closed_form, 1e-6);  // what is left is RK4's own error on the linear system
    EXPECT_LE(res.discrete, 1e-9);     // and against the same RK4 on it: rounding only
    EXPECT_EQ(res.state.steps_with_saturation, 0);  // no leg saturated: the linear solution applies
    EXPECT_EQ(res.state.steps, 4 * static_cast<std::int64_t>(std::lround(t_end / kH)));  // one call per RK4 stage
  }
}

TEST(StewartComputedTorque, ExactModelTracksASinusoid) {
  const fc::StewartGeometry g = stewartPreset("mathworks");
  const fc::StewartVector6 c = vec6(0.0, 0.01, -0.02, 0.0, 0.01, 0.0);
  const fc::StewartVector6 a = vec6(0.05, 0.04, 0.03, 0.04, 0.05, 0.06);
  const fc::StewartVector6 w = vec6(2.0, 2.5, 3.0, 1.5, 2.2, 1.8);
  const fc::StewartVector6 ph = vec6(0.0, 0.5, 1.0, 1.5, 2.0, 2.5);
  const auto traj = [=](double t) {
    fc::StewartDesiredMotion d;
    for (int i = 0; i < 6; ++i) {
      d.q[i] = c[i] + a[i] * std::sin(w[i] * t + ph[i]);
      d.qdot[i] = a[i] * w[i] * std::cos(w[i] * t + ph[i]);
      d.qddot[i] = -a[i] * w[i] * w[i] * std::sin(w[i] * t + ph[i]);
    }
    return d;
  };
  fc::StewartComputedTorqueController ctl({}, g);
  ctl.setDesiredTrajectory(traj);
  const fc::StewartVector6 e0 = vec6(1e-3, -1e-3, 2e-3, -1e-3, 1e-3, 2e-3);
  const fc::StewartVector6 edot0 = fc::StewartVector6::Zero();
  // Transient: ||e_lin(2 s)|| = 21 exp(-20) * 2e-3 = 8.7e-11; measured over [2, 2.5] s.
  const double t_end = 2.5, t_transient = 2.0;
  const auto r = runClosedLoop(g, ctl, traj(0.0).q + e0, traj(0.0).qdot + edot0, fc::StewartVector6::Zero(), t_end);

  double max_e_after = 0.0, max_e_linear_after = 0.0;
  for (const auto& s : r.samples) {
    if (s.t < t_transient - 1e-12) continue;
    max_e_after = std::max(max_e_after, (s.q - traj(s.t).q).cwiseAbs().maxCoeff());
    max_e_after = std::max(max_e_after, (s.qdot - traj(s.t).qdot).cwiseAbs().maxCoeff() / kOmegaN);
    max_e_linear_after =
        std::max(max_e_linear_after, criticallyDamped(e0, edot0, kOmegaN, s.t).cwiseAbs().maxCoeff());
  }
  const double dev = deviationFromLinear(r, [&](double t) { return traj(t).q; }, e0, edot0);
  report("tracking_error_after_transient", max_e_after);
  report("tracking_linear_solution_after_transient", max_e_linear_after);
  report("tracking_deviation_from_linear_rel", dev);
  EXPECT_LE(max_e_after, 1e-8);
  EXPECT_LE(dev, 1e-6);
  EXPECT_EQ(ctl.state().steps_with_saturation, 0);
}

TEST(StewartComputedTorque, TenPercentModelErrorBreaksTheLinearErrorDynamics) {
  const fc::StewartGeometry plant = stewartPreset("mathworks");
  const double t_end = 0.5;
  const SetPointResult exact = setPointRun(plant, plant, t_end);

  fc::StewartGeometry heavy_platform = plant;
  heavy_platform.platform_mass *= 1.1;
  fc::StewartGeometry lower_inertia = plant;
  lower_inertia.leg_lower.inertia_principal *= 1.1;
  fc::StewartGeometry upper_inertia = plant;
  upper_inertia.leg_upper.inertia_principal *= 1.1;

  const SetPointResult mass = setPointRun(plant, heavy_platform, t_end);
  const SetPointResult lower = setPointRun(plant, lower_inertia, t_end);
  const SetPointResult upper = setPointRun(plant, upper_inertia, t_end);
  report("exact_deviation_closed_form_rel_0.5s", exact.closed_form);
  report("platform_mass_plus10pct_deviation_rel", mass.closed_form);
  report("lower_leg_inertia_plus10pct_deviation_rel", lower.closed_form);
  report("upper_leg_inertia_plus10pct_deviation_rel", upper.closed_form);
  EXPECT_LE(exact.closed_form, 1e-6);
  // Each fails the 1e-6 check that the exact model passes, by more than a factor of 10,
  // and deviates by more than 1e5 times the exact model's deviation.
  for (const SetPointResult* r : {&mass, &lower, &upper}) {
    EXPECT_EQ(r->state.steps_with_saturation, 0);
    EXPECT_GT(r->closed_form, 1e-5);
    EXPECT_GT(r->closed_form, 1e5 * exact.closed_form);
    EXPECT_GT(r->discrete, 1e-5);
  }
}

// ---- saturation --------------------------------------------------------------------------------

TEST(StewartComputedTorque, SaturationClampsPerLegAndCounts) {
  const fc::StewartGeometry g = stewartPreset("mathworks");
  const fc::StewartVector6 q = vec6(0.05, -0.04, 0.03, 0.06, -0.05, 0.08);
  const fc::StewartVector6 qdot = vec6(0.2, -0.1, 0.15, -0.2, 0.1, 0.3);
  const auto in = plantInput(g, q, qdot, kQSet);
  fc::StewartComputedTorqueController free_ctl({}, g);
  const fc::StewartVector6 tau_u = stepController(free_ctl, 0.0, kH, in).tau;
  ASSERT_GT(tau_u.cwiseAbs().minCoeff(), 10.0);

  // Tiny tau_max: every leg clamped, counted per leg and per step.
  {
    fc::StewartComputedTorqueParams p;
    p.actuator.tau_max = 1.0;
    fc::StewartComputedTorqueController ctl(p, g);
    for (int k = 0; k < 3; ++k) {
      const auto out = stepController(ctl, k * kH, kH, in);
      EXPECT_EQ(out.n_saturated, 6);
      EXPECT_EQ(out.tau_unsaturated, tau_u);
      for (int i = 0; i < 6; ++i) {
        EXPECT_TRUE(out.saturated[static_cast<std::size_t>(i)]);
        EXPECT_EQ(out.tau[i], tau_u[i] > 0 ? 1.0 : -1.0);
      }
      EXPECT_LE((out.F_applied - in.J_L_q.transpose() * out.tau).cwiseAbs().maxCoeff(), 1e-12);
    }
    for (int i = 0; i < 6; ++i) EXPECT_EQ(ctl.state().saturation_count[static_cast<std::size_t>(i)], 3);
    EXPECT_EQ(ctl.state().steps_with_saturation, 3);
    EXPECT_EQ(ctl.state().steps, 3);
    EXPECT_EQ(ctl.state().max_abs_tau_unsaturated, tau_u.cwiseAbs().maxCoeff());
    ctl.reset();
    EXPECT_EQ(ctl.state().steps, 0);
    EXPECT_EQ(ctl.state().saturation_count[0], 0);
  }
  // tau_max between the smallest and the largest |tau_i|: only the legs above it clamp.
  {
    fc::StewartComputedTorqueParams p;
    p.actuator.tau_max = 0.5 * (tau_u.cwiseAbs().minCoeff() + tau_u.cwiseAbs().maxCoeff());
    fc::StewartComputedTorqueController ctl(p, g);
    const auto out = stepController(ctl, 0.0, kH, in);
    int expected = 0;
    for (int i = 0; i < 6; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const bool above = std::abs(tau_u[i]) > p.actuator.tau_max;
      expected += above ? 1 : 0;
      EXPECT_EQ(out.saturated[ui], above) << "leg " << i;
      EXPECT_EQ(ctl.state().saturation_count[ui], above ? 1 : 0);
      EXPECT_EQ(out.tau[i], above ? std::copysign(p.actuator.tau_max, tau_u[i]) : tau_u[i]);
    }
    EXPECT_GT(expected, 0);
    EXPECT_LT(expected, 6);
    EXPECT_EQ(out.n_saturated, expected);
  }
  // saturate = false: nothing clamped even with a tiny bound.
  {
    fc::StewartComputedTorqueParams p;
    p.actuator.tau_max = 1.0;
    p.actuator.saturate = false;
    fc::StewartComputedTorqueController ctl(p, g);
    const auto out = stepController(ctl, 0.0, kH, in);
    EXPECT_EQ(out.n_saturated, 0);
    EXPECT_EQ(out.tau, tau_u);
    EXPECT_EQ(ctl.state().steps_with_saturation, 0);
  }
}

// ---- refusals -----------------------------------------------------------------------------------

TEST(StewartComputedTorque, SingularJacobianIsRefused) {
  const fc::StewartGeometry g = stewartPreset("mathworks");
  auto in = plantInput(g, fc::StewartVector6::Zero(), fc::StewartVector6::Zero(), fc::StewartVector6::Zero());
  fc::StewartComputedTorqueController ctl({}, g);
  fc::StewartControllerInput singular = in;
  singular.J_L_q.row(3) = singular.J_L_q.row(1);  // two legs with the same rate row
  expectThrowWith<fc::StewartSingularityError>([&] { (void)stepController(ctl, 0.0, kH, singular); }, "J_L_q is singular");
  // cond just above the limit (1e8) is refused, and accepted with a larger limit.
  fc::StewartControllerInput ill = in;
  ill.J_L_q = fc::StewartMatrix6::Identity();
  ill.J_L_q(5, 5) = 1e-9;
  expectThrowWith<fc::StewartSingularityError>([&] { (void)stepController(ctl, 0.0, kH, ill); }, "max_condition_number");
  EXPECT_EQ(ctl.state().steps, 0);  // refused steps are not counted
  fc::StewartComputedTorqueParams p;
  p.actuator.max_condition_number = 1e10;
  fc::StewartComputedTorqueController tolerant(p, g);
  EXPECT_NO_THROW((void)stepController(tolerant, 0.0, kH, ill));
}

TEST(StewartComputedTorque, BadParametersAreRefusedNamingTheField) {
  const fc::StewartGeometry g = stewartPreset("mathworks");
  const auto bad = [&](const std::function<void(fc::StewartComputedTorqueParams&)>& edit, const std::string& needle) {
    fc::StewartComputedTorqueParams p;
    edit(p);
    expectThrowWith<std::invalid_argument>([&] { p.validate(); }, needle);
    expectThrowWith<std::invalid_argument>([&] { fc::StewartComputedTorqueController ctl(p, g); }, needle);
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  bad([](auto& p) { p.K_P[2] = 0.0; }, "StewartComputedTorqueParams.K_P[2]");
  bad([](auto& p) { p.K_P[0] = -1.0; }, "StewartComputedTorqueParams.K_P[0]");
  bad([&](auto& p) { p.K_P[5] = inf; }, "StewartComputedTorqueParams.K_P[5]");
  bad([&](auto& p) { p.K_D[0] = nan; }, "StewartComputedTorqueParams.K_D[0]");
  bad([](auto& p) { p.K_D[4] = -20.0; }, "StewartComputedTorqueParams.K_D[4]");
  bad([](auto& p) { p.gravity = -9.81; }, "StewartComputedTorqueParams.gravity");
  bad([&](auto& p) { p.gravity = nan; }, "StewartComputedTorqueParams.gravity");
  bad([](auto& p) { p.actuator.tau_max = 0.0; }, "StewartComputedTorqueParams.actuator.tau_max");
  bad([](auto& p) { p.actuator.max_condition_number = 0.5; },
      "StewartComputedTorqueParams.actuator.max_condition_number");

  // Constructor: dynamics options and the model geometry.
  fc::StewartDynamicsOptions o;
  o.gravity = 0.0;
  expectThrowWith<std::invalid_argument>([&] { fc::StewartComputedTorqueController ctl({}, g, o); },
                                         "options.gravity");
  fc::StewartComputedTorqueParams zero_g;
  zero_g.gravity = 0.0;
  EXPECT_NO_THROW((void)fc::StewartComputedTorqueController(zero_g, g, o));
  fc::StewartDynamicsOptions o2;
  o2.cross_inertia = -1.0;
  expectThrowWith<std::invalid_argument>([&] { fc::StewartComputedTorqueController ctl({}, g, o2); },
                                         "cross_inertia");
  fc::StewartGeometry broken = g;
  broken.platform_mass = -1.0;
  EXPECT_THROW((void)fc::StewartComputedTorqueController({}, broken), fc::StewartGeometryError);
  fc::StewartComputedTorqueController ctl({}, g);
  expectThrowWith<std::invalid_argument>([&] { ctl.setDesiredTrajectory(nullptr); }, "empty");
}

TEST(StewartComputedTorque, NonFiniteInputsAreRefusedNamingTheField) {
  const fc::StewartGeometry g = stewartPreset("mathworks");
  const auto good = plantInput(g, fc::StewartVector6::Zero(), fc::StewartVector6::Zero(), kQSet);
  fc::StewartComputedTorqueController ctl({}, g);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const auto bad = [&](const std::function<void(fc::StewartControllerInput&)>& edit, const std::string& needle) {
    fc::StewartControllerInput in = good;
    edit(in);
    expectThrowWith<std::invalid_argument>([&] { (void)stepController(ctl, 0.0, kH, in); }, needle);
    expectThrowWith<std::invalid_argument>([&] { (void)stepController(ctl, 0.0, kH, in, fc::StewartDesiredMotion{}); }, needle);
  };
  bad([&](auto& in) { in.q[3] = nan; }, "input q(3,0)");
  bad([&](auto& in) { in.qdot[0] = inf; }, "input qdot(0,0)");
  bad([&](auto& in) { in.q_des[5] = nan; }, "input q_des(5,0)");
  bad([&](auto& in) { in.J_L_q(2, 4) = nan; }, "input J_L_q(2,4)");
  bad([&](auto& in) { in.Y_q(1, 2) = -inf; }, "input Y_q(1,2)");
  expectThrowWith<std::invalid_argument>([&] { (void)stepController(ctl, nan, kH, good); }, "t is not finite");
  expectThrowWith<std::invalid_argument>([&] { (void)stepController(ctl, 0.0, 0.0, good); }, "dt must be finite and > 0");
  expectThrowWith<std::invalid_argument>([&] { (void)stepController(ctl, 0.0, nan, good); }, "dt must be finite and > 0");

  fc::StewartDesiredMotion d;
  d.q[1] = nan;
  expectThrowWith<std::invalid_argument>([&] { (void)stepController(ctl, 0.0, kH, good, d); }, "desired q(1,0)");
  d = {};
  d.qdot[2] = inf;
  expectThrowWith<std::invalid_argument>([&] { (void)stepController(ctl, 0.0, kH, good, d); }, "desired qdot(2,0)");
  d = {};
  d.qddot[4] = nan;
  expectThrowWith<std::invalid_argument>([&] { (void)stepController(ctl, 0.0, kH, good, d); }, "desired qddot(4,0)");
  ctl.setDesiredTrajectory([nan](double) {
    fc::StewartDesiredMotion m;
    m.qddot[0] = nan;
    return m;
  });
  expectThrowWith<std::invalid_argument>([&] { (void)stepController(ctl, 0.0, kH, good); }, "desired trajectory");
  EXPECT_EQ(ctl.state().steps, 0);
}

// ---- config (control/model/serialize.hpp through scenarios/common/config_archive.hpp) ----------

TEST(StewartComputedTorque, ConfigRoundTripAndKeyErrors) {
  using fbsim::scenario::ConfigError;
  using fbsim::scenario::Json;
  using fbsim::scenario::readConfig;
  using fbsim::scenario::toConfigJson;
  fc::StewartComputedTorqueParams p;
  p.K_P = vec6(50, 60, 70, 80, 90, 100);
  p.K_D = vec6(14, 15, 16, 17, 18, 19.5);
  p.actuator.tau_max = 1234.5;
  p.actuator.max_condition_number = 1e6;
  p.actuator.saturate = false;
  p.gravity = 9.80665;
  const Json j = toConfigJson(p);
  for (const char* key : {"K_P", "K_D", "actuator", "gravity"}) EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j.size(), 4u);
  fc::StewartComputedTorqueParams back;
  readConfig(j, back, "test");
  EXPECT_EQ(back.K_P, p.K_P);
  EXPECT_EQ(back.K_D, p.K_D);
  EXPECT_EQ(back.actuator.tau_max, p.actuator.tau_max);
  EXPECT_EQ(back.actuator.max_condition_number, p.actuator.max_condition_number);
  EXPECT_EQ(back.actuator.saturate, p.actuator.saturate);
  EXPECT_EQ(back.gravity, p.gravity);
  EXPECT_EQ(toConfigJson(back), j);

  // Only the keys present override; a number is s I.
  fc::StewartComputedTorqueParams q;
  readConfig(Json::parse(R"({"K_P": 4.0})"), q, "test");
  EXPECT_EQ(q.K_P, fc::StewartVector6::Constant(4.0));
  EXPECT_EQ(q.K_D, fc::StewartComputedTorqueParams{}.K_D);
  fc::StewartComputedTorqueParams r;
  readConfig(Json::object(), r, "test");
  EXPECT_EQ(toConfigJson(r), toConfigJson(fc::StewartComputedTorqueParams{}));

  // Keys and types: a ConfigError naming the dotted key, when read.
  const auto refuseRead = [](const char* text, const std::string& needle) {
    fc::StewartComputedTorqueParams x;
    expectThrowWith<ConfigError>([&] { readConfig(Json::parse(text), x, "test"); }, needle);
  };
  refuseRead(R"({"K_I": 1.0})", "test: unknown key 'K_I'");
  refuseRead(R"({"actuator": {"tau_mx": 1.0}})", "test: unknown key 'actuator.tau_mx'");
  refuseRead(R"({"K_D": [1, 2]})", "'K_D' must be a number s (for s*I) or an array of 6 numbers");
  refuseRead(R"([1, 2])", "must be a JSON object");
  refuseRead(R"({"gravity": "down"})", "'gravity' must be a number");
  // Values: validate() after reading, naming the field.
  const auto refuseValue = [](const char* text, const std::string& needle) {
    fc::StewartComputedTorqueParams x;
    readConfig(Json::parse(text), x, "test");
    expectThrowWith<std::invalid_argument>([&] { x.validate(); }, needle);
  };
  refuseValue(R"({"K_P": -1})", "StewartComputedTorqueParams.K_P[0]");
  refuseValue(R"({"gravity": -1})", "StewartComputedTorqueParams.gravity");
  refuseValue(R"({"actuator": {"tau_max": 0}})", "tau_max");
}
