// The paper's Appendix (A1)-(A25), as printed and corrected, against the general vector form.
#include "control/model/stewart_appendix.hpp"
#include "control/model/stewart_kinematics.hpp"
#include "control/parsers/stewart_geometry_file.hpp"
#include "stewart_test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <array>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fc = fbsim::control;

namespace {

using fbsim::testing::randomPoses;
using fbsim::testing::stewartPreset;

fc::StewartGeometry lebret() { return stewartPreset("lebret36"); }

// A 3-6 geometry for other (a, b, d): only the joint points and the neutral height matter
// for kinematics.
fc::StewartGeometry lebretWith(double a, double b, double d, double h) {
  fc::StewartGeometry g;
  g.name = "lebret_test";
  g.lebret36 = fc::Lebret36Parameters{a, b, d};
  g.p_WB = fc::lebret36BaseJoints(*g.lebret36);
  g.p_PT = fc::lebret36PlatformJoints(*g.lebret36);
  g.neutral_height = h;
  return g;
}

// Random poses (randomPoses) with cond(J_L) <= 1e3, +-0.5 m and +-0.7 rad; generic (no
// angle at a special value), so that a misprinted term that vanishes only on a special set
// shows up.
constexpr fbsim::testing::RandomPoseRange kAppendixPoses{.position = 0.5, .angle = 0.7, .max_cond = 1e3};

// The equation each Appendix quantity comes from, to name it in messages.
std::string nameLeg(int i) { return "L" + std::to_string(i + 1) + " (A" + std::to_string(i + 1) + ")"; }
std::string nameJ(int i, int c) {
  std::string eq;
  const int group = i / 2;  // 0: legs 1-2, 1: legs 3-4, 2: legs 5-6
  if (c < 3) {
    eq = "partial of (A" + std::to_string(i + 1) + ")";
  } else {
    const int first[3] = {16, 19, 22};
    eq = "A" + std::to_string(first[group] + (c - 3));
  }
  return "J(" + std::to_string(i + 1) + "," + std::to_string(c + 1) + ") (" + eq + ")";
}

// Entries of the Appendix (with the given corrections) that differ from the vector form by
// more than 1e-6 at some pose. 1e-6 separates the two cases cleanly: correct entries agree
// to ~1e-15 (see CorrectedEqualsVectorForm), a misprint changes an entry by O(0.01..1) at
// generic poses.
std::set<std::string> wrongEntries(const fc::StewartAppendixCorrections& fix, std::map<std::string, double>* worst) {
  const fc::StewartGeometry g = lebret();
  std::set<std::string> wrong;
  for (const fc::StewartVector6& q : randomPoses(g, 200, 31, kAppendixPoses)) {
    fc::StewartKinematicsData d;
    fc::computeStewartLegJacobian(g, q, d);
    const fc::StewartAppendixResult r = fc::evaluateStewartAppendix(*g.lebret36, g.neutral_height, q, fix);
    for (int i = 0; i < 6; ++i) {
      const double eL = std::abs(r.L(i) - d.L(i));
      if (eL > 1e-6) wrong.insert(nameLeg(i));
      if (worst) (*worst)[nameLeg(i)] = std::max((*worst)[nameLeg(i)], eL);
      for (int c = 0; c < 6; ++c) {
        const double e = std::abs(r.J(i, c) - d.J_L_q(i, c));
        if (e > 1e-6) wrong.insert(nameJ(i, c));
        if (worst) (*worst)[nameJ(i, c)] = std::max((*worst)[nameJ(i, c)], e);
      }
    }
  }
  return wrong;
}

std::string join(const std::set<std::string>& s) {
  std::ostringstream os;
  for (const auto& x : s) os << "  " << x << "\n";
  return os.str();
}

// What the derivation in docs/stewart_kinematics.md predicts:
// (A9)'s wrong Z_T1 enters L1, L2 and all of rows 1-2 (through L1, L2 and dL/dZ_T1,
// Z_T1 - p_Z in (A17)), and the delta column of rows 3-6 through Z_T3 - Z_T1 (A21) and
// Z_T1 - Z_T2 (A24).
std::set<std::string> predictedByA9() {
  std::set<std::string> s{nameLeg(0), nameLeg(1)};
  for (int i = 0; i < 2; ++i)
    for (int c = 0; c < 6; ++c) s.insert(nameJ(i, c));
  for (int i = 2; i < 6; ++i) s.insert(nameJ(i, 5));
  return s;
}
// (A19)'s sign error: only the beta column of rows 3-4.
std::set<std::string> predictedByA19() { return {nameJ(2, 3), nameJ(3, 3)}; }

}  // namespace

TEST(StewartAppendix, CorrectedEqualsVectorForm) {
  // Same quantities by two algebraically equal routes; entries O(1): 1e-10 is the
  // requirement, the measured agreement is ~1e-15.
  const fc::StewartGeometry g = lebret();
  double worst = 0.0;
  for (const fc::StewartVector6& q : randomPoses(g, 150, 2, kAppendixPoses)) {
    fc::StewartKinematicsData d;
    fc::computeStewartLegJacobian(g, q, d);
    const fc::StewartAppendixResult r = fc::evaluateStewartAppendixCorrected(g, q);
    EXPECT_LT((r.L - d.L).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LT((r.J - d.J_L_q).cwiseAbs().maxCoeff(), 1e-10) << "q = " << q.transpose();
    for (int k = 0; k < 3; ++k) EXPECT_LT((r.p_WV.col(k) - d.p_WT.col(2 * k)).norm(), 1e-10);
    worst = std::max(worst, (r.J - d.J_L_q).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-13);  // documents the measured margin: rounding only
}

TEST(StewartAppendix, CorrectedEqualsVectorFormForOtherDimensions) {
  // The reading of b, d in (A1)-(A6) must hold for any dimensions, not only the preset's.
  for (const auto& [a, b, d, h] : std::vector<std::array<double, 4>>{{1.0, 2.0, 1.5, 1.2}, {3.0, 4.0, 0.2, 2.5}, {0.8, 1.0, 3.0, 1.0}}) {
    const fc::StewartGeometry g = lebretWith(a, b, d, h);
    for (const fc::StewartVector6& q : randomPoses(g, 40, 3, kAppendixPoses)) {
      const fc::StewartAppendixResult r = fc::evaluateStewartAppendixCorrected(g, q);
      EXPECT_LT((r.L - fc::stewartLegLengths(g, q)).cwiseAbs().maxCoeff(), 1e-10);
      EXPECT_LT((r.J - fc::stewartLegJacobian(g, q)).cwiseAbs().maxCoeff(), 1e-10) << a << " " << b << " " << d;
    }
  }
}

TEST(StewartAppendix, PrintedDisagreesExactlyWhereTheMisprintsPredict) {
  std::map<std::string, double> worst;
  fc::StewartAppendixCorrections printed;
  printed.fix_A9 = false;
  printed.fix_A19 = false;
  const std::set<std::string> wrong = wrongEntries(printed, &worst);
  std::set<std::string> expected = predictedByA9();
  for (const auto& x : predictedByA19()) expected.insert(x);
  EXPECT_EQ(wrong, expected) << "entries of the printed Appendix that differ from the vector form:\n"
                             << join(wrong) << "predicted from misprints (A9) and (A19):\n"
                             << join(expected);
  // The disagreement is large, not rounding: e.g. (A19) flips the sign of an O(0.1..1) term.
  EXPECT_GT(worst[nameJ(2, 3)], 0.05);
  EXPECT_GT(worst[nameLeg(0)], 0.01);
  // And the printed Appendix is not the vector form in any norm sense either.
  const fc::StewartGeometry g = lebret();
  fc::StewartVector6 q;
  q << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  EXPECT_GT((fc::evaluateStewartAppendixPrinted(g, q).J - fc::stewartLegJacobian(g, q)).norm(), 0.05);
}

TEST(StewartAppendix, EachMisprintAccountsForItsOwnEntries) {
  fc::StewartAppendixCorrections only_A9;  // fix A9, keep A19 as printed
  only_A9.fix_A19 = false;
  const std::set<std::string> wrong19 = wrongEntries(only_A9, nullptr);
  EXPECT_EQ(wrong19, predictedByA19()) << "with only (A9) corrected, wrong entries:\n" << join(wrong19);
  fc::StewartAppendixCorrections only_A19;  // fix A19, keep A9 as printed
  only_A19.fix_A9 = false;
  const std::set<std::string> wrong9 = wrongEntries(only_A19, nullptr);
  EXPECT_EQ(wrong9, predictedByA9()) << "with only (A19) corrected, wrong entries:\n" << join(wrong9);
  EXPECT_TRUE(wrongEntries(fc::StewartAppendixCorrections{}, nullptr).empty());
}

TEST(StewartAppendix, PrintedA9IsNotTheRotatedVertex) {
  // Z_T1 from (A9) against the vertex rotated by R = Ry Rx Rz; Z_T2 (A12), Z_T3 (A15) agree.
  const fc::StewartGeometry g = lebret();
  fc::StewartVector6 q;
  q << 0.0, 0.0, 0.0, 0.5, 0.3, 0.2;
  const fc::StewartAppendixResult pr = fc::evaluateStewartAppendixPrinted(g, q);
  const fc::StewartPoints p_WT = fc::stewartPlatformJointsWorld(g, q);
  // difference (a/sqrt3) sin(beta) sin(delta + pi/3) (sin(gamma) - cos(gamma)), by hand:
  const double a = g.lebret36->a;
  const double diff = a / std::sqrt(3.0) * std::sin(0.5) * std::sin(0.2 + std::numbers::pi / 3) * (std::sin(0.3) - std::cos(0.3));
  EXPECT_NEAR(pr.p_WV(2, 0) - p_WT(2, 0), diff, 1e-14);
  EXPECT_NEAR(pr.p_WV(2, 1), p_WT(2, 2), 1e-14);
  EXPECT_NEAR(pr.p_WV(2, 2), p_WT(2, 4), 1e-14);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(pr.p_WV(0, k), p_WT(0, 2 * k), 1e-14);  // X_Tk (A7), (A10), (A13) are right
    EXPECT_NEAR(pr.p_WV(1, k), p_WT(1, 2 * k), 1e-14);  // Y_Tk (A8), (A11), (A14) are right
  }
}

TEST(StewartAppendix, PrintedAndCorrectedAgreeWhereTheMisprintsVanish) {
  // At beta = 0 both misprinted terms carry a factor sin(beta) and vanish.
  const fc::StewartGeometry g = lebret();
  fc::StewartVector6 q;
  q << 0.2, -0.1, 0.3, 0.0, 0.4, -0.5;
  EXPECT_LT((fc::evaluateStewartAppendixPrinted(g, q).J - fc::evaluateStewartAppendixCorrected(g, q).J).cwiseAbs().maxCoeff(),
            1e-15);
}

TEST(StewartAppendix, RejectsNonAppendixGeometry) {
  const fc::StewartGeometry g = stewartPreset("mathworks");
  EXPECT_THROW((void)fc::evaluateStewartAppendixPrinted(g, fc::StewartVector6::Zero()), std::invalid_argument);
  EXPECT_THROW((void)fc::evaluateStewartAppendixCorrected(g, fc::StewartVector6::Zero()), std::invalid_argument);
  EXPECT_THROW((void)fc::evaluateStewartAppendix(fc::Lebret36Parameters{1.0, -1.0, 1.0}, 2.0, fc::StewartVector6::Zero(), {}),
               std::invalid_argument);
}
