// The closed chain's dynamics: the Bullet Stewart platform (six U-P legs closed on the
// platform, defaults of the scenario) against an independent reference, the analytic
// task-space dynamics M, C, G of control/model/stewart_dynamics.hpp (Lagrange in the task
// coordinates, leg parts and universal-joint crosses included):
//  - the static hold of the neutral pose under its static leg forces;
//  - (a) one-step task-space accelerations at random states of both presets;
//  - (b) an open-loop forced, tumbling motion converging to the RK4-integrated model at
//    first order in dt;
//  - (c) energy: T + V conserved along an unforced motion, and T + V minus the work of
//    the leg forces along a forced one.
// Each check is also run with a wrong ingredient (the old legs-follow-the-platform
// projection, a 10 % error in a mass or inertia of the reference) and must then fail:
// the checks can tell. Numbers per loop-closure option: docs/stewart.md
// (build/bench/bench_stewart_closure).

#include "tests/stewart_chain_checks.hpp"

#include <gtest/gtest.h>

#include <cstdio>

namespace fbsim::testing {
namespace {

ChainSetting oldKinematicProjection() {
  ChainSetting s = scenarioDefaultSetting();
  s.name = "legs kinematic";
  s.closure = Closure::kLegsKinematic;
  return s;
}

// The scenario's alternative solver: Bullet's sequential impulses, 5 sweeps.
ChainSetting sequentialImpulses() {
  ChainSetting s = scenarioDefaultSetting();
  s.name = "sequential impulses";
  s.solver = engine::ConstraintSolverType::kSequentialImpulse;
  s.iterations = 5;
  return s;
}

const std::vector<std::string> kParameters{"platform_mass", "platform_Ixx", "platform_Izz", "lower_mass",
                                           "lower_Ixx",     "upper_mass",   "upper_Ixx"};

// With constant leg forces the neutral pose is an unstable equilibrium (a perturbation
// grows about as e^(3.9 t)), so a 2 s hold within 1e-7 m and 1e-7 rad needs every step
// to leave the platform still to ~1e-11: the loops closed without pushing anything.
TEST(StewartClosedChain, DefaultsHoldThePlatformAtRestFor2s) {
  for (const std::string name : {"mathworks", "lebret36"}) {
    const auto g = stewartPreset(name);
    const auto d = measureStaticHold(g, scenarioDefaultSetting(), 1e-3, 2.0);
    std::printf("%s hold: %.3e m, %.3e rad\n", name.c_str(), d.position, d.rotation);
    EXPECT_LT(d.position, 1e-7) << name;
    EXPECT_LT(d.rotation, 1e-7) << name;
  }
  // The same with Bullet's sequential impulses, which leave each step's loops open by
  // the drift the projection removes.
  const auto si = measureStaticHold(stewartPreset("mathworks"), sequentialImpulses(), 1e-3, 2.0);
  EXPECT_LT(si.position, 1e-7);
  EXPECT_LT(si.rotation, 1e-7);
  // The old projection (legs overwritten from the platform twist) after those steps lets
  // it wander. (After the direct solve, whose steps leave the loops closed at the
  // velocity level, it holds too: 5e-9 rad.)
  ChainSetting old = sequentialImpulses();
  old.name = "legs kinematic, sequential impulses";
  old.closure = Closure::kLegsKinematic;
  const auto d = measureStaticHold(stewartPreset("mathworks"), old, 1e-3, 2.0);
  EXPECT_GT(d.rotation, 1e-3);
}

// (a) Tolerance 1e-6 relative: the Richardson combination of a dt = 1e-4 s and a
// 5e-5 s step leaves O(dt^2) of the acceleration's rate of change (measured 5e-8 at
// 100 states per preset); a 10 % error in any mass or inertia moves the acceleration by
// 1e-3 or more, the old projection by 1e-2.
TEST(StewartClosedChain, TaskAccelerationsEqualTheAnalyticModel) {
  for (const std::string name : {"mathworks", "lebret36"}) {
    const auto g = stewartPreset(name);
    const auto a = checkAccelerations(g, g, scenarioDefaultSetting(), 100, 21);
    std::printf("%s (a): worst relative %.3e over %d states\n", name.c_str(), a.worst_relative, a.states);
    EXPECT_LT(a.worst_relative, 1e-6) << name;
    EXPECT_EQ(a.states, 100);
  }
  const auto g = stewartPreset("mathworks");
  const auto old = checkAccelerations(g, g, oldKinematicProjection(), 10, 22);
  EXPECT_GT(old.worst_relative, 1e-4) << "the old projection must fail (a)";
  for (const auto& p : kParameters) {
    const auto wrong = checkAccelerations(g, perturbed(g, p, 1.1), scenarioDefaultSetting(), 10, 23);
    std::printf("(a) with 10%% error in %s: %.3e\n", p.c_str(), wrong.worst_relative);
    EXPECT_GT(wrong.worst_relative, 1e-5) << "a 10% error in " << p << " must fail (a)";
  }
}

// (b) Open loop: static forces + 2000 sin(2 pi t + i pi/3) N for 1 s (the platform
// tumbles). Bullet's step is first order, so the distance to the RK4 reference (h =
// 5e-4 s; bench_stewart_closure prints its self-check against h/2) must halve with dt:
// ratios in [1.8, 2.2]; at
// dt = 1 ms it is 1.9e-3 m (bound 3e-3 m). The Richardson combination of dt = 1 ms and
// 0.5 ms removes that first-order part: its distance to the reference is O(dt^2)
// (measured below 1e-5), while the old projection (which converges to another
// trajectory) or a 10 % error in a mass or inertia of the reference leaves 1e-4 or more.
TEST(StewartClosedChain, ForcedMotionConvergesToTheAnalyticModelAtFirstOrder) {
  const auto g = stewartPreset("mathworks");
  const double t_end = 1.0, amplitude = 2000.0;
  const auto ref = trajectoryReference(g, g, t_end, amplitude, 5e-4);
  // Bullet's final poses at dt = 1, 0.5, 0.25 ms, made once and judged against every reference.
  StewartVector6 q_final[3];
  double e[3];
  for (int k = 0; k < 3; ++k) {
    q_final[k] = finalPose(g, scenarioDefaultSetting(), 1e-3 / (1 << k), t_end, amplitude);
    e[k] = trajectoryPositionError(q_final[k], ref);
  }
  std::printf("(b) distance at t_end: dt 1ms %.3e, 0.5ms %.3e, 0.25ms %.3e m\n", e[0], e[1], e[2]);
  EXPECT_LT(e[0], 3e-3);
  EXPECT_GT(e[0] / e[1], 1.8);
  EXPECT_LT(e[0] / e[1], 2.2);
  EXPECT_GT(e[1] / e[2], 1.8);
  EXPECT_LT(e[1] / e[2], 2.2);

  const double extrapolated = richardsonTrajectoryError(q_final[0], q_final[1], ref);
  std::printf("(b) Richardson (1 ms, 0.5 ms): %.3e\n", extrapolated);
  EXPECT_LT(extrapolated, 1e-5);
  const double old = richardsonTrajectoryError(g, oldKinematicProjection(), 1e-3, t_end, amplitude, ref);
  std::printf("(b) Richardson, old projection: %.3e\n", old);
  EXPECT_GT(old, 1e-4) << "the old projection must fail (b)";
  for (const auto& p : kParameters) {
    const auto wrong_ref = trajectoryReference(g, perturbed(g, p, 1.1), t_end, amplitude, 5e-4);
    const double w = richardsonTrajectoryError(q_final[0], q_final[1], wrong_ref);
    std::printf("(b) Richardson with 10%% error in %s: %.3e\n", p.c_str(), w);
    EXPECT_GT(w, 1e-4) << "a 10% error in " << p << " must fail (b)";
  }
}

// (b) with the direct solver (World's solver "direct": the rows solved by one
// factorisation, the velocity projection in the projected positions' metric, its
// factorisation reused by the next solve): the same first order and the same bound on
// the Richardson-extrapolated distance to the analytic model as the default setting.
TEST(StewartClosedChain, DirectSolverForcedMotionConvergesToTheAnalyticModelAtFirstOrder) {
  const auto g = stewartPreset("mathworks");
  const double t_end = 1.0, amplitude = 2000.0;
  const auto ref = trajectoryReference(g, g, t_end, amplitude, 5e-4);
  ChainSetting direct = scenarioDefaultSetting();
  direct.name = "direct";
  direct.solver = engine::ConstraintSolverType::kDirect;
  StewartVector6 q_final[3];
  double e[3];
  for (int k = 0; k < 3; ++k) {
    q_final[k] = finalPose(g, direct, 1e-3 / (1 << k), t_end, amplitude);
    e[k] = trajectoryPositionError(q_final[k], ref);
  }
  const double extrapolated = richardsonTrajectoryError(q_final[0], q_final[1], ref);
  std::printf("(b) direct: distance at t_end: dt 1ms %.3e, 0.5ms %.3e, 0.25ms %.3e m; Richardson %.3e\n", e[0], e[1],
              e[2], extrapolated);
  EXPECT_LT(e[0], 3e-3);
  EXPECT_GT(e[0] / e[1], 1.8);
  EXPECT_LT(e[0] / e[1], 2.2);
  EXPECT_GT(e[1] / e[2], 1.8);
  EXPECT_LT(e[1] / e[2], 2.2);
  EXPECT_LT(extrapolated, 1e-5);
}

// (c) Energy. Bullet's step is first order and the projection removes the velocity
// component that leaves the manifold (an inelastic impulse, O(dt^2) per step), so
// B(t) = E - E(0) - W drifts by O(dt): bounded by 1 % of the largest kinetic energy at
// dt = 1 ms (measured 0.4-0.6 %), and halving with dt (ratio in [1.7, 2.3]). The
// Richardson combination 2 B_{dt/2} - B_dt cancels that part and leaves O(dt^2): it must
// stay below 1e-4 of the largest kinetic energy (measured 6e-8 unforced, 4e-5 forced),
// and a model with a wrong mass or inertia, or a non-physical push, must exceed that
// same bound (the smallest excess measured: 6e-4, upper-part transverse inertia).
// Unforced (gravity only, from the start pose with rates, 0.3 s: the platform falls
// ~0.45 m): there a wrong mass cannot show (free fall does not depend on mass) and only
// conservation is checked; forced (1 s tumble): the input power tau . L' must balance.
TEST(StewartClosedChain, EnergyBalanceHoldsToTheStepOrder) {
  const auto g = stewartPreset("mathworks");
  StewartVector6 qdot0;
  qdot0 << 0.3, -0.2, 0.4, 0.5, -0.4, 0.6;
  struct Case {
    const char* name;
    double t_end, amplitude;
    bool unforced;
  };
  for (const Case c : {Case{"unforced", 0.3, 0.0, true}, Case{"forced", 1.0, 2000.0, false}}) {
    auto run = [&](const ChainSetting& s, const control::StewartGeometry& model, double dt) {
      return checkEnergy(g, model, s, dt, c.t_end, c.amplitude, c.unforced, qdot0);
    };
    const auto e1 = run(scenarioDefaultSetting(), g, 1e-3);
    const auto e2 = run(scenarioDefaultSetting(), g, 0.5e-3);
    const double extrapolated = richardsonEnergyBalance(e1, e2);
    std::printf("(c) %s: |E - E0 - W| %.3e J (dt 1ms), %.3e J (0.5ms), Richardson %.3e J, largest T %.3e J\n", c.name,
                e1.worst_balance, e2.worst_balance, extrapolated, e1.energy_scale);
    EXPECT_LT(e1.worst_balance, 1e-2 * e1.energy_scale) << c.name;
    EXPECT_GT(e1.worst_balance / e2.worst_balance, 1.7) << c.name;
    EXPECT_LT(e1.worst_balance / e2.worst_balance, 2.3) << c.name;
    EXPECT_LT(extrapolated, 1e-4 * e1.energy_scale) << c.name;
    const double old = richardsonEnergyBalance(run(oldKinematicProjection(), g, 1e-3), run(oldKinematicProjection(), g, 0.5e-3));
    std::printf("(c) %s, old projection: Richardson %.3e J\n", c.name, old);
    EXPECT_GT(old, 1e-4 * e1.energy_scale) << "the old projection must fail (c): " << c.name;
    if (c.unforced) continue;
    for (const auto& p : kParameters) {
      const auto wrong = perturbed(g, p, 1.1);
      const double w = richardsonEnergyBalance(run(scenarioDefaultSetting(), wrong, 1e-3),
                                               run(scenarioDefaultSetting(), wrong, 0.5e-3));
      std::printf("(c) %s with 10%% error in %s: Richardson %.3e J\n", c.name, p.c_str(), w);
      EXPECT_GT(w, 1e-4 * e1.energy_scale) << "a 10% error in " << p << " must fail (c): " << c.name;
    }
  }
}

}  // namespace
}  // namespace fbsim::testing
