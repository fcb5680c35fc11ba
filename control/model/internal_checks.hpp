#pragma once
// Small helpers shared by control/'s .cpp files for argument checks and the numbers in
// their messages. Internal: not part of any public interface.

#include "control/model/stewart_geometry.hpp"

#include <Eigen/Core>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace fbsim::control::internal {

/// @throws std::invalid_argument "name[i] must be finite and > 0, got x" for the first bad entry.
template <typename Derived>
void checkPositiveEntries(const Eigen::MatrixBase<Derived>& v, const std::string& name) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i]) || !(v[i] > 0.0)) {
      throw std::invalid_argument(name + "[" + std::to_string(i) + "] must be finite and > 0, got " +
                                  std::to_string(v[i]));
    }
  }
}

/// @throws std::invalid_argument "name(r,c) is not finite" for the first non-finite entry.
template <typename Derived>
void checkFiniteEntries(const Eigen::MatrixBase<Derived>& m, const std::string& name) {
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      if (!std::isfinite(m(r, c))) {
        throw std::invalid_argument(name + "(" + std::to_string(r) + "," + std::to_string(c) +
                                    ") is not finite");
      }
    }
  }
}

/// dt of a controller's advance(): finite and > 0. @throws std::invalid_argument naming `who`.
inline void checkTimeStep(const char* who, double dt) {
  if (!std::isfinite(dt) || !(dt > 0.0)) {
    throw std::invalid_argument(std::string(who) + ": dt must be finite and > 0, got " + std::to_string(dt));
  }
}

/// The input every Stewart controller's computeOutput() takes (a StewartControllerInput):
/// t and every entry finite. @throws std::invalid_argument naming `who` and the entry.
template <typename Input>
void checkStepArguments(const char* who, const Input& in) {
  // The common case without a message built (no allocation on the step path); the
  // entry-by-entry checks below only when something is not finite.
  if (std::isfinite(in.t) && in.q.allFinite() && in.qdot.allFinite() && in.q_des.allFinite() &&
      in.J_L_q.allFinite() && in.Y_q.allFinite()) {
    return;
  }
  const std::string w(who);
  if (!std::isfinite(in.t)) {
    throw std::invalid_argument(w + ": t is not finite");
  }
  checkFiniteEntries(in.q, w + ": input q");
  checkFiniteEntries(in.qdot, w + ": input qdot");
  checkFiniteEntries(in.q_des, w + ": input q_des");
  checkFiniteEntries(in.J_L_q, w + ": input J_L_q");
  checkFiniteEntries(in.Y_q, w + ": input Y_q");
}

/// A number with 10 significant digits, for messages.
inline std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

/// "[a, b, c, d, e, f]" with 10 significant digits, for messages.
inline std::string vec(const StewartVector6& v) {
  std::ostringstream os;
  os.precision(10);
  os << "[";
  for (int i = 0; i < 6; ++i) os << (i ? ", " : "") << v(i);
  os << "]";
  return os.str();
}

}  // namespace fbsim::control::internal
