// Stewart gravity: potential energy, regressor Y(q) with G = Y phi, against finite
// differences, AutoDiff of an independently written potential, a hand computation and a
// Newton-Euler statics solution of platform + legs.
#include "control/model/stewart_gravity.hpp"
#include "control/model/stewart_kinematics.hpp"
#include "control/parsers/stewart_geometry_file.hpp"
#include "stewart_test_support.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <unsupported/Eigen/AutoDiff>

#include <Eigen/LU>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace fc = fbsim::control;

namespace {

using fbsim::testing::randomPoses;
using fbsim::testing::stewartPreset;

constexpr double kG = 9.81;

// mathworks with the platform COM moved off the centre, to exercise that term.
fc::StewartGeometry offsetCom() {
  fc::StewartGeometry g = stewartPreset("mathworks");
  g.p_PC = Eigen::Vector3d(0.12, -0.07, 0.25);
  return g;
}

// Potential energy written independently: COMs placed on the rigid-body model
// (lower part about the base joint, upper part at c_upper below the platform joint).
template <typename S>
Eigen::Matrix<S, 3, 1> potentialRegressorIndependent(const fc::StewartGeometry& g, const Eigen::Matrix<S, 6, 1>& q) {
  using std::sqrt;
  using V3 = Eigen::Matrix<S, 3, 1>;
  // The platform points in the world, written independently (stewart_test_support.hpp).
  const auto world = [&](const V3& p) { return fbsim::testing::platformPointIndependent(g, q, p); };
  Eigen::Matrix<S, 3, 1> v;
  v(0) = S(kG) * world(g.p_PC.cast<S>())(2);
  v(1) = S(0);
  v(2) = S(0);
  for (int i = 0; i < 6; ++i) {
    const V3 T = world(g.p_PT.col(i).cast<S>());
    const V3 B = g.p_WB.col(i).cast<S>();
    const V3 l = T - B;
    const V3 u = l / sqrt(l.squaredNorm());
    const V3 upper_com = T - S(g.leg_upper.com_from_joint) * u;
    const V3 lower_com = B + S(g.leg_lower.com_from_joint) * u;
    v(1) += S(kG) * upper_com(2);
    v(2) += S(kG) * lower_com(2);
  }
  return v;
}

}  // namespace

TEST(StewartGravity, PotentialMatchesIndependentForm) {
  for (const fc::StewartGeometry& g : {stewartPreset("mathworks"), stewartPreset("lebret36"), offsetCom()}) {
    for (const fc::StewartVector6& q : randomPoses(g, 100, 8)) {
      const Eigen::Vector3d v = fc::stewartPotentialEnergyRegressor(g, q);
      // V ~ 1e2 J/kg: 1e-12 is rounding of a sum of a dozen O(10) terms.
      EXPECT_LT((v - potentialRegressorIndependent<double>(g, q)).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_NEAR(fc::stewartPotentialEnergy(g, q), v.dot(fc::stewartMassParameters(g)), 1e-9);
    }
  }
}

TEST(StewartGravity, RegressorMatchesCentralFiniteDifferencesOfPotential) {
  // Step h = 1e-5 on v(q) (entries ~1e2 J/kg): rounding eps |v| / h ~ 2.2e-16 * 2e2 / 1e-5
  // ~ 4e-9, truncation h^2/6 |v'''| ~ 2e-11 * O(1e2) ~ 2e-9, i.e. ~1e-10 relative to the
  // entries of Y (up to ~60). Tolerance 1e-8 relative to max(1, max |Y|).
  const double h = 1e-5;
  double worst = 0.0;
  int checked = 0;
  for (const fc::StewartGeometry& g : {stewartPreset("mathworks"), stewartPreset("lebret36"), offsetCom()}) {
    for (const fc::StewartVector6& q : randomPoses(g, 100, 21)) {
      const fc::StewartGravityRegressor Y = fc::stewartGravityRegressor(g, q);
      fc::StewartGravityRegressor Y_fd;
      for (int k = 0; k < 6; ++k) {
        fc::StewartVector6 dq = fc::StewartVector6::Zero();
        dq(k) = h;
        Y_fd.row(k) = ((fc::stewartPotentialEnergyRegressor(g, q + dq) - fc::stewartPotentialEnergyRegressor(g, q - dq)) /
                       (2 * h))
                          .transpose();
      }
      const double scale = std::max(1.0, Y.cwiseAbs().maxCoeff());
      const double err = (Y - Y_fd).cwiseAbs().maxCoeff() / scale;
      worst = std::max(worst, err);
      EXPECT_LT(err, 1e-8) << g.name << " q = " << q.transpose();
      // G for the true masses is the gradient of the total potential energy.
      fc::StewartVector6 G_fd;
      for (int k = 0; k < 6; ++k) {
        fc::StewartVector6 dq = fc::StewartVector6::Zero();
        dq(k) = h;
        G_fd(k) = (fc::stewartPotentialEnergy(g, q + dq) - fc::stewartPotentialEnergy(g, q - dq)) / (2 * h);
      }
      const fc::StewartVector6 G = fc::stewartGravityVector(g, q);
      // Same argument, scaled by |V| ~ 1e5 J: relative 1e-8 of max |G| (~1e4 N).
      EXPECT_LT((G - G_fd).cwiseAbs().maxCoeff(), 1e-8 * std::max(1.0, G.cwiseAbs().maxCoeff()));
      ++checked;
    }
  }
  EXPECT_EQ(checked, 300);
  fbsim::testing::recordMeasured("worst_relative_fd_error", worst);
}

TEST(StewartGravity, RegressorMatchesAutoDiffOfIndependentPotential) {
  using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, 6, 1>>;
  for (const fc::StewartGeometry& g : {stewartPreset("mathworks"), stewartPreset("lebret36"), offsetCom()}) {
    for (const fc::StewartVector6& q : randomPoses(g, 100, 4)) {
      Eigen::Matrix<AD, 6, 1> qa;
      for (int k = 0; k < 6; ++k) qa(k) = AD(q(k), 6, k);
      const Eigen::Matrix<AD, 3, 1> va = potentialRegressorIndependent<AD>(g, qa);
      fc::StewartGravityRegressor Y_ad;
      for (int j = 0; j < 3; ++j) Y_ad.col(j) = va(j).derivatives();
      // Exact derivatives in floating point, entries up to ~60: 1e-11.
      EXPECT_LT((fc::stewartGravityRegressor(g, q) - Y_ad).cwiseAbs().maxCoeff(), 1e-11) << g.name;
    }
  }
}

TEST(StewartGravity, HandComputationAtHome) {
  // mathworks is threefold and mirror symmetric, so at home G = [0, 0, G_z, 0, 0, 0] with
  // G_z = g [m_p + 6 m_u (1 - c_u rho^2 / L^3) + 6 m_l c_l rho^2 / L^3]
  // (d(u_z)/dZ = d(h/L)/dh = rho^2 / L^3, rho = horizontal leg extent).
  const fc::StewartGeometry g = stewartPreset("mathworks");
  const double L = std::sqrt(std::pow(std::cos(-50 * std::numbers::pi / 180) - 3 * std::cos(-2.5 * std::numbers::pi / 180), 2) +
                             std::pow(std::sin(-50 * std::numbers::pi / 180) - 3 * std::sin(-2.5 * std::numbers::pi / 180), 2) + 4.0);
  const double rho2 = L * L - 4.0;
  const double duz = rho2 / (L * L * L);
  const double Gz = kG * (1216.9 + 6 * 51.81 * (1 - g.leg_upper.com_from_joint * duz) + 6 * 92.11 * g.leg_lower.com_from_joint * duz);
  const fc::StewartVector6 G = fc::stewartGravityVector(g, fc::StewartVector6::Zero());
  // Symmetric zeros up to rounding of O(1e4) sums: 1e-9.
  EXPECT_NEAR(G(0), 0.0, 1e-9);
  EXPECT_NEAR(G(1), 0.0, 1e-9);
  EXPECT_NEAR(G(2), Gz, 1e-9);
  EXPECT_NEAR(G(3), 0.0, 1e-9);
  EXPECT_NEAR(G(4), 0.0, 1e-9);
  EXPECT_NEAR(G(5), 0.0, 1e-9);
  // Platform column: a point mass at the centre, g e_Z, at any pose.
  fc::StewartVector6 q;
  q << 0.2, -0.3, 0.1, 0.4, -0.2, 0.7;
  const fc::StewartGravityRegressor Y = fc::stewartGravityRegressor(g, q);
  fc::StewartVector6 expected;
  expected << 0, 0, kG, 0, 0, 0;
  EXPECT_LT((Y.col(0) - expected).cwiseAbs().maxCoeff(), 1e-15);
  // Gravity scales linearly; g = 0 gives no gravity.
  EXPECT_LT((fc::stewartGravityRegressor(g, q, 2 * kG) - 2 * Y).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(fc::stewartGravityRegressor(g, q, 0.0).isZero());
}

TEST(StewartGravity, LegForcesFromRegressorSolveNewtonEulerStatics) {
  // Independent statics of the rigid-body model. Leg i: lower part about the base joint
  // (universal), upper part on a prismatic joint, spherical joint at the platform. F_i is the
  // force leg i exerts on the platform. Leg moment balance about the base joint (the
  // components normal to the leg; the universal joint takes the axial one):
  //   u x (L F_i + m_eff g e_z) = 0,  m_eff = c_l m_l + (L - c_u) m_u
  //   => F_i = f_i u_i - (m_eff g / L) (e_z - u_z u_i).
  // Platform: sum F_i = m_p g e_z, sum r_i x F_i = (R p_PC) x m_p g e_z, solved for f_i.
  // Upper part along the axis: tau_i = f_i + m_u g u_z (actuator force, positive extends).
  // Virtual work says the same forces satisfy J_L^T tau = G = Y phi.
  for (const fc::StewartGeometry& g : {stewartPreset("mathworks"), stewartPreset("lebret36"), offsetCom()}) {
    const double mp = g.platform_mass, mu = g.leg_upper.mass, ml = g.leg_lower.mass;
    const double cu = g.leg_upper.com_from_joint, cl = g.leg_lower.com_from_joint;
    const Eigen::Vector3d ez = Eigen::Vector3d::UnitZ();
    for (const fc::StewartVector6& q : randomPoses(g, 100, 13)) {
      fc::StewartKinematicsData d;
      fc::computeStewartInverseKinematics(g, q, d);
      Eigen::Matrix<double, 6, 6> A;  // columns: [u_i; r_i x u_i]
      Eigen::Matrix<double, 6, 1> rhs;
      rhs << mp * kG * ez, (d.R_WP * g.p_PC).cross(mp * kG * ez);
      for (int i = 0; i < 6; ++i) {
        const Eigen::Vector3d u = d.u_W.col(i), r = d.r_WT.col(i);
        const double L = d.L(i);
        const double m_eff = cl * ml + (L - cu) * mu;
        const Eigen::Vector3d F_perp = -(m_eff * kG / L) * (ez - u.z() * u);
        A.col(i) << u, r.cross(u);
        rhs.head<3>() -= F_perp;
        rhs.tail<3>() -= r.cross(F_perp);
      }
      const Eigen::Matrix<double, 6, 1> f = A.fullPivLu().solve(rhs);
      fc::StewartVector6 tau_ne;
      for (int i = 0; i < 6; ++i) tau_ne(i) = f(i) + mu * kG * d.u_W(2, i);
      const fc::StewartMatrix6 J = fc::stewartLegJacobian(g, q);
      const fc::StewartVector6 tau = J.transpose().fullPivLu().solve(fc::stewartGravityVector(g, q));
      // Leg forces ~1e3..1e4 N, two linear solves with cond <= 1e3: 1e-7 relative.
      EXPECT_LT((tau - tau_ne).cwiseAbs().maxCoeff(), 1e-7 * tau_ne.cwiseAbs().maxCoeff()) << g.name << " q = " << q.transpose();
    }
  }
}

TEST(StewartGravity, MasslessLegsCarryThePlatformWeight) {
  // phi = [m_p, 0, 0]: leg forces along the legs balance the platform weight exactly.
  const fc::StewartGeometry g = stewartPreset("mathworks");
  for (const fc::StewartVector6& q : randomPoses(g, 100, 17)) {
    fc::StewartKinematicsData d;
    const fc::StewartGravityRegressor Y = fc::computeStewartGravityRegressor(g, q, d);
    const fc::StewartVector6 tau = d.J_L_q.transpose().fullPivLu().solve(Y * Eigen::Vector3d(g.platform_mass, 0, 0));
    Eigen::Vector3d F = Eigen::Vector3d::Zero(), M = Eigen::Vector3d::Zero();
    for (int i = 0; i < 6; ++i) {
      F += tau(i) * d.u_W.col(i);
      M += d.r_WT.col(i).cross(tau(i) * d.u_W.col(i));
    }
    // Weight 1.2e4 N. A solve with cond <= 1e3 loses at most ~cond * eps ~ 2e-13
    // relative; 1e-10 relative (1.2e-6 N, 1.2e-6 N m with |r| = 1 m) leaves ample room.
    const double W = g.platform_mass * kG;
    EXPECT_LT((F - Eigen::Vector3d(0, 0, W)).norm(), 1e-10 * W);
    EXPECT_LT(M.norm(), 1e-10 * W);
  }
}

TEST(StewartGravity, BadGravityOrMassesThrow) {
  const fc::StewartGeometry g = stewartPreset("mathworks");
  EXPECT_THROW((void)fc::stewartGravityRegressor(g, fc::StewartVector6::Zero(), -1.0), std::invalid_argument);
  EXPECT_THROW((void)fc::stewartGravityRegressor(g, fc::StewartVector6::Zero(), std::nan("")), std::invalid_argument);
  EXPECT_THROW((void)fc::stewartPotentialEnergy(g, fc::StewartVector6::Zero(), Eigen::Vector3d(1, std::nan(""), 1)),
               std::invalid_argument);
}
