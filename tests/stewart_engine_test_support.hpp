#pragma once
// Fixtures on the engine's Stewart model shared by the loop-closure tests.

#include "engine/stewart_model.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <Eigen/Core>

#include <random>

namespace fbsim::testing {

/// Random velocities of every body that do NOT respect the loops (legs and platform
/// independently, uniform in +-scale), so a velocity projection has something to do.
inline void randomizeVelocities(engine::StewartModel& model, std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  for (int i = 0; i < 6; ++i) {
    engine::MultiBody& leg = model.leg(i);
    leg.setState(leg.q(), Eigen::Vector3d(u(rng), u(rng), u(rng)));
  }
  btMultiBody& p = model.platform().bullet();
  p.setBaseVel(btVector3(u(rng), u(rng), u(rng)));
  p.setBaseOmega(btVector3(u(rng), u(rng), u(rng)));
}

}  // namespace fbsim::testing
