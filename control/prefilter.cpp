#include "control/prefilter.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <stdexcept>
#include <string>

namespace fbsim::control {

namespace {

void requirePositive(double v, const char* name) {
  if (!std::isfinite(v) || v <= 0.0) {
    throw std::invalid_argument(std::string("makePrefilterModel: ") + name + " = " + std::to_string(v) +
                                " must be positive and finite");
  }
}

void requireSameSize(const PrefilterState& state, Eigen::Index n, const char* where) {
  if (state.y.size() != n || state.y_dot.size() != n) {
    throw std::invalid_argument(std::string(where) + ": reference has size " + std::to_string(n) + ", state " +
                                std::to_string(state.y.size()) + " and " + std::to_string(state.y_dot.size()));
  }
}

}  // namespace

PrefilterModel makePrefilterModel(double xi, double omega_n, double dt) {
  requirePositive(xi, "xi");
  requirePositive(omega_n, "omega_n");
  requirePositive(dt, "dt");
  PrefilterModel model;
  model.xi = xi;
  model.omega_n = omega_n;
  model.dt = dt;
  // exp([[A, B], [0, 0]] dt) = [[A_d, B_d], [0, 1]] (Van Loan), which also covers xi >= 1.
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  M(0, 1) = 1.0;
  M(1, 0) = -omega_n * omega_n;
  M(1, 1) = -2.0 * xi * omega_n;
  M(1, 2) = omega_n * omega_n;
  const Eigen::Matrix3d E = (M * dt).exp();
  model.A_d = E.topLeftCorner<2, 2>();
  model.B_d = E.topRightCorner<2, 1>();
  return model;
}

void computePrefilterOutput(const PrefilterModel& model, const PrefilterState& state,
                            const Eigen::Ref<const Eigen::VectorXd>& y_r, PrefilterOutput& out) {
  requireSameSize(state, y_r.size(), "computePrefilterOutput");
  const double wn2 = model.omega_n * model.omega_n;
  out.y = state.y;
  out.y_dot = state.y_dot;
  out.y_ddot = wn2 * (y_r - state.y) - 2.0 * model.xi * model.omega_n * state.y_dot;
}

void stepPrefilter(const PrefilterModel& model, PrefilterState& state, const Eigen::Ref<const Eigen::VectorXd>& y_r) {
  requireSameSize(state, y_r.size(), "stepPrefilter");
  // Channel by channel (the same arithmetic as the vector expressions, without temporaries).
  for (Eigen::Index i = 0; i < y_r.size(); ++i) {
    const double y = state.y(i), y_dot = state.y_dot(i);
    state.y(i) = model.A_d(0, 0) * y + model.A_d(0, 1) * y_dot + model.B_d(0) * y_r(i);
    state.y_dot(i) = model.A_d(1, 0) * y + model.A_d(1, 1) * y_dot + model.B_d(1) * y_r(i);
  }
}

}  // namespace fbsim::control
