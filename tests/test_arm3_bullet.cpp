// The NNAC paper's 3-DOF arm in Bullet (assets/arm3/arm3.urdf) against the analytic model
// (control/arm3_model): the URDF's link parameters reproduce p of (51), Bullet's
// joint-space inertia equals (51), Bullet's bias forces equal C q' with zero gravity
// contribution (vertical joint axes), and one lockstep step applies tau + d + chi as the
// plant torque.
//
// Why relative 1e-9 for M and the bias forces: both sides compute the same quantities in
// double precision. Bullet's M comes from inverting its M^-1 (cond(M) ~ 1e2 here, so
// ~1e-14 relative), the URDF stores 17 significant digits (1e-16), and the box links'
// principal-axis rotation is the identity up to round-off. 1e-9 leaves orders of margin
// and is far below any modelling error (a wrong lc, I or p reading is >= 1e-3 relative).

#include "control/model/arm3_model.hpp"
#include "control/model/coupling_uncertainty.hpp"
#include "engine/lockstep.hpp"
#include "engine/multibody.hpp"
#include "engine/multibody_kinematics.hpp"
#include "engine/urdf_model.hpp"
#include "engine/world.hpp"
#include "scenarios/arm3_coupled/arm3_coupled_config.hpp"
#include "scenarios/arm3_coupled/arm3_coupled_run.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <random>
#include <sstream>

namespace fbsim {
namespace {

constexpr double kRelTol = 1e-9;

engine::UrdfModel loadArm3() {
  return engine::parseUrdfFile(std::filesystem::path(FBSIM_ASSETS_DIR) / scenario::Arm3CoupledConfig{}.simulation.urdf);
}

control::Arm3Model paperModel() { return scenario::Arm3CoupledConfig{}.armModel(); }

struct Plant {
  explicit Plant(const Eigen::Vector3d& gravity) {
    engine::WorldConfig wc;
    wc.dt = 1e-3;
    wc.gravity = gravity;
    world = std::make_unique<engine::World>(wc);
    body = std::make_unique<engine::MultiBody>(engine::buildMultiBody(loadArm3(), *world));
  }
  std::unique_ptr<engine::World> world;
  std::unique_ptr<engine::MultiBody> body;
};

TEST(Arm3Bullet, UrdfLinksReproduceThePapersP) {
  const std::array<control::Arm3Link, 3> links = scenario::readArm3Links(loadArm3());
  const control::Vector6d p = control::computeArm3LumpedParameters(links);
  const control::Vector6d p_paper = paperModel().p;
  for (int i = 0; i < 6; ++i) {
    // 17 significant digits in the file: ~1e-16 relative; 1e-13 for the sums.
    EXPECT_NEAR(p(i) / p_paper(i), 1.0, 1e-13) << "p" << i + 1;
  }
  // Physical validity of the solution: positive masses, centre of mass within the link.
  for (const control::Arm3Link& k : links) {
    EXPECT_GT(k.m, 0.0);
    EXPECT_GT(k.Izz, 0.0);
    EXPECT_GT(k.lc, 0.0);
    EXPECT_LE(k.lc, k.l);
  }
  // The loader has checked the triangle inequality of each inertia; the principal moments
  // must also satisfy it strictly (a real body that is not a flat lamina).
  for (const engine::UrdfLink& ln : loadArm3().links) {
    if (!ln.inertial) continue;
    const Eigen::Vector3d I = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(ln.inertial->I_I).eigenvalues();
    EXPECT_LT(I(2), I(0) + I(1)) << ln.name;
  }
}

TEST(Arm3Bullet, MassMatrixEqualsEquation51AtRandomStates) {
  Plant plant(Eigen::Vector3d(0.0, 0.0, -9.81));
  const control::Arm3Model model = paperModel();
  std::mt19937_64 rng(51);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), rate(-3.0, 3.0);
  double worst = 0.0;
  for (int trial = 0; trial < 150; ++trial) {
    const Eigen::Vector3d q(angle(rng), angle(rng), angle(rng)), qd(rate(rng), rate(rng), rate(rng));
    plant.body->setState(q, qd);
    const Eigen::MatrixXd M = engine::computeMassMatrix(*plant.body);
    const Eigen::Matrix3d H = control::computeArm3MassMatrix(model, q);
    const double rel = (M - H).norm() / H.norm();
    worst = std::max(worst, rel);
    EXPECT_LT(rel, kRelTol) << "q = " << q.transpose();
  }
  std::ostringstream os;
  os << std::scientific << worst;
  RecordProperty("worst_relative_error", os.str());
}

TEST(Arm3Bullet, BiasForcesEqualCoriolisAndGravityDoesNoWork) {
  Plant plant(Eigen::Vector3d(0.0, 0.0, -9.81));
  const control::Arm3Model model = paperModel();
  std::mt19937_64 rng(52);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), rate(-3.0, 3.0);
  const Eigen::Vector3d g_W(0.0, 0.0, -9.81);
  for (int trial = 0; trial < 150; ++trial) {
    const Eigen::Vector3d q(angle(rng), angle(rng), angle(rng)), qd(rate(rng), rate(rng), rate(rng));
    plant.body->setState(q, qd);
    const Eigen::VectorXd h_gravity = engine::computeBiasForces(*plant.body, g_W);
    const Eigen::VectorXd h_zero = engine::computeBiasForces(*plant.body, Eigen::Vector3d::Zero());
    const Eigen::Vector3d Cqd = control::computeArm3CoriolisMatrix(model, q, qd) * qd;
    // Scale: C q' is O(|H| |q'|^2); relative to that, 1e-9 (see the header).
    const double scale = control::computeArm3MassMatrix(model, q).norm() * qd.squaredNorm();
    EXPECT_LT((h_gravity - Cqd).norm(), kRelTol * scale) << "q = " << q.transpose() << " qd = " << qd.transpose();
    // Gravity along -z on vertical joint axes: the joint torques of r x m g have no z part.
    EXPECT_LT((h_gravity - h_zero).norm(), 1e-12 * scale);
    // With q' = 0 the bias is the gravity torque alone: it must vanish (not just be small
    // against C q'). Scale: m g l ~ 150 kg * 9.81 * 1 m ~ 1.5e3 N m; round-off ~1e-12 of it.
    plant.body->setState(q, Eigen::Vector3d::Zero());
    EXPECT_LT(engine::computeBiasForces(*plant.body, g_W).norm(), 1e-9);
  }
}

TEST(Arm3Bullet, LockstepAppliesTauPlusDisturbancePlusChi) {
  // One Bullet step from (q0, q0') with tau and the additive term d + chi(tau): Bullet's
  // semi-implicit Euler gives q1' = q0' + dt H^-1 (tau + d + chi - C q'), evaluated at the
  // start of the step. The difference quotient (q1' - q0')/dt loses ~eps |q'| / dt ~ 1e-13
  // of |q''|: 1e-9 relative.
  Plant plant(Eigen::Vector3d(0.0, 0.0, -9.81));
  const control::Arm3Model model = paperModel();
  const scenario::Arm3CoupledConfig cfg;
  const control::CouplingUncertaintyModel unc = cfg.uncertaintyModel();
  const control::DisturbanceModel dist = cfg.disturbanceModel();
  engine::JointLockstep lock(*plant.world, *plant.body,
                             Eigen::VectorXd::Constant(3, std::numeric_limits<double>::infinity()));
  const Eigen::Vector3d q0(0.0675, -0.5738, 0.4536), qd0(0.4, -0.7, 1.1);
  plant.body->setState(q0, qd0);
  const double t = 0.3, eta = 0.8, dt = plant.world->config().dt;
  const Eigen::Vector3d tau(40.0, -15.0, 6.0);
  Eigen::Vector3d chi_seen = Eigen::Vector3d::Zero();
  const engine::LockstepStep step = lock.advance(tau, [&](const Eigen::VectorXd& tau_act) -> Eigen::VectorXd {
    chi_seen = control::computeCouplingUncertainty(unc, t, eta, q0, qd0, tau_act);
    return control::computeDisturbance(dist, t) + chi_seen;
  });
  const Eigen::Vector3d plant_torque = tau + control::computeDisturbance(dist, t) +
                                       control::computeCouplingUncertainty(unc, t, eta, q0, qd0, tau);
  EXPECT_LT((chi_seen - control::computeCouplingUncertainty(unc, t, eta, q0, qd0, tau)).norm(), 1e-15);
  const Eigen::Vector3d qdd_expected = control::computeArm3ForwardDynamics(model, q0, qd0, plant_torque);
  const Eigen::Vector3d qdd_bullet = (plant.body->qdot() - qd0) / dt;
  EXPECT_LT((qdd_bullet - qdd_expected).norm(), kRelTol * qdd_expected.norm());
  // ... and positions advance with the new rates (semi-implicit Euler): q1 = q0 + dt q1'.
  EXPECT_LT((plant.body->q() - (q0 + dt * plant.body->qdot())).norm(), 1e-12);
  EXPECT_EQ(step.tau_actuator, Eigen::VectorXd(tau));
}

TEST(Arm3Bullet, FreeMotionConservesEnergyWithGravityOn) {
  // No torque, gravity on: gravity does no work and there is no damping, so the kinetic
  // energy stays at its initial value up to Bullet's integration error. Semi-implicit
  // Euler keeps energy errors bounded at O(dt |q''| |q'|) relative ~ 1e-3 * 3 for this
  // motion; 1e-2 separates that from any leak (damping 0.04 would lose ~8 % in 2 s).
  Plant plant(Eigen::Vector3d(0.0, 0.0, -9.81));
  const control::Arm3Model model = paperModel();
  const Eigen::Vector3d q0(0.0675, -0.5738, 0.4536), qd0(1.0, -2.0, 1.5);
  plant.body->setState(q0, qd0);
  const double T0 = control::computeArm3KineticEnergy(model, q0, qd0);
  Plant no_gravity(Eigen::Vector3d::Zero());
  no_gravity.body->setState(q0, qd0);
  for (int k = 0; k < 2000; ++k) {
    plant.world->step();
    no_gravity.world->step();
  }
  const double T1 = control::computeArm3KineticEnergy(model, plant.body->q(), plant.body->qdot());
  EXPECT_NEAR(T1 / T0, 1.0, 1e-2);
  std::ostringstream os;
  os << std::scientific << T1 / T0 - 1.0;
  RecordProperty("kinetic_energy_relative_change", os.str());
  // Same motion with and without gravity (to round-off accumulated over 2000 steps).
  EXPECT_LT((plant.body->q() - no_gravity.body->q()).norm(), 1e-9);
}

}  // namespace
}  // namespace fbsim
