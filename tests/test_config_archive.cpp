// The one config mechanism (control/model/serialize.hpp, scenarios/common/config_archive.hpp)
// through the three scenarios' configs: a scalar for a diagonal gain, phihat0 following
// phi_lo, zero / negative / NaN values refused naming the key, unknown keys and wrong types
// named, and written configs that read back to the same config.
#include "scenarios/arm2_delay/arm2_delay_config.hpp"
#include "scenarios/arm3_coupled/arm3_coupled_config.hpp"
#include "scenarios/common/config_archive.hpp"
#include "scenarios/stewart/stewart_config.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace fbsim::scenario {
namespace {

using control::StewartParamVector;
using control::StewartVector6;

std::string thrown(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

#define EXPECT_CONTAINS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << "message: " << (text)

StewartScenarioConfig stewartWith(const std::vector<std::string>& settings) {
  return stewartConfigFromJson(resolveStewartConfig({}, settings));
}
std::string stewartRefuses(const std::vector<std::string>& settings) {
  return thrown([&] { (void)stewartWith(settings); });
}
arm2::Arm2DelayConfig arm2With(const std::vector<std::string>& settings) {
  const arm2::Arm2DelayConfig defaults;
  arm2::Arm2DelayConfig c = resolveConfigStruct(defaults, {}, settings);
  arm2::validateArm2DelayConfig(c);
  return c;
}
std::string arm2Refuses(const std::vector<std::string>& settings) {
  return thrown([&] { (void)arm2With(settings); });
}
Arm3CoupledConfig arm3With(const std::vector<std::string>& settings) {
  const Arm3CoupledConfig defaults;
  Arm3CoupledConfig c = resolveConfigStruct(defaults, {}, settings);
  c.validate();
  return c;
}
std::string arm3Refuses(const std::vector<std::string>& settings) {
  return thrown([&] { (void)arm3With(settings); });
}

TEST(ConfigArchive, ScalarForADiagonalGainMeansSTimesI) {
  const StewartScenarioConfig c = stewartWith({"tcac.L_P1=1e5"});
  EXPECT_EQ(c.tcac.L_P1, StewartVector6::Constant(1e5));
  EXPECT_EQ(c.tcac.L_P2, StewartVector6::Constant(1e6));  // untouched
  EXPECT_EQ(stewartWith({"ac.adaptation.Gamma=2"}).ac.adaptation.Gamma, StewartParamVector::Constant(2.0));
  EXPECT_EQ(stewartWith({"model_check.computed_torque.K_P=49"}).model_check.computed_torque.K_P,
            StewartVector6::Constant(49.0));
  // In a gain set's override, too, and through the set's parameters.
  EXPECT_EQ(stewartWith({"gain_set_overrides.scaled.tcac.L_D=3e4"}).tcacParams("scaled").L_D,
            StewartVector6::Constant(3e4));
  // arm2's diagonal gains.
  const arm2::Arm2DelayConfig a = arm2With({"controller.k_d1=30"});
  EXPECT_EQ(a.controller.k_d1, Eigen::Vector2d(30.0, 30.0));
  // Not for a vector that is not a gain: a wrong type, named.
  EXPECT_CONTAINS(stewartRefuses({"camera.position=1"}), "'camera.position' must be an array of 3 numbers");
}

TEST(ConfigArchive, PhihatZeroFollowsPhiLoWhenOnlyPhiLoIsGiven) {
  const StewartScenarioConfig c = stewartWith({"tcac.adaptation.phi_lo=[1100,70,40]"});
  EXPECT_EQ(c.tcac.adaptation.phi_lo, StewartParamVector(1100.0, 70.0, 40.0));
  EXPECT_EQ(c.tcac.adaptation.phihat0, StewartParamVector(1100.0, 70.0, 40.0));
  EXPECT_EQ(c.ac.adaptation.phihat0, StewartParamVector(1000.0, 62.0, 31.0));  // the other controller's stays
  // Given both (in either order of the sources), phihat0 is what was given.
  const StewartScenarioConfig both =
      stewartWith({"tcac.adaptation.phihat0=[1200,80,50]", "tcac.adaptation.phi_lo=[1100,70,40]"});
  EXPECT_EQ(both.tcac.adaptation.phihat0, StewartParamVector(1200.0, 80.0, 50.0));
  // In a gain set's override.
  const StewartScenarioConfig set = stewartWith({"gain_set_overrides.scaled.ac.adaptation.phi_lo=[1050,64,33]"});
  EXPECT_EQ(set.acParams("scaled").adaptation.phihat0, StewartParamVector(1050.0, 64.0, 33.0));
  // The written config has both, and reads back to the same config.
  EXPECT_EQ(toJson(stewartConfigFromJson(toJson(c))), toJson(c));
}

TEST(ConfigArchive, ZeroNegativeAndNanGainsAreRefusedNamingTheKeyInEveryScenario) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Stewart: the base gains, a gain set's override, the model check's gains.
  EXPECT_CONTAINS(stewartRefuses({"tcac.L_P1=0"}), "config: 'tcac.L_P1[0]' must be positive and finite (got 0)");
  EXPECT_CONTAINS(stewartRefuses({"ac.L_D=[1,1,1,1,-2,1]"}), "'ac.L_D[4]' must be positive and finite (got -2)");
  EXPECT_CONTAINS(stewartRefuses({"tcac.adaptation.eps=-1"}), "'tcac.adaptation.eps' must be positive");
  EXPECT_CONTAINS(stewartRefuses({"gain_set_overrides.scaled.tcac.K_D=0"}), "'gain_set_overrides.scaled.tcac.K_D[0]'");
  EXPECT_CONTAINS(stewartRefuses({"model_check.computed_torque.K_D=-20"}), "'model_check.computed_torque.K_D[0]'");
  EXPECT_CONTAINS(stewartRefuses({"tcac.alpha=0"}), "'tcac': TcacParams.alpha");
  StewartScenarioConfig s;
  s.tcac.K_P2(3) = nan;
  EXPECT_CONTAINS(thrown([&] { s.validate(); }), "'tcac.K_P2[3]' must be positive and finite (got nan)");
  // arm2_delay.
  EXPECT_CONTAINS(arm2Refuses({"controller.k_d=[10,-5]"}), "config: 'controller.k_d[1]' must be positive");
  EXPECT_CONTAINS(arm2Refuses({"controller.gamma0=0"}), "'controller.gamma0' must be positive");
  EXPECT_CONTAINS(arm2Refuses({"controller.lambda=0"}), "'controller.lambda[0]' must be positive");
  arm2::Arm2DelayConfig a;
  a.controller.gamma = nan;
  EXPECT_CONTAINS(thrown([&] { arm2::validateArm2DelayConfig(a); }), "'controller.gamma' must be positive");
  // gamma^2 > max(k_d1, k_d2) (Theorem 4.1), reached through --set.
  EXPECT_CONTAINS(arm2Refuses({"controller.gamma=3"}), "gamma^2 > max(k_d1, k_d2)");
  // arm3_coupled.
  EXPECT_CONTAINS(arm3Refuses({"controller.k0=0"}), "config: 'controller.k0' must be positive and finite (got 0)");
  EXPECT_CONTAINS(arm3Refuses({"controller.eps_v=-0.1"}), "'controller.eps_v' must be positive");
  EXPECT_CONTAINS(arm3Refuses({"rbf.width=0"}), "'rbf.width' must be positive");
  Arm3CoupledConfig b;
  b.controller.Gamma_r = nan;
  EXPECT_CONTAINS(thrown([&] { b.validate(); }), "'controller.Gamma_r' must be positive and finite (got nan)");
  // "nan" is no JSON number: a wrong type, named.
  EXPECT_CONTAINS(arm3Refuses({"controller.k1=nan"}), "'controller.k1' must be a number (got \"nan\")");
  // t_end whole steps, reached through --set.
  EXPECT_CONTAINS(stewartRefuses({"t_end=1.0005"}), "'t_end' must be a whole number of steps dt");
  EXPECT_CONTAINS(arm3Refuses({"simulation.t_end=2.0005"}), "'simulation.t_end' must be a whole number of steps dt");
}

TEST(ConfigArchive, UnknownKeysAndWrongTypesAreNamed) {
  EXPECT_CONTAINS(stewartRefuses({"tcac.adaptation.epsilon=1"}), "--set tcac.adaptation.epsilon: unknown key 'tcac.adaptation.epsilon'");
  EXPECT_CONTAINS(stewartRefuses({"tcac.L_P1=[1,2]"}), "'tcac.L_P1' must be a number s (for s*I) or an array of 6 numbers (got [1,2])");
  EXPECT_CONTAINS(stewartRefuses({"tcac.actuator.saturate=1"}), "'tcac.actuator.saturate' must be true or false");
  EXPECT_CONTAINS(stewartRefuses({"solver_iterations=2.5"}), "'solver_iterations' must be an integer");
  EXPECT_CONTAINS(stewartRefuses({"gain_set_overrides.scaled.tcac.L_P1=\"big\""}),
                  "'gain_set_overrides.scaled.tcac.L_P1' must be a number");
  EXPECT_CONTAINS(arm2Refuses({"controller.Q=[[1,0],[0,1]]"}), "'controller.Q' must be an array of 5 arrays of 5 numbers");
  EXPECT_CONTAINS(arm2Refuses({"cases=[{\"name\":\"a\",\"dleay\":1}]"}), "unknown key 'cases[0].dleay'");
  EXPECT_CONTAINS(arm2Refuses({"controller.law=\"ful\""}), "'controller.law'");
  EXPECT_CONTAINS(arm3Refuses({"rbf.nodes=2.5"}), "'rbf.nodes' must be an integer");
  EXPECT_CONTAINS(arm3Refuses({"initial.q=[1,2]"}), "'initial.q' must be an array of 3 numbers");
  EXPECT_CONTAINS(arm3Refuses({"controller.no_such_gain=1"}), "unknown key 'controller.no_such_gain'");
  EXPECT_CONTAINS(arm3Refuses({"uncertainty.apply_chi=\"yes\""}), "'uncertainty.apply_chi' must be true or false");
}

TEST(ConfigArchive, WrittenConfigsReadBackToTheSameConfig) {
  // Every scenario's defaults, and a changed config, write and read back unchanged.
  const arm2::Arm2DelayConfig a = arm2With({"controller.gamma0=12", "cases=[{\"name\":\"x\",\"delay\":1}]"});
  arm2::Arm2DelayConfig a2;
  readConfig(toConfigJson(a), a2, "test");
  EXPECT_EQ(toConfigJson(a2), toConfigJson(a));
  EXPECT_EQ(a2.cases.size(), 1u);
  const Arm3CoupledConfig b = arm3With({"controller.k1=7", "rbf.e2_upper=[2,2,2]"});
  Arm3CoupledConfig b2;
  readConfig(toConfigJson(b), b2, "test");
  EXPECT_EQ(toConfigJson(b2), toConfigJson(b));
  EXPECT_EQ(b2.rbf.e2_upper, Eigen::Vector3d(2.0, 2.0, 2.0));
  const StewartScenarioConfig c = stewartWith({"camera.width=320", "fault=\"jacobian\"", "loop_projection=\"positions\""});
  EXPECT_EQ(c.camera.width, 320);
  EXPECT_EQ(toJson(stewartConfigFromJson(toJson(c))), toJson(c));
  const StewartScenarioConfig defaults;
  EXPECT_NE(toJson(c), toJson(defaults));
}

}  // namespace
}  // namespace fbsim::scenario
