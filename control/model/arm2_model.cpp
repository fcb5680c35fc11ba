#include "control/model/arm2_model.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace fbsim::control {

namespace {

void requirePositive(double value, const char* name) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string("Arm2Model: ") + name + " must be positive and finite, got " +
                                std::to_string(value));
  }
}

}  // namespace

void validateArm2Model(const Arm2Model& model) {
  requirePositive(model.m1, "m1");
  requirePositive(model.m2, "m2");
  requirePositive(model.l1, "l1");
  requirePositive(model.l2, "l2");
  requirePositive(model.lc1, "lc1");
  requirePositive(model.lc2, "lc2");
  requirePositive(model.I1, "I1");
  requirePositive(model.I2, "I2");
  requirePositive(model.g, "g");
  if (model.lc1 > model.l1) {
    throw std::invalid_argument("Arm2Model: lc1 (" + std::to_string(model.lc1) + ") exceeds l1 (" +
                                std::to_string(model.l1) + ")");
  }
  if (model.lc2 > model.l2) {
    throw std::invalid_argument("Arm2Model: lc2 (" + std::to_string(model.lc2) + ") exceeds l2 (" +
                                std::to_string(model.l2) + ")");
  }
}

Arm2Lumped computeArm2Lumped(const Arm2Model& model, double m_p) {
  Arm2Lumped c;
  c.m1bar = model.m1 * model.lc1 * model.lc1 + model.m2 * model.l1 * model.l1 + model.I1 + m_p * model.l1 * model.l1;
  c.m2bar = model.m2 * model.lc2 * model.lc2 + model.I2 + m_p * model.l2 * model.l2;
  c.m3bar = model.m2 * model.l1 * model.lc2 + m_p * model.l1 * model.l2;
  c.m4bar = model.m1 * model.lc1 + model.m2 * model.l1 + m_p * model.l1;  // lc1: see header
  c.m5bar = model.m2 * model.lc2 + m_p * model.l2;
  return c;
}

Eigen::Matrix2d computeArm2MassMatrix(const Arm2Model& model, double m_p, const Eigen::Vector2d& q) {
  return computeArm2MassMatrix(computeArm2Lumped(model, m_p), std::cos(q(1)));
}

Eigen::Matrix2d computeArm2MassMatrixDerivativeQ2(const Arm2Model& model, double m_p,
                                                  const Eigen::Vector2d& q) {
  return computeArm2MassMatrixDerivativeQ2(computeArm2Lumped(model, m_p), std::sin(q(1)));
}

Eigen::Matrix2d computeArm2CoriolisMatrix(const Arm2Model& model, double m_p, const Eigen::Vector2d& q,
                                          const Eigen::Vector2d& qdot) {
  const Arm2Lumped c = computeArm2Lumped(model, m_p);
  const double s2 = std::sin(q(1));
  Eigen::Matrix2d C;
  C(0, 0) = -c.m3bar * qdot(1) * s2;
  C(0, 1) = -c.m3bar * (qdot(0) + qdot(1)) * s2;
  C(1, 0) = c.m3bar * qdot(0) * s2;
  C(1, 1) = 0.0;
  return C;
}

Eigen::Vector2d computeArm2Gravity(const Arm2Model& model, double m_p, const Eigen::Vector2d& q) {
  const Arm2Lumped c = computeArm2Lumped(model, m_p);
  const double c1 = std::cos(q(0));
  const double c12 = std::cos(q(0) + q(1));
  return {c.m4bar * model.g * c1 + c.m5bar * model.g * c12, c.m5bar * model.g * c12};
}

Eigen::Vector2d computeArm2NominalGravity(const Arm2Model& model, const Eigen::Vector2d& q) {
  return computeArm2NominalGravity(model, std::cos(q(0)), std::cos(q(0) + q(1)));
}

Eigen::Vector2d computeArm2GravityRegressor(const Arm2Model& model, const Eigen::Vector2d& q) {
  return computeArm2GravityRegressor(model, std::cos(q(0)), std::cos(q(0) + q(1)));
}

Eigen::Vector2d computeArm2TipPosition(const Arm2Model& model, const Eigen::Vector2d& q) {
  const double q12 = q(0) + q(1);
  return {model.l1 * std::cos(q(0)) + model.l2 * std::cos(q12), model.l1 * std::sin(q(0)) + model.l2 * std::sin(q12)};
}

Eigen::Matrix2d computeArm2TipJacobian(const Arm2Model& model, const Eigen::Vector2d& q) {
  const double q12 = q(0) + q(1);
  const double s1 = std::sin(q(0));
  const double c1 = std::cos(q(0));
  const double s12 = std::sin(q12);
  const double c12 = std::cos(q12);
  Eigen::Matrix2d J_T_q;
  J_T_q(0, 0) = -model.l1 * s1 - model.l2 * s12;
  J_T_q(0, 1) = -model.l2 * s12;
  J_T_q(1, 0) = model.l1 * c1 + model.l2 * c12;
  J_T_q(1, 1) = model.l2 * c12;
  return J_T_q;
}

double computeArm2KineticEnergy(const Arm2Model& model, double m_p, const Eigen::Vector2d& q,
                                const Eigen::Vector2d& qdot) {
  return 0.5 * qdot.dot(computeArm2MassMatrix(model, m_p, q) * qdot);
}

double computeArm2PotentialEnergy(const Arm2Model& model, double m_p, const Eigen::Vector2d& q) {
  const Arm2Lumped c = computeArm2Lumped(model, m_p);
  return model.g * (c.m4bar * std::sin(q(0)) + c.m5bar * std::sin(q(0) + q(1)));
}

}  // namespace fbsim::control
