#include "control/model/stewart_dynamics.hpp"

#include "control/model/internal_checks.hpp"

#include <unsupported/Eigen/AutoDiff>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <cmath>
#include <cstddef>
#include <sstream>
#include <stdexcept>
#include <string>

namespace fbsim::control {
namespace {

using internal::num;
using internal::vec;

using Frames = std::array<Eigen::Matrix3d, 6>;
using AD = Eigen::AutoDiffScalar<StewartVector6>;  // value + gradient with respect to q
template <typename S>
using V3 = Eigen::Matrix<S, 3, 1>;
template <typename S>
using M3 = Eigen::Matrix<S, 3, 3>;
template <typename S>
using J36 = Eigen::Matrix<S, 3, 6>;
template <typename S>
using M6 = Eigen::Matrix<S, 6, 6>;

// A leg whose direction is within this of the first universal-joint axis (sqrt(d_y^2 +
// d_z^2) = cos t2 below it) is in gimbal lock: the leg Jacobian A_i is singular
// (det A_i = L^2 u . (a1 x a2) = L^2 cos t2). The engine refuses |d_x| > 1 - 1e-9, i.e.
// cos t2 < ~4.5e-5; this only guards the division (the dynamics is already badly
// conditioned long before).
constexpr double kMinCosT2 = 1e-9;

double value(double x) { return x; }
double value(const AD& x) { return x.value(); }

void checkFinite(const StewartVector6& v, const char* name, const std::string& caller) {
  if (!v.allFinite())
    throw std::invalid_argument(caller + ": " + name + " = " + vec(v) + " has a non-finite entry");
}

void checkState(const StewartVector6& q, const StewartVector6& qdot, const StewartDynamicsOptions& options,
                const std::string& caller) {
  validateStewartDynamicsOptions(options, caller);
  checkFinite(q, "q", caller);
  checkFinite(qdot, "qdot", caller);
  if (!(std::abs(std::cos(q(3))) >= options.min_abs_cos_beta))
    throw StewartSingularityError(caller + ": beta = " + num(q(3)) +
                                  " rad is at the singularity of R = Ry(gamma) Rx(beta) Rz(delta) (|cos beta| = " +
                                  num(std::abs(std::cos(q(3)))) + " < " + num(options.min_abs_cos_beta) +
                                  "): M is singular in these coordinates");
}

// R_WP = Ry(gamma) Rx(beta) Rz(delta), written out so that it runs on any scalar.
template <typename S>
M3<S> rotation(const V3<S>& a) {
  using std::cos;
  using std::sin;
  const S sb = sin(a(0)), cb = cos(a(0)), sg = sin(a(1)), cg = cos(a(1)), sd = sin(a(2)), cd = cos(a(2));
  M3<S> R;
  R << cg * cd + sg * sb * sd, sg * sb * cd - cg * sd, sg * cb,  //
      cb * sd, cb * cd, -sb,                                     //
      cg * sb * sd - sg * cd, sg * sd + cg * sb * cd, cg * cb;
  return R;
}

// E with omega_W = E angle rates: columns Ry(gamma) e_x, e_y, Ry(gamma) Rx(beta) e_z.
template <typename S>
M3<S> angularVelocityMap(const V3<S>& a) {
  using std::cos;
  using std::sin;
  const S sb = sin(a(0)), cb = cos(a(0)), sg = sin(a(1)), cg = cos(a(1));
  M3<S> E;
  E << cg, S(0), sg * cb,  //
      S(0), S(1), -sb,     //
      -sg, S(0), cg * cb;
  return E;
}

template <typename S>
struct BodyView {
  StewartBodyKind kind;
  int leg;
  double mass;
  Eigen::Vector3d inertia_principal;
  M3<S> R_WB;
  V3<S> p_WC;
  J36<S> Jv;  ///< COM velocity = Jv q'
  J36<S> Jw;  ///< angular velocity = Jw q'
};

template <typename S>
struct LegView {
  int leg;
  V3<S> d;        ///< leg direction in the R0 frame
  S L;            ///< leg length
  J36<S> Jrates;  ///< [t1', t2', L'] = Jrates q'
};

// Calls body(BodyView) for the 19 bodies and leg(LegView) for the 6 legs at pose q.
template <typename S, typename BodyFn, typename LegFn>
void forEachBody(const StewartGeometry& g, const Frames& R0, const Eigen::Matrix<S, 6, 1>& q, double cross_inertia,
                 BodyFn&& body, LegFn&& leg) {
  using std::sqrt;
  const V3<S> angles = q.template tail<3>();
  const M3<S> R = rotation<S>(angles);
  const M3<S> E = angularVelocityMap<S>(angles);
  const V3<S> p(q(0), q(1), S(g.neutral_height) + q(2));
  // A point fixed in P at r_W from the centre: v = v_P + omega x r = [I, -[r]x E] q'.
  auto pointJacobian = [&E](const V3<S>& r) {
    J36<S> J;
    J.template leftCols<3>().setIdentity();
    for (int k = 0; k < 3; ++k) J.col(3 + k) = E.col(k).cross(r);
    return J;
  };
  {
    const V3<S> r_C = R * g.p_PC.cast<S>();
    J36<S> Jw;
    Jw.template leftCols<3>().setZero();
    Jw.template rightCols<3>() = E;
    body(BodyView<S>{StewartBodyKind::Platform, -1, g.platform_mass, g.platform_inertia_principal, R, V3<S>(p + r_C),
                     pointJacobian(r_C), Jw});
  }
  const S c_l(g.leg_lower.com_from_joint), c_u(g.leg_upper.com_from_joint);
  for (int i = 0; i < 6; ++i) {
    const M3<S> R0i = R0[static_cast<std::size_t>(i)].cast<S>();
    const V3<S> B = g.p_WB.col(i).cast<S>();
    const V3<S> r = R * g.p_PT.col(i).cast<S>();
    const V3<S> l = p + r - B;
    const S L = sqrt(l.squaredNorm());
    if (!(value(L) > 0.0))
      throw StewartSingularityError("stewart dynamics: leg " + std::to_string(i + 1) + " has zero length");
    const V3<S> u = l / L;
    // Leg frame without trigonometry: R_leg = R0 Rx(t1) Ry(t2) = R0 [y x d, y, d] with
    // d = R0^T u and y = Rx(t1) e_y = (0, d_z, -d_y) / sqrt(d_y^2 + d_z^2).
    const V3<S> d = R0i.transpose() * u;
    const S cos_t2 = sqrt(d(1) * d(1) + d(2) * d(2));
    if (!(value(cos_t2) >= kMinCosT2))
      throw StewartSingularityError("stewart dynamics: leg " + std::to_string(i + 1) +
                                    " is aligned with the first axis of its universal joint (gimbal lock, cos t2 = " +
                                    num(value(cos_t2)) + ")");
    const V3<S> y(S(0), d(2) / cos_t2, -d(1) / cos_t2);
    M3<S> cross_local;  // Rx(t1) = [e_x, y, e_x x y]
    cross_local.col(0) = V3<S>(S(1), S(0), S(0));
    cross_local.col(1) = y;
    cross_local.col(2) = V3<S>(S(0), -y(2), y(1));
    M3<S> leg_local;  // Rx(t1) Ry(t2) = [y x d, y, d]
    leg_local.col(0) = y.cross(d);
    leg_local.col(1) = y;
    leg_local.col(2) = d;
    const M3<S> R_cross = R0i * cross_local;
    const M3<S> R_leg = R0i * leg_local;
    const V3<S> a1 = R0i.col(0);
    const V3<S> a2 = R_leg.col(1);
    // v_T = A [t1', t2', L'],  A = [a1 x l, a2 x l, u]; A^-1 by the rows of the adjugate.
    const V3<S> c0 = a1.cross(l), c1 = a2.cross(l);
    const V3<S> n0 = c1.cross(u), n1 = u.cross(c0), n2 = c0.cross(c1);
    const S det = c0.dot(n0);
    M3<S> A_inv;
    A_inv.row(0) = n0.transpose() / det;
    A_inv.row(1) = n1.transpose() / det;
    A_inv.row(2) = n2.transpose() / det;
    const J36<S> Jrates = A_inv * pointJacobian(r);
    const J36<S> Jw_cross = a1 * Jrates.row(0);
    const J36<S> Jw_leg = Jw_cross + a2 * Jrates.row(1);
    J36<S> Jv_lower, Jv_upper;
    for (int k = 0; k < 6; ++k) {
      const V3<S> w_x_u = V3<S>(Jw_leg.col(k)).cross(u);
      Jv_lower.col(k) = c_l * w_x_u;
      Jv_upper.col(k) = u * Jrates(2, k) + (L - c_u) * w_x_u;
    }
    // Cross: COM fixed at B_i, so only its rotation about a1 has energy (mass 0 here).
    body(BodyView<S>{StewartBodyKind::Cross, i, 0.0, Eigen::Vector3d::Constant(cross_inertia), R_cross, B,
                     J36<S>::Zero(), Jw_cross});
    body(BodyView<S>{StewartBodyKind::LowerPart, i, g.leg_lower.mass, g.leg_lower.inertia_principal, R_leg,
                     V3<S>(B + c_l * u), Jv_lower, Jw_leg});
    body(BodyView<S>{StewartBodyKind::UpperPart, i, g.leg_upper.mass, g.leg_upper.inertia_principal, R_leg,
                     V3<S>(B + (L - c_u) * u), Jv_upper, Jw_leg});
    leg(LegView<S>{i, d, L, Jrates});
  }
}

// M(q) = sum_b m Jv^T Jv + (R^T Jw)^T diag(I) (R^T Jw).
template <typename S>
M6<S> massMatrix(const StewartGeometry& g, const Frames& R0, const Eigen::Matrix<S, 6, 1>& q, double cross_inertia) {
  M6<S> M = M6<S>::Zero();
  forEachBody<S>(
      g, R0, q, cross_inertia,
      [&M](const BodyView<S>& b) {
        if (b.mass != 0.0) M += S(b.mass) * (b.Jv.transpose() * b.Jv);
        const J36<S> K = b.R_WB.transpose() * b.Jw;  // body-axis angular velocity per q'
        J36<S> IK;
        for (int a = 0; a < 3; ++a) IK.row(a) = S(b.inertia_principal(a)) * K.row(a);
        M += K.transpose() * IK;
      },
      [](const LegView<S>&) {});
  return M;
}

}  // namespace

std::array<Eigen::Matrix3d, 6> stewartUniversalJointFrames(const StewartGeometry& geometry) {
  StewartKinematicsData data;
  computeStewartInverseKinematics(geometry, StewartVector6::Zero(), data);
  Frames R;
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d u0 = data.u_W.col(i);
    Eigen::Vector3d a1 = Eigen::Vector3d::UnitZ().cross(u0);
    if (a1.norm() < 1e-6) {
      // (Nearly) vertical leg: any horizontal axis; e_x, made orthogonal to u0 so that R0
      // stays a rotation (for an exactly vertical leg this is e_x, as in the engine).
      a1 = Eigen::Vector3d::UnitX() - u0 * u0.x();
    }
    a1.normalize();
    const Eigen::Vector3d a2 = u0.cross(a1).normalized();
    auto& Ri = R[static_cast<std::size_t>(i)];
    Ri.col(0) = a1;
    Ri.col(1) = a2;
    Ri.col(2) = u0;
  }
  return R;
}

void validateStewartDynamicsOptions(const StewartDynamicsOptions& o, const std::string& caller) {
  auto check = [&caller](double v, const char* name) {
    if (!std::isfinite(v) || v < 0.0)
      throw std::invalid_argument(caller + ": options." + name + " = " + num(v) + " must be finite and >= 0");
  };
  check(o.cross_inertia, "cross_inertia");
  check(o.gravity, "gravity");
  check(o.min_abs_cos_beta, "min_abs_cos_beta");
  check(o.min_rcond, "min_rcond");
}

StewartDynamicsTerms computeStewartDynamics(const StewartGeometry& geometry, const StewartVector6& q,
                                            const StewartVector6& qdot, const StewartDynamicsOptions& options) {
  checkState(q, qdot, options, "computeStewartDynamics");
  const Frames R0 = stewartUniversalJointFrames(geometry);
  Eigen::Matrix<AD, 6, 1> q_ad;
  for (int k = 0; k < 6; ++k) q_ad(k) = AD(q(k), 6, k);
  const M6<AD> M_ad = massMatrix<AD>(geometry, R0, q_ad, options.cross_inertia);
  StewartDynamicsTerms t;
  // M_dot = sum_k dM/dq_k q'_k;  A.col(j) = (dM/dq_j) q'.
  StewartMatrix6 M_dot;
  std::array<StewartMatrix6, 6> dM;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      t.M(i, j) = M_ad(i, j).value();
      M_dot(i, j) = M_ad(i, j).derivatives().dot(qdot);
      for (int k = 0; k < 6; ++k) dM[static_cast<std::size_t>(k)](i, j) = M_ad(i, j).derivatives()(k);
    }
  StewartMatrix6 A;
  for (int j = 0; j < 6; ++j) A.col(j) = dM[static_cast<std::size_t>(j)] * qdot;
  // C_ij = sum_k 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) q'_k = 1/2 (M_dot + A - A^T)_ij.
  t.C = 0.5 * (M_dot + A - A.transpose());
  t.G = stewartGravityVector(geometry, q, options.gravity);
  t.J_L = stewartLegJacobian(geometry, q);
  return t;
}

StewartMatrix6 stewartMassMatrix(const StewartGeometry& geometry, const StewartVector6& q,
                                 const StewartDynamicsOptions& options) {
  checkState(q, StewartVector6::Zero(), options, "stewartMassMatrix");
  return massMatrix<double>(geometry, stewartUniversalJointFrames(geometry), q, options.cross_inertia);
}

StewartVector6 stewartForwardDynamics(const StewartGeometry& geometry, const StewartVector6& q,
                                      const StewartVector6& qdot, const StewartVector6& tau_legs,
                                      const StewartDynamicsOptions& options) {
  checkFinite(tau_legs, "tau_legs", "stewartForwardDynamics");
  const StewartDynamicsTerms t = computeStewartDynamics(geometry, q, qdot, options);
  const Eigen::LLT<StewartMatrix6> llt(t.M);
  if (llt.info() != Eigen::Success)
    throw StewartSingularityError("stewartForwardDynamics: M is not positive definite at q = " + vec(q));
  return llt.solve(t.J_L.transpose() * tau_legs - t.C * qdot - t.G);
}

StewartVector6 stewartInverseDynamics(const StewartGeometry& geometry, const StewartVector6& q,
                                      const StewartVector6& qdot, const StewartVector6& qddot,
                                      const StewartDynamicsOptions& options) {
  checkFinite(qddot, "qddot", "stewartInverseDynamics");
  const StewartDynamicsTerms t = computeStewartDynamics(geometry, q, qdot, options);
  const double rc = 1.0 / stewartConditionNumber(t.J_L);  // sigma_min / sigma_max, 0 when singular
  if (!(rc >= options.min_rcond))
    throw StewartSingularityError("stewartInverseDynamics: the leg Jacobian J_L is singular at q = " + vec(q) +
                                  " (rcond = " + num(rc) + " < " + num(options.min_rcond) +
                                  "): leg forces are not determined");
  return t.J_L.transpose().fullPivLu().solve(t.M * qddot + t.C * qdot + t.G);
}

double stewartKineticEnergy(const StewartGeometry& geometry, const StewartVector6& q, const StewartVector6& qdot,
                            const StewartDynamicsOptions& options) {
  checkState(q, qdot, options, "stewartKineticEnergy");
  const StewartMatrix6 M = massMatrix<double>(geometry, stewartUniversalJointFrames(geometry), q, options.cross_inertia);
  return 0.5 * qdot.dot(M * qdot);
}

double stewartTotalEnergy(const StewartGeometry& geometry, const StewartVector6& q, const StewartVector6& qdot,
                          const StewartDynamicsOptions& options) {
  return stewartKineticEnergy(geometry, q, qdot, options) + stewartPotentialEnergy(geometry, q, options.gravity);
}

StewartBodyStates stewartBodyStates(const StewartGeometry& geometry, const StewartVector6& q,
                                    const StewartVector6& qdot, const StewartDynamicsOptions& options) {
  checkState(q, qdot, options, "stewartBodyStates");
  StewartBodyStates out;
  out.bodies.reserve(19);
  forEachBody<double>(
      geometry, stewartUniversalJointFrames(geometry), q, options.cross_inertia,
      [&](const BodyView<double>& b) {
        StewartBodyState s;
        s.kind = b.kind;
        s.leg = b.leg;
        s.mass = b.mass;
        s.inertia_principal = b.inertia_principal;
        s.R_WB = b.R_WB;
        s.p_WC = b.p_WC;
        s.v_WC = b.Jv * qdot;
        s.omega_W = b.Jw * qdot;
        out.bodies.push_back(s);
      },
      [&](const LegView<double>& l) {
        const Eigen::Vector3d& d = l.d;
        out.leg_joint_positions.col(l.leg) << std::atan2(-d.y(), d.z()), std::atan2(d.x(), std::hypot(d.y(), d.z())),
            l.L;
        out.leg_joint_rates.col(l.leg) = l.Jrates * qdot;
      });
  return out;
}

StewartRk4Result integrateStewartRk4(const StewartGeometry& geometry, const StewartVector6& q0,
                                     const StewartVector6& qdot0, const StewartLegForceFunction& tau_of_t_q_qdot,
                                     double t_end, double h, const StewartDynamicsOptions& options, int sample_every) {
  const std::string fn = "integrateStewartRk4";
  checkFinite(q0, "q0", fn);
  checkFinite(qdot0, "qdot0", fn);
  if (!tau_of_t_q_qdot) throw std::invalid_argument(fn + ": the leg force function tau_of_t_q_qdot is empty");
  if (!std::isfinite(t_end) || t_end < 0.0)
    throw std::invalid_argument(fn + ": t_end = " + num(t_end) + " must be finite and >= 0");
  if (!std::isfinite(h) || !(h > 0.0)) throw std::invalid_argument(fn + ": h = " + num(h) + " must be finite and > 0");
  if (sample_every < 0) throw std::invalid_argument(fn + ": sample_every = " + std::to_string(sample_every) + " must be >= 0");
  validateStewartDynamicsOptions(options, fn);
  const double n_real = std::ceil(t_end / h - 1e-9);
  if (!(n_real < 2e9)) throw std::invalid_argument(fn + ": t_end / h = " + num(t_end / h) + " steps is too many");
  const int n = static_cast<int>(n_real);
  const double dt = n > 0 ? t_end / n : 0.0;

  auto accel = [&](double t, const StewartVector6& q, const StewartVector6& qd) {
    const StewartVector6 tau = tau_of_t_q_qdot(t, q, qd);
    if (!tau.allFinite())
      throw std::invalid_argument(fn + ": tau_of_t_q_qdot returned " + vec(tau) + " at t = " + num(t) + " s");
    return stewartForwardDynamics(geometry, q, qd, tau, options);
  };

  StewartRk4Result result;
  result.steps = n;
  result.step = dt;
  StewartVector6 q = q0, qd = qdot0;
  if (sample_every > 0) result.samples.push_back({0.0, q, qd});
  for (int s = 0; s < n; ++s) {
    const double t = s * dt;
    const StewartVector6 k1q = qd, k1v = accel(t, q, qd);
    const StewartVector6 q2 = q + 0.5 * dt * k1q, v2 = qd + 0.5 * dt * k1v;
    const StewartVector6 k2q = v2, k2v = accel(t + 0.5 * dt, q2, v2);
    const StewartVector6 q3 = q + 0.5 * dt * k2q, v3 = qd + 0.5 * dt * k2v;
    const StewartVector6 k3q = v3, k3v = accel(t + 0.5 * dt, q3, v3);
    const StewartVector6 q4 = q + dt * k3q, v4 = qd + dt * k3v;
    const StewartVector6 k4q = v4, k4v = accel(t + dt, q4, v4);
    q += dt / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
    qd += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    if (sample_every > 0 && (s + 1) % sample_every == 0) result.samples.push_back({(s + 1) * dt, q, qd});
  }
  result.final_state = {n * dt, q, qd};
  return result;
}

}  // namespace fbsim::control
