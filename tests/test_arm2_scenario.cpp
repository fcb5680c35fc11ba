// Short-horizon reproduction of Ren, Sun & Fu (2014), section 5, against the Bullet arm
// (scenarios/arm2_delay): the arm converges to q0 in all three runs, the larger delay settles
// more slowly, thetahat converges, the measured dissipation inequality (4.11) holds in its
// integrated ("weak") form; and what does not reproduce: the sharp form fails before the
// disturbance acts, by a term of Q that u cannot reach (not a discretisation effect).
#include "engine/errors.hpp"
#include "scenarios/arm2_delay/arm2_delay_config.hpp"
#include "scenarios/arm2_delay/arm2_delay_run.hpp"
#include "scenarios/common/output.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace fbsim::scenario::arm2 {
namespace {

using fbsim::testing::readFile;
using fbsim::testing::TempDir;

struct Runs {
  std::vector<Arm2CaseResult> results;
  const Arm2CaseResult& byName(const Arm2DelayConfig& cfg, const std::string& name) const {
    for (std::size_t i = 0; i < cfg.cases.size(); ++i)
      if (cfg.cases[i].name == name) return results[i];
    throw std::runtime_error("no case " + name);
  }
};

Runs runAll(const Arm2DelayConfig& cfg) {
  Runs r;
  for (const auto& c : cfg.cases) r.results.push_back(runArm2Case(cfg, c, {}, false));
  return r;
}

// 12 s: the slowest run (h = 2.5 s) settles near 7 s; shorter than the default 20 s to keep
// the test quick (3 x 12000 steps per law).
Arm2DelayConfig shortConfig(control::Arm2L2Law law) {
  Arm2DelayConfig cfg;
  cfg.t_end = 12.0;
  cfg.controller.law = law;
  return cfg;
}

void expectPaperClaims(const Arm2DelayConfig& cfg, const Runs& runs) {
  for (std::size_t i = 0; i < cfg.cases.size(); ++i) {
    const Arm2CaseResult& r = runs.results[i];
    const std::string& name = cfg.cases[i].name;
    // q -> q0: settled inside the 0.01 rad band and still there at t_end.
    EXPECT_TRUE(std::isfinite(r.settling_time)) << name;
    EXPECT_LT(r.error_inf.back(), cfg.metrics.settling_band) << name;
    // thetahat converges: it stops moving (changes < 1e-3 kg over the last second).
    EXPECT_TRUE(r.summary["thetahat_kg"]["converged"].get<bool>()) << name;
    // (4.11) integrated: int |z|^2 <= gamma^2 int |w|^2 + 2 V(0) at every sample.
    EXPECT_LE(r.max_weak_residual, 0.0) << name;
    EXPECT_LT(r.summary["l2_gain"]["ratio_sqrt_int_z2_over_int_w2"].get<double>(), cfg.controller.gamma) << name;
  }
  // The larger delay settles more slowly (same initial state X0^2).
  EXPECT_GT(runs.byName(cfg, "h2.5_X02").settling_time, runs.byName(cfg, "h0.5_X02").settling_time);
}

TEST(Arm2Scenario, FullLawReproducesSectionFive) {
  const Arm2DelayConfig cfg = shortConfig(control::Arm2L2Law::Full);
  const Runs runs = runAll(cfg);
  expectPaperClaims(cfg, runs);
  const Json claims = evaluateArm2Claims(cfg, cfg.cases, runs.results)["claims"];
  EXPECT_TRUE(claims["q_converges_to_q0"]["holds"].get<bool>());
  EXPECT_TRUE(claims["larger_delay_settles_more_slowly"]["holds"].get<bool>());
  EXPECT_TRUE(claims["dissipation_inequality_4_11"]["weak_holds"].get<bool>());
}

TEST(Arm2Scenario, PrintedLawWithoutUAlsoConverges) {
  // (5.10) as printed (no u): the pre-feedback alone, K_D1 = 2 K_D.
  const Arm2DelayConfig cfg = shortConfig(control::Arm2L2Law::PreFeedback);
  expectPaperClaims(cfg, runAll(cfg));
}

TEST(Arm2Scenario, EstimateDoesNotConvergeToThePayload) {
  // Not a paper claim but a measured fact the summary reports: the estimate settles away
  // from m_p = 0.5 kg because (5.6) integrates the tip's height change (Phi = g grad y_tip)
  // and Phi(q0) ~ 0 at the upright target. From X0^2 the tip rises by
  // y(q0) - y(X0^2) = (1 + 0.8) - (sin 2 + 0.8 sin 2.5) = 0.41 m, and the undelayed half of
  // (5.6) alone moves thetahat by -(g / (2 Gamma0)) 0.41 = -0.20 kg: a negative estimate.
  Arm2DelayConfig cfg = shortConfig(control::Arm2L2Law::Full);
  cfg.cases = {cfg.cases[1]};
  const Arm2CaseResult r = runArm2Case(cfg, cfg.cases[0], {}, false);
  const double thetahat = r.thetahat.back();
  EXPECT_LT(thetahat, 0.0);
  EXPECT_GT(std::abs(thetahat - cfg.plant.payload_mass), 0.5);
}

double sharpResidualBeforeDisturbance(Arm2DelayConfig cfg) {
  cfg.t_end = cfg.disturbance.t_on;  // only the part of the run before w acts
  cfg.cases = {cfg.cases[0]};        // h = 0.5 s from X0^1 = q0, thetahat(0) = 0 != m_p
  return runArm2Case(cfg, cfg.cases[0], {}, false).max_sharp_residual;
}

TEST(Arm2Scenario, SharpDissipationFailsThroughTheUnreachedBlockOfQ) {
  // Before the disturbance (w = 0) the sharp form says V(t) + int x'(R - ...)x + 1/2 int |z|^2
  // cannot grow. It does: the arm drifts under the unestimated payload's gravity
  // (Phi(q0) m_p != 0 at q1 = 1.57 != pi/2), and the history term of V picks up
  // 1/2 x_q' Q_q x_q, which u of (4.7) cannot cancel (gc^+ keeps only the momentum rows).
  Arm2DelayConfig cfg;
  const double base = sharpResidualBeforeDisturbance(cfg);
  EXPECT_GT(base, 0.0);
  // Not discretisation: halving dt changes it by < 1%.
  Arm2DelayConfig fine = cfg;
  fine.dt = 5e-4;
  EXPECT_NEAR(sharpResidualBeforeDisturbance(fine), base, 0.01 * base);
  // It grows with the q-block of Q (x100 in Q_q: more than x10 in the residual).
  Arm2DelayConfig big = cfg;
  big.controller.Q(0, 0) = big.controller.Q(1, 1) = 100.0;
  EXPECT_GT(sharpResidualBeforeDisturbance(big), 10.0 * base);
}

TEST(Arm2Scenario, TwoRunsWriteIdenticalBytes) {
  Arm2DelayConfig cfg;
  cfg.t_end = 1.2;
  const std::filesystem::path root =
      std::filesystem::temp_directory_path() / ("fbsim_test_arm2_scenario_" + std::to_string(::getpid()));
  std::filesystem::remove_all(root);
  for (const char* run : {"a", "b"}) runArm2Case(cfg, cfg.cases[2], root / run, false);
  for (const char* file : {"data.csv", "summary.json"}) {
    const std::string a = readFile(root / "a" / file), b = readFile(root / "b" / file);
    EXPECT_FALSE(a.empty()) << file;
    EXPECT_EQ(a, b) << file;
  }
  // data.csv: header + one row per csv_every steps, t = 0 .. t_end.
  std::istringstream csv(readFile(root / "a" / "data.csv"));
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 1 + 1200 / cfg.output.csv_every + 1);
  std::filesystem::remove_all(root);
}

TEST(Arm2Scenario, DivergingRunStopsWithAClearErrorAndWritesNothing) {
  // Delayed damping six times the undelayed one without u: the loop oscillates and grows.
  Arm2DelayConfig cfg;
  cfg.controller.law = control::Arm2L2Law::PreFeedback;
  cfg.controller.k_d = Eigen::Vector2d(60.0, 30.0);
  cfg.controller.k_d1 = Eigen::Vector2d(1.0, 1.0);
  cfg.controller.gamma = 8.0;
  cfg.t_end = 5.0;
  const std::filesystem::path dest =
      std::filesystem::temp_directory_path() / ("fbsim_test_arm2_diverging_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dest);
  try {
    StagedDirectory staged(dest);  // as the binary does
    runArm2Case(cfg, cfg.cases[1], staged.path() / cfg.cases[1].name, false);
    staged.commit();
    FAIL() << "diverging run finished";
  } catch (const engine::SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("diverged at t = "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("h0.5_X02"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dest));
  EXPECT_FALSE(std::filesystem::exists(dest.string() + ".partial"));
}

TEST(Arm2Scenario, BadConfigValuesNameTheKey) {
  auto expectConfigError = [](const Arm2DelayConfig& cfg, const std::string& needle) {
    try {
      validateArm2DelayConfig(cfg);
      ADD_FAILURE() << "accepted; expected an error naming " << needle;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  const Arm2DelayConfig defaults;  // named: GCC 12 sees a temporary's std::string as maybe uninitialized
  Arm2DelayConfig cfg;
  cfg.controller.gamma = 3.0;  // 9 < max(k_d) = 10
  expectConfigError(cfg, "gamma^2 > max(k_d1, k_d2)");
  cfg = defaults;
  cfg.plant.payload_mass = 0.0;
  expectConfigError(cfg, "plant.payload_mass");
  cfg = defaults;
  cfg.cases[1].name = "h0.5_X01";  // duplicate
  expectConfigError(cfg, "repeats");
  cfg = defaults;
  cfg.cases[0].delay = -1.0;
  expectConfigError(cfg, "cases[0].delay");
  // The law and the gradient mode are enums, read by name: another name is refused, naming the key.
  for (const char* key : {"law", "gradient_theta"}) {
    Json bad = toConfigJson(defaults);
    bad["controller"][key] = "ful";
    Arm2DelayConfig read = defaults;
    const std::string msg = fbsim::testing::thrownMessage<ConfigError>([&] { readConfig(bad, read, "config"); });
    EXPECT_NE(msg.find(std::string("'controller.") + key + "'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("(got \"ful\")"), std::string::npos) << msg;
  }
  cfg = defaults;
  cfg.t_end = 1.0005;  // not a whole number of 1 ms steps
  expectConfigError(cfg, "t_end");
  // An unknown key inside a case (arrays are not merged key by key, so the reader checks).
  Json j = Json(defaults);
  j["cases"][0]["dleay"] = 1.0;
  Arm2DelayConfig read = defaults;
  EXPECT_THROW(readConfig(j, read, "config"), ConfigError);
}


// ---- numeric inputs, memory, the URDF, determinism (docs/reliability.md) -------------------

std::string refusal(const Arm2DelayConfig& cfg) {
  return fbsim::testing::thrownMessage<ConfigError>([&] { validateArm2DelayConfig(cfg); }, "(accepted)");
}

TEST(Arm2Scenario, EveryNumberIsCheckedForRangeAndFinitenessNamingItsKey) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    std::string key;  // must appear in the message, quoted
    std::function<void(Arm2DelayConfig&)> spoil;
  };
  std::vector<Case> cases{
      {"t_end", [](Arm2DelayConfig& c) { c.t_end = 0.0; }},
      {"t_end", [](Arm2DelayConfig& c) { c.t_end = -1.0; }},
      {"t_end", [](Arm2DelayConfig& c) { c.t_end = -0.0; }},
      {"t_end", [=](Arm2DelayConfig& c) { c.t_end = nan; }},
      {"t_end", [=](Arm2DelayConfig& c) { c.t_end = inf; }},
      {"t_end", [](Arm2DelayConfig& c) { c.t_end = 2e5; }},
      {"dt", [](Arm2DelayConfig& c) { c.dt = 0.0; }},
      {"dt", [](Arm2DelayConfig& c) { c.dt = -1e-3; }},
      {"dt", [=](Arm2DelayConfig& c) { c.dt = nan; }},
      {"dt", [](Arm2DelayConfig& c) { c.dt = 0.02; }},
      {"arm.m1", [](Arm2DelayConfig& c) { c.arm.m1 = 0.0; }},
      {"arm.m2", [=](Arm2DelayConfig& c) { c.arm.m2 = nan; }},
      {"arm.l1", [](Arm2DelayConfig& c) { c.arm.l1 = -1.0; }},
      {"arm.l2", [=](Arm2DelayConfig& c) { c.arm.l2 = inf; }},
      {"arm.lc1", [=](Arm2DelayConfig& c) { c.arm.lc1 = nan; }},
      {"arm.lc2", [](Arm2DelayConfig& c) { c.arm.lc2 = 0.0; }},
      {"arm.I1", [=](Arm2DelayConfig& c) { c.arm.I1 = nan; }},
      {"arm.I2", [](Arm2DelayConfig& c) { c.arm.I2 = -0.0; }},
      {"arm.g", [=](Arm2DelayConfig& c) { c.arm.g = nan; }},
      {"plant.payload_mass", [=](Arm2DelayConfig& c) { c.plant.payload_mass = nan; }},
      {"plant.payload_mass", [=](Arm2DelayConfig& c) { c.plant.payload_mass = inf; }},
      {"plant.effort_limit", [](Arm2DelayConfig& c) { c.plant.effort_limit = -1.0; }},
      {"plant.effort_limit", [=](Arm2DelayConfig& c) { c.plant.effort_limit = nan; }},
      {"plant.urdf", [](Arm2DelayConfig& c) { c.plant.urdf.clear(); }},
      {"controller.q0[1]", [=](Arm2DelayConfig& c) { c.controller.q0[1] = nan; }},
      {"controller.lambda[0]", [](Arm2DelayConfig& c) { c.controller.lambda[0] = 0.0; }},
      {"controller.k_d[1]", [](Arm2DelayConfig& c) { c.controller.k_d[1] = -5.0; }},
      {"controller.k_d1[0]", [=](Arm2DelayConfig& c) { c.controller.k_d1[0] = nan; }},
      {"controller.gamma0", [](Arm2DelayConfig& c) { c.controller.gamma0 = 0.0; }},
      {"controller.Q[2][3]", [=](Arm2DelayConfig& c) { c.controller.Q(2, 3) = nan; }},
      {"controller.h[1][0]", [=](Arm2DelayConfig& c) { c.controller.h(1, 0) = inf; }},
      {"controller.gamma", [=](Arm2DelayConfig& c) { c.controller.gamma = nan; }},
      {"controller.thetahat_initial", [=](Arm2DelayConfig& c) { c.controller.thetahat_initial = inf; }},
      {"disturbance.amplitude[0]", [=](Arm2DelayConfig& c) { c.disturbance.amplitude[0] = nan; }},
      {"disturbance.t_on", [](Arm2DelayConfig& c) { c.disturbance.t_on = -1.0; }},
      {"disturbance.t_on", [=](Arm2DelayConfig& c) { c.disturbance.t_on = nan; }},
      {"disturbance.t_off", [](Arm2DelayConfig& c) { c.disturbance.t_off = 0.5; }},  // before t_on
      {"disturbance.t_off", [=](Arm2DelayConfig& c) { c.disturbance.t_off = inf; }},
      {"metrics.settling_band", [](Arm2DelayConfig& c) { c.metrics.settling_band = 0.0; }},
      {"metrics.divergence_bound", [=](Arm2DelayConfig& c) { c.metrics.divergence_bound = nan; }},
      {"metrics.thetahat_window", [](Arm2DelayConfig& c) { c.metrics.thetahat_window = -1.0; }},
      {"metrics.thetahat_tolerance", [=](Arm2DelayConfig& c) { c.metrics.thetahat_tolerance = inf; }},
      {"output.csv_every", [](Arm2DelayConfig& c) { c.output.csv_every = 0; }},
      {"cases[1].delay", [=](Arm2DelayConfig& c) { c.cases[1].delay = nan; }},
      {"cases[1].delay", [=](Arm2DelayConfig& c) { c.cases[1].delay = inf; }},
      {"cases[2].delay", [](Arm2DelayConfig& c) { c.cases[2].delay = -0.5; }},
      {"cases[0].x0[2]", [=](Arm2DelayConfig& c) { c.cases[0].x0[2] = nan; }},
  };
  for (const Case& c : cases) {
    Arm2DelayConfig cfg;
    c.spoil(cfg);
    const std::string msg = refusal(cfg);
    EXPECT_NE(msg.find("'" + c.key + "'"), std::string::npos) << c.key << ": " << msg;
  }
  const Arm2DelayConfig defaults;
  EXPECT_EQ(refusal(defaults), "(accepted)");
}

TEST(Arm2Scenario, MemoryOfTheRunIsEstimatedAndBounded) {
  // Defaults: 3 cases x 20001 samples x 24 bytes + the 2.5 s delay's lines (2502 x 32 bytes).
  const Arm2DelayConfig defaults;
  const Arm2MemoryEstimate m = estimateArm2Memory(defaults);
  EXPECT_EQ(m.series_bytes, 3.0 * 20001.0 * 24.0);
  EXPECT_EQ(m.delay_bytes, 2502.0 * 32.0);
  EXPECT_EQ(m.longest_delay_case, 2u);
  EXPECT_LT(m.total(), 2e6);
  // The inputs: t_end = 1e5 s (6.7 GiB of series), dt = 1e-9 s, h = 1e308 s.
  Arm2DelayConfig cfg;
  cfg.t_end = 1e5;
  std::string msg = refusal(cfg);
  EXPECT_NE(msg.find("'t_end' = 100000 s with 'dt' = 0.001 s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("about 6.71 GiB"), std::string::npos) << msg;
  EXPECT_NE(msg.find("limit of 2 GiB"), std::string::npos) << msg;
  cfg.cases = {cfg.cases[0]};  // one case: 2.2 GiB, still refused; --case is not enough here
  EXPECT_NE(refusal(cfg).find("about 2.24 GiB"), std::string::npos) << refusal(cfg);
  cfg.t_end = 8e4;  // 1.79 GiB: accepted
  EXPECT_EQ(refusal(cfg), "(accepted)");
  cfg = defaults;
  cfg.dt = 1e-9;
  cfg.t_end = 1e-6;
  msg = refusal(cfg);  // the 2.5 s delay needs 2.5e9 samples of delay line
  EXPECT_NE(msg.find("'cases[2].delay' = 2.5 s with 'dt' = 1e-09 s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("74.5 GiB"), std::string::npos) << msg;
  cfg = defaults;
  cfg.cases[1].delay = 1e308;
  msg = refusal(cfg);
  EXPECT_NE(msg.find("'cases[1].delay' = 1e+308 s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("inf bytes"), std::string::npos) << msg;
  // ... and runArm2Case refuses before allocating anything.
  EXPECT_THROW(runArm2Case(cfg, cfg.cases[1], {}, false), ConfigError);
}

TEST(Arm2Scenario, FarDisturbanceAndWindowTimesDoNotOverflow) {
  // t_off and the thetahat window far beyond the horizon: "until the end" and "the whole run"
  // (they were converted to int64 steps, which overflowed).
  Arm2DelayConfig cfg;
  cfg.t_end = 0.2;
  cfg.disturbance.t_on = 0.1;
  cfg.disturbance.t_off = 1e300;
  cfg.metrics.thetahat_window = 1e300;
  EXPECT_EQ(disturbanceAtStep(cfg, 99), Eigen::Vector2d::Zero());
  EXPECT_EQ(disturbanceAtStep(cfg, 100), Eigen::Vector2d(8.0, 6.0));
  EXPECT_EQ(disturbanceAtStep(cfg, std::int64_t{1} << 52), Eigen::Vector2d(8.0, 6.0));
  cfg.cases = {cfg.cases[0]};
  const Arm2CaseResult r = runArm2Case(cfg, cfg.cases[0], {}, false);
  const double change = std::abs(r.thetahat.back() - r.thetahat.front());  // the window is the whole run
  EXPECT_NEAR(r.summary["thetahat_kg"]["change_over_last_window"].get<double>(), change, 1e-11 * change);
  EXPECT_GT(change, 0.0);
  EXPECT_GT(r.summary["l2_gain"]["int_w2"].get<double>(), 0.0);  // on from 0.1 s to the end
}

// The arm2 URDF with one change, written to a file the scenario is given (plant.urdf).
std::filesystem::path writeArm2Variant(const std::filesystem::path& dir, const std::string& name,
                                       const std::string& from, const std::string& to) {
  return fbsim::testing::writeVariant(std::filesystem::path(FBSIM_ASSETS_DIR) / "arm2" / "arm2.urdf", dir, name, from,
                                      to);
}

TEST(Arm2Scenario, RefusesAUrdfThatIsNotTheTwoRevoluteJointArm) {
  TempDir dir;
  struct Variant {
    std::string name, from, to, needle;
  };
  const std::string joint2 = "<joint name=\"joint2\" type=\"revolute\">";
  const std::vector<Variant> variants{
      {"prismatic_joint2", joint2, "<joint name=\"joint2\" type=\"prismatic\">",
       "joint 'joint2' must be revolute about -y"},
      {"vertical_axis_joint1", "<axis xyz=\"0 -1 0\"/>", "<axis xyz=\"0 0 1\"/>",
       "joint 'joint1' must be revolute about -y"},
      {"third_movable_joint", "<joint name=\"payload_joint\" type=\"fixed\">",
       "<joint name=\"payload_joint\" type=\"revolute\"><axis xyz=\"0 -1 0\"/>"
       "<limit lower=\"-1\" upper=\"1\" effort=\"0\" velocity=\"0\"/>",
       "joint 'payload_joint' must be fixed"},
      {"joint1_fixed", "<joint name=\"joint1\" type=\"revolute\">", "<joint name=\"joint1\" type=\"fixed\">",
       "joint 'joint1' must be revolute"},
  };
  for (const Variant& v : variants) {
    Arm2DelayConfig cfg;
    cfg.t_end = 0.01;
    cfg.plant.urdf = writeArm2Variant(dir.path(), v.name, v.from, v.to).string();
    try {
      (void)runArm2Case(cfg, cfg.cases[0], {}, false);
      ADD_FAILURE() << v.name << ": accepted";
    } catch (const engine::ModelError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(v.name + ".urdf"), std::string::npos) << msg;  // the file
      EXPECT_NE(msg.find(v.needle), std::string::npos) << msg;          // the joint and the problem
    }
  }
}

// The whole scenario as the binary writes it (every case, the top-level summary.json and
// config.json), twice: the same bytes in every file (arm2_delay writes no timing.json; its
// speed goes to stdout only).
TEST(Arm2Scenario, WholeScenarioWritesIdenticalBytes) {
  TempDir dir;
  Arm2DelayConfig cfg;
  cfg.t_end = 1.2;  // past the disturbance's start at 1 s
  for (const char* run : {"a", "b"}) {
    const std::filesystem::path out = dir.path() / run;
    std::vector<Arm2CaseResult> results;
    for (const auto& c : cfg.cases) results.push_back(runArm2Case(cfg, c, out / c.name, false));
    writeJson(out / "summary.json", evaluateArm2Claims(cfg, cfg.cases, results));
    writeJson(out / "config.json", Json(cfg));
  }
  std::size_t compared = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir.path() / "a")) {
    if (!entry.is_regular_file()) continue;
    const auto rel = std::filesystem::relative(entry.path(), dir.path() / "a");
    EXPECT_EQ(readFile(entry.path()), readFile(dir.path() / "b" / rel)) << rel;
    ++compared;
  }
  EXPECT_EQ(compared, 2u + 2u * cfg.cases.size());
}

}  // namespace
}  // namespace fbsim::scenario::arm2
