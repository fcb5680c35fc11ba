#pragma once
// Analytic model of the 3-DOF planar arm of the NNAC paper (IEEE Access, "Learning-based
// neural adaptive anti-coupling control for a class of robots under input and structural
// coupled uncertainties"), section IV:
//
//   H(q) q'' + C(q, q') q' = tau                      (1), no gravity term
//
// with the joint-space inertia (51) in the lumped parameters p = [p1 .. p6]:
//
//   H11 = 2 p1 c1 + 2 p2 c2 + 2 p3 c12 + p4 + p5 + p6
//   H12 = H21 = p1 c1 + 2 p2 c2 + p3 c12 + p4 + p5
//   H13 = H31 = p2 c2 + p3 c12 + p4
//   H22 = 2 p2 c2 + p4 + p5,   H23 = H32 = p2 c2 + p4,   H33 = p4
//
//   c1 = cos q2, c2 = cos q3, c12 = cos(q2 + q3)
//
// This is the standard planar 3-link arm with relative joint angles and vertical joint
// axes (the arm moves in a horizontal plane, so gravity does no work):
//
//   p1 = l1 (m2 lc2 + m3 l2)   p2 = m3 l2 lc3   p3 = m3 l1 lc3
//   p4 = I3 + m3 lc3^2         p5 = I2 + m2 lc2^2 + m3 l2^2
//   p6 = I1 + m1 lc1^2 + (m2 + m3) l1^2
//
// (link i: mass m_i, length l_i joint i to joint i+1, centre of mass at lc_i along the
// link, I_i its inertia about the vertical axis through the centre of mass).
//
// The printed C (52)-(53) is garbled. Here C is derived from H by the Christoffel symbols
// of the first kind,
//
//   C_kj(q, q') = sum_i 1/2 (dH_kj/dq_i + dH_ki/dq_j - dH_ij/dq_k) q'_i,
//
// which makes H' - 2C skew-symmetric (Property 1, (12)). Written out (w = q', s1 = sin q2,
// s2 = sin q3, s12 = sin(q2 + q3); the printed definition "s_ijk" is garbled):
//
//   C11 = -p1 w2 s1 - p2 w3 s2 - p3 (w2 + w3) s12
//   C12 = -p1 (w1 + w2) s1 - p2 w3 s2 - p3 (w1 + w2 + w3) s12
//   C13 = -(w1 + w2 + w3) (p2 s2 + p3 s12)      printed: -(w1 + w2 + w3)(p2 s1 - p3 s12)
//   C21 =  p1 w1 s1 - p2 w3 s2 + p3 w1 s12,     C22 = -p2 w3 s2,   C23 = -p2 (w1 + w2 + w3) s2
//   C31 =  p2 (w1 + w2) s2 + p3 w1 s12,         C32 =  p2 (w1 + w2) s2,   C33 = 0
//
// i.e. the printed (53) agrees with the Christoffel form except in C13. tests/
// test_arm3_model.cpp checks the closed form, the skew symmetry and Lagrange's equations;
// tests/test_arm3_bullet.cpp checks C q' against Bullet's bias forces.

#include <Eigen/Core>

#include <array>

namespace fbsim::control {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// The lumped parameters p of (51) [kg m^2]. There is no default: the paper's values are
/// the default of the scenario config (scenarios/arm3_coupled/arm3_coupled_config.hpp).
struct Arm3Model {
  Vector6d p = Vector6d::Zero();  ///< [p1, ..., p6] of (51) [kg m^2]
};

/// Link parameters of one link of the planar arm (SI units).
struct Arm3Link {
  double m = 0.0;    ///< mass [kg]
  double l = 0.0;    ///< length, joint i to joint i+1 (for link 3: to its tip) [m]
  double lc = 0.0;   ///< joint i to the centre of mass, along the link [m]
  double Izz = 0.0;  ///< inertia about the vertical axis through the centre of mass [kg m^2]
};

/// The lumped parameters p of (51) of a planar arm with links `links` (formulas above).
/// @throws std::invalid_argument naming the link and field if a mass, length or inertia is
///         not positive and finite or lc is outside [0, l].
Vector6d computeArm3LumpedParameters(const std::array<Arm3Link, 3>& links);

/// @throws std::invalid_argument naming the entry if a p_i is not finite, p1..p3 < 0 or
///         p4..p6 <= 0. (Positive definiteness of H(q) is checked where H is factorised,
///         computeArm3Dynamics.)
void validateArm3Model(const Arm3Model& model);

/// Joint-space inertia H(q) of (51) [kg m^2] (3x3, symmetric).
Eigen::Matrix3d computeArm3MassMatrix(const Arm3Model& model, const Eigen::Vector3d& q);

/// Partial derivatives dH/dq_i (i = 0, 1, 2) [kg m^2 / rad]; dH/dq_0 = 0.
std::array<Eigen::Matrix3d, 3> computeArm3MassMatrixPartials(const Arm3Model& model, const Eigen::Vector3d& q);

/// Time derivative H'(q, q') = sum_i dH/dq_i q'_i [kg m^2 / s].
Eigen::Matrix3d computeArm3MassMatrixRate(const Arm3Model& model, const Eigen::Vector3d& q,
                                          const Eigen::Vector3d& qd);

/// Coriolis/centrifugal matrix C(q, q') by the Christoffel symbols of H [kg m^2 / s].
Eigen::Matrix3d computeArm3CoriolisMatrix(const Arm3Model& model, const Eigen::Vector3d& q,
                                          const Eigen::Vector3d& qd);

/// Kinetic energy 1/2 q'^T H(q) q' [J].
double computeArm3KineticEnergy(const Arm3Model& model, const Eigen::Vector3d& q, const Eigen::Vector3d& qd);

/// Everything the controllers read from the nominal model at one state (workspace).
struct Arm3Data {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();      ///< H(q) (51) [kg m^2]
  Eigen::Matrix3d g = Eigen::Matrix3d::Zero();      ///< g(x) = H^-1(q) (5) [1 / (kg m^2)]
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();      ///< C(q, q') [kg m^2 / s]
  Eigen::Vector3d Cqd = Eigen::Vector3d::Zero();    ///< C(q, q') q' [N m]
  Eigen::Vector3d f = Eigen::Vector3d::Zero();      ///< f(x) = -H^-1 C q' (5) [rad / s^2]
};

/// Fills `data` at (q, q'): H, g = H^-1 (Cholesky), C, C q', f.
/// @throws std::runtime_error if H(q) is not positive definite (an invalid model).
void computeArm3Dynamics(const Arm3Model& model, const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                         Arm3Data& data);

/// Forward dynamics q'' = H^-1 (tau - C q') [rad / s^2].
/// @throws std::runtime_error as computeArm3Dynamics.
Eigen::Vector3d computeArm3ForwardDynamics(const Arm3Model& model, const Eigen::Vector3d& q,
                                           const Eigen::Vector3d& qd, const Eigen::Vector3d& tau);

}  // namespace fbsim::control
