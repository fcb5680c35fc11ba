#pragma once
// Analytic model of the planar two-link arm with a tip payload of Ren, Sun & Fu (2014),
// section 5, equation (5.1):
//
//   M(q) q'' + C(q, q') q' + G(q) = tau + w,      G(q) = G0(q) + Phi(q) theta,  theta := m_p.
//
// Frames and conventions (shared with assets/arm2/arm2.urdf):
// - The arm moves in a vertical plane. Plane coordinates (x, y): x horizontal, y up (in the
//   URDF/Bullet world, plane x = world x and plane y = world z; gravity is -g along plane y).
// - q1 is the angle of link 1 from the horizontal x axis, counter-clockwise (towards up);
//   q2 is the angle of link 2 relative to link 1. q = [1.57, 0] is the arm pointing up.
// - Link i has mass m_i, length l_i, centre of mass at distance lc_i from joint i along the
//   link, and moment of inertia I_i about the axis normal to the plane through its centre
//   of mass. The payload is a point mass m_p at the tip of link 2 (distance l2 from joint 2).
//
// Misprint fixed here: the paper prints m4bar = m1 lc2 + m2 l1 + m_p l1 and uses "m1 lc2" in
// G0 (5.3); the potential energy of link 1 is m1 g lc1 sin q1, so both use lc1. The Bullet
// comparison in tests/test_arm2_bullet.cpp checks this against an independent model.

#include "control/model/serialize.hpp"

#include <Eigen/Core>

#include <limits>

namespace fbsim::control {

/// Link parameters of the arm without the payload (the part the controller knows).
/// SI units. All lengths, masses and inertias must be positive and lc_i <= l_i. There are
/// no defaults (NaN, rejected by validateArm2Model): the numbers live in one place, the
/// scenario's config (scenarios/arm2_delay/arm2_delay_config.hpp).
struct Arm2Model {
  static constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  double m1 = kUnset;   ///< mass of link 1 [kg]
  double m2 = kUnset;   ///< mass of link 2 [kg]
  double l1 = kUnset;   ///< length of link 1, joint 1 to joint 2 [m]
  double l2 = kUnset;   ///< length of link 2, joint 2 to the tip (payload) [m]
  double lc1 = kUnset;  ///< joint 1 to the centre of mass of link 1 [m]
  double lc2 = kUnset;  ///< joint 2 to the centre of mass of link 2 [m]
  double I1 = kUnset;   ///< inertia of link 1 about its centre of mass, normal to the plane [kg m^2]
  double I2 = kUnset;   ///< inertia of link 2 about its centre of mass, normal to the plane [kg m^2]
  double g = kUnset;    ///< gravitational acceleration [m/s^2], acting along -y of the plane

  /// The config keys, in the order they are written (control/model/serialize.hpp); the
  /// rule lc_i <= l_i: validateArm2Model.
  template <class Archive>
  void serialize(Archive& a) {
    a.visit("m1", m1, spec::positive());
    a.visit("m2", m2, spec::positive());
    a.visit("l1", l1, spec::positive());
    a.visit("l2", l2, spec::positive());
    a.visit("lc1", lc1, spec::positive());
    a.visit("lc2", lc2, spec::positive());
    a.visit("I1", I1, spec::positive());
    a.visit("I2", I2, spec::positive());
    a.visit("g", g, spec::positive());
  }
};

/// The lumped constants of (5.1) for a given payload mass m_p (with the lc1 fix in m4bar).
struct Arm2Lumped {
  double m1bar = 0.0;  ///< m1 lc1^2 + m2 l1^2 + I1 + m_p l1^2          [kg m^2]
  double m2bar = 0.0;  ///< m2 lc2^2 + I2 + m_p l2^2                    [kg m^2]
  double m3bar = 0.0;  ///< m2 l1 lc2 + m_p l1 l2                       [kg m^2]
  double m4bar = 0.0;  ///< m1 lc1 + m2 l1 + m_p l1   (paper: m1 lc2)   [kg m]
  double m5bar = 0.0;  ///< m2 lc2 + m_p l2                             [kg m]
};

/// The terms of (5.1)-(5.4) from the trigonometric functions of q they use, for a caller
/// that evaluates several terms at one q (a controller step: one cosine per angle instead
/// of one per term). The functions below that take q are these with cos q1, cos(q1 + q2),
/// sin q2 or cos q2 evaluated: the same arithmetic, so the same numbers.
inline Eigen::Vector2d computeArm2NominalGravity(const Arm2Model& model, double cos_q1, double cos_q12) {
  const double a = model.m1 * model.lc1 + model.m2 * model.l1;  // (5.3) with lc1 for link 1
  const double b = model.m2 * model.lc2;
  return {a * model.g * cos_q1 + b * model.g * cos_q12, b * model.g * cos_q12};
}
inline Eigen::Vector2d computeArm2GravityRegressor(const Arm2Model& model, double cos_q1, double cos_q12) {
  return {model.l1 * model.g * cos_q1 + model.l2 * model.g * cos_q12, model.l2 * model.g * cos_q12};
}
inline Eigen::Matrix2d computeArm2MassMatrix(const Arm2Lumped& c, double cos_q2) {
  Eigen::Matrix2d M;
  M(0, 0) = c.m1bar + c.m2bar + 2.0 * c.m3bar * cos_q2;
  M(0, 1) = c.m2bar + c.m3bar * cos_q2;
  M(1, 0) = M(0, 1);
  M(1, 1) = c.m2bar;
  return M;
}
inline Eigen::Matrix2d computeArm2MassMatrixDerivativeQ2(const Arm2Lumped& c, double sin_q2) {
  Eigen::Matrix2d dM;
  dM(0, 0) = -2.0 * c.m3bar * sin_q2;
  dM(0, 1) = -c.m3bar * sin_q2;
  dM(1, 0) = dM(0, 1);
  dM(1, 1) = 0.0;
  return dM;
}

/// Checks the link parameters.
/// @throws std::invalid_argument naming the parameter if one is non-positive, not finite,
///         or lc_i > l_i.
void validateArm2Model(const Arm2Model& model);

/// Lumped constants of (5.1) for payload mass m_p [kg] (m_p >= 0 is not checked here: the
/// controller also evaluates the model at an estimate, which may be negative).
Arm2Lumped computeArm2Lumped(const Arm2Model& model, double m_p);

/// Inertia matrix M(q) of (5.1) [kg m^2], 2x2, symmetric positive definite for m_p >= 0.
Eigen::Matrix2d computeArm2MassMatrix(const Arm2Model& model, double m_p, const Eigen::Vector2d& q);

/// Partial derivative dM/dq2 (M does not depend on q1) [kg m^2 / rad].
Eigen::Matrix2d computeArm2MassMatrixDerivativeQ2(const Arm2Model& model, double m_p,
                                                  const Eigen::Vector2d& q);

/// Coriolis/centrifugal matrix C(q, q') of (5.1) as printed [kg m^2 / s]; with it
/// M'(q) - 2 C(q, q') is skew-symmetric.
Eigen::Matrix2d computeArm2CoriolisMatrix(const Arm2Model& model, double m_p, const Eigen::Vector2d& q,
                                          const Eigen::Vector2d& qdot);

/// Gravity torques G(q) = G0(q) + Phi(q) m_p of (5.1) [N m].
Eigen::Vector2d computeArm2Gravity(const Arm2Model& model, double m_p, const Eigen::Vector2d& q);

/// Nominal gravity G0(q) of (5.3) [N m], with lc1 for link 1 (the paper prints lc2).
Eigen::Vector2d computeArm2NominalGravity(const Arm2Model& model, const Eigen::Vector2d& q);

/// Gravity regressor Phi(q) of (5.4) [N m / kg]: G(q) - G0(q) = Phi(q) m_p.
Eigen::Vector2d computeArm2GravityRegressor(const Arm2Model& model, const Eigen::Vector2d& q);

/// Tip (payload) position in the plane [m]: p_BT = [x, y] relative to joint 1.
Eigen::Vector2d computeArm2TipPosition(const Arm2Model& model, const Eigen::Vector2d& q);

/// Planar tip Jacobian J_T_q (2x2): d p_BT / d q, so that the tip velocity is J_T_q q'.
Eigen::Matrix2d computeArm2TipJacobian(const Arm2Model& model, const Eigen::Vector2d& q);

/// Kinetic energy 1/2 q'^T M(q) q' [J].
double computeArm2KineticEnergy(const Arm2Model& model, double m_p, const Eigen::Vector2d& q,
                                const Eigen::Vector2d& qdot);

/// Gravitational potential energy relative to joint 1 [J]: links and payload.
double computeArm2PotentialEnergy(const Arm2Model& model, double m_p, const Eigen::Vector2d& q);

}  // namespace fbsim::control
