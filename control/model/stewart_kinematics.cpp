#include "control/model/stewart_kinematics.hpp"

#include "control/model/internal_checks.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>

#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace fbsim::control {
namespace {

using internal::num;
using internal::vec;

double rcond(const StewartMatrix6& J) {
  const Eigen::JacobiSVD<StewartMatrix6> svd(J);
  const auto& s = svd.singularValues();
  return s(0) > 0.0 ? s(5) / s(0) : 0.0;
}

}  // namespace

void computeStewartInverseKinematics(const StewartGeometry& g, const StewartVector6& q, StewartKinematicsData& d) {
  if (!q.allFinite())
    throw StewartSingularityError("computeStewartInverseKinematics: pose q = " + vec(q) + " is not finite");
  d.q = q;
  const Eigen::Vector3d angles = q.tail<3>();
  d.R_WP = stewartRotation(angles);
  d.E = stewartAngularVelocityMap(angles);
  d.p_WP = stewartPlatformCentre(g, q);
  d.r_WT = d.R_WP * g.p_PT;
  d.p_WT = d.r_WT.colwise() + d.p_WP;
  d.l_W = d.p_WT - g.p_WB;
  for (int i = 0; i < 6; ++i) {
    d.L(i) = d.l_W.col(i).norm();
    if (!(d.L(i) > 0.0))
      throw StewartSingularityError("computeStewartInverseKinematics: leg " + std::to_string(i + 1) +
                                    " has zero length at q = " + vec(q) + " (direction undefined)");
    d.u_W.col(i) = d.l_W.col(i) / d.L(i);
  }
}

const StewartMatrix6& computeStewartLegJacobian(const StewartGeometry& g, const StewartVector6& q,
                                                StewartKinematicsData& d) {
  computeStewartInverseKinematics(g, q, d);
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d u = d.u_W.col(i);
    const Eigen::Vector3d r = d.r_WT.col(i);
    // dL_i = u_i . (dp_WP + omega_W x r_i) = u_i . dp + (r_i x u_i) . E dangles
    d.J_L_q.block<1, 3>(i, 0) = u.transpose();
    d.J_L_q.block<1, 3>(i, 3) = r.cross(u).transpose() * d.E;
  }
  return d.J_L_q;
}

StewartVector6 stewartLegLengths(const StewartGeometry& g, const StewartVector6& q) {
  StewartKinematicsData d;
  computeStewartInverseKinematics(g, q, d);
  return d.L;
}

StewartMatrix6 stewartLegJacobian(const StewartGeometry& g, const StewartVector6& q) {
  StewartKinematicsData d;
  return computeStewartLegJacobian(g, q, d);
}

double stewartConditionNumber(const StewartMatrix6& J) {
  const Eigen::JacobiSVD<StewartMatrix6> svd(J);
  const auto& s = svd.singularValues();
  if (!(s(5) > 0.0)) return std::numeric_limits<double>::infinity();
  return s(0) / s(5);
}

StewartForwardKinematicsResult solveStewartForwardKinematics(const StewartGeometry& g, const StewartVector6& L_target,
                                                             const StewartVector6& q_initial,
                                                             StewartKinematicsData& d,
                                                             const StewartForwardKinematicsOptions& opt) {
  if (!L_target.allFinite() || !(L_target.minCoeff() > 0.0))
    throw std::invalid_argument("solveStewartForwardKinematics: target leg lengths " + vec(L_target) +
                                " must be finite and > 0");
  if (!q_initial.allFinite())
    throw std::invalid_argument("solveStewartForwardKinematics: initial guess " + vec(q_initial) + " is not finite");
  if (!(opt.tolerance > 0.0) || opt.max_iterations < 1 || !(opt.min_rcond >= 0.0) || opt.max_step_halvings < 0)
    throw std::invalid_argument(
        "solveStewartForwardKinematics: options need tolerance > 0, max_iterations >= 1, min_rcond >= 0, "
        "max_step_halvings >= 0");

  StewartForwardKinematicsResult res;
  res.q = q_initial;
  computeStewartLegJacobian(g, res.q, d);
  StewartVector6 r = d.L - L_target;
  double rnorm = r.norm();
  for (int it = 0;; ++it) {
    res.iterations = it;
    res.residual = r.cwiseAbs().maxCoeff();
    if (res.residual <= opt.tolerance) return res;
    if (it == opt.max_iterations)
      throw StewartConvergenceError("solveStewartForwardKinematics: no convergence in " +
                                    std::to_string(opt.max_iterations) + " Newton iterations (residual " +
                                    num(res.residual) + " m > tolerance " + num(opt.tolerance) +
                                    " m) for target L = " + vec(L_target) + " from q0 = " + vec(q_initial) +
                                    "; last q = " + vec(res.q));
    const double rc = rcond(d.J_L_q);
    if (!(rc >= opt.min_rcond))
      throw StewartSingularityError("solveStewartForwardKinematics: J_L singular at iterate " + std::to_string(it) +
                                    " q = " + vec(res.q) + " (sigma_min/sigma_max = " + num(rc) + " < " +
                                    num(opt.min_rcond) + ")");
    const StewartVector6 step = -d.J_L_q.fullPivLu().solve(r);
    // Backtracking: halve the step until the residual norm decreases.
    double t = 1.0;
    bool accepted = false;
    StewartVector6 q_new;
    for (int h = 0; h <= opt.max_step_halvings; ++h, t *= 0.5) {
      q_new = res.q + t * step;
      computeStewartLegJacobian(g, q_new, d);
      const StewartVector6 r_new = d.L - L_target;
      if (r_new.norm() < rnorm) {
        r = r_new;
        rnorm = r.norm();
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      computeStewartLegJacobian(g, res.q, d);
      throw StewartConvergenceError("solveStewartForwardKinematics: no Newton step reduces the residual " +
                                    num(res.residual) + " m at iterate " + std::to_string(it) + " q = " +
                                    vec(res.q) + " (target L = " + vec(L_target) +
                                    " may be unreachable from this initial guess)");
    }
    res.q = q_new;
  }
}

}  // namespace fbsim::control
