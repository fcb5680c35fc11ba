#pragma once
// One lockstep control step of any controller (control/controller.hpp) for the tests:
// computeOutput at t, then advance(dt); returns the output as advance() left it (with the
// parts that depend on dt, such as the projection's clamp flags).

#include "control/controller.hpp"

namespace fbsim::testing {

template <control::Controller C, class... Reference>
typename C::Output stepController(C& controller, double t, double dt, typename C::Input in,
                                  const Reference&... reference) {
  in.t = t;
  (void)controller.computeOutput(in, reference...);
  controller.advance(dt);
  return controller.output();
}

}  // namespace fbsim::testing
