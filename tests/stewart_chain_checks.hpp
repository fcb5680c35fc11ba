#pragma once
// The three physics checks of the Bullet Stewart platform against the analytic
// task-space dynamics (control/model/stewart_dynamics.hpp), as functions shared by the tests
// (tests/test_stewart_closed_chain.cpp) and the table in docs/stewart.md
// (bench/bench_stewart_closure.cpp):
//  (a) one-step task-space acceleration vs M^-1 (J_L^T tau - C q' - G);
//  (b) an open-loop forced motion vs the analytic model integrated by RK4;
//  (c) energy: T + V - (work of the leg forces) along Bullet's motion.
// `model_geometry` is what the analytic side believes; pass a perturbed copy to show a
// check fails for a wrong mass or inertia.

#include "control/model/stewart_dynamics.hpp"
#include "tests/stewart_chain_fixture.hpp"

#include <cmath>
#include <random>

namespace fbsim::testing {

using control::StewartVector6;

/// Bullet's task-space acceleration at (q, q') under tau: one step of dt and one of dt/2
/// from the same state, (q'_after - q') / h each, combined by Richardson extrapolation
/// (2 a(dt/2) - a(dt)) to remove the first-order term of the step.
inline StewartVector6 bulletTaskAcceleration(const control::StewartGeometry& g, const ChainSetting& s,
                                             const StewartVector6& q, const StewartVector6& qdot,
                                             const StewartVector6& tau, double dt) {
  auto oneStep = [&](double h) {
    StewartChain chain(g, s, h, q, qdot);
    chain.step(tau);
    return StewartVector6((chain.measure().qdot - qdot) / h);
  };
  return 2.0 * oneStep(0.5 * dt) - oneStep(dt);
}

struct AccelerationCheck {
  double worst_relative = 0.0;  ///< max over states of |a_bullet - a_model| / |a_model|
  int states = 0;
};

/// (a) at `n` random states (poses within 0.3 m / 0.3 rad of home, task rates up to
/// `rate` per axis, leg forces = static + up to `force` N per leg).
inline AccelerationCheck checkAccelerations(const control::StewartGeometry& plant, const control::StewartGeometry& model,
                                            const ChainSetting& s, int n, unsigned seed, double dt = 1e-4,
                                            double rate = 0.5, double force = 5e3) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  AccelerationCheck out;
  for (int k = 0; k < n; ++k) {
    StewartVector6 q, qdot, dtau;
    for (int a = 0; a < 6; ++a) {
      q(a) = 0.3 * u(rng);
      qdot(a) = rate * u(rng);
      dtau(a) = force * u(rng);
    }
    const StewartVector6 tau = staticLegForces(plant, q) + dtau;
    const StewartVector6 a_bullet = bulletTaskAcceleration(plant, s, q, qdot, tau, dt);
    const StewartVector6 a_model = control::stewartForwardDynamics(model, q, qdot, tau);
    out.worst_relative = std::max(out.worst_relative, (a_bullet - a_model).norm() / a_model.norm());
    ++out.states;
  }
  return out;
}

/// The open-loop forcing of (b) and (c): static forces of the start pose plus
/// amplitude * sin(2 pi t + i pi / 3) on leg i (an unstable, tumbling motion for large
/// amplitudes; every body, inertia and axis is exercised).
inline StewartVector6 openLoopForce(const StewartVector6& tau_static, double amplitude, double t) {
  StewartVector6 tau = tau_static;
  for (int i = 0; i < 6; ++i) tau(i) += amplitude * std::sin(2.0 * M_PI * t + i * M_PI / 3.0);
  return tau;
}

/// Starting pose of (b) and (c): off home in every axis, at rest.
inline StewartVector6 trajectoryStartPose() {
  StewartVector6 q;
  q << 0.05, -0.04, 0.1, 0.05, -0.06, 0.08;
  return q;
}

/// Bullet's final pose at dt under the forcing of (b).
inline StewartVector6 finalPose(const control::StewartGeometry& plant, const ChainSetting& s, double dt, double t_end,
                                double amplitude) {
  const StewartVector6 q0 = trajectoryStartPose();
  const StewartVector6 tau_static = staticLegForces(plant, q0);
  StewartChain chain(plant, s, dt, q0, StewartVector6::Zero());
  const long n = std::lround(t_end / dt);
  for (long k = 0; k < n; ++k) chain.step(openLoopForce(tau_static, amplitude, k * dt));
  return chain.measure().q;
}

/// (b) Distance [m] of a final platform position to the reference's.
inline double trajectoryPositionError(const StewartVector6& q, const control::StewartRk4Result& reference) {
  return (q.head<3>() - reference.final_state.q.head<3>()).norm();
}

/// (b) extrapolated: Richardson 2 q(dt/2) - q(dt) of Bullet's final pose against the
/// reference's, largest component [m or rad]. For a first-order step that converges to
/// the reference this is O(dt^2); a wrong model or a non-physical push leaves an error
/// that does not shrink.
inline double richardsonTrajectoryError(const StewartVector6& q_dt, const StewartVector6& q_half_dt,
                                        const control::StewartRk4Result& reference) {
  StewartVector6 d = 2.0 * q_half_dt - q_dt - reference.final_state.q;
  // The angles of the three may sit on branches 2 pi apart (yaw is unwrapped along each run).
  for (int a = 3; a < 6; ++a) d(a) -= 2.0 * M_PI * std::round(d(a) / (2.0 * M_PI));
  return d.cwiseAbs().maxCoeff();
}

/// The same from Bullet runs at dt and dt/2 made here.
inline double richardsonTrajectoryError(const control::StewartGeometry& plant, const ChainSetting& s, double dt,
                                        double t_end, double amplitude, const control::StewartRk4Result& reference) {
  return richardsonTrajectoryError(finalPose(plant, s, dt, t_end, amplitude),
                                   finalPose(plant, s, 0.5 * dt, t_end, amplitude), reference);
}

/// The analytic reference of (b): RK4 at step h under the same forcing.
inline control::StewartRk4Result trajectoryReference(const control::StewartGeometry& plant,
                                                     const control::StewartGeometry& model, double t_end,
                                                     double amplitude, double h) {
  const StewartVector6 q0 = trajectoryStartPose();
  const StewartVector6 tau_static = staticLegForces(plant, q0);
  return control::integrateStewartRk4(
      model, q0, StewartVector6::Zero(),
      [&](double t, const StewartVector6&, const StewartVector6&) { return openLoopForce(tau_static, amplitude, t); },
      t_end, h);
}

struct EnergyCheck {
  double worst_balance = 0.0;  ///< [J] max |E(t) - E(0) - W(t)| along the run
  double energy_scale = 0.0;   ///< [J] max kinetic energy along the run (the scale of the error)
  std::vector<double> balance;  ///< [J] E(t) - E(0) - W(t) after each step
};

/// (c) Along Bullet's motion under openLoopForce (amplitude 0: the static forces of the
/// start pose only, constant), E = T + V from the analytic model at Bullet's measured
/// states and W = int tau . L' dt (trapezoid on Bullet's leg rates). For constant forces
/// tau . L' is an exact differential, so E - W is conserved by the physics.
/// With unforced = true no leg force acts at all (tau = 0: the platform falls under
/// gravity from the start pose with initial rates qdot0, T + V is conserved).
inline EnergyCheck checkEnergy(const control::StewartGeometry& plant, const control::StewartGeometry& model,
                               const ChainSetting& s, double dt, double t_end, double amplitude,
                               bool unforced = false, const StewartVector6& qdot0 = StewartVector6::Zero()) {
  const StewartVector6 q0 = trajectoryStartPose();
  const StewartVector6 tau_static = unforced ? StewartVector6::Zero() : staticLegForces(plant, q0);
  if (unforced) amplitude = 0.0;
  StewartChain chain(plant, s, dt, q0, qdot0);
  auto st = chain.measure();
  const double E0 = control::stewartTotalEnergy(model, st.q, st.qdot);
  double W = 0.0;
  StewartVector6 Ld_prev = chain.model().legRates();
  EnergyCheck out;
  const long n = std::lround(t_end / dt);
  for (long k = 0; k < n; ++k) {
    const StewartVector6 tau = openLoopForce(tau_static, amplitude, k * dt);
    chain.step(tau);
    st = chain.measure();
    const StewartVector6 Ld = chain.model().legRates();
    // Power over the step: the force held during the step times the mean leg rate.
    W += 0.5 * dt * tau.dot(Ld + Ld_prev);
    Ld_prev = Ld;
    const double E = control::stewartTotalEnergy(model, st.q, st.qdot);
    out.worst_balance = std::max(out.worst_balance, std::abs(E - E0 - W));
    out.balance.push_back(E - E0 - W);
    out.energy_scale = std::max(out.energy_scale, control::stewartKineticEnergy(model, st.q, st.qdot));
  }
  return out;
}

/// Richardson combination of the energy balance at dt and dt/2 (same horizon): the
/// first-order part of a first-order step cancels, max_t |2 B_{dt/2}(t) - B_dt(t)| is
/// O(dt^2) when the physics and the model agree, while an error in the model (or a
/// non-physical push) leaves a part that does not shrink with dt and stays.
inline double richardsonEnergyBalance(const EnergyCheck& coarse, const EnergyCheck& fine) {
  double worst = 0.0;
  for (std::size_t k = 0; k < coarse.balance.size() && 2 * k + 1 < fine.balance.size(); ++k)
    worst = std::max(worst, std::abs(2.0 * fine.balance[2 * k + 1] - coarse.balance[k]));
  return worst;
}

/// A copy of `g` with one mass or inertia scaled by `factor`: which = "platform_mass",
/// "platform_Ixx", "platform_Izz", "lower_mass", "lower_Ixx", "upper_mass", "upper_Ixx".
inline control::StewartGeometry perturbed(control::StewartGeometry g, const std::string& which, double factor) {
  if (which == "platform_mass") g.platform_mass *= factor;
  else if (which == "platform_Ixx") g.platform_inertia_principal.x() *= factor;
  else if (which == "platform_Izz") g.platform_inertia_principal.z() *= factor;
  else if (which == "lower_mass") g.leg_lower.mass *= factor;
  else if (which == "lower_Ixx") { g.leg_lower.inertia_principal.x() *= factor; g.leg_lower.inertia_principal.y() *= factor; }
  else if (which == "upper_mass") g.leg_upper.mass *= factor;
  else if (which == "upper_Ixx") { g.leg_upper.inertia_principal.x() *= factor; g.leg_upper.inertia_principal.y() *= factor; }
  else throw std::invalid_argument("perturbed: unknown parameter " + which);
  return g;
}

}  // namespace fbsim::testing
