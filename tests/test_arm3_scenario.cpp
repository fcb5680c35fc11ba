// Short-horizon version of the arm3_coupled comparison (scenarios/arm3_coupled): the three
// controllers on the same desired signal, uncertainty and disturbance in Bullet, for 3 s.
// Checks that every controller tracks, that the metrics are what the recorded errors
// give, that the verdict on the paper's claim follows from the numbers, that runs are
// deterministic and write their files, and that divergence is reported.

#include "engine/errors.hpp"
#include "scenarios/arm3_coupled/arm3_coupled_config.hpp"
#include "scenarios/arm3_coupled/arm3_coupled_run.hpp"
#include "scenarios/common/output.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iterator>
#include <limits>
#include <utility>
#include <vector>
#include <filesystem>
#include <fstream>
#include <string>

namespace fbsim::scenario {
namespace {

using control::Arm3ControllerKind;
using fbsim::testing::TempDir;

Arm3CoupledConfig shortConfig() {
  Arm3CoupledConfig c;
  c.simulation.t_end = 3.0;
  return c;
}

class Arm3Scenario : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const Arm3CoupledConfig c = shortConfig();
    runs_ = new std::vector<Arm3RunResult>();
    for (auto k : {Arm3ControllerKind::kNnacCuc, Arm3ControllerKind::kNnacNoCuc, Arm3ControllerKind::kAdaptive}) {
      runs_->push_back(runArm3Coupled(c, k, std::nullopt));
    }
  }
  static void TearDownTestSuite() {
    delete runs_;
    runs_ = nullptr;
  }
  static std::vector<Arm3RunResult>* runs_;
};
std::vector<Arm3RunResult>* Arm3Scenario::runs_ = nullptr;

TEST_F(Arm3Scenario, EveryControllerTracks) {
  // |e1(0)| = |q(0) - y_d(0)| = |q(0)| = 0.735 rad. With e2 -> 0 the inner loop decays as
  // e^{-0.55 t} (poles of s^2 + k1 s + k0), so by 3 s the error is ~0.735 e^{-1.65} ~ 0.14
  // rad at most; the outer loop brings e2 down faster still. A bound of 0.1 rad on the
  // final norm fails for any controller that does not track.
  for (const Arm3RunResult& r : *runs_) {
    EXPECT_NEAR(r.summary["tracking"]["initial_error_norm_rad"].get<double>(),
                Eigen::Vector3d(0.0675, -0.5738, 0.4536).norm(), 1e-11);
    EXPECT_LT(r.summary["tracking"]["final_error_norm_rad"].get<double>(), 0.1) << control::toString(r.kind);
    EXPECT_EQ(r.steps, 3000);
  }
}

TEST_F(Arm3Scenario, MetricsAreThoseOfTheRecordedErrors) {
  // Independent of the metrics library: Riemann sums over the 1 ms samples after 1 s
  // (trapezoid vs rectangle differ by O(dt |e| |e'|) ~ 1e-3 * 0.05 relative: 1e-3).
  for (const Arm3RunResult& r : *runs_) {
    double sum = 0.0, mx = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < r.t.size(); ++i) {
      if (r.t[i] < 1.0) continue;
      const double e = r.e1.row(static_cast<Eigen::Index>(i)).norm();
      sum += e * e;
      mx = std::max(mx, e);
      ++n;
    }
    const Json& tr = r.summary["tracking"];
    EXPECT_NEAR(tr["rms_norm_after_t_start_rad"].get<double>() / std::sqrt(sum / n), 1.0, 1e-3);
    EXPECT_NEAR(tr["max_norm_after_t_start_rad"].get<double>(), mx, 1e-11 * mx);
    double effort = 0.0;
    for (Eigen::Index i = 0; i + 1 < r.tau.rows(); ++i) effort += 1e-3 * r.tau.row(i).squaredNorm();
    // Effort is dominated by the first 0.1 s where tau changes fast: rectangle vs
    // trapezoid differ by ~dt |tau(0)|^2 / 2 relative to the integral: 1e-2.
    EXPECT_NEAR(r.summary["effort"]["integral_tau_squared_N2m2s"].get<double>() / effort, 1.0, 1e-2);
  }
}

TEST_F(Arm3Scenario, VerdictFollowsFromTheNumbers) {
  const Json c = compareArm3Runs(shortConfig(), *runs_);
  ASSERT_TRUE(c["claim_holds"].is_boolean());
  const Json& t = c["controllers"];
  bool expected = true;
  for (const char* base : {"nnac", "ac"}) {
    expected = expected &&
               t["nnac_cuc"]["rms_norm_after_t_start_rad"].get<double>() < t[base]["rms_norm_after_t_start_rad"].get<double>() &&
               t["nnac_cuc"]["max_norm_after_t_start_rad"].get<double>() < t[base]["max_norm_after_t_start_rad"].get<double>();
  }
  EXPECT_EQ(c["claim_holds"].get<bool>(), expected);
  // The measurement over [1, 3] s: the full law tracks better here. The reason is not the
  // compensation of chi but the indirect law (26): e2(0) = k1 e1(0) is large and
  // e2^T g u_c < 0 in that transient, so (27) drives varthetahat above its initial 1.5
  // and u ~ varthetahat u_c amplifies the whole law (docs/arm3_coupled.md). Both facts
  // are checked: the verdict, and that varthetahat rose above vartheta0 during the run.
  EXPECT_TRUE(c["claim_holds"].get<bool>());
  const Arm3RunResult& cuc = (*runs_)[0];
  ASSERT_EQ(cuc.kind, Arm3ControllerKind::kNnacCuc);
  EXPECT_TRUE(cuc.summary["estimates_final"]["vartheta_hat_adapted"].get<bool>());
  EXPECT_FALSE((*runs_)[1].summary["estimates_final"]["vartheta_hat_adapted"].get<bool>());
  // Only one controller: no verdict.
  const Json one = compareArm3Runs(shortConfig(), {(*runs_)[2]});
  EXPECT_TRUE(one["claim_holds"].is_null());
}

TEST(Arm3ScenarioRun, VarthetaHatRisesInTheTransient) {
  Arm3CoupledConfig c = shortConfig();
  c.simulation.t_end = 0.5;
  c.evaluation.t_start = 0.1;  // must lie inside the run
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "fbsim_test_arm3_scenario_run";
  std::filesystem::remove_all(dir);
  const Arm3RunResult r = runArm3Coupled(c, Arm3ControllerKind::kNnacCuc, dir);
  // data.csv: header + one row every csv_every = 10 steps, t = 0 .. 0.5 s -> 51 rows.
  std::ifstream in(dir / "data.csv");
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("t,yd_1,yd_2,yd_3,q_1", 0), 0u) << header;
  int rows = 0;
  double vh_max = 0.0;
  const auto col = [&] {
    int i = 0;
    std::size_t pos = 0, next;
    while ((next = header.find(',', pos)) != std::string::npos && header.substr(pos, next - pos) != "vartheta_hat") {
      pos = next + 1;
      ++i;
    }
    return i;
  }();
  while (std::getline(in, line)) {
    ++rows;
    std::size_t pos = 0;
    for (int i = 0; i < col; ++i) pos = line.find(',', pos) + 1;
    vh_max = std::max(vh_max, std::stod(line.substr(pos)));
  }
  EXPECT_EQ(rows, 51);
  EXPECT_GT(vh_max, c.controller.vartheta0);
  EXPECT_TRUE(std::filesystem::exists(dir / "summary.json"));
  std::filesystem::remove_all(dir);
}

TEST(Arm3ScenarioRun, DeterministicAndDivergenceIsReported) {
  Arm3CoupledConfig c = shortConfig();
  c.simulation.t_end = 0.3;
  c.evaluation.t_start = 0.1;
  const Json a = runArm3Coupled(c, Arm3ControllerKind::kNnacCuc, std::nullopt).summary;
  const Json b = runArm3Coupled(c, Arm3ControllerKind::kNnacCuc, std::nullopt).summary;
  EXPECT_EQ(a.dump(), b.dump());
  c.evaluation.max_error_norm = 0.5;  // below |e1(0)| = 0.735: "diverged" at t = 0
  try {
    (void)runArm3Coupled(c, Arm3ControllerKind::kNnacNoCuc, std::nullopt);
    FAIL() << "no divergence reported";
  } catch (const engine::SimulationError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("nnac diverged at t = 0"), std::string::npos) << msg;
    EXPECT_NE(msg.find("max_error_norm"), std::string::npos) << msg;
  }
  c = shortConfig();
  c.controller.eps_rho = -1.0;
  EXPECT_THROW((void)runArm3Coupled(c, Arm3ControllerKind::kNnacCuc, std::nullopt), ConfigError);
}


// ---- numeric inputs, memory, the URDF, determinism (docs/reliability.md) -------------------

std::string refusal(const Arm3CoupledConfig& c) {
  return fbsim::testing::thrownMessage<ConfigError>([&] { c.validate(); }, "(accepted)");
}

TEST(Arm3ScenarioConfig, EveryNumberIsCheckedForRangeAndFinitenessNamingItsKey) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  using C = Arm3CoupledConfig;
  const std::vector<std::pair<std::string, std::function<void(C&)>>> cases{
      {"simulation.t_end", [](C& c) { c.simulation.t_end = 0.0; }},
      {"simulation.t_end", [](C& c) { c.simulation.t_end = -1.0; }},
      {"simulation.t_end", [](C& c) { c.simulation.t_end = -0.0; }},
      {"simulation.t_end", [=](C& c) { c.simulation.t_end = nan; }},
      {"simulation.t_end", [=](C& c) { c.simulation.t_end = inf; }},
      {"simulation.t_end", [](C& c) { c.simulation.t_end = 2e5; }},
      {"simulation.t_end", [](C& c) { c.simulation.t_end = 2.0005; }},  // not a whole number of 1 ms steps
      {"simulation.dt", [](C& c) { c.simulation.dt = 0.0; }},
      {"simulation.dt", [=](C& c) { c.simulation.dt = nan; }},
      {"simulation.dt", [](C& c) { c.simulation.dt = 0.1; }},
      {"simulation.gravity[2]", [=](C& c) { c.simulation.gravity(2) = nan; }},
      {"simulation.gravity", [](C& c) { c.simulation.gravity(0) = 9.81; }},  // not along the joint axes
      {"simulation.urdf", [](C& c) { c.simulation.urdf.clear(); }},
      {"simulation.effort_limit", [](C& c) { c.simulation.effort_limit = -1.0; }},
      {"simulation.effort_limit", [=](C& c) { c.simulation.effort_limit = inf; }},
      {"simulation.csv_every", [](C& c) { c.simulation.csv_every = 0; }},
      {"arm.p[3]", [=](C& c) { c.arm.p[3] = nan; }},
      {"initial.q[1]", [=](C& c) { c.initial.q(1) = nan; }},
      {"initial.qd[2]", [=](C& c) { c.initial.qd(2) = inf; }},
      {"uncertainty.eta0", [=](C& c) { c.uncertainty.eta0 = nan; }},
      {"uncertainty.eta_decay", [](C& c) { c.uncertainty.eta_decay = 0.0; }},
      {"uncertainty.chi_q_gain", [=](C& c) { c.uncertainty.chi_q_gain = inf; }},
      {"uncertainty.chi_tau_gain", [](C& c) { c.uncertainty.chi_tau_gain = 1.0; }},
      {"disturbance.offset[0]", [=](C& c) { c.disturbance.offset(0) = nan; }},
      {"disturbance.amplitude[1]", [=](C& c) { c.disturbance.amplitude(1) = inf; }},
      {"disturbance.omega[2]", [=](C& c) { c.disturbance.omega(2) = nan; }},
      {"disturbance.phase[0]", [=](C& c) { c.disturbance.phase(0) = nan; }},
      {"reference.offset[2]", [=](C& c) { c.reference.offset(2) = nan; }},
      {"reference.amplitude[0]", [=](C& c) { c.reference.amplitude(0) = inf; }},
      {"reference.omega[1]", [=](C& c) { c.reference.omega(1) = nan; }},
      {"reference.phase[1]", [=](C& c) { c.reference.phase(1) = nan; }},
      {"reference.xi", [](C& c) { c.reference.xi = 0.0; }},
      {"reference.omega_n", [=](C& c) { c.reference.omega_n = nan; }},
      {"controller.k0", [](C& c) { c.controller.k0 = -3.0; }},
      {"controller.k1", [=](C& c) { c.controller.k1 = nan; }},
      {"controller.k2", [](C& c) { c.controller.k2 = 0.0; }},
      {"controller.Gamma_Theta", [=](C& c) { c.controller.Gamma_Theta = inf; }},
      {"controller.Gamma_vartheta", [](C& c) { c.controller.Gamma_vartheta = 0.0; }},
      {"controller.Gamma_D", [=](C& c) { c.controller.Gamma_D = nan; }},
      {"controller.lambda_Theta", [](C& c) { c.controller.lambda_Theta = -0.2; }},
      {"controller.lambda_vartheta", [=](C& c) { c.controller.lambda_vartheta = nan; }},
      {"controller.lambda_D", [](C& c) { c.controller.lambda_D = 0.0; }},
      {"controller.gamma0", [=](C& c) { c.controller.gamma0 = nan; }},
      {"controller.Theta0", [=](C& c) { c.controller.Theta0 = nan; }},
      {"controller.vartheta0", [=](C& c) { c.controller.vartheta0 = inf; }},
      {"controller.D0", [=](C& c) { c.controller.D0 = nan; }},
      {"controller.r0", [](C& c) { c.controller.r0 = -1.0; }},
      {"controller.eps_rho", [](C& c) { c.controller.eps_rho = 0.0; }},
      {"controller.eps_d", [=](C& c) { c.controller.eps_d = nan; }},
      {"controller.eps_v", [](C& c) { c.controller.eps_v = -0.1; }},
      {"controller.Gamma_r", [=](C& c) { c.controller.Gamma_r = inf; }},
      {"rbf.nodes", [](C& c) { c.rbf.nodes = 0; }},
      {"rbf.nodes", [](C& c) { c.rbf.nodes = 1000000000; }},
      {"rbf.width", [](C& c) { c.rbf.width = 0.0; }},
      {"rbf.e2_lower[0]", [=](C& c) { c.rbf.e2_lower(0) = nan; }},
      {"rbf.qd_upper[2]", [=](C& c) { c.rbf.qd_upper(2) = inf; }},
      {"rbf.r_upper", [=](C& c) { c.rbf.r_upper = nan; }},
      {"evaluation.t_start", [=](C& c) { c.evaluation.t_start = nan; }},
      {"evaluation.t_start", [](C& c) { c.evaluation.t_start = 20.0; }},
      {"evaluation.max_error_norm", [](C& c) { c.evaluation.max_error_norm = 0.0; }},
      {"evaluation.max_abs_torque", [=](C& c) { c.evaluation.max_abs_torque = inf; }},
      {"evaluation.controllers", [](C& c) { c.evaluation.controllers.clear(); }},
      {"evaluation.controllers", [](C& c) { c.evaluation.controllers = {"ac", "nnac", "ac"}; }},
  };
  for (const auto& [key, spoil] : cases) {
    C c;
    spoil(c);
    const std::string msg = refusal(c);
    EXPECT_NE(msg.find("'" + key + "'"), std::string::npos) << key << ": " << msg;
  }
  EXPECT_EQ(refusal(C{}), "(accepted)");
}

TEST(Arm3ScenarioConfig, MemoryOfTheRunIsEstimatedAndBounded) {
  // Defaults: 20001 samples x (192 bytes of the running controller + 2 x 56 kept).
  const Arm3CoupledConfig defaults;
  EXPECT_EQ(defaults.estimatedMemoryBytes(), 20001.0 * (192.0 + 2.0 * 56.0));
  Arm3CoupledConfig c;
  c.simulation.t_end = 1e5;  // the input: 28 GiB
  std::string msg = refusal(c);
  EXPECT_NE(msg.find("'simulation.t_end' = 100000 s with 'simulation.dt' = 0.001 s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("about 28.3 GiB"), std::string::npos) << msg;
  EXPECT_NE(msg.find("limit of 2 GiB"), std::string::npos) << msg;
  EXPECT_THROW((void)runArm3Coupled(c, Arm3ControllerKind::kAdaptive, std::nullopt), ConfigError);
  c.simulation.t_end = 7000.0;  // 7e6 samples x 304 bytes = 1.98 GiB: accepted
  EXPECT_EQ(refusal(c), "(accepted)");
  c.evaluation.controllers = {"ac"};  // one controller: 192 bytes per sample
  c.simulation.t_end = 11000.0;
  EXPECT_EQ(refusal(c), "(accepted)");
  c = Arm3CoupledConfig{};
  c.simulation.dt = 1e-9;  // the input: 2e10 steps
  msg = refusal(c);
  EXPECT_NE(msg.find("'simulation.dt' = 1e-09 s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("GiB in memory"), std::string::npos) << msg;
}

// The arm3 URDF with one change, written where simulation.urdf (absolute) points.
std::filesystem::path writeArm3Variant(const std::filesystem::path& dir, const std::string& name,
                                       const std::string& from, const std::string& to) {
  return fbsim::testing::writeVariant(std::filesystem::path(FBSIM_ASSETS_DIR) / "arm3" / "arm3.urdf", dir, name, from,
                                      to);
}

TEST(Arm3ScenarioRun, RefusesAUrdfThatIsNotThreeRevoluteJointsAboutVerticalAxes) {
  TempDir dir;
  struct Variant {
    std::string name, from, to, needle;
  };
  const std::string joint1 = "<joint name=\"joint1\" type=\"continuous\">";
  const std::vector<Variant> variants{
      // The input: joint 1 prismatic (along z), which was simulated without a word.
      {"prismatic_joint1", joint1,
       "<joint name=\"joint1\" type=\"prismatic\"><limit lower=\"-1\" upper=\"1\" effort=\"0\" velocity=\"0\"/>",
       "joint 'joint1' is prismatic, not revolute"},
      {"horizontal_axis_joint2", "<origin xyz=\"1 0 0\" rpy=\"0 0 0\"/>\n    <axis xyz=\"0 0 1\"/>",
       "<origin xyz=\"1 0 0\" rpy=\"0 0 0\"/>\n    <axis xyz=\"0 1 0\"/>", "joint 'joint2' must turn about its parent's z axis"},
      {"tilted_mount", "<link name=\"base\">",
       "<link name=\"world\"/><joint name=\"mount\" type=\"fixed\"><parent link=\"world\"/><child link=\"base\"/>"
       "<origin xyz=\"0 0 0\" rpy=\"1.5707963267948966 0 0\"/></joint><link name=\"base\"><inertial><mass value=\"1\"/>"
       "<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>",
       "joint 'mount' rotates the frame of joint 'joint1'"},
      {"fourth_joint", "</robot>",
       "<joint name=\"joint4\" type=\"continuous\"><parent link=\"link3\"/><child link=\"link4\"/>"
       "<origin xyz=\"2 0 0\"/><axis xyz=\"0 0 1\"/></joint><link name=\"link4\"><inertial><mass value=\"1\"/>"
       "<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link></robot>",
       "expected 3 movable joints, got 4 (joint1, joint2, joint3, joint4)"},
  };
  for (const Variant& v : variants) {
    Arm3CoupledConfig c = shortConfig();
    c.simulation.t_end = 0.1;
    c.evaluation.t_start = 0.0;
    c.simulation.urdf = writeArm3Variant(dir.path(), v.name, v.from, v.to).string();
    try {
      (void)runArm3Coupled(c, Arm3ControllerKind::kAdaptive, std::nullopt);
      ADD_FAILURE() << v.name << ": accepted";
    } catch (const engine::ModelError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(v.name + ".urdf"), std::string::npos) << msg;  // the file
      EXPECT_NE(msg.find(v.needle), std::string::npos) << msg;          // the joint and the problem
    }
  }
}

// Every file the binary writes (per controller data.csv and summary.json, comparison.json,
// config.json), twice: the same bytes (arm3_coupled writes no timing.json; its wall time
// goes to stderr only).
TEST(Arm3ScenarioRun, WholeScenarioWritesIdenticalBytes) {
  TempDir dir;
  Arm3CoupledConfig c = shortConfig();
  c.simulation.t_end = 0.5;
  c.evaluation.t_start = 0.1;
  for (const char* run : {"a", "b"}) {
    const std::filesystem::path out = dir.path() / run;
    std::vector<Arm3RunResult> results;
    for (const std::string& name : c.evaluation.controllers)
      results.push_back(runArm3Coupled(c, control::parseArm3ControllerKind(name), out / name));
    writeJson(out / "comparison.json", compareArm3Runs(c, results));
    writeJson(out / "config.json", Json(c));
  }
  std::size_t compared = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir.path() / "a")) {
    if (!entry.is_regular_file()) continue;
    const auto rel = std::filesystem::relative(entry.path(), dir.path() / "a");
    const std::string a = fbsim::testing::readFile(entry.path());
    const std::string b = fbsim::testing::readFile(dir.path() / "b" / rel);
    EXPECT_FALSE(a.empty()) << rel;
    EXPECT_EQ(a, b) << rel;
    ++compared;
  }
  EXPECT_EQ(compared, 2u + 2u * c.evaluation.controllers.size());
}

}  // namespace
}  // namespace fbsim::scenario
