// FrameClock: frames at a fixed rate of simulated time, whatever the physics step.

#include "engine/render/frame_clock.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace fbsim::engine {
namespace {

TEST(FrameClock, TakesOneFramePerPeriodWithSmallSteps) {
  FrameClock clock(10.0);
  const double dt = 1e-3;
  std::vector<double> taken;
  double t = 0.0;
  for (int n = 0; n <= 1000; ++n) {  // t = 0 .. 1 s, accumulated as a simulator does
    const int due = clock.framesDue(t);
    ASSERT_LE(due, 1);
    if (due == 1) taken.push_back(t);
    t += dt;
  }
  // Frame instants 0, 0.1, ..., 1.0: eleven, by hand (floor(1 s * 10 / s) + 1).
  ASSERT_EQ(taken.size(), 11U);
  for (std::size_t k = 0; k < taken.size(); ++k) {
    // Each frame is taken at the first step at or after its instant: within one dt
    // (or a hair before, for the rounding of the accumulated t).
    EXPECT_GE(taken[k], 0.1 * static_cast<double>(k) - 1e-9) << k;
    EXPECT_LT(taken[k], 0.1 * static_cast<double>(k) + dt) << k;
  }
}

TEST(FrameClock, StepsThatLandOnFrameInstantsTakeThemDespiteRounding) {
  // fps 30 and dt = 1/120: every 4th step is a frame instant, but n * dt in floating
  // point lands a few ulps below k / 30 for some n. All 301 frames of 10 s must come
  // exactly at the 4th steps.
  FrameClock clock(30.0);
  const double dt = 1.0 / 120.0;
  double t = 0.0;
  int frames = 0;
  for (int n = 0; n <= 1200; ++n) {
    const int due = clock.framesDue(t);
    EXPECT_EQ(due, n % 4 == 0 ? 1 : 0) << "step " << n << " t " << t;
    frames += due;
    t += dt;
  }
  EXPECT_EQ(frames, 301);
}

TEST(FrameClock, LongStepsReportEveryFrameInstantPassed) {
  FrameClock clock(10.0);
  EXPECT_EQ(clock.framesDue(0.0), 1);   // frame 0
  EXPECT_EQ(clock.framesDue(0.25), 2);  // frames 1 (0.1 s) and 2 (0.2 s)
  EXPECT_EQ(clock.framesDue(0.25), 0);  // nothing new at the same time
  EXPECT_EQ(clock.framesDue(0.30), 1);  // frame 3
  EXPECT_EQ(clock.nextIndex(), 4);
  EXPECT_DOUBLE_EQ(clock.timeOf(4), 0.4);
}

TEST(FrameClock, StartTimeShiftsTheInstants) {
  FrameClock clock(2.0, 1.0);  // frames at 1.0, 1.5, 2.0 s
  EXPECT_EQ(clock.framesDue(0.5), 0);
  EXPECT_EQ(clock.framesDue(1.0), 1);
  EXPECT_EQ(clock.framesDue(1.4), 0);
  EXPECT_EQ(clock.framesDue(2.0), 2);
}

TEST(FrameClock, BadInputThrows) {
  EXPECT_THROW(FrameClock{0.0}, std::invalid_argument);
  EXPECT_THROW(FrameClock{-5.0}, std::invalid_argument);
  EXPECT_THROW(FrameClock{std::nan("")}, std::invalid_argument);
  EXPECT_THROW(FrameClock{INFINITY}, std::invalid_argument);
  FrameClock clock(10.0);
  (void)clock.framesDue(1.0);
  EXPECT_THROW((void)clock.framesDue(0.5), std::invalid_argument);  // time went back
  EXPECT_THROW((void)clock.framesDue(std::nan("")), std::invalid_argument);
}

}  // namespace
}  // namespace fbsim::engine
