#include "control/model/arm3_model.hpp"

#include <Eigen/Cholesky>

#include <cmath>
#include <stdexcept>
#include <string>

namespace fbsim::control {

namespace {

void requireLink(bool ok, int link, const char* field, double value, const char* what) {
  if (!ok) {
    throw std::invalid_argument("Arm3Link " + std::to_string(link) + ": " + field + " = " + std::to_string(value) +
                                " " + what);
  }
}

}  // namespace

Vector6d computeArm3LumpedParameters(const std::array<Arm3Link, 3>& links) {
  for (int i = 0; i < 3; ++i) {
    const Arm3Link& k = links[static_cast<std::size_t>(i)];
    requireLink(std::isfinite(k.m) && k.m > 0.0, i + 1, "m", k.m, "must be positive and finite");
    requireLink(std::isfinite(k.l) && k.l > 0.0, i + 1, "l", k.l, "must be positive and finite");
    requireLink(std::isfinite(k.Izz) && k.Izz > 0.0, i + 1, "Izz", k.Izz, "must be positive and finite");
    requireLink(std::isfinite(k.lc) && k.lc >= 0.0 && k.lc <= k.l, i + 1, "lc", k.lc, "must lie within [0, l]");
  }
  const Arm3Link& a = links[0];
  const Arm3Link& b = links[1];
  const Arm3Link& c = links[2];
  Vector6d p;
  p(0) = a.l * (b.m * b.lc + c.m * b.l);
  p(1) = c.m * b.l * c.lc;
  p(2) = c.m * a.l * c.lc;
  p(3) = c.Izz + c.m * c.lc * c.lc;
  p(4) = b.Izz + b.m * b.lc * b.lc + c.m * b.l * b.l;
  p(5) = a.Izz + a.m * a.lc * a.lc + (b.m + c.m) * a.l * a.l;
  return p;
}

void validateArm3Model(const Arm3Model& model) {
  for (int i = 0; i < 6; ++i) {
    const double v = model.p(i);
    const bool ok = std::isfinite(v) && (i < 3 ? v >= 0.0 : v > 0.0);
    if (!ok) {
      throw std::invalid_argument("Arm3Model: p" + std::to_string(i + 1) + " = " + std::to_string(v) +
                                  (i < 3 ? " must be finite and non-negative" : " must be finite and positive"));
    }
  }
}

Eigen::Matrix3d computeArm3MassMatrix(const Arm3Model& model, const Eigen::Vector3d& q) {
  const Vector6d& p = model.p;
  const double c1 = std::cos(q(1));
  const double c2 = std::cos(q(2));
  const double c12 = std::cos(q(1) + q(2));
  Eigen::Matrix3d H;
  H(0, 0) = 2.0 * p(0) * c1 + 2.0 * p(1) * c2 + 2.0 * p(2) * c12 + p(3) + p(4) + p(5);
  H(0, 1) = p(0) * c1 + 2.0 * p(1) * c2 + p(2) * c12 + p(3) + p(4);
  H(0, 2) = p(1) * c2 + p(2) * c12 + p(3);
  H(1, 1) = 2.0 * p(1) * c2 + p(3) + p(4);
  H(1, 2) = p(1) * c2 + p(3);
  H(2, 2) = p(3);
  H(1, 0) = H(0, 1);
  H(2, 0) = H(0, 2);
  H(2, 1) = H(1, 2);
  return H;
}

std::array<Eigen::Matrix3d, 3> computeArm3MassMatrixPartials(const Arm3Model& model, const Eigen::Vector3d& q) {
  const Vector6d& p = model.p;
  const double s1 = std::sin(q(1));
  const double s2 = std::sin(q(2));
  const double s12 = std::sin(q(1) + q(2));
  std::array<Eigen::Matrix3d, 3> dH;
  dH[0].setZero();  // H does not depend on q1
  // d/dq2: c1 = cos q2 -> -s1, c12 -> -s12.
  Eigen::Matrix3d& d2 = dH[1];
  d2.setZero();
  d2(0, 0) = -2.0 * p(0) * s1 - 2.0 * p(2) * s12;
  d2(0, 1) = -p(0) * s1 - p(2) * s12;
  d2(0, 2) = -p(2) * s12;
  d2(1, 0) = d2(0, 1);
  d2(2, 0) = d2(0, 2);
  // d/dq3: c2 = cos q3 -> -s2, c12 -> -s12.
  Eigen::Matrix3d& d3 = dH[2];
  d3.setZero();
  d3(0, 0) = -2.0 * p(1) * s2 - 2.0 * p(2) * s12;
  d3(0, 1) = -2.0 * p(1) * s2 - p(2) * s12;
  d3(0, 2) = -p(1) * s2 - p(2) * s12;
  d3(1, 1) = -2.0 * p(1) * s2;
  d3(1, 2) = -p(1) * s2;
  d3(1, 0) = d3(0, 1);
  d3(2, 0) = d3(0, 2);
  d3(2, 1) = d3(1, 2);
  return dH;
}

Eigen::Matrix3d computeArm3MassMatrixRate(const Arm3Model& model, const Eigen::Vector3d& q,
                                          const Eigen::Vector3d& qd) {
  const std::array<Eigen::Matrix3d, 3> dH = computeArm3MassMatrixPartials(model, q);
  return dH[0] * qd(0) + dH[1] * qd(1) + dH[2] * qd(2);
}

Eigen::Matrix3d computeArm3CoriolisMatrix(const Arm3Model& model, const Eigen::Vector3d& q,
                                          const Eigen::Vector3d& qd) {
  const std::array<Eigen::Matrix3d, 3> dH = computeArm3MassMatrixPartials(model, q);
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < 3; ++j) {
      double c_kj = 0.0;
      for (int i = 0; i < 3; ++i) {
        // Christoffel symbol of the first kind Gamma_{k j i}.
        c_kj += 0.5 * (dH[static_cast<std::size_t>(i)](k, j) + dH[static_cast<std::size_t>(j)](k, i) -
                       dH[static_cast<std::size_t>(k)](i, j)) *
                qd(i);
      }
      C(k, j) = c_kj;
    }
  }
  return C;
}

double computeArm3KineticEnergy(const Arm3Model& model, const Eigen::Vector3d& q, const Eigen::Vector3d& qd) {
  return 0.5 * qd.dot(computeArm3MassMatrix(model, q) * qd);
}

void computeArm3Dynamics(const Arm3Model& model, const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                         Arm3Data& data) {
  data.H = computeArm3MassMatrix(model, q);
  const Eigen::LLT<Eigen::Matrix3d> llt(data.H);
  if (llt.info() != Eigen::Success) {
    throw std::runtime_error("computeArm3Dynamics: H(q) is not positive definite at q = [" + std::to_string(q(0)) +
                             ", " + std::to_string(q(1)) + ", " + std::to_string(q(2)) +
                             "]; the parameters p are not those of a physical arm");
  }
  data.g = llt.solve(Eigen::Matrix3d::Identity());
  data.g = 0.5 * (data.g + data.g.transpose()).eval();  // symmetric to round-off
  data.C = computeArm3CoriolisMatrix(model, q, qd);
  data.Cqd = data.C * qd;
  data.f = -llt.solve(data.Cqd);
}

Eigen::Vector3d computeArm3ForwardDynamics(const Arm3Model& model, const Eigen::Vector3d& q,
                                           const Eigen::Vector3d& qd, const Eigen::Vector3d& tau) {
  Arm3Data data;
  computeArm3Dynamics(model, q, qd, data);
  return data.g * tau + data.f;
}

}  // namespace fbsim::control
