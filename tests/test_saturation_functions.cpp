// Tests of control/saturation_functions: definitions (4)-(8) of paper 002.
// Expected values are hand computations: tanh(ln 2) = (4 - 1)/(4 + 1) = 0.6 exactly,
// ln cosh(ln 2) = ln((2 + 1/2)/2) = ln 1.25, roots of perfect powers, closed-form or series
// integrals. Tolerances are stated where they are not exact-to-rounding.

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "control/saturation_functions.hpp"

namespace fc = fbsim::control;

namespace {
// A few ulps of the value: for results of one or two libm calls (pow, tanh, log1p), each
// correctly rounded to <= 1 ulp in glibc, composed with at most two more roundings.
constexpr double kUlps = 8.0 * std::numeric_limits<double>::epsilon();
const double kLn2 = std::numbers::ln2;
}  // namespace

TEST(Sgn, ZeroIsZeroAndSignsOtherwise) {
  EXPECT_EQ(fc::sgn(0.0), 0.0);
  EXPECT_EQ(fc::sgn(-0.0), 0.0);
  EXPECT_EQ(fc::sgn(2.5), 1.0);
  EXPECT_EQ(fc::sgn(-1e-300), -1.0);
}

TEST(SigPow, HandValues) {
  // |8|^(1/3) = 2, sign kept.
  EXPECT_NEAR(fc::sigPow(8.0, 1.0 / 3.0), 2.0, 2.0 * kUlps);
  EXPECT_NEAR(fc::sigPow(-8.0, 1.0 / 3.0), -2.0, 2.0 * kUlps);
  // 0.25^0.5 = 0.5.
  EXPECT_DOUBLE_EQ(fc::sigPow(-0.25, 0.5), -0.5);
  EXPECT_DOUBLE_EQ(fc::sigPow(4.0, 0.5), 2.0);
  // 32^0.6 = 2^3 = 8 (alpha of Table 1).
  EXPECT_NEAR(fc::sigPow(32.0, 0.6), 8.0, 8.0 * kUlps);
  EXPECT_NEAR(fc::sigPow(-32.0, 0.6), -8.0, 8.0 * kUlps);
}

TEST(SigPow, ZeroAndAlphaEdgeCases) {
  // x = 0: 0 for every alpha >= 0, including alpha = 0 (sgn(0) = 0, not 0^0 = 1).
  EXPECT_EQ(fc::sigPow(0.0, 0.6), 0.0);
  EXPECT_EQ(fc::sigPow(0.0, 0.0), 0.0);
  EXPECT_EQ(fc::sigPow(0.0, 1.0), 0.0);
  // alpha = 1: identity.
  EXPECT_EQ(fc::sigPow(-3.7, 1.0), -3.7);
  // alpha = 0: sgn.
  EXPECT_EQ(fc::sigPow(-3.7, 0.0), -1.0);
  EXPECT_EQ(fc::sigPow(1e-9, 0.0), 1.0);
  // alpha > 1 is allowed by (7): |−3|^2 sgn = −9.
  EXPECT_DOUBLE_EQ(fc::sigPow(-3.0, 2.0), -9.0);
  // Invalid alpha.
  EXPECT_THROW(fc::sigPow(1.0, -0.1), std::invalid_argument);
  EXPECT_THROW(fc::sigPow(1.0, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
}

TEST(SigPow, FractionalPowerAmplifiesSmallErrors) {
  // The paper's argument after (22): for |x| < 1 and 0 < alpha < 1, |x|^alpha > |x|; and for
  // |x| > 1, |x|^alpha < |x|. This could be false for a wrong implementation (e.g. x^(1/alpha)).
  for (double x : {-0.9, -0.3, -1e-4, 1e-4, 0.3, 0.9}) {
    EXPECT_GT(std::abs(fc::sigPow(x, 0.6)), std::abs(x)) << x;
    EXPECT_EQ(fc::sgn(fc::sigPow(x, 0.6)), fc::sgn(x)) << x;
  }
  for (double x : {-5.0, 1.5, 10.0}) {
    EXPECT_LT(std::abs(fc::sigPow(x, 0.6)), std::abs(x)) << x;
  }
}

TEST(ComputeSig, Elementwise) {
  Eigen::VectorXd x(5);
  x << 0.0, -0.25, 4.0, -32.0, 1.0;
  const Eigen::VectorXd s = fc::computeSig(x, 0.5);
  EXPECT_EQ(s[0], 0.0);
  EXPECT_DOUBLE_EQ(s[1], -0.5);
  EXPECT_DOUBLE_EQ(s[2], 2.0);
  EXPECT_NEAR(s[3], -std::sqrt(32.0), 2.0 * kUlps * std::sqrt(32.0));
  EXPECT_EQ(s[4], 1.0);
  EXPECT_THROW(fc::computeSig(x, -1.0), std::invalid_argument);
}

TEST(ComputeTanh, HandValues) {
  Eigen::VectorXd x(4);
  x << 0.0, kLn2, -kLn2, 1000.0;
  const Eigen::VectorXd t = fc::computeTanh(x);
  EXPECT_EQ(t[0], 0.0);
  EXPECT_NEAR(t[1], 0.6, kUlps);
  EXPECT_NEAR(t[2], -0.6, kUlps);
  EXPECT_EQ(t[3], 1.0);  // saturates, no NaN
}

TEST(ComputeSech2, HandValuesAndIdentity) {
  Eigen::VectorXd x(4);
  x << 0.0, kLn2, -kLn2, 800.0;
  const Eigen::VectorXd s = fc::computeSech2(x);
  EXPECT_EQ(s[0], 1.0);
  EXPECT_NEAR(s[1], 0.64, kUlps);  // 1 - 0.6^2
  EXPECT_NEAR(s[2], 0.64, kUlps);
  EXPECT_EQ(s[3], 0.0);  // cosh overflows to inf -> 0, no NaN
  // sech^2 is d tanh/dx: central difference, h = 1e-5, error ~ h^2 |tanh'''| / 6 < 1e-10.
  const double h = 1e-5;
  for (double xi : {-2.0, -0.3, 0.7, 1.9}) {
    Eigen::VectorXd p(1), m(1), c(1);
    p << xi + h;
    m << xi - h;
    c << xi;
    const double fd = (fc::computeTanh(p)[0] - fc::computeTanh(m)[0]) / (2.0 * h);
    EXPECT_NEAR(fc::computeSech2(c)[0], fd, 1e-9) << xi;
  }
}

TEST(LnCosh, HandValuesAcrossRanges) {
  EXPECT_EQ(fc::lnCosh(0.0), 0.0);
  EXPECT_NEAR(fc::lnCosh(kLn2), std::log(1.25), kUlps);
  EXPECT_NEAR(fc::lnCosh(-kLn2), std::log(1.25), kUlps);
  // cosh(2 ln 2) = (4 + 1/4)/2 = 17/8 (branch |x| > 1).
  EXPECT_NEAR(fc::lnCosh(2.0 * kLn2), std::log(17.0 / 8.0), kUlps);
  // Large |x|: ln cosh x = |x| - ln 2 + ln(1 + e^{-2|x|}), e^{-2000} = 0 in double.
  EXPECT_DOUBLE_EQ(fc::lnCosh(1000.0), 1000.0 - kLn2);
  EXPECT_DOUBLE_EQ(fc::lnCosh(-1000.0), 1000.0 - kLn2);
  // Tiny |x|: ln cosh x = x^2/2 - x^4/12 + ..., relative 1e-14 keeps the leading term
  // exact and would fail for a formula that cancels (log(cosh(1e-8)) returns 0).
  EXPECT_NEAR(fc::lnCosh(1e-8), 0.5e-16, 1e-14 * 0.5e-16);
  // Both branches agree near the switch point |x| = 1 (continuity to rounding).
  EXPECT_NEAR(fc::lnCosh(1.0 - 1e-12), fc::lnCosh(1.0 + 1e-12), 1e-11);
  EXPECT_NEAR(fc::lnCosh(1.0), std::log(std::cosh(1.0)), kUlps);
}

TEST(IntegrateTanhSig, ClosedFormAlphaOne) {
  // alpha = 1: int_0^a tanh(k r) dr = ln cosh(k a) / k. Quadrature is accurate to ~1e-14
  // relative here (16-point Gauss x 4 panels on a smooth integrand); 1e-12 leaves margin.
  for (double k : {0.5, 2.0, 50.0}) {
    for (double a : {0.1, 1.5, -1.5}) {
      const double expected = fc::lnCosh(k * a) / k;
      EXPECT_NEAR(fc::integrateTanhSig(a, k, 1.0), expected, 1e-12 * expected) << k << " " << a;
    }
  }
}

TEST(IntegrateTanhSig, ClosedFormAlphaZero) {
  // alpha = 0: tanh(k sgn(r)) = tanh(k) on (0, a], integral tanh(k) |a|.
  EXPECT_NEAR(fc::integrateTanhSig(2.5, 1.2, 0.0), std::tanh(1.2) * 2.5, 1e-13);
  EXPECT_NEAR(fc::integrateTanhSig(-2.5, 1.2, 0.0), std::tanh(1.2) * 2.5, 1e-13);
}

TEST(IntegrateTanhSig, SeriesAlphaPointSix) {
  // tanh z = z - z^3/3 + 2 z^5/15 - 17 z^7/315 + 62 z^9/2835 - 1382 z^11/155925 + O(z^13),
  // and int_0^a (k r^alpha)^n dr = k^n a^(n alpha + 1) / (n alpha + 1). For z = k a^alpha <= 0.1
  // the neglected O(z^13) term is < 1e-15 relative, so 1e-12 is a quadrature check.
  const double alpha = 0.6;
  const double coeffs[] = {1.0, -1.0 / 3.0, 2.0 / 15.0, -17.0 / 315.0, 62.0 / 2835.0, -1382.0 / 155925.0};
  for (auto [k, a] : {std::pair{0.1, 1.0}, std::pair{0.12, 0.5}, std::pair{0.05, -0.8}}) {
    double expected = 0.0;
    for (int m = 0; m < 6; ++m) {
      const int n = 2 * m + 1;
      expected += coeffs[m] * std::pow(k, n) * std::pow(std::abs(a), n * alpha + 1.0) / (n * alpha + 1.0);
    }
    EXPECT_NEAR(fc::integrateTanhSig(a, k, alpha), expected, 1e-12 * expected) << k << " " << a;
  }
}

TEST(IntegrateTanhSig, DerivativeIsTheIntegrand) {
  // d/da int_0^a f = f(a) = tanh(k sig(a)^alpha), for a of both signs. Central difference
  // with h = 1e-6: truncation h^2 |f''|/6 < 1e-10 away from a = 0 for these k, roundoff
  // ~1e-16 |I| / h < 1e-9; tolerance 1e-8.
  const double h = 1e-6;
  for (double alpha : {0.3, 0.6, 0.9}) {
    for (double k : {1.0, 5.0, 50.0}) {
      for (double a : {-1.3, -0.2, 0.05, 0.7, 2.0}) {
        const double fd = (fc::integrateTanhSig(a + h, k, alpha) - fc::integrateTanhSig(a - h, k, alpha)) /
                          (2.0 * h);
        EXPECT_NEAR(fd, std::tanh(k * fc::sigPow(a, alpha)), 1e-8) << alpha << " " << k << " " << a;
      }
    }
  }
}

TEST(IntegrateTanhSig, ZeroAndValidation) {
  EXPECT_EQ(fc::integrateTanhSig(0.0, 3.0, 0.6), 0.0);
  EXPECT_EQ(fc::integrateTanhSig(2.0, 0.0, 0.6), 0.0);
  EXPECT_THROW(fc::integrateTanhSig(1.0, -1.0, 0.6), std::invalid_argument);
  EXPECT_THROW(fc::integrateTanhSig(1.0, 1.0, -0.6), std::invalid_argument);
  Eigen::VectorXd dx(2), k(3);
  dx << 1.0, 2.0;
  k << 1.0, 1.0, 1.0;
  EXPECT_THROW(fc::computeIntegralTanhSig(dx, k, 0.6), std::invalid_argument);
}

TEST(ComputeIntegralTanhSig, ElementwiseWithPerAxisGains) {
  Eigen::VectorXd dx(3), k(3);
  dx << 1.5, -0.4, 0.0;
  k << 2.0, 0.5, 7.0;
  const Eigen::VectorXd out = fc::computeIntegralTanhSig(dx, k, 1.0);
  EXPECT_NEAR(out[0], fc::lnCosh(3.0) / 2.0, 1e-13);
  EXPECT_NEAR(out[1], fc::lnCosh(0.2) / 0.5, 1e-13);
  EXPECT_EQ(out[2], 0.0);
}

TEST(FixedSize, TanhAndSigAreTheDynamicFormsBitForBit) {
  // The controllers' fixed-size forms (no heap temporary) against the VectorXd ones, at
  // run-time values (constants would let the compiler fold tanh with its own, correctly
  // rounded arithmetic, which is not libm's).
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  for (int i = 0; i < 200; ++i) {
    Eigen::Matrix<double, 6, 1> x;
    for (int k = 0; k < 6; ++k) x[k] = u(rng) * (k == 5 ? 10.0 : 1.0);
    if (i == 0) x[2] = 0.0;
    const double alpha = 0.5 + 0.25 * u(rng) / 4.0;
    const Eigen::Matrix<double, 6, 1> sig_fixed = fc::computeSig(x, alpha);
    EXPECT_EQ(Eigen::VectorXd(sig_fixed), fc::computeSig(Eigen::VectorXd(x), alpha)) << i;
    const Eigen::Matrix<double, 6, 1> tanh_fixed = fc::computeTanh(x);
    EXPECT_EQ(Eigen::VectorXd(tanh_fixed), fc::computeTanh(Eigen::VectorXd(x))) << i;
  }
}
