// Tests of control/projection: the projection (21) of paper 002 and its Euler+clamp
// discretisation. Values are exact (additions and products of small binary fractions), so
// comparisons are exact unless stated.

#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "control/projection.hpp"

namespace fc = fbsim::control;

namespace {
fc::ParameterBox makeBox() {
  fc::ParameterBox b;
  b.lower = Eigen::Vector3d(1000.0, 62.0, 31.0);  // section 4 bounds
  b.upper = Eigen::Vector3d(1300.0, 108.0, 72.0);
  return b;
}
}  // namespace

TEST(Projection, InsideTheBoxPassesOmegaThrough) {
  const auto box = makeBox();
  const Eigen::Vector3d phihat(1100.0, 80.0, 50.0);
  const Eigen::Vector3d omega(-3.0, 4.0, 0.5);
  EXPECT_EQ(fc::computeProjectedRate(phihat, omega, box), omega);
}

TEST(Projection, AtLowerBound) {
  const auto box = makeBox();
  const Eigen::Vector3d phihat(1000.0, 62.0, 31.0);  // all at the lower bound
  // Outward (Omega < 0): frozen. Inward (Omega > 0) or zero: passed (21), rows 2-3.
  const Eigen::Vector3d omega(-3.0, 4.0, 0.0);
  const Eigen::VectorXd rate = fc::computeProjectedRate(phihat, omega, box);
  EXPECT_EQ(rate[0], 0.0);
  EXPECT_EQ(rate[1], 4.0);
  EXPECT_EQ(rate[2], 0.0);
}

TEST(Projection, AtUpperBound) {
  const auto box = makeBox();
  const Eigen::Vector3d phihat(1300.0, 108.0, 72.0);
  // Outward (Omega > 0): frozen. Inward (Omega < 0): passed (21), rows 4-5.
  const Eigen::Vector3d omega(3.0, -4.0, 1e-300);
  const Eigen::VectorXd rate = fc::computeProjectedRate(phihat, omega, box);
  EXPECT_EQ(rate[0], 0.0);
  EXPECT_EQ(rate[1], -4.0);
  EXPECT_EQ(rate[2], 0.0);
}

TEST(Projection, MixedComponentsAreIndependent) {
  const auto box = makeBox();
  const Eigen::Vector3d phihat(1000.0, 80.0, 72.0);  // lower, inside, upper
  const Eigen::Vector3d omega(-1.0, -1.0, 1.0);       // all outward-pointing where at a bound
  const Eigen::VectorXd rate = fc::computeProjectedRate(phihat, omega, box);
  EXPECT_EQ(rate, Eigen::Vector3d(0.0, -1.0, 0.0));
}

TEST(StepProjectedEuler, InsideIsPlainEuler) {
  const auto box = makeBox();
  const Eigen::Vector3d phihat(1100.0, 80.0, 50.0);
  const Eigen::Vector3d omega(-8.0, 16.0, 0.5);
  const double dt = 0.25;
  EXPECT_EQ(fc::stepProjectedEuler(phihat, omega, box, dt), Eigen::Vector3d(1098.0, 84.0, 50.125));
}

TEST(StepProjectedEuler, OvershootIsClampedThenFrozen) {
  const auto box = makeBox();
  // 2 above the lower bound, rate -16 over dt 0.25 would go to 998: clamped to 1000 exactly.
  Eigen::VectorXd phihat = Eigen::Vector3d(1002.0, 107.0, 50.0);
  const Eigen::Vector3d omega(-16.0, 8.0, 0.0);
  phihat = fc::stepProjectedEuler(phihat, omega, box, 0.25);
  EXPECT_EQ(phihat, Eigen::Vector3d(1000.0, 108.0, 50.0));
  // Next step: at the bounds with outward Omega, (21) freezes both.
  EXPECT_EQ(fc::computeProjectedRate(phihat, omega, box), Eigen::Vector3d(0.0, 0.0, 0.0));
  phihat = fc::stepProjectedEuler(phihat, omega, box, 0.25);
  EXPECT_EQ(phihat, Eigen::Vector3d(1000.0, 108.0, 50.0));
  // Reversing Omega releases them.
  phihat = fc::stepProjectedEuler(phihat, -omega, box, 0.25);
  EXPECT_EQ(phihat, Eigen::Vector3d(1004.0, 106.0, 50.0));
}

TEST(StepProjectedEuler, EstimateNeverLeavesTheBox) {
  // Random Omega of magnitude up to 1e4 with dt = 1e-2 (steps up to 100, i.e. comparable to
  // the box widths) over 5000 steps: the box must hold at every step.
  const auto box = makeBox();
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> u(-1e4, 1e4);
  Eigen::VectorXd phihat = box.lower;
  int hits_lower = 0;
  int hits_upper = 0;
  for (int k = 0; k < 5000; ++k) {
    const Eigen::Vector3d omega(u(rng), u(rng), u(rng));
    phihat = fc::stepProjectedEuler(phihat, omega, box, 1e-2);
    ASSERT_TRUE(box.contains(phihat)) << "step " << k;
    hits_lower += (phihat.array() == box.lower.array()).count();
    hits_upper += (phihat.array() == box.upper.array()).count();
  }
  // The walk does reach both bounds (so the clamp was exercised).
  EXPECT_GT(hits_lower, 0);
  EXPECT_GT(hits_upper, 0);
}

TEST(Projection, Validation) {
  auto box = makeBox();
  const Eigen::Vector3d inside(1100.0, 80.0, 50.0);
  const Eigen::Vector3d omega(1.0, 1.0, 1.0);
  // Outside the box.
  EXPECT_THROW(fc::computeProjectedRate(Eigen::Vector3d(999.0, 80.0, 50.0), omega, box),
               std::invalid_argument);
  // Size mismatch.
  EXPECT_THROW(fc::computeProjectedRate(Eigen::Vector2d(1100.0, 80.0), omega, box), std::invalid_argument);
  // dt <= 0.
  EXPECT_THROW(fc::stepProjectedEuler(inside, omega, box, 0.0), std::invalid_argument);
  EXPECT_THROW(fc::stepProjectedEuler(inside, omega, box, -1e-3), std::invalid_argument);
  // lo >= hi, named in the message.
  box.lower[1] = 108.0;
  try {
    box.validate("box");
    FAIL() << "expected invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("phi_lo[1]"), std::string::npos) << e.what();
  }
}

TEST(StepProjectedEuler, IntoAVectorIsTheVectorFormBitForBit) {
  // The controllers' in-place forms against the returning ones (the literal vector
  // expressions before): inside the box, at both bounds with Omega in and out, clamped
  // overshoots, and the step written over phihat itself.
  const auto box = makeBox();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 500; ++i) {
    Eigen::Vector3d phihat, omega;
    for (int k = 0; k < 3; ++k) {
      const double r = u(rng);
      phihat[k] = r < 0.2 ? box.lower[k] : r < 0.4 ? box.upper[k] : box.lower[k] + u(rng) * (box.upper[k] - box.lower[k]);
      omega[k] = (u(rng) - 0.5) * (i % 2 == 0 ? 10.0 : 1e5);
    }
    const double dt = 1e-3 * (0.5 + u(rng));
    Eigen::Vector3d rate, next;
    fc::computeProjectedRate(phihat, omega, box, rate);
    EXPECT_EQ(rate, fc::computeProjectedRate(phihat, omega, box)) << i;
    const Eigen::VectorXd expected = fc::stepProjectedEuler(phihat, omega, box, dt);
    // The expression the returning form was before the in-place one existed.
    Eigen::VectorXd literal = phihat + dt * fc::computeProjectedRate(phihat, omega, box);
    literal = literal.cwiseMax(box.lower).cwiseMin(box.upper);
    EXPECT_EQ(expected, literal) << i;
    fc::stepProjectedEuler(phihat, omega, box, dt, next);
    EXPECT_EQ(Eigen::VectorXd(next), expected) << i;
    Eigen::Vector3d in_place = phihat;
    fc::stepProjectedEuler(in_place, omega, box, dt, in_place);
    EXPECT_EQ(in_place, next) << i;
  }
  Eigen::Vector2d wrong;
  EXPECT_THROW(fc::stepProjectedEuler(Eigen::Vector3d(1100, 80, 50), Eigen::Vector3d::Zero(), box, 1e-3, wrong),
               std::invalid_argument);
}
