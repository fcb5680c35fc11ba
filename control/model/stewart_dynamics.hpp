#pragma once
// Analytic task-space dynamics of the Stewart platform with leg masses (6-UPS), paper 002
// eq. (2):  M(q) q'' + C(q, q') q' + G(q) = J_L(q)^T tau,
// q = [X, Y, Z, beta, gamma, delta] (control/model/stewart_geometry.hpp), q' = their rates
// (Euler-angle rates: omega_W = E(angles) [beta', gamma', delta']'), tau = the six leg
// forces along the legs (positive extends), J_L = dL/dq (control/model/stewart_kinematics.hpp).
//
// Model: exactly the rigid bodies that engine/stewart_model.cpp builds in Bullet.
//   platform        mass m_P, principal inertia along the axes of P, COM at p_PC in P.
//   leg i, cross    universal-joint cross at the base joint B_i, rotates about the first
//                   axis a1_i (fixed in W) only: omega = t1' a1. Isotropic inertia
//                   options.cross_inertia. Its COM is B_i, fixed, so its mass never enters
//                   the dynamics (no kinetic or potential energy of translation); only its
//                   rotation about a1 does.
//   leg i, lower    frame R_leg = R0_i Rx(t1) Ry(t2) (z = leg axis u_i), COM at
//                   B_i + c_lower u_i, principal inertia leg_lower.inertia_principal in that
//                   frame, omega_leg = t1' a1 + t2' a2 (a2 = R0_i Rx(t1) e_y).
//   leg i, upper    same frame and omega_leg, slides along u_i: COM at B_i + (L_i - c_upper) u_i.
//   platform joint  spherical, at T_i = p_WP + R_WP p_PT_i (a holonomic constraint; the
//                   task coordinates q are the independent coordinates of the closed chain).
// R0_i = [a1, a2_0, u0] (columns) is the universal-joint frame at the home pose
// (stewartUniversalJointFrames).
//
// Route: the Lagrangian of the closed chain written in the independent task coordinates
// through the leg kinematics, i.e. the Lagrange / virtual-work formulation of the
// parallel-robot literature (L.-W. Tsai, "Solving the inverse dynamics of a Stewart-Gough
// manipulator by the principle of virtual work", J. Mech. Des. 122 (2000) 3-9;
// B. Dasgupta, T.S. Mruthyunjaya, Mech. Mach. Theory 33 (1998), the Newton-Euler
// counterpart for the same kind of body-by-body leg model):
//   1. for every body b a 6x6 velocity Jacobian [Jv_b; Jw_b] with [v_COM; omega_W] = [Jv_b; Jw_b] q':
//      platform  Jv = [I, -[R p_PC]x E], Jw = [0, E];
//      leg i     tip velocity v_T = v_P + omega x r_i = [I, -[r_i]x E] q', joint rates
//                [t1', t2', L'] = A_i^-1 v_T with the 3x3 leg Jacobian
//                A_i = [a1 x l_i, a2 x l_i, u_i], then omega_leg = t1' a1 + t2' a2,
//                v_lower = c_lower omega_leg x u, v_upper = L' u + (L - c_upper) omega_leg x u;
//   2. M(q) = sum_b m_b Jv_b^T Jv_b + Jw_b^T I_b,W Jw_b, T = 1/2 q'^T M q';
//   3. C(q, q') from the Christoffel symbols of M,
//      C_ij = sum_k 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) q'_k,
//      with dM/dq exact (M is templated on the scalar and differentiated with Eigen's
//      forward-mode AutoDiff), so M' - 2C is skew-symmetric;
//   4. G(q) = dV/dq = Y(q) phi (control/model/stewart_gravity.hpp);
//   5. the leg forces enter by virtual work: delta W = tau . delta L = (J_L^T tau) . delta q.
//
// Leg frame without trigonometry: with d = R0^T u (u in the R0 frame), Rx(t1) e_y =
// (0, d_z, -d_y) / sqrt(d_y^2 + d_z^2), Rx(t1) Ry(t2) e_z = d, and the first column is their
// cross product (the engine's angles t1 = atan2(-d_y, d_z), t2 = asin(d_x) give the same frame).

#include "control/model/stewart_geometry.hpp"
#include "control/model/stewart_gravity.hpp"
#include "control/model/stewart_kinematics.hpp"

#include <array>
#include <functional>
#include <string>
#include <vector>

namespace fbsim::control {

struct StewartDynamicsOptions {
  double cross_inertia = 1e-4;      ///< [kg m^2] universal-joint cross (engine default StewartModelOptions::cross_inertia)
  double gravity = kStewartGravity;  ///< [m/s^2] along -z of W
  /// Below this |cos beta| the Euler-angle map E (det E = cos beta) counts as singular.
  double min_abs_cos_beta = 1e-9;
  /// Below this sigma_min / sigma_max of J_L the leg forces of the inverse dynamics are undefined.
  double min_rcond = 1e-12;
};

struct StewartDynamicsTerms {
  StewartMatrix6 M = StewartMatrix6::Zero();    ///< inertia matrix (symmetric positive definite)
  StewartMatrix6 C = StewartMatrix6::Zero();    ///< Coriolis/centrifugal matrix (Christoffel form)
  StewartVector6 G = StewartVector6::Zero();    ///< gravity generalized force dV/dq
  StewartMatrix6 J_L = StewartMatrix6::Zero();  ///< dL/dq (leg forces enter as J_L^T tau)
};

/// Universal-joint frames R0_i = [a1, a2_0, u0] (columns, in W) at the home pose q = 0:
/// u0 the home leg direction, a1 = normalize(e_z x u0) (horizontal, fixed in W),
/// a2_0 = u0 x a1. For a leg within 1e-6 of vertical a1 = e_x (made orthogonal to u0).
/// Same frames as engine/stewart_model.cpp (legFrames) builds its legs on.
/// @throws StewartSingularityError when a home-pose leg has zero length.
std::array<Eigen::Matrix3d, 6> stewartUniversalJointFrames(const StewartGeometry& geometry);

/// Validates options. @throws std::invalid_argument naming the field when a value is not
/// finite or negative.
void validateStewartDynamicsOptions(const StewartDynamicsOptions& options, const std::string& caller);

/// M, C, G and J_L at (q, q').
/// @throws std::invalid_argument when q or qdot is not finite (naming it) or the options are invalid.
/// @throws StewartSingularityError when |cos beta| < options.min_abs_cos_beta, a leg has
///   zero length or a leg is aligned with the first axis of its universal joint (gimbal
///   lock: the 3x3 leg Jacobian A_i is singular).
StewartDynamicsTerms computeStewartDynamics(const StewartGeometry& geometry, const StewartVector6& q,
                                            const StewartVector6& qdot, const StewartDynamicsOptions& options = {});

/// M(q) alone (no derivatives). @throws as computeStewartDynamics.
StewartMatrix6 stewartMassMatrix(const StewartGeometry& geometry, const StewartVector6& q,
                                 const StewartDynamicsOptions& options = {});

/// q'' = M^-1 (J_L^T tau - C q' - G). J_L may be singular (the platform still moves).
/// @throws std::invalid_argument for non-finite q, qdot or tau_legs; as computeStewartDynamics.
StewartVector6 stewartForwardDynamics(const StewartGeometry& geometry, const StewartVector6& q,
                                      const StewartVector6& qdot, const StewartVector6& tau_legs,
                                      const StewartDynamicsOptions& options = {});

/// Leg forces tau = J_L^-T (M q'' + C q' + G).
/// @throws std::invalid_argument for non-finite q, qdot or qddot; as computeStewartDynamics;
///   StewartSingularityError when rcond(J_L) < options.min_rcond.
StewartVector6 stewartInverseDynamics(const StewartGeometry& geometry, const StewartVector6& q,
                                      const StewartVector6& qdot, const StewartVector6& qddot,
                                      const StewartDynamicsOptions& options = {});

/// T = 1/2 q'^T M(q) q' [J]. @throws as stewartMassMatrix, and for non-finite qdot.
double stewartKineticEnergy(const StewartGeometry& geometry, const StewartVector6& q, const StewartVector6& qdot,
                            const StewartDynamicsOptions& options = {});

/// T + V, V = stewartPotentialEnergy(geometry, q, options.gravity) (zero at z = 0) [J].
/// @throws as stewartKineticEnergy.
double stewartTotalEnergy(const StewartGeometry& geometry, const StewartVector6& q, const StewartVector6& qdot,
                          const StewartDynamicsOptions& options = {});

// ---- Body-by-body state (for comparisons with a multibody engine, link by link) ----

enum class StewartBodyKind { Platform, Cross, LowerPart, UpperPart };

struct StewartBodyState {
  StewartBodyKind kind = StewartBodyKind::Platform;
  int leg = -1;                 ///< 0..5 for leg bodies, -1 for the platform
  /// [kg] mass entering the dynamics; 0 for the cross (its COM is fixed, its mass never enters).
  double mass = 0.0;
  Eigen::Vector3d inertia_principal = Eigen::Vector3d::Zero();  ///< [kg m^2] about the COM, body axes
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();  ///< body axes: P; R0 Rx(t1) (cross); R_leg (leg parts)
  Eigen::Vector3d p_WC = Eigen::Vector3d::Zero();      ///< [m] COM in W
  Eigen::Vector3d v_WC = Eigen::Vector3d::Zero();      ///< [m/s] COM velocity in W
  Eigen::Vector3d omega_W = Eigen::Vector3d::Zero();   ///< [rad/s] angular velocity in W
};

struct StewartBodyStates {
  /// 19 bodies: platform, then for legs 1..6: cross, lower part, upper part.
  std::vector<StewartBodyState> bodies;
  /// Leg joint coordinates as the engine defines them: rows t1 = atan2(-d_y, d_z),
  /// t2 = atan2(d_x, sqrt(d_y^2 + d_z^2)) [rad], L [m]; columns legs 1..6.
  Eigen::Matrix<double, 3, 6> leg_joint_positions = Eigen::Matrix<double, 3, 6>::Zero();
  /// Their rates [t1', t2', L'] = A_i^-1 v_T.
  Eigen::Matrix<double, 3, 6> leg_joint_rates = Eigen::Matrix<double, 3, 6>::Zero();
};

/// Poses and velocities of all bodies of the model at (q, q'), from the same velocity
/// Jacobians that build M (so sum_b 1/2 m v^T v + 1/2 omega^T I_W omega = 1/2 q'^T M q').
/// @throws as computeStewartDynamics.
StewartBodyStates stewartBodyStates(const StewartGeometry& geometry, const StewartVector6& q,
                                    const StewartVector6& qdot, const StewartDynamicsOptions& options = {});

// ---- Time integration of the analytic model ----

/// Leg forces as a function of time and state: tau(t, q, q').
using StewartLegForceFunction =
    std::function<StewartVector6(double t, const StewartVector6& q, const StewartVector6& qdot)>;

struct StewartTrajectorySample {
  double t = 0.0;
  StewartVector6 q = StewartVector6::Zero();
  StewartVector6 qdot = StewartVector6::Zero();
};

struct StewartRk4Result {
  StewartTrajectorySample final_state;           ///< state at t_end
  std::vector<StewartTrajectorySample> samples;  ///< t = 0, then every sample_every steps (empty if sample_every = 0)
  int steps = 0;                                 ///< RK4 steps taken
  double step = 0.0;                             ///< [s] step used, t_end / steps
};

/// Classical RK4 on x = [q, q'] with x' = [q', stewartForwardDynamics(q, q', tau(t, q, q'))],
/// from t = 0 to t_end in steps = ceil(t_end / h) equal steps of t_end / steps (= h when
/// t_end is a multiple of h, up to 1e-9 relative). tau is evaluated at the four RK4
/// stages (t, t + h/2, t + h/2, t + h) with the stage states. The last sample is at t_end
/// when sample_every divides steps; final_state always is.
/// @throws std::invalid_argument for non-finite q0/qdot0, an empty tau function, t_end
///   not finite or < 0, h not finite or <= 0, sample_every < 0, or tau returning a
///   non-finite value (naming the time); as stewartForwardDynamics along the way.
StewartRk4Result integrateStewartRk4(const StewartGeometry& geometry, const StewartVector6& q0,
                                     const StewartVector6& qdot0, const StewartLegForceFunction& tau_of_t_q_qdot,
                                     double t_end, double h, const StewartDynamicsOptions& options = {},
                                     int sample_every = 0);

}  // namespace fbsim::control
