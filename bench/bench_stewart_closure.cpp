// Measures each way of keeping the Stewart platform's loops closed on the three
// physics checks of docs/stewart.md ("Loop closure: which option keeps the physics"):
//  1. static hold: the neutral pose under its static leg forces for 2 s (drift);
//  2. forced motion: distance at t_end to the analytic model (control/stewart_dynamics)
//     integrated with RK4 at a small step, at dt and dt/2, dt/4 (order in dt);
//  3. energy: T + V along an unforced motion and the input power balance.
// Prints one table row per setting. Not a timing benchmark: run it as
//   build/bench/bench_stewart_closure [mathworks|lebret36]

#include "tests/stewart_chain_checks.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

using namespace fbsim;
using testing::ChainSetting;
using testing::Closure;
using control::StewartVector6;

int main(int argc, char** argv) {
  const std::string preset = argc > 1 ? argv[1] : "mathworks";
  const auto g = testing::stewartPreset(preset);
  using engine::ConstraintSolverType;
  const std::vector<ChainSetting> settings{
      {"SI 5, erp 0.8, legs kinematic (old default)", ConstraintSolverType::kSequentialImpulse, 5, 0.8, Closure::kLegsKinematic},
      {"SI 5, erp 0.8, none", ConstraintSolverType::kSequentialImpulse, 5, 0.8, Closure::kNone},
      {"SI 50, erp 0.8, none", ConstraintSolverType::kSequentialImpulse, 50, 0.8, Closure::kNone},
      {"MLCP, erp 0.8, none", ConstraintSolverType::kMlcpDantzig, 10, 0.8, Closure::kNone},
      {"SI 5, erp 0.8, positions (mass metric)", ConstraintSolverType::kSequentialImpulse, 5, 0.8, Closure::kPositions},
      {"SI 5, erp 0.8, pos+vel (mass metric)", ConstraintSolverType::kSequentialImpulse, 5, 0.8,
       Closure::kPositionsAndVelocities},
      {"MLCP, erp 0.8, pos+vel (mass metric)", ConstraintSolverType::kMlcpDantzig, 10, 0.8,
       Closure::kPositionsAndVelocities},
      {"direct, erp 0.8, pos+vel (mass metric, default)", ConstraintSolverType::kDirect, 1, 0.8,
       Closure::kPositionsAndVelocities},
  };
  const double t_end = argc > 2 ? std::atof(argv[2]) : 1.0;
  const double amplitude = argc > 3 ? std::atof(argv[3]) : 2000.0;
  const double h_ref = 5e-4;
  std::printf("preset %s, forced motion: t_end %.3g s, amplitude %.4g N, RK4 reference h = %.1e s\n", preset.c_str(),
              t_end, amplitude, h_ref);
  const auto ref = testing::trajectoryReference(g, g, t_end, amplitude, h_ref);
  const auto ref2 = testing::trajectoryReference(g, g, t_end, amplitude, 0.5 * h_ref);
  std::printf("RK4 reference self-check (h vs h/2): %.3e\n", (ref.final_state.q - ref2.final_state.q).cwiseAbs().maxCoeff());
  StewartVector6 qdot0;
  qdot0 << 0.3, -0.2, 0.4, 0.5, -0.4, 0.6;
  std::printf("columns: hold = largest drift over 2 s at the neutral pose under static forces (dt 1 ms);\n"
              "  (a) = worst relative one-step task acceleration error vs the analytic model, 20 random states;\n"
              "  (b) = distance of Bullet's final platform position to the RK4 reference at dt = 1, 0.5, 0.25 ms,\n"
              "        observed order, and the Richardson-extrapolated error (1 ms, 0.5 ms) [m or rad];\n"
              "  (c) = largest |E - E0 - W| [J] at dt 1 ms: unforced fall (0.3 s) and forced tumble, and the\n"
              "        Richardson-extrapolated forced balance\n");
  std::printf("%-48s | %8s %8s | %8s | %8s %8s %8s %5s %8s | %8s %8s %8s\n", "setting", "hold m", "hold rad", "(a)",
              "(b) dt", "dt/2", "dt/4", "order", "(b) R", "(c) free", "(c) frc", "(c) R");
  for (const auto& s : settings) {
    const auto d = testing::measureStaticHold(g, s, 1e-3, 2.0);
    const auto a = testing::checkAccelerations(g, g, s, 20, 5);
    StewartVector6 q_final[3];
    double e[3];
    for (int k = 0; k < 3; ++k) {
      q_final[k] = testing::finalPose(g, s, 1e-3 / (1 << k), t_end, amplitude);
      e[k] = testing::trajectoryPositionError(q_final[k], ref);
    }
    const double bR = testing::richardsonTrajectoryError(q_final[0], q_final[1], ref);
    const auto c0 = testing::checkEnergy(g, g, s, 1e-3, 0.3, 0.0, true, qdot0);
    const auto c1 = testing::checkEnergy(g, g, s, 1e-3, t_end, amplitude);
    const auto c2 = testing::checkEnergy(g, g, s, 0.5e-3, t_end, amplitude);
    std::printf("%-48s | %8.1e %8.1e | %8.1e | %8.2e %8.2e %8.2e %5.2f %8.1e | %8.2e %8.2e %8.1e\n", s.name.c_str(),
                d.position, d.rotation, a.worst_relative, e[0], e[1], e[2], std::log2(e[1] / e[2]), bR, c0.worst_balance,
                c1.worst_balance, testing::richardsonEnergyBalance(c1, c2));
    std::fflush(stdout);
  }
  return 0;
}
