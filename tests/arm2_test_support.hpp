#pragma once
// The two-link arm shared by the arm tests (entry point: test_support.hpp).

#include "control/model/arm2_model.hpp"

namespace fbsim::testing {

/// Distinct values for every parameter, so that an lc1/lc2 or l1/l2 mix-up changes the
/// result, and decimals that hand computations keep exact.
inline control::Arm2Model arm2HandModel() {
  control::Arm2Model m;
  m.m1 = 2.0;
  m.m2 = 1.0;
  m.l1 = 1.0;
  m.l2 = 0.8;
  m.lc1 = 0.4;
  m.lc2 = 0.3;
  m.I1 = 0.1;
  m.I2 = 0.05;
  m.g = 10.0;
  return m;
}

}  // namespace fbsim::testing
