#pragma once
// Gravity of the Stewart platform with leg masses: potential energy V(q) and the gravity
// regressor Y(q) with G(q) = dV/dq = Y(q) phi, phi = [platform mass, upper-leg part mass,
// lower-leg part mass] (paper (3); every leg has the same two parts).
//
// Mass model (exactly the rigid-body model with a universal base joint + prismatic leg +
// spherical platform joint):
//   platform COM     p_WP + R_WP p_PC
//   lower part COM   p_WB_i + c_lower u_i          (rotates about the base joint)
//   upper part COM   p_WT_i - c_upper u_i          (= p_WB_i + (L_i - c_upper) u_i, slides along the leg)
// with c_lower = leg_lower.com_from_joint, c_upper = leg_upper.com_from_joint, u_i the
// unit leg vector; gravity is -g e_z in W, V = 0 at z = 0 (the base joint plane).
// G is the generalized force conjugate to q = [X, Y, Z, beta, gamma, delta] (angle
// components are torques mapped by E^T). In (2), J = J_L^T, so the leg forces holding
// the platform still are tau = J_L^-T G.

#include "control/model/stewart_geometry.hpp"
#include "control/model/stewart_kinematics.hpp"

namespace fbsim::control {

using StewartGravityRegressor = Eigen::Matrix<double, 6, 3>;  ///< rows q components, cols phi

/// Standard gravity used by default [m/s^2].
inline constexpr double kStewartGravity = 9.81;

/// Potential-energy regressor v(q) with V(q) = v(q) . phi [J per kg of each parameter].
/// @throws std::invalid_argument when g is not finite or negative; as stewartLegLengths.
Eigen::Vector3d stewartPotentialEnergyRegressor(const StewartGeometry& geometry, const StewartVector6& q,
                                                double g = kStewartGravity);

/// V(q) = v(q) . phi [J] for given masses phi. @throws as stewartPotentialEnergyRegressor,
/// and std::invalid_argument when phi is not finite.
double stewartPotentialEnergy(const StewartGeometry& geometry, const StewartVector6& q, const Eigen::Vector3d& phi,
                              double g = kStewartGravity);

/// V(q) with the geometry's own masses (stewartMassParameters). @throws as above.
double stewartPotentialEnergy(const StewartGeometry& geometry, const StewartVector6& q, double g = kStewartGravity);

/// Runs computeStewartLegJacobian(geometry, q, data) and returns Y(q) = dv/dq (6x3):
///   Y(:,0) = g [e_z; E^T ((R p_PC) x e_z)]
///   Y(:,1) = g sum_i ( [e_z; E^T (r_i x e_z)] - c_upper [w_i; E^T (r_i x w_i)] )
///   Y(:,2) = g sum_i c_lower [w_i; E^T (r_i x w_i)]
/// with r_i = R p_PT_i and w_i = (I - u_i u_i^T) e_z / L_i = d(u_i,z)/d(p_WT_i).
/// @throws as stewartPotentialEnergyRegressor.
StewartGravityRegressor computeStewartGravityRegressor(const StewartGeometry& geometry, const StewartVector6& q,
                                                       StewartKinematicsData& data, double g = kStewartGravity);

/// Convenience: Y(q). @throws as computeStewartGravityRegressor.
StewartGravityRegressor stewartGravityRegressor(const StewartGeometry& geometry, const StewartVector6& q,
                                                double g = kStewartGravity);

/// G(q) = Y(q) phi with the geometry's own masses. @throws as computeStewartGravityRegressor.
StewartVector6 stewartGravityVector(const StewartGeometry& geometry, const StewartVector6& q,
                                    double g = kStewartGravity);

}  // namespace fbsim::control
