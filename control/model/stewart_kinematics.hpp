#pragma once
// Analytic Stewart platform kinematics in general vector form (any 6-6 or 3-6 geometry):
// inverse kinematics L(q), the leg-rate Jacobian J_L = dL/dq and forward kinematics by
// Newton's method. Conventions (frames, pose q, angles): control/model/stewart_geometry.hpp.

#include "control/model/stewart_geometry.hpp"

#include <stdexcept>

namespace fbsim::control {

/// Thrown when forward kinematics does not converge.
class StewartConvergenceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Workspace / results of one kinematic evaluation at a pose q.
struct StewartKinematicsData {
  StewartVector6 q = StewartVector6::Zero();        ///< pose the data were computed at
  Eigen::Vector3d p_WP = Eigen::Vector3d::Zero();   ///< [m] platform centre in W
  Eigen::Matrix3d R_WP = Eigen::Matrix3d::Identity();  ///< platform orientation
  Eigen::Matrix3d E = Eigen::Matrix3d::Identity();  ///< omega_W = E * angle rates
  StewartPoints r_WT = StewartPoints::Zero();       ///< [m] R_WP p_PT_i: joint i from the platform centre, in W
  StewartPoints p_WT = StewartPoints::Zero();       ///< [m] platform joint points in W
  StewartPoints l_W = StewartPoints::Zero();        ///< [m] leg vectors p_WT_i - p_WB_i
  StewartPoints u_W = StewartPoints::Zero();        ///< unit leg directions (base -> platform) in W
  StewartVector6 L = StewartVector6::Zero();        ///< [m] leg lengths (joint to joint)
  StewartMatrix6 J_L_q = StewartMatrix6::Zero();    ///< dL/dq: rows legs 1-6, cols X, Y, Z, beta, gamma, delta
};

/// Inverse kinematics: fills q, p_WP, R_WP, E, r_WT, p_WT, l_W, u_W and L.
/// @throws StewartSingularityError when a leg has zero length (direction undefined) or
///   q is not finite.
void computeStewartInverseKinematics(const StewartGeometry& geometry, const StewartVector6& q,
                                     StewartKinematicsData& data);

/// Runs computeStewartInverseKinematics, then fills J_L_q with the vector form
/// row i = [u_i^T, ((R p_i) x u_i)^T E(angles)]  (dL_i = u_i . (dp + omega x R p_i)).
/// @return data.J_L_q
/// @throws as computeStewartInverseKinematics.
const StewartMatrix6& computeStewartLegJacobian(const StewartGeometry& geometry, const StewartVector6& q,
                                                StewartKinematicsData& data);

/// Convenience: leg lengths L(q). @throws as computeStewartInverseKinematics.
StewartVector6 stewartLegLengths(const StewartGeometry& geometry, const StewartVector6& q);

/// Convenience: J_L(q) = dL/dq. @throws as computeStewartInverseKinematics.
StewartMatrix6 stewartLegJacobian(const StewartGeometry& geometry, const StewartVector6& q);

/// 2-norm condition number sigma_max / sigma_min of a 6x6 matrix (infinity if sigma_min = 0).
/// Note that J_L mixes m/m and m/rad columns, so the number depends on those units.
double stewartConditionNumber(const StewartMatrix6& J);

struct StewartForwardKinematicsOptions {
  double tolerance = 1e-12;     ///< [m] stop when max_i |L_i(q) - L_target_i| <= tolerance
  int max_iterations = 50;      ///< Newton iterations before giving up
  double min_rcond = 1e-12;     ///< sigma_min / sigma_max of J_L below this -> singular
  int max_step_halvings = 30;   ///< backtracking on the residual norm within one iteration
};

struct StewartForwardKinematicsResult {
  StewartVector6 q = StewartVector6::Zero();  ///< pose whose leg lengths are the target
  int iterations = 0;                         ///< Newton iterations used
  double residual = 0.0;                      ///< [m] max_i |L_i(q) - L_target_i| at q
};

/// Forward kinematics: pose q with L(q) = L_target, by Newton's method on L from
/// q_initial (damped by step halving when a full step increases the residual). The
/// solution found is the one the iteration reaches from q_initial (a Stewart platform
/// has several assembly modes). On return `data` holds the kinematics at the solution.
/// @throws std::invalid_argument when L_target has a non-finite or non-positive entry or
///   the options are invalid.
/// @throws StewartSingularityError when J_L is singular (rcond < min_rcond) at an iterate.
/// @throws StewartConvergenceError when the residual does not reach the tolerance within
///   max_iterations or no step reduces it.
StewartForwardKinematicsResult solveStewartForwardKinematics(const StewartGeometry& geometry,
                                                             const StewartVector6& L_target,
                                                             const StewartVector6& q_initial,
                                                             StewartKinematicsData& data,
                                                             const StewartForwardKinematicsOptions& options = {});

}  // namespace fbsim::control
