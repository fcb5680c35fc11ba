// Analytic model of the NNAC paper's 3-DOF planar arm (control/arm3_model): H(q) of (51)
// against hand values and against an independent path (H = sum m J^T J + I a^T a from the
// planar forward kinematics of the links), dH/dq and H' against finite differences,
// C q' against Lagrange's equations evaluated by finite differences of the kinetic energy,
// and Property 1 (H' - 2C skew-symmetric).

#include "control/model/arm3_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>
#include <stdexcept>

namespace fbsim::control {
namespace {

// The paper's p (section IV).
Arm3Model paperModel() {
  Arm3Model m;
  m.p << 10.0035, 7.7841, 3.4628, 5.1357, 20.3174, 55.7713;
  return m;
}

// Reference inertia from link parameters by the Jacobian form: the COM of link i at
// p_ci(q) in the plane, angle theta_i = q1 + .. + qi; H = sum m_i J_ci^T J_ci + I_i a_i^T a_i.
Eigen::Matrix3d referenceMassMatrix(const std::array<Arm3Link, 3>& L, const Eigen::Vector3d& q) {
  const double th[3] = {q(0), q(0) + q(1), q(0) + q(1) + q(2)};
  auto perp = [](double a) { return Eigen::Vector2d(-std::sin(a), std::cos(a)); };
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 3; ++i) {
    Eigen::Matrix<double, 2, 3> J = Eigen::Matrix<double, 2, 3>::Zero();
    // Column k (joint k) of the COM Jacobian of link i: sum over the segments j >= k of
    // the arm up to the COM; segment j has length l_j (j < i) or lc_i (j = i).
    for (int k = 0; k <= i; ++k) {
      for (int j = k; j <= i; ++j) {
        const double len = j < i ? L[static_cast<std::size_t>(j)].l : L[static_cast<std::size_t>(i)].lc;
        J.col(k) += len * perp(th[j]);
      }
    }
    Eigen::RowVector3d a = Eigen::RowVector3d::Zero();
    for (int k = 0; k <= i; ++k) a(k) = 1.0;
    const Arm3Link& li = L[static_cast<std::size_t>(i)];
    H += li.m * J.transpose() * J + li.Izz * a.transpose() * a;
  }
  return H;
}

TEST(Arm3Model, MassMatrixHandValuesAtTwoPoses) {
  const Arm3Model m = paperModel();
  // q = 0: c1 = c2 = c12 = 1. Sums written out by hand from (51):
  // H11 = 2(10.0035 + 7.7841 + 3.4628) + 5.1357 + 20.3174 + 55.7713 = 123.7252
  // H12 = 10.0035 + 2*7.7841 + 3.4628 + 5.1357 + 20.3174 = 54.4876
  // H13 = 7.7841 + 3.4628 + 5.1357 = 16.3826, H22 = 2*7.7841 + 5.1357 + 20.3174 = 41.0213
  // H23 = 7.7841 + 5.1357 = 12.9198, H33 = 5.1357
  Eigen::Matrix3d expected;
  expected << 123.7252, 54.4876, 16.3826, 54.4876, 41.0213, 12.9198, 16.3826, 12.9198, 5.1357;
  // 1e-12: the only error is round-off of sums of numbers of size ~100.
  EXPECT_LT((computeArm3MassMatrix(m, Eigen::Vector3d(0.7, 0.0, 0.0)) - expected).norm(), 1e-12);
  // q2 = pi/2, q3 = -pi/2: c1 = 0, c2 = 0, c12 = 1.
  // H11 = 2*3.4628 + 81.2244 = 88.15, H12 = 3.4628 + 25.4531 = 28.9159, H13 = 3.4628 + 5.1357 = 8.5985
  // H22 = 25.4531, H23 = 5.1357, H33 = 5.1357
  expected << 88.15, 28.9159, 8.5985, 28.9159, 25.4531, 5.1357, 8.5985, 5.1357, 5.1357;
  EXPECT_LT((computeArm3MassMatrix(m, Eigen::Vector3d(-1.0, M_PI / 2, -M_PI / 2)) - expected).norm(), 1e-12);
}

TEST(Arm3Model, LumpedParametersOfUnitLinks) {
  // m = 1, l = 1, lc = 1/2, I = 1/12 for each link, by hand:
  // p1 = 1 (1/2 + 1) = 3/2, p2 = 1/2, p3 = 1/2, p4 = 1/12 + 1/4 = 1/3,
  // p5 = 1/12 + 1/4 + 1 = 4/3, p6 = 1/12 + 1/4 + 2 = 7/3.
  const Arm3Link unit{1.0, 1.0, 0.5, 1.0 / 12.0};
  const Vector6d p = computeArm3LumpedParameters({unit, unit, unit});
  Vector6d expected;
  expected << 1.5, 0.5, 0.5, 1.0 / 3.0, 4.0 / 3.0, 7.0 / 3.0;
  EXPECT_LT((p - expected).norm(), 1e-15);
}

TEST(Arm3Model, LumpedFormMatchesJacobianFormForRandomLinks) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.2, 3.0), ang(-M_PI, M_PI), frac(0.05, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    std::array<Arm3Link, 3> L;
    for (Arm3Link& k : L) {
      k.m = u(rng);
      k.l = u(rng);
      k.lc = frac(rng) * k.l;
      k.Izz = 0.1 * u(rng);
    }
    Arm3Model m;
    m.p = computeArm3LumpedParameters(L);
    const Eigen::Vector3d q(ang(rng), ang(rng), ang(rng));
    const Eigen::Matrix3d H = computeArm3MassMatrix(m, q);
    const Eigen::Matrix3d Href = referenceMassMatrix(L, q);
    // Both are sums of O(10) terms of size O(10): 1e-12 relative is round-off.
    EXPECT_LT((H - Href).norm(), 1e-12 * Href.norm()) << "trial " << trial;
  }
}

TEST(Arm3Model, RejectsInvalidLinksAndParameters) {
  const Arm3Link ok{1.0, 1.0, 0.5, 0.1};
  EXPECT_THROW(computeArm3LumpedParameters({ok, Arm3Link{-1.0, 1.0, 0.5, 0.1}, ok}), std::invalid_argument);
  EXPECT_THROW(computeArm3LumpedParameters({ok, ok, Arm3Link{1.0, 1.0, 1.5, 0.1}}), std::invalid_argument);
  EXPECT_THROW(computeArm3LumpedParameters({Arm3Link{1.0, 1.0, 0.5, 0.0}, ok, ok}), std::invalid_argument);
  Arm3Model m = paperModel();
  EXPECT_NO_THROW(validateArm3Model(m));
  m.p(3) = 0.0;
  EXPECT_THROW(validateArm3Model(m), std::invalid_argument);
  m = paperModel();
  m.p(0) = std::nan("");
  EXPECT_THROW(validateArm3Model(m), std::invalid_argument);
  // Not a physical arm: H11 = -2 p1 + ... < 0 at q2 = pi.
  m = paperModel();
  m.p(0) = 100.0;
  Arm3Data data;
  EXPECT_THROW(computeArm3Dynamics(m, Eigen::Vector3d(0.0, M_PI, 0.0), Eigen::Vector3d::Zero(), data),
               std::runtime_error);
}

TEST(Arm3Model, PartialsAndRateMatchFiniteDifferences) {
  const Arm3Model m = paperModel();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ang(-M_PI, M_PI), vel(-2.0, 2.0);
  // Central differences with h = 1e-6: truncation h^2/6 |H'''| ~ 1e-11, round-off
  // eps |H| / h ~ 2.2e-16 * 124 / 1e-6 ~ 3e-8, hence 1e-7.
  const double h = 1e-6, tol = 1e-7;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector3d q(ang(rng), ang(rng), ang(rng)), qd(vel(rng), vel(rng), vel(rng));
    const auto dH = computeArm3MassMatrixPartials(m, q);
    for (int i = 0; i < 3; ++i) {
      Eigen::Vector3d dq = Eigen::Vector3d::Zero();
      dq(i) = h;
      const Eigen::Matrix3d fd = (computeArm3MassMatrix(m, q + dq) - computeArm3MassMatrix(m, q - dq)) / (2 * h);
      EXPECT_LT((dH[static_cast<std::size_t>(i)] - fd).norm(), tol) << "dH/dq" << i + 1;
    }
    const Eigen::Matrix3d fd_rate =
        (computeArm3MassMatrix(m, q + h * qd) - computeArm3MassMatrix(m, q - h * qd)) / (2 * h);
    EXPECT_LT((computeArm3MassMatrixRate(m, q, qd) - fd_rate).norm(), 2.0 * tol * qd.norm());
  }
}

TEST(Arm3Model, CoriolisSatisfiesLagrangeAndSkewSymmetry) {
  const Arm3Model m = paperModel();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ang(-M_PI, M_PI), vel(-2.0, 2.0);
  const double h = 1e-6;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector3d q(ang(rng), ang(rng), ang(rng)), qd(vel(rng), vel(rng), vel(rng));
    const Eigen::Matrix3d C = computeArm3CoriolisMatrix(m, q, qd);
    // Lagrange: H q'' + H' q' - dT/dq = tau, so C q' = H' q' - dT/dq; both H' q' and
    // dT/dq by central differences of H and T (independent of the Christoffel code).
    // Tolerance as above, scaled by |q'|^2 <= 12: 1e-6.
    const Eigen::Matrix3d Hdot_fd =
        (computeArm3MassMatrix(m, q + h * qd) - computeArm3MassMatrix(m, q - h * qd)) / (2 * h);
    Eigen::Vector3d dT_dq;
    for (int i = 0; i < 3; ++i) {
      Eigen::Vector3d dq = Eigen::Vector3d::Zero();
      dq(i) = h;
      dT_dq(i) = (computeArm3KineticEnergy(m, q + dq, qd) - computeArm3KineticEnergy(m, q - dq, qd)) / (2 * h);
    }
    EXPECT_LT((C * qd - (Hdot_fd * qd - dT_dq)).norm(), 1e-6) << "trial " << trial;
    // Property 1: N = H' - 2C skew-symmetric; entries are O(100), round-off ~1e-13.
    const Eigen::Matrix3d N = computeArm3MassMatrixRate(m, q, qd) - 2.0 * C;
    EXPECT_LT((N + N.transpose()).norm(), 1e-12) << "trial " << trial;
    // The diagonal of a skew matrix is zero: x^T N x = 0 (12).
    const Eigen::Vector3d x(vel(rng), vel(rng), vel(rng));
    EXPECT_NEAR(x.dot(N * x), 0.0, 1e-12);
  }
}

// The printed (53) typed in by hand, with its one misprint (C13) corrected: an independent
// closed form to compare the Christoffel code with. Reading of the print: q2x, q2y, q2z are
// the joint rates w1, w2, w3; s1 = sin q2, s2 = sin q3, s12 = sin(q2 + q3).
Eigen::Matrix3d printedCoriolis53(const Vector6d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& w) {
  const double s1 = std::sin(q(1)), s2 = std::sin(q(2)), s12 = std::sin(q(1) + q(2));
  const double W = w.sum();
  Eigen::Matrix3d C;
  C(0, 0) = -p(0) * w(1) * s1 - p(1) * w(2) * s2 - p(2) * (w(1) + w(2)) * s12;
  C(0, 1) = -p(0) * (w(0) + w(1)) * s1 - p(1) * w(2) * s2 - p(2) * W * s12;
  C(0, 2) = -W * (p(1) * s2 + p(2) * s12);  // printed: -W (p2 s1 - p3 s12)
  C(1, 0) = p(0) * w(0) * s1 - p(1) * w(2) * s2 + p(2) * w(0) * s12;
  C(1, 1) = -p(1) * w(2) * s2;
  C(1, 2) = -p(1) * W * s2;
  C(2, 0) = p(1) * (w(0) + w(1)) * s2 + p(2) * w(0) * s12;
  C(2, 1) = p(1) * (w(0) + w(1)) * s2;
  C(2, 2) = 0.0;
  return C;
}

TEST(Arm3Model, CoriolisEqualsThePrintedFormWithC13Corrected) {
  const Arm3Model m = paperModel();
  std::mt19937 rng(53);
  std::uniform_real_distribution<double> ang(-M_PI, M_PI), vel(-2.0, 2.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector3d q(ang(rng), ang(rng), ang(rng)), w(vel(rng), vel(rng), vel(rng));
    // Same products in another order: round-off of O(1e2) entries, 1e-12.
    EXPECT_LT((computeArm3CoriolisMatrix(m, q, w) - printedCoriolis53(m.p, q, w)).norm(), 1e-12);
  }
  // The entry as printed is wrong: it differs from the Christoffel C13 at a generic state
  // by far more than round-off (here by ~6 kg m^2/s).
  const Eigen::Vector3d q(0.1, 0.7, -0.4), w(0.5, -1.0, 1.5);
  const double s1 = std::sin(q(1)), s12 = std::sin(q(1) + q(2));
  const double printed_C13 = -w.sum() * (m.p(1) * s1 - m.p(2) * s12);
  EXPECT_GT(std::abs(printed_C13 - computeArm3CoriolisMatrix(m, q, w)(0, 2)), 1.0);
}

TEST(Arm3Model, DynamicsDataIsConsistent) {
  const Arm3Model m = paperModel();
  const Eigen::Vector3d q(0.0675, -0.5738, 0.4536), qd(0.3, -1.2, 0.8);
  Arm3Data d;
  computeArm3Dynamics(m, q, qd, d);
  // g H = I to round-off of a condition number ~1e2 matrix: 1e-13.
  EXPECT_LT((d.g * d.H - Eigen::Matrix3d::Identity()).norm(), 1e-13);
  EXPECT_LT((d.g - d.g.transpose()).norm(), 1e-16);
  EXPECT_LT((d.H * d.f + d.C * qd).norm(), 1e-12);
  const Eigen::Vector3d tau(5.0, -2.0, 1.0);
  EXPECT_LT((d.H * computeArm3ForwardDynamics(m, q, qd, tau) + d.Cqd - tau).norm(), 1e-12);
}

TEST(Arm3Model, UnforcedMotionConservesKineticEnergy) {
  // No gravity, no torque: T is constant along solutions (the physics check of C).
  // RK4 with dt = 1e-3 over 2 s: global error ~ (dt)^4 * 2 s * |x^(5)| ~ 1e-11 relative.
  const Arm3Model m = paperModel();
  Eigen::Vector3d q(0.0675, -0.5738, 0.4536), qd(1.0, -2.0, 1.5);
  const double T0 = computeArm3KineticEnergy(m, q, qd);
  const double dt = 1e-3;
  auto acc = [&](const Eigen::Vector3d& qq, const Eigen::Vector3d& vv) {
    return computeArm3ForwardDynamics(m, qq, vv, Eigen::Vector3d::Zero());
  };
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d k1q = qd, k1v = acc(q, qd);
    const Eigen::Vector3d k2q = qd + 0.5 * dt * k1v, k2v = acc(q + 0.5 * dt * k1q, qd + 0.5 * dt * k1v);
    const Eigen::Vector3d k3q = qd + 0.5 * dt * k2v, k3v = acc(q + 0.5 * dt * k2q, qd + 0.5 * dt * k2v);
    const Eigen::Vector3d k4q = qd + dt * k3v, k4v = acc(q + dt * k3q, qd + dt * k3v);
    q += dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
    qd += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
  EXPECT_NEAR(computeArm3KineticEnergy(m, q, qd) / T0, 1.0, 1e-8);
}

}  // namespace
}  // namespace fbsim::control
