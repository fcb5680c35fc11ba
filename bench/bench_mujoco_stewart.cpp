// The Stewart platform in MuJoCo (Debian's libmujoco-dev, 2.2) and in the project's Bullet
// model, side by side in one run: the same bodies, masses, inertias and joint placement
// (the mathworks preset; engine/stewart_model.hpp's legs: universal-joint cross, lower
// part, upper part, prismatic leg; the platform a free body; six spherical platform
// joints), the same leg forces, the same step. Reported: steps per second of each, their
// ratio, and the loop error each leaves (MuJoCo: distance between the two points of a
// connect equality after the step; Bullet: before and after the projection).
//
//   build/bench/bench_mujoco_stewart [steps]      default 3000 steps (3 s), best of 3 rounds
//
// MuJoCo settings (the reference): semi-implicit Euler ("Euler"), Newton solver,
// connect equalities with solref 0.002 1 (stiff, critically damped), contacts off,
// dt = 1 ms. Bullet settings: WorldConfig's defaults (10 iterations, erp 0.2, impulse cap
// 1e9 N s) and the mass-metric projection of positions and velocities after each step
// (engine/loop_closure.hpp), in three variants measured in the same run: Bullet's
// sequential impulses with the projection's algebra before issue 11 (row by row through
// Bullet's articulated-body algorithm), the same solver with the explicit algebra, and the
// "direct" solver (the 18 rows solved by one factorisation) with the explicit algebra (the
// Stewart scenario's default since issue 11's seventh pass), and sequential impulses on
// the explicit rows (its default before).
// The floor, in the same rounds: the same seven multibodies with the loops left open (no
// constraint, no projection) under the same leg forces, Bullet's whole step and its
// articulated-body pass alone (runBulletOpen).
//
// The motion: each leg force is a PD on its length towards L0_i + 0.05 sin(2 pi t + i) m
// plus the static force that holds the platform at home (from the analytic gravity model),
// computed by each engine from its own leg length and rate.

#include "control/model/stewart_dynamics.hpp"
#include "control/model/stewart_gravity.hpp"
#include "control/model/stewart_kinematics.hpp"
#include "control/parsers/stewart_geometry_file.hpp"
#include "engine/stewart_model.hpp"
#include "engine/world.hpp"

#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

using namespace fbsim;
using control::StewartVector6;

constexpr double kDt = 1e-3;
constexpr double kKp = 2e6;  // [N/m] leg PD: stiff enough to follow 5 cm at 1 Hz
constexpr double kKd = 2e5;  // [N s/m]

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
std::string vec(const Eigen::Vector3d& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); }

// MJCF of the same chain as engine::StewartModel (frames: engine/stewart_model.hpp).
std::string stewartMjcf(const control::StewartGeometry& g, const StewartVector6& L0) {
  const auto frames = control::stewartUniversalJointFrames(g);
  const double cross_mass = engine::StewartModelOptions{}.cross_mass;
  const double cross_inertia = engine::StewartModelOptions{}.cross_inertia;
  std::ostringstream x;
  x << "<mujoco model='stewart'>\n<compiler angle='radian' inertiafromgeom='false'/>\n"
    << "<option timestep='" << kDt << "' gravity='0 0 -9.81' integrator='Euler' solver='Newton'>"
    << "<flag contact='disable'/></option>\n<worldbody>\n";
  for (int i = 0; i < 6; ++i) {
    const Eigen::Quaterniond q(frames[static_cast<std::size_t>(i)]);
    x << "<body name='cross" << i << "' pos='" << vec(g.p_WB.col(i)) << "' quat='" << num(q.w()) << " " << num(q.x()) << " "
      << num(q.y()) << " " << num(q.z()) << "'>\n"
      << " <inertial pos='0 0 0' mass='" << num(cross_mass) << "' diaginertia='" << num(cross_inertia) << " "
      << num(cross_inertia) << " " << num(cross_inertia) << "'/>\n <joint name='u1_" << i << "' type='hinge' axis='1 0 0'/>\n"
      << " <body name='lower" << i << "'>\n  <inertial pos='0 0 " << num(g.leg_lower.com_from_joint) << "' mass='"
      << num(g.leg_lower.mass) << "' diaginertia='" << vec(g.leg_lower.inertia_principal) << "'/>\n"
      << "  <joint name='u2_" << i << "' type='hinge' axis='0 1 0'/>\n"
      << "  <body name='upper" << i << "'>\n   <inertial pos='0 0 " << num(L0(i) - g.leg_upper.com_from_joint) << "' mass='"
      << num(g.leg_upper.mass) << "' diaginertia='" << vec(g.leg_upper.inertia_principal) << "'/>\n"
      << "   <joint name='leg" << i << "' type='slide' axis='0 0 1'/>\n  </body>\n </body>\n</body>\n";
  }
  x << "<body name='platform' pos='0 0 " << num(g.neutral_height) << "'>\n <freejoint/>\n <inertial pos='" << vec(g.p_PC)
    << "' mass='" << num(g.platform_mass) << "' diaginertia='" << vec(g.platform_inertia_principal) << "'/>\n</body>\n"
    << "</worldbody>\n<equality>\n";
  for (int i = 0; i < 6; ++i)
    x << "<connect body1='upper" << i << "' body2='platform' anchor='0 0 " << num(L0(i)) << "' solref='0.002 1'/>\n";
  x << "</equality>\n</mujoco>\n";
  return x.str();
}

// Leg forces of the benchmark's motion at time t from leg lengths and rates.
StewartVector6 legForces(double t, const StewartVector6& L, const StewartVector6& Ld, const StewartVector6& L0,
                         const StewartVector6& F_hold) {
  StewartVector6 f;
  for (int i = 0; i < 6; ++i) {
    const double target = L0(i) + 0.05 * std::sin(2.0 * M_PI * t + i);
    f(i) = F_hold(i) + kKp * (target - L(i)) - kKd * Ld(i);
  }
  return f;
}

struct Rates {
  double steps_per_second = 0.0;
  double loop_error = 0.0;         // MuJoCo: after the step; Bullet: after the projection
  double loop_error_before = 0.0;  // Bullet: what its step left
  double newton_iterations = 0.0;  // Bullet: the projection's position iterations a step (mean)
  Eigen::Vector3d platform_end = Eigen::Vector3d::Zero();
};

Rates runMujoco(const std::string& xml_path, const StewartVector6& L0, const StewartVector6& F_hold, int steps, bool measure) {
  char err[1000] = "";
  mjModel* m = mj_loadXML(xml_path.c_str(), nullptr, err, sizeof err);
  if (!m) throw std::runtime_error(std::string("mujoco: ") + err);
  mjData* d = mj_makeData(m);
  int leg_dof[6], upper_body[6];
  for (int i = 0; i < 6; ++i) {
    leg_dof[i] = m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, ("leg" + std::to_string(i)).c_str())];
    upper_body[i] = mj_name2id(m, mjOBJ_BODY, ("upper" + std::to_string(i)).c_str());
  }
  const int platform = mj_name2id(m, mjOBJ_BODY, "platform");
  Rates r;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) {
    StewartVector6 L, Ld;
    for (int i = 0; i < 6; ++i) {
      L(i) = L0(i) + d->qpos[m->jnt_qposadr[m->dof_jntid[leg_dof[i]]]];
      Ld(i) = d->qvel[leg_dof[i]];
    }
    const StewartVector6 f = legForces(d->time, L, Ld, L0, F_hold);
    for (int i = 0; i < 6; ++i) d->qfrc_applied[leg_dof[i]] = f(i);
    mj_step(m, d);
    if (measure) {
      mj_kinematics(m, d);
      for (int i = 0; i < 6; ++i) {
        // connect: upper's point (0, 0, L0) against the same point held by the platform at
        // the start (MuJoCo computes the platform-side anchor from the initial configuration).
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->xmat + 9 * upper_body[i]);
        const Eigen::Vector3d tip = Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * upper_body[i]) + R * Eigen::Vector3d(0, 0, L0(i));
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Rp(d->xmat + 9 * platform);
        const Eigen::Vector3d anchor_P(m->eq_data[mjNEQDATA * i + 3], m->eq_data[mjNEQDATA * i + 4], m->eq_data[mjNEQDATA * i + 5]);
        const Eigen::Vector3d att = Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * platform) + Rp * anchor_P;
        r.loop_error = std::max(r.loop_error, (tip - att).norm());
      }
    }
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.steps_per_second = steps / s;
  r.platform_end = Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * platform);
  mj_deleteData(d);
  mj_deleteModel(m);
  return r;
}

// The Bullet variants measured: the constraint solver, the projection's algebra and how
// the solver's rows are formed.
struct BulletVariant {
  const char* name;
  engine::ConstraintSolverType solver;
  engine::LoopAlgebra algebra;
  engine::SolverRowAlgebra rows = engine::SolverRowAlgebra::kBullet;
};
constexpr BulletVariant kVariants[] = {
    {"Bullet SI + projection, row algebra (before)", engine::ConstraintSolverType::kSequentialImpulse,
     engine::LoopAlgebra::kBulletRows},
    {"Bullet SI + projection, explicit algebra", engine::ConstraintSolverType::kSequentialImpulse,
     engine::LoopAlgebra::kExplicit},
    {"Bullet direct + projection, explicit", engine::ConstraintSolverType::kDirect, engine::LoopAlgebra::kExplicit},
    {"Bullet SI, explicit rows + projection, explicit", engine::ConstraintSolverType::kSequentialImpulse,
     engine::LoopAlgebra::kExplicit, engine::SolverRowAlgebra::kExplicit},
};
constexpr int kNumVariants = static_cast<int>(sizeof kVariants / sizeof kVariants[0]);

// Leg lengths and rates of one Bullet run, step by step: the open-loop runs below compute
// the same leg forces from them.
struct LegHistory {
  std::vector<StewartVector6> L, Ld;
};

Rates runBullet(const control::StewartGeometry& g, const StewartVector6& L0, const StewartVector6& F_hold, int steps,
                const BulletVariant& variant, LegHistory* history = nullptr) {
  engine::WorldConfig wc;
  wc.dt = kDt;
  wc.max_applied_impulse = 1e9;
  wc.solver = variant.solver;
  engine::World world(wc);
  engine::StewartModelOptions mo;
  mo.loop_algebra = variant.algebra;
  mo.solver_rows = variant.rows;
  engine::StewartModel model(g, world, mo);
  Rates r;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) {
    if (history) {
      history->L.push_back(model.legLengths());
      history->Ld.push_back(model.legRates());
    }
    model.addLegForces(legForces(world.time(), model.legLengths(), model.legRates(), L0, F_hold));
    world.step();
    const engine::LoopProjectionReport rep = model.projectLoops(engine::LoopProjection::kPositionsAndVelocities);
    r.loop_error = std::max(r.loop_error, rep.position_error_after);
    r.loop_error_before = std::max(r.loop_error_before, rep.position_error_before);
    r.newton_iterations += rep.iterations;
  }
  r.newton_iterations /= steps;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.steps_per_second = steps / s;
  const Eigen::Isometry3d X = model.platform().linkPose(-1);
  r.platform_end = X * g.p_PC;
  return r;
}

// The floor: what Bullet costs with the loops left open. The same seven multibodies (the
// six legs and the free platform) with no loop constraint and no projection, stepped under
// the same leg forces as the closed chain (the force law evaluated on the closed run's leg
// lengths and rates, so the arithmetic per step is MuJoCo's and the closed runs'; the
// open legs' own feedback would diverge: kKd dt / m_upper > 2). kStep: World::step
// (Bullet's whole step: articulated-body pass, its island and solver bookkeeping over no
// constraints, position integration); kArticulatedPass: Bullet's articulated-body pass
// alone (btMultiBodyDynamicsWorld::solveExternalForces: forward kinematics, gravity,
// v* = v + dt M^-1 (f - h); then the forces cleared), positions not integrated.
enum class OpenLoop { kStep, kArticulatedPass };

double runBulletOpen(const control::StewartGeometry& g, const StewartVector6& L0, const StewartVector6& F_hold,
                     int steps, const LegHistory& history, OpenLoop mode) {
  engine::WorldConfig wc;
  wc.dt = kDt;
  wc.max_applied_impulse = 1e9;
  engine::World world(wc);
  engine::StewartModel model(g, world);
  // The loops opened: the platform joints' Bullet constraints out of Bullet's world (World
  // still owns them; removing an absent constraint again at its destruction is a no-op).
  btMultiBodyDynamicsWorld& bw = world.bullet();
  while (bw.getNumMultiBodyConstraints() > 0) bw.removeMultiBodyConstraint(bw.getMultiBodyConstraint(0));
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    model.addLegForces(legForces(k * kDt, history.L[uk], history.Ld[uk], L0, F_hold));
    if (mode == OpenLoop::kStep) {
      world.step();
    } else {
      bw.solveExternalForces(bw.getSolverInfo());
      bw.clearMultiBodyForces();
    }
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return steps / s;
}

}  // namespace

int main(int argc, char** argv) {
  const int steps = argc > 1 ? std::atoi(argv[1]) : 3000;
  if (steps <= 0) {
    std::fprintf(stderr, "bench_mujoco_stewart: usage: bench_mujoco_stewart [steps > 0]\n");
    return 2;
  }
  const auto g = control::loadStewartGeometry(control::stewartPresetPath(FBSIM_ASSETS_DIR, "mathworks"));
  const StewartVector6 q0 = StewartVector6::Zero();
  const StewartVector6 L0 = control::stewartLegLengths(g, q0);
  // Leg forces that hold the platform at home against gravity: J_L^T F = G(q) = Y phi
  // (control/model/stewart_gravity.hpp), so F = J_L^-T G.
  control::StewartKinematicsData kin;
  const auto Y = control::computeStewartGravityRegressor(g, q0, kin, 9.81);
  const StewartVector6 G = Y * control::stewartMassParameters(g);
  const StewartVector6 F_hold = kin.J_L_q.transpose().fullPivLu().solve(G);
  // The MJCF goes to a file of this process's own (MuJoCo 2.2 loads XML from files), removed after.
  const std::filesystem::path xml =
      std::filesystem::temp_directory_path() / ("fbsim_bench_stewart_" + std::to_string(::getpid()) + ".xml");
  {
    std::ofstream out(xml);
    out << stewartMjcf(g, L0);
  }
  try {
    // The closed chain's leg lengths and rates (the default variant, untimed) for the open-loop runs.
    LegHistory history;
    runBullet(g, L0, F_hold, steps, kVariants[1], &history);
    Rates mj_best;
    Rates bt_best[kNumVariants];
    double open_step_best = 0.0, open_pass_best = 0.0;
    for (int round = 0; round < 3; ++round) {
      const Rates mj = runMujoco(xml.string(), L0, F_hold, steps, false);
      if (mj.steps_per_second > mj_best.steps_per_second) mj_best = mj;
      for (int v = 0; v < kNumVariants; ++v) {
        const Rates bt = runBullet(g, L0, F_hold, steps, kVariants[v]);
        if (bt.steps_per_second > bt_best[v].steps_per_second) bt_best[v] = bt;
      }
      open_step_best = std::max(open_step_best, runBulletOpen(g, L0, F_hold, steps, history, OpenLoop::kStep));
      open_pass_best = std::max(open_pass_best, runBulletOpen(g, L0, F_hold, steps, history, OpenLoop::kArticulatedPass));
    }
    const Rates mj_err = runMujoco(xml.string(), L0, F_hold, steps, true);
    std::filesystem::remove(xml);
    std::printf("Stewart platform (mathworks), %d steps of dt = 1 ms, best of 3 rounds, one core:\n", steps);
    std::printf("  MuJoCo %s (Newton, connect solref 0.002 1): %9.0f steps/s, loop error %.3g m\n", mj_versionString(),
                mj_best.steps_per_second, mj_err.loop_error);
    for (int v = 0; v < kNumVariants; ++v) {
      const Rates& bt = bt_best[v];
      std::printf("  %-46s %9.0f steps/s, ratio to MuJoCo %.3f, loop error %.3g m after projection (%.3g m left by "
                  "the step, %.2f Newton iterations a step)\n",
                  kVariants[v].name, bt.steps_per_second, bt.steps_per_second / mj_best.steps_per_second, bt.loop_error,
                  bt.loop_error_before, bt.newton_iterations);
    }
    std::printf("  %-46s %9.0f steps/s, ratio to MuJoCo %.3f (MuJoCo / this %.3f)\n",
                "Bullet step, loops open (no constraints/proj.)", open_step_best,
                open_step_best / mj_best.steps_per_second, mj_best.steps_per_second / open_step_best);
    std::printf("  %-46s %9.0f steps/s, ratio to MuJoCo %.3f (MuJoCo / this %.3f)\n",
                "Bullet's articulated-body pass alone, open", open_pass_best,
                open_pass_best / mj_best.steps_per_second, mj_best.steps_per_second / open_pass_best);
    std::printf("  platform COM at the end: MuJoCo [%.6f %.6f %.6f]\n", mj_best.platform_end.x(), mj_best.platform_end.y(),
                mj_best.platform_end.z());
    for (int v = 0; v < kNumVariants; ++v) {
      const Rates& bt = bt_best[v];
      std::printf("    %-46s [%.6f %.6f %.6f], difference to MuJoCo %.3g m, to the first Bullet variant %.3g m\n",
                  kVariants[v].name, bt.platform_end.x(), bt.platform_end.y(), bt.platform_end.z(),
                  (mj_best.platform_end - bt.platform_end).norm(), (bt_best[0].platform_end - bt.platform_end).norm());
    }
  } catch (const std::exception& e) {
    std::filesystem::remove(xml);
    std::fprintf(stderr, "bench_mujoco_stewart: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
