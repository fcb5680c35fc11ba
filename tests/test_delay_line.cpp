// Delay line x(t - h) with an initial function on [-h, 0): hand-computed values.
#include "control/model/delay_line.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace fbsim::control {
namespace {

Eigen::VectorXd vec(double a, double b) {
  Eigen::VectorXd v(2);
  v << a, b;
  return v;
}

// phi(s) = [100 s, 7]: distinguishable from every stored sample.
DelayLine::InitialFunction phiLinear() {
  return [](double s) { return vec(100.0 * s, 7.0); };
}

TEST(DelayLine, WholeStepsReturnStoredSamplesExactly) {
  // h / dt = 0.3 / 0.1 = 2.9999999999999996 in doubles: recognised as 3 whole steps.
  DelayLine line(2, 0.1, 0.3, phiLinear());
  EXPECT_TRUE(line.isWholeSteps());
  EXPECT_EQ(line.delaySteps(), 3);
  for (int k = 0; k < 50; ++k) {
    line.push(vec(k + 0.25, -2.0 * k));
    const Eigen::VectorXd y = line.delayed();
    if (k < 3) {
      // t_k - h = (k - 3) * 0.1 < 0: the initial function, evaluated at (k - 3) dt.
      EXPECT_DOUBLE_EQ(y(0), 100.0 * ((k - 3) * 0.1)) << k;
      EXPECT_EQ(y(1), 7.0);
    } else {
      EXPECT_EQ(y(0), (k - 3) + 0.25) << k;  // bit for bit: the stored sample
      EXPECT_EQ(y(1), -2.0 * (k - 3));
    }
  }
}

TEST(DelayLine, ZeroDelayReturnsTheLatestSample) {
  DelayLine line(2, 1e-3, 0.0, phiLinear());
  line.push(vec(1.0, 2.0));
  EXPECT_EQ(line.delayed(), vec(1.0, 2.0));
  line.push(vec(3.0, 4.0));
  EXPECT_EQ(line.delayed(), vec(3.0, 4.0));
}

TEST(DelayLine, FractionalDelayInterpolatesLinearly) {
  // dt = 0.1, h = 0.25, samples x_k = [k^2, 1 - k].
  DelayLine line(2, 0.1, 0.25, phiLinear());
  EXPECT_FALSE(line.isWholeSteps());
  const double tol = 1e-12;  // a few roundings of O(10) values
  for (int k = 0; k <= 5; ++k) {
    line.push(vec(k * k, 1.0 - k));
    const Eigen::VectorXd y = line.delayed();
    switch (k) {
      case 0:  // s = -0.25: phi(-0.25) = [-25, 7]
        EXPECT_NEAR(y(0), -25.0, tol);
        break;
      case 2:  // s = -0.05: phi = [-5, 7]
        EXPECT_NEAR(y(0), -5.0, tol);
        EXPECT_EQ(y(1), 7.0);
        break;
      case 3:  // s = 0.05: halfway between x_0 = [0, 1] and x_1 = [1, 0]
        EXPECT_NEAR(y(0), 0.5, tol);
        EXPECT_NEAR(y(1), 0.5, tol);
        break;
      case 5:  // s = 0.25: halfway between x_2 = [4, -1] and x_3 = [9, -2]
        EXPECT_NEAR(y(0), 6.5, tol);
        EXPECT_NEAR(y(1), -1.5, tol);
        break;
      default:
        break;
    }
  }
}

TEST(DelayLine, DelayShorterThanOneStep) {
  // dt = 0.1, h = 0.04: at t_1 = 0.1, s = 0.06 = 0.6 of the way from x_0 to x_1.
  DelayLine line(2, 0.1, 0.04, phiLinear());
  line.push(vec(10.0, 0.0));
  EXPECT_NEAR(line.delayed()(0), -4.0, 1e-12);  // s = -0.04: phi
  line.push(vec(20.0, 5.0));
  EXPECT_NEAR(line.delayed()(0), 0.4 * 10.0 + 0.6 * 20.0, 1e-12);
  EXPECT_NEAR(line.delayed()(1), 0.6 * 5.0, 1e-12);
}

TEST(DelayLine, LongRunKeepsExactSamplesThroughTheRingBuffer) {
  // h = 2.5 s at dt = 1 ms: the paper's longest delay, 2500 steps.
  DelayLine line = DelayLine::withConstantHistory(vec(0.0, 0.0), 1e-3, 2.5);
  EXPECT_TRUE(line.isWholeSteps());
  EXPECT_EQ(line.delaySteps(), 2500);
  for (int k = 0; k < 10000; ++k) {
    line.push(vec(k, 0.5 * k));
    const Eigen::VectorXd y = line.delayed();
    const double expected = k >= 2500 ? static_cast<double>(k - 2500) : 0.0;
    ASSERT_EQ(y(0), expected) << k;
    ASSERT_EQ(y(1), 0.5 * expected) << k;
  }
  line.reset();
  EXPECT_EQ(line.samplesPushed(), 0);
  line.push(vec(9.0, 9.0));
  EXPECT_EQ(line.delayed(), vec(0.0, 0.0));  // back on the initial function
}

TEST(DelayLine, RejectsBadInput) {
  EXPECT_THROW(DelayLine(0, 0.1, 0.1, phiLinear()), std::invalid_argument);
  EXPECT_THROW(DelayLine(2, 0.0, 0.1, phiLinear()), std::invalid_argument);
  EXPECT_THROW(DelayLine(2, 0.1, -0.1, phiLinear()), std::invalid_argument);
  EXPECT_THROW(DelayLine(2, 0.1, 0.1, DelayLine::InitialFunction{}), std::invalid_argument);
  EXPECT_THROW(DelayLine(3, 0.1, 0.1, phiLinear()), std::invalid_argument);  // phi has size 2
  DelayLine line(2, 0.1, 0.2, phiLinear());
  EXPECT_THROW(line.delayed(), std::logic_error);  // nothing pushed
  Eigen::VectorXd wrong(3);
  EXPECT_THROW(line.push(wrong), std::invalid_argument);
  line.push(vec(1.0, 1.0));
  Eigen::VectorXd out(3);
  EXPECT_THROW(line.delayed(out), std::invalid_argument);
}

}  // namespace
}  // namespace fbsim::control
