// Stewart task-space dynamics M q'' + C q' + G = J_L^T tau (control/model/stewart_dynamics.hpp):
// M against kinetic energies computed body by body from finite differences of body poses
// written independently here (the engine's own construction: Euler angles of the
// universal joints, no Jacobians), C against the Lagrange equations and the skew
// property, G against the potential, energy balance of RK4 trajectories, inverse vs
// forward dynamics, errors. Both presets, 100+ states each.
#include "control/model/stewart_dynamics.hpp"
#include "control/model/stewart_gravity.hpp"
#include "control/model/stewart_kinematics.hpp"
#include "control/parsers/stewart_geometry_file.hpp"
#include "stewart_test_support.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace fc = fbsim::control;

namespace {

using fbsim::testing::report;
using fbsim::testing::stewartPreset;

constexpr int kStatesPerPreset = 100;

std::vector<fc::StewartGeometry> presets() { return {stewartPreset("mathworks"), stewartPreset("lebret36")}; }

struct State {
  fc::StewartVector6 q, qd;
};

// Poses near home, |X|, |Y|, |Z| < 0.3 m, angles < 0.3 rad, kept when the platform
// assembles (every leg length inside [leg_length_min, leg_length_max], as the engine's
// setTaskState demands) and J_L is well conditioned (cond <= 1e3); rates up to 0.5 m/s
// and 0.5 rad/s per component.
std::vector<State> randomStates(const fc::StewartGeometry& g, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-0.3, 0.3), ang(-0.3, 0.3), rate(-0.5, 0.5);
  std::vector<State> out;
  while (static_cast<int>(out.size()) < count) {
    State s;
    s.q << pos(rng), pos(rng), pos(rng), ang(rng), ang(rng), ang(rng);
    for (int k = 0; k < 6; ++k) s.qd(k) = rate(rng);
    const fc::StewartVector6 L = fc::stewartLegLengths(g, s.q);
    if (L.minCoeff() < g.leg_length_min || L.maxCoeff() > g.leg_length_max) continue;
    if (fc::stewartConditionNumber(fc::stewartLegJacobian(g, s.q)) > 1e3) continue;
    out.push_back(s);
  }
  return out;
}

// ---- Independent body poses: the engine's construction (engine/stewart_model.cpp),
// written again here with its Euler angles (atan2 / asin) and Eigen's AngleAxis. ----

// legFrames of the engine: z = home leg direction u0, x = a1 = normalize(e_z x u0)
// (e_x for a vertical leg), y = a2 = u0 x a1.
std::array<Eigen::Matrix3d, 6> engineLegFrames(const fc::StewartGeometry& g) {
  std::array<Eigen::Matrix3d, 6> R;
  const Eigen::Vector3d p_WP(0, 0, g.neutral_height);
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d u0 = (p_WP + g.p_PT.col(i) - g.p_WB.col(i)).normalized();
    Eigen::Vector3d a1 = Eigen::Vector3d::UnitZ().cross(u0);
    if (a1.norm() < 1e-6) a1 = Eigen::Vector3d::UnitX();
    a1.normalize();
    R[static_cast<std::size_t>(i)] << a1, u0.cross(a1).normalized(), u0;
  }
  return R;
}

struct BodyPose {
  Eigen::Vector3d p;  // COM in W
  Eigen::Matrix3d R;  // body axes (principal axes) in W
  double mass;
  Eigen::Vector3d inertia;  // principal, about the COM
};

Eigen::Matrix3d platformRotation(const fc::StewartVector6& q) {
  return (Eigen::AngleAxisd(q(4), Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(q(3), Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(q(5), Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

// Universal-joint angles of the engine (universalAngles): R0 Rx(t1) Ry(t2) e_z = u.
Eigen::Vector2d engineUniversalAngles(const Eigen::Matrix3d& R0, const Eigen::Vector3d& u) {
  const Eigen::Vector3d d = R0.transpose() * u;
  return {std::atan2(-d.y(), d.z()), std::asin(std::clamp(d.x(), -1.0, 1.0))};
}

// The 19 bodies in the order of stewartBodyStates: platform, then per leg cross, lower, upper.
std::vector<BodyPose> bodyPoses(const fc::StewartGeometry& g, const fc::StewartVector6& q, double cross_inertia) {
  const auto R0 = engineLegFrames(g);
  const Eigen::Matrix3d R = platformRotation(q);
  const Eigen::Vector3d p_WP(q(0), q(1), g.neutral_height + q(2));
  std::vector<BodyPose> out;
  out.push_back({p_WP + R * g.p_PC, R, g.platform_mass, g.platform_inertia_principal});
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d B = g.p_WB.col(i);
    const Eigen::Vector3d l = p_WP + R * g.p_PT.col(i) - B;
    const double L = l.norm();
    const Eigen::Vector2d t = engineUniversalAngles(R0[static_cast<std::size_t>(i)], l / L);
    const Eigen::Matrix3d R_cross = R0[static_cast<std::size_t>(i)] * Eigen::AngleAxisd(t(0), Eigen::Vector3d::UnitX());
    const Eigen::Matrix3d R_leg = R_cross * Eigen::AngleAxisd(t(1), Eigen::Vector3d::UnitY());
    // Cross: its mass never enters (COM fixed at B); 1 kg here changes nothing, v = 0.
    out.push_back({B, R_cross, 1.0, Eigen::Vector3d::Constant(cross_inertia)});
    out.push_back({B + R_leg * Eigen::Vector3d(0, 0, g.leg_lower.com_from_joint), R_leg, g.leg_lower.mass,
                   g.leg_lower.inertia_principal});
    out.push_back({B + R_leg * Eigen::Vector3d(0, 0, L - g.leg_upper.com_from_joint), R_leg, g.leg_upper.mass,
                   g.leg_upper.inertia_principal});
  }
  return out;
}

struct BodyVelocity {
  Eigen::Vector3d v, omega;
};

// Central differences of the body poses along q': v = (p(q + h q') - p(q - h q')) / 2h and
// omega = log(R(q + h q') R(q - h q')^T) / 2h (R(t+h) R(t-h)^T = exp(2h [omega]x) + O(h^3)).
// Step h = 1e-5 s: truncation h^2/6 |p'''| ~ 2e-11 m/s, rounding eps |p| / h ~ 7e-11 m/s
// for positions of ~3 m; both ~1e-10 of velocities of ~0.5 m/s.
std::vector<BodyVelocity> bodyVelocitiesFd(const fc::StewartGeometry& g, const State& s, double cross_inertia,
                                           double h = 1e-5) {
  const auto plus = bodyPoses(g, s.q + h * s.qd, cross_inertia);
  const auto minus = bodyPoses(g, s.q - h * s.qd, cross_inertia);
  std::vector<BodyVelocity> out;
  for (std::size_t b = 0; b < plus.size(); ++b) {
    const Eigen::AngleAxisd aa(plus[b].R * minus[b].R.transpose());
    out.push_back({(plus[b].p - minus[b].p) / (2 * h), aa.angle() * aa.axis() / (2 * h)});
  }
  return out;
}

struct EnergyFd {
  double T = 0.0;       // sum_b 1/2 m v^2 + 1/2 omega^T I_W omega
  double scale = 0.0;   // sum_b 1/2 m v^2 + 1/2 max(I) |omega|^2 (what FD errors scale with)
};

EnergyFd kineticEnergyFd(const fc::StewartGeometry& g, const State& s, double cross_inertia) {
  const auto poses = bodyPoses(g, s.q, cross_inertia);
  const auto vel = bodyVelocitiesFd(g, s, cross_inertia);
  EnergyFd e;
  for (std::size_t b = 0; b < poses.size(); ++b) {
    const Eigen::Vector3d w_body = poses[b].R.transpose() * vel[b].omega;
    const double trans = 0.5 * poses[b].mass * vel[b].v.squaredNorm();
    e.T += trans + 0.5 * w_body.dot(poses[b].inertia.cwiseProduct(w_body));
    e.scale += trans + 0.5 * poses[b].inertia.maxCoeff() * w_body.squaredNorm();
  }
  return e;
}

double kineticEnergyM(const fc::StewartGeometry& g, const State& s, double cross_inertia) {
  fc::StewartDynamicsOptions o;
  o.cross_inertia = cross_inertia;
  return 0.5 * s.qd.dot(fc::stewartMassMatrix(g, s.q, o) * s.qd);
}

// One mass parameter of the model: a body type's mass or one of its principal inertias.
struct Parameter {
  std::string name;
  std::function<double&(fc::StewartGeometry&)> ref;
};

std::vector<Parameter> massParameters() {
  return {
      {"platform_mass", [](fc::StewartGeometry& g) -> double& { return g.platform_mass; }},
      {"platform_Ix", [](fc::StewartGeometry& g) -> double& { return g.platform_inertia_principal.x(); }},
      {"platform_Iy", [](fc::StewartGeometry& g) -> double& { return g.platform_inertia_principal.y(); }},
      {"platform_Iz", [](fc::StewartGeometry& g) -> double& { return g.platform_inertia_principal.z(); }},
      {"lower_mass", [](fc::StewartGeometry& g) -> double& { return g.leg_lower.mass; }},
      {"lower_Ix", [](fc::StewartGeometry& g) -> double& { return g.leg_lower.inertia_principal.x(); }},
      {"lower_Iy", [](fc::StewartGeometry& g) -> double& { return g.leg_lower.inertia_principal.y(); }},
      {"lower_Iz", [](fc::StewartGeometry& g) -> double& { return g.leg_lower.inertia_principal.z(); }},
      {"upper_mass", [](fc::StewartGeometry& g) -> double& { return g.leg_upper.mass; }},
      {"upper_Ix", [](fc::StewartGeometry& g) -> double& { return g.leg_upper.inertia_principal.x(); }},
      {"upper_Iy", [](fc::StewartGeometry& g) -> double& { return g.leg_upper.inertia_principal.y(); }},
      {"upper_Iz", [](fc::StewartGeometry& g) -> double& { return g.leg_upper.inertia_principal.z(); }},
  };
}

// The geometry with every mass and inertia zero except parameter p (M is linear in them,
// so this isolates one body type's term of the kinetic energy).
fc::StewartGeometry onlyParameter(const fc::StewartGeometry& g, const Parameter& p) {
  fc::StewartGeometry source = g, z = g;
  for (const Parameter& other : massParameters()) other.ref(z) = 0.0;
  p.ref(z) = p.ref(source);
  return z;
}

double relErr(const fc::StewartMatrix6& a, const fc::StewartMatrix6& b) {
  return (a - b).norm() / std::max(a.norm(), b.norm());
}

}  // namespace

// Kinetic energy consistency. T from the body velocities obtained by finite differences of
// the body poses (no Jacobian involved), summed body by body with the geometry's masses and
// inertias (cross: options.cross_inertia), equals 1/2 q'^T M q'. Also term by term: with
// only one mass parameter non-zero (M is linear in them), so that the small terms (axial
// inertias, the cross) are checked on their own scale too (that parameter times the squared
// speeds of its bodies, rather than the whole platform's energy).
TEST(StewartDynamics, KineticEnergyEqualsBodyByBodyEnergyFromFiniteDifferences) {
  // FD velocities are good to ~1e-10 relative (bodyVelocitiesFd), so energies to ~2e-10
  // of their scale (measured: 7e-11 total, 2e-10 term by term); tolerance 1e-8 of the
  // scale (sum over bodies of 1/2 m v^2 + 1/2 I_max omega^2 of the terms involved) leaves
  // 50x margin and stays below every 10 % parameter error: >= 79x the tolerance in the
  // total, except the leg parts' axial inertias, which the term-by-term comparison
  // resolves at >= 368x (next test).
  const double kTol = 1e-8;
  double worst_total = 0.0, worst_term = 0.0;
  int checked = 0;
  for (const fc::StewartGeometry& g : presets()) {
    for (const State& s : randomStates(g, kStatesPerPreset, 11)) {
      const EnergyFd e = kineticEnergyFd(g, s, 1e-4);
      const double T_M = kineticEnergyM(g, s, 1e-4);
      const double err = std::abs(T_M - e.T) / e.scale;
      worst_total = std::max(worst_total, err);
      EXPECT_LT(err, kTol) << g.name << " q = " << s.q.transpose() << " qd = " << s.qd.transpose();
      // Term by term: each mass parameter alone; the cross inertia alone (1 kg m^2, to
      // see it above rounding of the other terms).
      for (const Parameter& p : massParameters()) {
        const fc::StewartGeometry gp = onlyParameter(g, p);
        const EnergyFd ep = kineticEnergyFd(gp, s, 0.0);
        const double err_p = std::abs(kineticEnergyM(gp, s, 0.0) - ep.T) / ep.scale;
        worst_term = std::max(worst_term, err_p);
        EXPECT_LT(err_p, kTol) << g.name << " " << p.name;
      }
      fc::StewartGeometry g0 = onlyParameter(g, massParameters()[0]);
      g0.platform_mass = 0.0;
      const EnergyFd ec = kineticEnergyFd(g0, s, 1.0);
      const double err_c = std::abs(kineticEnergyM(g0, s, 1.0) - ec.T) / ec.scale;
      worst_term = std::max(worst_term, err_c);
      EXPECT_LT(err_c, kTol) << g.name << " cross inertia";
      ++checked;
    }
  }
  EXPECT_EQ(checked, 2 * kStatesPerPreset);
  report("worst_total_energy_error_rel_scale", worst_total);
  report("worst_term_energy_error_rel_scale", worst_term);
}

// The check above can fail: a 10 % error in any mass or principal inertia of the model
// (library side), or in a COM position, gives a discrepancy beyond the tolerance.
TEST(StewartDynamics, TenPercentParameterErrorFailsTheEnergyCheck) {
  const double kTol = 1e-8;  // the tolerance of the test above
  for (const fc::StewartGeometry& g : presets()) {
    const auto states = randomStates(g, kStatesPerPreset, 11);
    for (const Parameter& p : massParameters()) {
      fc::StewartGeometry wrong = g;
      p.ref(wrong) *= 1.1;
      // Total energy: smallest discrepancy over the states, in units of the tolerance.
      double min_total = 1e300, min_term = 1e300;
      for (const State& s : states) {
        const EnergyFd e = kineticEnergyFd(g, s, 1e-4);
        min_total = std::min(min_total, std::abs(kineticEnergyM(wrong, s, 1e-4) - e.T) / e.scale / kTol);
        const EnergyFd ep = kineticEnergyFd(onlyParameter(g, p), s, 0.0);
        min_term = std::min(min_term, std::abs(kineticEnergyM(onlyParameter(wrong, p), s, 0.0) - ep.T) / ep.scale / kTol);
      }
      std::printf("  [measured] %s %s +10%%: min over states of |dT| / tol: total %.3g, term %.3g\n", g.name.c_str(),
                  p.name.c_str(), min_total, min_term);
      // The term-by-term check fails at every state for every parameter.
      EXPECT_GT(min_term, 1.0) << g.name << " " << p.name;
      // The total-energy check fails at every state for the masses and the transverse
      // inertias; the axial inertias of the leg parts (0.156 and 0.023 kg m^2, spin
      // rates ~ t1' sin t2, small near home) are below it at some states: checked by
      // the term-by-term comparison only.
      const bool axial_leg = p.name == "lower_Iz" || p.name == "upper_Iz";
      if (!axial_leg) {
        EXPECT_GT(min_total, 1.0) << g.name << " " << p.name;
      }
    }
    // COM positions: platform COM moved by 10 % of the platform radius, leg COMs by 10 %.
    std::vector<std::pair<std::string, fc::StewartGeometry>> moved;
    moved.emplace_back("p_PC", g);
    moved.back().second.p_PC.x() += 0.1 * g.p_PT.col(0).norm();
    moved.emplace_back("lower_com", g);
    moved.back().second.leg_lower.com_from_joint *= 1.1;
    moved.emplace_back("upper_com", g);
    moved.back().second.leg_upper.com_from_joint *= 1.1;
    for (const auto& [name, wrong] : moved) {
      double min_total = 1e300;
      for (const State& s : states) {
        const EnergyFd e = kineticEnergyFd(g, s, 1e-4);
        min_total = std::min(min_total, std::abs(kineticEnergyM(wrong, s, 1e-4) - e.T) / e.scale / kTol);
      }
      std::printf("  [measured] %s %s moved: min over states of |dT| / tol: %.3g\n", g.name.c_str(), name.c_str(),
                  min_total);
      EXPECT_GT(min_total, 1.0) << g.name << " " << name;
    }
  }
}

// Body velocities from the library's Jacobians (stewartBodyStates) against the central
// differences of the independent body poses; body frames against the engine's Euler-angle
// construction; leg joint coordinates and rates against the engine's angles.
TEST(StewartDynamics, BodyStatesMatchIndependentPosesAndTheirFiniteDifferences) {
  double worst_v = 0.0, worst_R = 0.0, worst_joint = 0.0, worst_rate = 0.0;
  for (const fc::StewartGeometry& g : presets()) {
    const auto R0_engine = engineLegFrames(g);
    const auto R0 = fc::stewartUniversalJointFrames(g);
    for (int i = 0; i < 6; ++i) {
      const Eigen::Matrix3d& F = R0[static_cast<std::size_t>(i)];
      // Same frames as the engine (no vertical legs in the presets), and rotations.
      EXPECT_LT((F - R0_engine[static_cast<std::size_t>(i)]).norm(), 1e-15);
      EXPECT_LT((F.transpose() * F - Eigen::Matrix3d::Identity()).norm(), 1e-15);
      EXPECT_NEAR(F.determinant(), 1.0, 1e-15);
      EXPECT_NEAR(F(2, 0), 0.0, 1e-15);  // a1 horizontal
    }
    for (const State& s : randomStates(g, kStatesPerPreset, 5)) {
      const fc::StewartBodyStates bs = fc::stewartBodyStates(g, s.q, s.qd);
      const auto poses = bodyPoses(g, s.q, 1e-4);
      const auto vel = bodyVelocitiesFd(g, s, 1e-4);
      ASSERT_EQ(bs.bodies.size(), poses.size());
      for (std::size_t b = 0; b < poses.size(); ++b) {
        const fc::StewartBodyState& st = bs.bodies[b];
        // Frames and COMs: rounding of a dozen O(1) operations, 1e-14 (m, rotation entries).
        worst_R = std::max({worst_R, (st.R_WB - poses[b].R).norm(), (st.p_WC - poses[b].p).norm()});
        EXPECT_LT((st.R_WB - poses[b].R).norm(), 1e-14) << g.name << " body " << b;
        EXPECT_LT((st.p_WC - poses[b].p).norm(), 1e-14) << g.name << " body " << b;
        // Velocities: FD good to ~1e-10 of |q'| ~ 1 (bodyVelocitiesFd): 1e-8 m/s, rad/s.
        const double e = std::max((st.v_WC - vel[b].v).norm(), (st.omega_W - vel[b].omega).norm());
        worst_v = std::max(worst_v, e);
        EXPECT_LT(e, 1e-8) << g.name << " body " << b;
      }
      // Joint coordinates: engine angles; rates by central differences of them (h = 1e-5,
      // same error budget as above) and L' = J_L q'.
      const double h = 1e-5;
      const fc::StewartVector6 Ld = fc::stewartLegJacobian(g, s.q) * s.qd;
      const fc::StewartVector6 L = fc::stewartLegLengths(g, s.q);
      for (int i = 0; i < 6; ++i) {
        const auto& F = R0_engine[static_cast<std::size_t>(i)];
        auto angles = [&](const fc::StewartVector6& q) {
          const Eigen::Vector3d T = stewartPlatformJointsWorld(g, q).col(i);
          return engineUniversalAngles(F, (T - g.p_WB.col(i)).normalized());
        };
        const Eigen::Vector2d t = angles(s.q);
        const Eigen::Vector2d td = (angles(s.q + h * s.qd) - angles(s.q - h * s.qd)) / (2 * h);
        const Eigen::Vector3d jp(t(0), t(1), L(i)), jr(td(0), td(1), Ld(i));
        worst_joint = std::max(worst_joint, (bs.leg_joint_positions.col(i) - jp).norm());
        worst_rate = std::max(worst_rate, (bs.leg_joint_rates.col(i) - jr).norm());
        EXPECT_LT((bs.leg_joint_positions.col(i) - jp).norm(), 1e-14);
        EXPECT_LT((bs.leg_joint_rates.col(i) - jr).norm(), 1e-8);
      }
      // The body-by-body energy of the library's velocities is 1/2 q'^T M q' (rounding).
      double T = 0.0;
      for (const auto& st : bs.bodies) {
        const Eigen::Vector3d w = st.R_WB.transpose() * st.omega_W;
        T += 0.5 * st.mass * st.v_WC.squaredNorm() + 0.5 * w.dot(st.inertia_principal.cwiseProduct(w));
      }
      EXPECT_NEAR(T, fc::stewartKineticEnergy(g, s.q, s.qd), 1e-12 * T);
    }
  }
  report("worst_body_velocity_error", worst_v);
  report("worst_body_pose_error", worst_R);
  report("worst_joint_position_error", worst_joint);
  report("worst_joint_rate_error", worst_rate);
}

TEST(StewartDynamics, MassMatrixIsSymmetricPositiveDefinite) {
  double worst_sym = 0.0, min_ratio = 1e300;
  for (const fc::StewartGeometry& g : presets()) {
    for (const State& s : randomStates(g, kStatesPerPreset, 3)) {
      const fc::StewartDynamicsTerms t = fc::computeStewartDynamics(g, s.q, s.qd);
      // M = sum of K^T D K products: symmetric to the rounding of the products, 1e-14 relative.
      const double sym = (t.M - t.M.transpose()).norm() / t.M.norm();
      worst_sym = std::max(worst_sym, sym);
      EXPECT_LT(sym, 1e-14);
      EXPECT_LT(relErr(t.M, fc::stewartMassMatrix(g, s.q)), 1e-15);  // AutoDiff value = double M
      const Eigen::SelfAdjointEigenSolver<fc::StewartMatrix6> es(0.5 * (t.M + t.M.transpose()));
      const double ratio = es.eigenvalues()(0) / es.eigenvalues()(5);
      min_ratio = std::min(min_ratio, ratio);
      // Smallest eigenvalue well above rounding (~1e-16 of the largest): the platform
      // alone gives m_P and its inertias, so M is far from singular near home.
      EXPECT_GT(ratio, 1e-6) << g.name << " q = " << s.q.transpose();
    }
  }
  report("worst_asymmetry_rel", worst_sym);
  report("min_eigenvalue_ratio", min_ratio);
}

// M' - 2C is skew-symmetric, with M' = (M(q + h q') - M(q - h q')) / 2h independent of the
// AutoDiff derivatives used by C.
TEST(StewartDynamics, MdotMinusTwoCIsSkewSymmetric) {
  // h = 1e-5 s on M entries ~1e3 kg: rounding eps |M| / h ~ 2e-8 kg/s, truncation
  // h^2/6 |M'''| ~ 1e-10 * O(1e3) ~ 1e-7 kg/s, against |M'| from ~1 (slow states) to ~1e3
  // kg/s: up to ~1e-8 relative (measured worst 1.1e-8). Tolerance 1e-7.
  const double h = 1e-5;
  double worst = 0.0;
  for (const fc::StewartGeometry& g : presets()) {
    for (const State& s : randomStates(g, kStatesPerPreset, 17)) {
      const fc::StewartDynamicsTerms t = fc::computeStewartDynamics(g, s.q, s.qd);
      const fc::StewartMatrix6 Md =
          (fc::stewartMassMatrix(g, s.q + h * s.qd) - fc::stewartMassMatrix(g, s.q - h * s.qd)) / (2 * h);
      const fc::StewartMatrix6 N = Md - 2 * t.C;
      const double err = (N + N.transpose()).norm() / Md.norm();
      worst = std::max(worst, err);
      EXPECT_LT(err, 1e-7) << g.name << " q = " << s.q.transpose();
    }
  }
  report("worst_skew_error_rel_Mdot", worst);
}

// C q' from the Lagrange equations by finite differences of M only:
// d/dt(dT/dq') - dT/dq = M q'' + M' q' - 1/2 d(q'^T M q')/dq, so C q' = M' q' - 1/2 grad_q(q'^T M q').
// (The skew property alone would also hold for C = M'/2; this fixes C q'.)
TEST(StewartDynamics, CoriolisTermsSatisfyTheLagrangeEquations) {
  // Same step and error budget as the skew test (measured worst 2e-9): tolerance 1e-7
  // relative to |M' q'| + |grad|. With C replaced by M'/2 this test fails at 0.94 relative
  // while the skew, energy and power tests still pass (they are blind to the skew part of C).
  const double h = 1e-5;
  double worst = 0.0;
  for (const fc::StewartGeometry& g : presets()) {
    for (const State& s : randomStates(g, kStatesPerPreset, 19)) {
      const fc::StewartDynamicsTerms t = fc::computeStewartDynamics(g, s.q, s.qd);
      const fc::StewartMatrix6 Md =
          (fc::stewartMassMatrix(g, s.q + h * s.qd) - fc::stewartMassMatrix(g, s.q - h * s.qd)) / (2 * h);
      fc::StewartVector6 grad;
      for (int k = 0; k < 6; ++k) {
        fc::StewartVector6 dq = fc::StewartVector6::Zero();
        dq(k) = h;
        grad(k) = 0.5 * s.qd.dot((fc::stewartMassMatrix(g, s.q + dq) - fc::stewartMassMatrix(g, s.q - dq)) * s.qd) / (2 * h);
      }
      const fc::StewartVector6 expected = Md * s.qd - grad;
      const double err = (t.C * s.qd - expected).norm() / ((Md * s.qd).norm() + grad.norm());
      worst = std::max(worst, err);
      EXPECT_LT(err, 1e-7) << g.name << " q = " << s.q.transpose();
    }
  }
  report("worst_Cqdot_error_rel", worst);
}

TEST(StewartDynamics, GravityIsTheGradientOfThePotential) {
  // h = 1e-5 on V ~ 6e4 J: rounding eps |V| / h ~ 1.3e-6 N, truncation h^2/6 |V'''| ~
  // 1e-7 N; against |G| ~ 1e4: tolerance 1e-8 relative to max |G|.
  const double h = 1e-5;
  double worst = 0.0;
  for (const fc::StewartGeometry& g : presets()) {
    for (const State& s : randomStates(g, kStatesPerPreset, 23)) {
      const fc::StewartDynamicsTerms t = fc::computeStewartDynamics(g, s.q, s.qd);
      fc::StewartVector6 G_fd;
      for (int k = 0; k < 6; ++k) {
        fc::StewartVector6 dq = fc::StewartVector6::Zero();
        dq(k) = h;
        G_fd(k) = (fc::stewartPotentialEnergy(g, s.q + dq) - fc::stewartPotentialEnergy(g, s.q - dq)) / (2 * h);
      }
      const double err = (t.G - G_fd).cwiseAbs().maxCoeff() / t.G.cwiseAbs().maxCoeff();
      worst = std::max(worst, err);
      EXPECT_LT(err, 1e-8);
      // J_L is the kinematics' leg Jacobian.
      EXPECT_EQ(t.J_L, fc::stewartLegJacobian(g, s.q));
    }
  }
  report("worst_G_error_rel", worst);
}

// Energy of the analytic model along RK4 trajectories (0.5 s, h = 1 ms): with tau = 0,
// T + V is constant; with constant tau, T + V - tau . (L(q) - L(q0)) is (the leg forces
// are then conservative, J_L^T tau = grad(tau . L)). (Blind to the skew part of C, which
// does no work: CoriolisTermsSatisfyTheLagrangeEquations checks that.)
TEST(StewartDynamics, Rk4TrajectoriesConserveEnergy) {
  // RK4 energy error per step ~ (h / time scale)^5 E; measured <= 3.5e-11 of the energy
  // scale over 0.5 s (time scales ~0.1 s). Tolerance 1e-8 relative to the energy scale
  // max_t T + (max_t V - min_t V) (the energy actually exchanged: V's zero at the base
  // plane is arbitrary; relative to |T + V| ~ 6e4 J the drift is smaller still).
  const double kTol = 1e-8;
  double worst = 0.0, worst_abs_E = 0.0, min_scale = 1e300;
  for (const fc::StewartGeometry& g : presets()) {
    const auto states = randomStates(g, 3, 29);
    for (std::size_t n = 0; n < states.size(); ++n) {
      const State& s0 = states[n];
      for (const bool constant_force : {false, true}) {
        // Constant force: the forces that hold the platform at home (so it oscillates
        // about home instead of falling), scaled by 1.05 to drive it.
        const fc::StewartVector6 tau =
            constant_force ? fc::StewartVector6(1.05 * fc::stewartInverseDynamics(g, fc::StewartVector6::Zero(),
                                                                                  fc::StewartVector6::Zero(),
                                                                                  fc::StewartVector6::Zero()))
                           : fc::StewartVector6::Zero();
        const fc::StewartRk4Result r = fc::integrateStewartRk4(
            g, s0.q, s0.qd, [&tau](double, const fc::StewartVector6&, const fc::StewartVector6&) { return tau; }, 0.5,
            1e-3, {}, 1);
        ASSERT_EQ(r.steps, 500);
        ASSERT_EQ(r.samples.size(), 501u);
        const fc::StewartVector6 L0 = fc::stewartLegLengths(g, s0.q);
        double E_min = 1e300, E_max = -1e300, T_max = 0.0, V_min = 1e300, V_max = -1e300;
        for (const auto& smp : r.samples) {
          const double T = fc::stewartKineticEnergy(g, smp.q, smp.qdot);
          const double V = fc::stewartPotentialEnergy(g, smp.q) - tau.dot(fc::stewartLegLengths(g, smp.q) - L0);
          E_min = std::min(E_min, T + V);
          E_max = std::max(E_max, T + V);
          T_max = std::max(T_max, T);
          V_min = std::min(V_min, V);
          V_max = std::max(V_max, V);
        }
        const double scale = T_max + (V_max - V_min);
        min_scale = std::min(min_scale, scale);
        const double err = (E_max - E_min) / scale;
        worst = std::max(worst, err);
        worst_abs_E = std::max(worst_abs_E, (E_max - E_min) / std::abs(fc::stewartTotalEnergy(g, s0.q, s0.qd)));
        EXPECT_LT(err, kTol) << g.name << " state " << n << (constant_force ? " constant tau" : " tau = 0");
        // The motion is not trivial (energy scale measured >= 8.5e3 J).
        EXPECT_GT(scale, 10.0);
      }
    }
  }
  report("worst_energy_drift_rel_exchanged", worst);
  report("worst_energy_drift_rel_total", worst_abs_E);
  report("min_energy_scale_J", min_scale);
}

// Input power along a forced trajectory: d(T + V)/dt = tau . L', L' = J_L q'. Leg forces
// depend on time and state: holding forces + sinusoids + damping on the leg rates.
TEST(StewartDynamics, EnergyRateEqualsLegForcePower) {
  // d(T+V)/dt by the 5-point stencil on the RK4 samples (h = 1 ms): truncation h^4/30
  // |E^(5)| ~ 3e-14 * P * (2 pi * 3 Hz ... 10 /s)^4 ~ 1e-9 P; RK4 trajectory error in E
  // ~1e-11 of the energy, smooth; rounding eps |E| / h ~ 1.3e-8 W. Measured worst 3.2e-9
  // of max |P| (max |P| >= 3.4e3 W per trajectory); tolerance 1e-6 of max |P|.
  double worst = 0.0, min_P_max = 1e300;
  for (const fc::StewartGeometry& g : presets()) {
    const fc::StewartVector6 hold = fc::stewartInverseDynamics(g, fc::StewartVector6::Zero(), fc::StewartVector6::Zero(),
                                                               fc::StewartVector6::Zero());
    auto tau = [&g, hold](double t, const fc::StewartVector6& q, const fc::StewartVector6& qd) {
      fc::StewartVector6 f = hold - 2e3 * (fc::stewartLegJacobian(g, q) * qd);
      for (int i = 0; i < 6; ++i) f(i) += 1.5e3 * std::sin(2 * std::numbers::pi * 3.0 * t + i);
      return f;
    };
    for (const State& s0 : randomStates(g, 2, 31)) {
      const double h = 1e-3;
      const fc::StewartRk4Result r = fc::integrateStewartRk4(g, s0.q, s0.qd, tau, 0.5, h, {}, 1);
      std::vector<double> E, P;
      for (const auto& smp : r.samples) {
        E.push_back(fc::stewartTotalEnergy(g, smp.q, smp.qdot));
        P.push_back(tau(smp.t, smp.q, smp.qdot).dot(fc::stewartLegJacobian(g, smp.q) * smp.qdot));
      }
      double P_max = 0.0, err_max = 0.0;
      for (std::size_t k = 2; k + 2 < E.size(); ++k) {
        const double dE = (E[k - 2] - 8 * E[k - 1] + 8 * E[k + 1] - E[k + 2]) / (12 * h);
        err_max = std::max(err_max, std::abs(dE - P[k]));
        P_max = std::max(P_max, std::abs(P[k]));
      }
      EXPECT_GT(P_max, 100.0);  // the forces do work
      min_P_max = std::min(min_P_max, P_max);
      worst = std::max(worst, err_max / P_max);
      EXPECT_LT(err_max, 1e-6 * P_max) << g.name;
    }
  }
  report("worst_power_error_rel", worst);
  report("min_max_power_W", min_P_max);
}

// RK4 is fourth order on this model: the final-state error falls ~16x per halving of h.
TEST(StewartDynamics, Rk4ConvergesAtFourthOrder) {
  const fc::StewartGeometry g = stewartPreset("mathworks");
  const State s0 = randomStates(g, 1, 37)[0];
  auto tau = [](double t, const fc::StewartVector6&, const fc::StewartVector6&) {
    fc::StewartVector6 f = fc::StewartVector6::Constant(4e3);
    f(0) += 2e3 * std::sin(10 * t);
    return f;
  };
  auto final_q = [&](double h) { return fc::integrateStewartRk4(g, s0.q, s0.qd, tau, 0.2, h).final_state.q; };
  const fc::StewartVector6 ref = final_q(1.25e-4);
  const double e1 = (final_q(4e-3) - ref).norm(), e2 = (final_q(2e-3) - ref).norm();
  report("rk4_error_h4ms", e1);
  report("rk4_error_h2ms", e2);
  // Ratio 16 for an exactly fourth-order error; 10..22 allows the next-order term.
  EXPECT_GT(e1 / e2, 10.0);
  EXPECT_LT(e1 / e2, 22.0);
  // Step handling: 0.2 s in steps of 4 ms is 50 steps; a non-multiple rounds up.
  EXPECT_EQ(fc::integrateStewartRk4(g, s0.q, s0.qd, tau, 0.2, 4e-3).steps, 50);
  const fc::StewartRk4Result odd = fc::integrateStewartRk4(g, s0.q, s0.qd, tau, 0.01, 3e-3, {}, 2);
  EXPECT_EQ(odd.steps, 4);
  EXPECT_DOUBLE_EQ(odd.step, 0.0025);
  ASSERT_EQ(odd.samples.size(), 3u);  // t = 0, 0.005, 0.01
  EXPECT_DOUBLE_EQ(odd.samples.back().t, 0.01);
  EXPECT_EQ(odd.samples.back().q, odd.final_state.q);
  const fc::StewartRk4Result none = fc::integrateStewartRk4(g, s0.q, s0.qd, tau, 0.0, 1e-3, {}, 1);
  EXPECT_EQ(none.steps, 0);
  EXPECT_EQ(none.final_state.q, s0.q);
}

TEST(StewartDynamics, InverseAndForwardDynamicsAreInverses) {
  // Two 6x6 solves (M by Cholesky, J_L^T by LU, cond(J_L) <= 1e3): relative error
  // ~cond * eps ~ 1e-12; tolerance 1e-9 relative.
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> acc(-2.0, 2.0);
  double worst = 0.0;
  for (const fc::StewartGeometry& g : presets()) {
    for (const State& s : randomStates(g, kStatesPerPreset, 43)) {
      fc::StewartVector6 qdd;
      for (int k = 0; k < 6; ++k) qdd(k) = acc(rng);
      const fc::StewartVector6 tau = fc::stewartInverseDynamics(g, s.q, s.qd, qdd);
      const fc::StewartVector6 back = fc::stewartForwardDynamics(g, s.q, s.qd, tau);
      const double e1 = (back - qdd).norm() / qdd.norm();
      const fc::StewartVector6 tau_back = fc::stewartInverseDynamics(g, s.q, s.qd, back);
      const double e2 = (tau_back - tau).norm() / tau.norm();
      worst = std::max({worst, e1, e2});
      EXPECT_LT(e1, 1e-9);
      EXPECT_LT(e2, 1e-9);
      // The equation itself: M q'' + C q' + G = J_L^T tau.
      const fc::StewartDynamicsTerms t = fc::computeStewartDynamics(g, s.q, s.qd);
      const fc::StewartVector6 lhs = t.M * qdd + t.C * s.qd + t.G;
      EXPECT_LT((lhs - t.J_L.transpose() * tau).norm(), 1e-9 * lhs.norm());
    }
    // At rest the leg forces are the static ones, J_L^-T G.
    const fc::StewartVector6 q = randomStates(g, 1, 47)[0].q;
    const fc::StewartVector6 z = fc::StewartVector6::Zero();
    const fc::StewartVector6 tau_static =
        fc::stewartLegJacobian(g, q).transpose().fullPivLu().solve(fc::stewartGravityVector(g, q));
    EXPECT_LT((fc::stewartInverseDynamics(g, q, z, z) - tau_static).norm(), 1e-9 * tau_static.norm());
    EXPECT_LT(fc::stewartForwardDynamics(g, q, z, tau_static).norm(), 1e-9);
    // Without gravity and at rest, no force, no motion; gravity is the option's.
    fc::StewartDynamicsOptions no_g;
    no_g.gravity = 0.0;
    EXPECT_LT(fc::stewartInverseDynamics(g, q, z, z, no_g).norm(), 1e-12);
    EXPECT_DOUBLE_EQ(fc::stewartTotalEnergy(g, q, z, no_g), 0.0);
  }
  report("worst_inverse_forward_error_rel", worst);
}

TEST(StewartDynamics, BadInputThrows) {
  const fc::StewartGeometry g = stewartPreset("mathworks");
  const fc::StewartVector6 z = fc::StewartVector6::Zero();
  fc::StewartVector6 bad = z;
  bad(2) = std::nan("");
  auto expectInvalid = [](auto&& call, const std::string& word) {
    try {
      call();
      ADD_FAILURE() << "no exception, expected one naming " << word;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
  };
  expectInvalid([&] { (void)fc::computeStewartDynamics(g, bad, z); }, "q =");
  expectInvalid([&] { (void)fc::computeStewartDynamics(g, z, bad); }, "qdot");
  expectInvalid([&] { (void)fc::stewartMassMatrix(g, bad); }, "q =");
  expectInvalid([&] { (void)fc::stewartForwardDynamics(g, z, z, bad); }, "tau_legs");
  expectInvalid([&] { (void)fc::stewartInverseDynamics(g, z, z, bad); }, "qddot");
  expectInvalid([&] { (void)fc::stewartKineticEnergy(g, z, bad); }, "qdot");
  expectInvalid([&] { (void)fc::stewartTotalEnergy(g, bad, z); }, "q =");
  expectInvalid([&] { (void)fc::stewartBodyStates(g, z, bad); }, "qdot");
  for (const double v : {-1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    fc::StewartDynamicsOptions o;
    o.cross_inertia = v;
    expectInvalid([&] { (void)fc::stewartMassMatrix(g, z, o); }, "cross_inertia");
    o = {};
    o.gravity = v;
    expectInvalid([&] { (void)fc::computeStewartDynamics(g, z, z, o); }, "gravity");
    o = {};
    o.min_rcond = v;
    expectInvalid([&] { (void)fc::stewartInverseDynamics(g, z, z, z, o); }, "min_rcond");
    o = {};
    o.min_abs_cos_beta = v;
    expectInvalid([&] { (void)fc::stewartForwardDynamics(g, z, z, z, o); }, "min_abs_cos_beta");
  }
  // RK4 arguments.
  const fc::StewartLegForceFunction zero = [](double, const fc::StewartVector6&, const fc::StewartVector6&) {
    return fc::StewartVector6::Zero().eval();
  };
  expectInvalid([&] { (void)fc::integrateStewartRk4(g, bad, z, zero, 0.1, 1e-3); }, "q0");
  expectInvalid([&] { (void)fc::integrateStewartRk4(g, z, bad, zero, 0.1, 1e-3); }, "qdot0");
  expectInvalid([&] { (void)fc::integrateStewartRk4(g, z, z, fc::StewartLegForceFunction{}, 0.1, 1e-3); }, "empty");
  expectInvalid([&] { (void)fc::integrateStewartRk4(g, z, z, zero, -0.1, 1e-3); }, "t_end");
  expectInvalid([&] { (void)fc::integrateStewartRk4(g, z, z, zero, std::nan(""), 1e-3); }, "t_end");
  expectInvalid([&] { (void)fc::integrateStewartRk4(g, z, z, zero, 0.1, 0.0); }, "h =");
  expectInvalid([&] { (void)fc::integrateStewartRk4(g, z, z, zero, 0.1, 1e-3, {}, -1); }, "sample_every");
  const fc::StewartLegForceFunction nan_force = [](double t, const fc::StewartVector6&, const fc::StewartVector6&) {
    return fc::StewartVector6::Constant(t > 0.002 ? std::nan("") : 0.0).eval();
  };
  expectInvalid([&] { (void)fc::integrateStewartRk4(g, z, z, nan_force, 0.1, 1e-3); }, "tau_of_t_q_qdot returned");

  // beta = pi/2: E (det E = cos beta) and M are singular.
  fc::StewartVector6 lock = z;
  lock(3) = std::numbers::pi / 2;
  EXPECT_THROW((void)fc::computeStewartDynamics(g, lock, z), fc::StewartSingularityError);
  EXPECT_THROW((void)fc::stewartMassMatrix(g, lock), fc::StewartSingularityError);
  EXPECT_THROW((void)fc::stewartForwardDynamics(g, lock, z, z), fc::StewartSingularityError);

  // Singular J_L: all platform joints at the centre (J_L has rank 3). Forward dynamics
  // is still defined (M does not involve J_L), inverse dynamics is not.
  fc::StewartGeometry point = g;
  point.p_PT.setZero();
  EXPECT_NO_THROW((void)fc::stewartForwardDynamics(point, z, z, z));
  EXPECT_THROW((void)fc::stewartInverseDynamics(point, z, z, z), fc::StewartSingularityError);

  // Gimbal lock of a universal joint: translate the platform so that leg 1 lies along
  // the first axis a1 of its universal joint (T_1 = B_1 + 2 a1, platform down at z = 0).
  const auto R0 = fc::stewartUniversalJointFrames(g);
  const Eigen::Vector3d a1 = R0[0].col(0);
  const Eigen::Vector3d T1_home = fc::stewartPlatformJointsWorld(g, z).col(0);
  const Eigen::Vector3d target = g.p_WB.col(0) + 2.0 * a1;
  fc::StewartVector6 q_lock = z;
  q_lock.head<3>() = target - T1_home;
  EXPECT_THROW((void)fc::stewartMassMatrix(g, q_lock), fc::StewartSingularityError);
}

// Wall time of one evaluation (for the report; no assertion on speed).
TEST(StewartDynamics, EvaluationCost) {
  const fc::StewartGeometry g = stewartPreset("mathworks");
  const auto states = randomStates(g, 50, 53);
  const auto t0 = std::chrono::steady_clock::now();
  double sink = 0.0;
  for (int rep = 0; rep < 20; ++rep)
    for (const State& s : states) sink += fc::computeStewartDynamics(g, s.q, s.qd).C(0, 0);
  const auto t1 = std::chrono::steady_clock::now();
  for (int rep = 0; rep < 20; ++rep)
    for (const State& s : states) sink += fc::stewartMassMatrix(g, s.q)(0, 0);
  const auto t2 = std::chrono::steady_clock::now();
  EXPECT_TRUE(std::isfinite(sink));
  report("computeStewartDynamics_us", std::chrono::duration<double, std::micro>(t1 - t0).count() / 1000.0);
  report("stewartMassMatrix_us", std::chrono::duration<double, std::micro>(t2 - t1).count() / 1000.0);
}
