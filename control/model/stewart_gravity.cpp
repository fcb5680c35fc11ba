#include "control/model/stewart_gravity.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace fbsim::control {
namespace {

void checkGravity(double g, const char* fn) {
  if (!std::isfinite(g) || g < 0.0)
    throw std::invalid_argument(std::string(fn) + ": gravity g = " + std::to_string(g) + " must be finite and >= 0");
}

}  // namespace

Eigen::Vector3d stewartPotentialEnergyRegressor(const StewartGeometry& geo, const StewartVector6& q, double g) {
  checkGravity(g, "stewartPotentialEnergyRegressor");
  StewartKinematicsData d;
  computeStewartInverseKinematics(geo, q, d);
  const double c_u = geo.leg_upper.com_from_joint, c_l = geo.leg_lower.com_from_joint;
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  v(0) = g * (d.p_WP + d.R_WP * geo.p_PC).z();
  for (int i = 0; i < 6; ++i) {
    v(1) += g * (d.p_WT(2, i) - c_u * d.u_W(2, i));
    v(2) += g * (geo.p_WB(2, i) + c_l * d.u_W(2, i));
  }
  return v;
}

double stewartPotentialEnergy(const StewartGeometry& geo, const StewartVector6& q, const Eigen::Vector3d& phi,
                              double g) {
  if (!phi.allFinite()) throw std::invalid_argument("stewartPotentialEnergy: mass parameters phi are not finite");
  return stewartPotentialEnergyRegressor(geo, q, g).dot(phi);
}

double stewartPotentialEnergy(const StewartGeometry& geo, const StewartVector6& q, double g) {
  return stewartPotentialEnergy(geo, q, stewartMassParameters(geo), g);
}

StewartGravityRegressor computeStewartGravityRegressor(const StewartGeometry& geo, const StewartVector6& q,
                                                       StewartKinematicsData& d, double g) {
  checkGravity(g, "computeStewartGravityRegressor");
  computeStewartLegJacobian(geo, q, d);
  const Eigen::Vector3d ez = Eigen::Vector3d::UnitZ();
  const double c_u = geo.leg_upper.com_from_joint, c_l = geo.leg_lower.com_from_joint;
  // d(z of a point fixed in P at r_W from the centre)/dq = [e_z; E^T (r x e_z)]
  // (dz = e_z . (dp + omega x r) = e_z . dp + (r x e_z) . E dangles).
  auto pointHeightGradient = [&](const Eigen::Vector3d& r) {
    StewartVector6 out;
    out << ez, d.E.transpose() * r.cross(ez);
    return out;
  };
  StewartGravityRegressor Y = StewartGravityRegressor::Zero();
  Y.col(0) = g * pointHeightGradient(d.R_WP * geo.p_PC);
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d u = d.u_W.col(i), r = d.r_WT.col(i);
    // d(u_z)/d(p_WT) = e_z^T (I - u u^T) / L  (the base joint is fixed)
    const Eigen::Vector3d w = (ez - u * u.z()) / d.L(i);
    StewartVector6 duz;
    duz << w, d.E.transpose() * r.cross(w);
    Y.col(1) += g * (pointHeightGradient(r) - c_u * duz);
    Y.col(2) += g * c_l * duz;
  }
  return Y;
}

StewartGravityRegressor stewartGravityRegressor(const StewartGeometry& geo, const StewartVector6& q, double g) {
  StewartKinematicsData d;
  return computeStewartGravityRegressor(geo, q, d, g);
}

StewartVector6 stewartGravityVector(const StewartGeometry& geo, const StewartVector6& q, double g) {
  return stewartGravityRegressor(geo, q, g) * stewartMassParameters(geo);
}

}  // namespace fbsim::control
