#include "scenarios/stewart/stewart_config.hpp"

#include "scenarios/common/memory_limit.hpp"

#include <algorithm>
#include <functional>
#include <utility>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

namespace fbsim::scenario {
namespace {

void requirePositiveFinite(double v, const std::string& key) {
  require(std::isfinite(v) && v > 0.0, key, "be positive and finite", v);
}

// t_end / dt is a whole number of steps (the run ends at t_end, not at the nearest step).
void requireWholeSteps(double t_end, double dt, const std::string& key) {
  const double steps = t_end / dt;
  require(steps >= 1.0 - 1e-9, key, "be at least one step dt", t_end);
  require(std::abs(steps - std::round(steps)) <= 1e-9 * steps, key, "be a whole number of steps dt", t_end);
}

void requireVector6(const std::vector<double>& v, const std::string& key) {
  if (v.size() != 6) throw ConfigError("config: '" + key + "' must have 6 entries [X, Y, Z, beta, gamma, delta]");
  for (double x : v) require(std::isfinite(x), key, "be finite", x);
}

constexpr const char* kGainSetsKey = "gain_set_overrides";

bool validSetName(const std::string& name) {
  if (name.empty()) return false;
  for (char ch : name)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-')) return false;
  return true;
}

// The override `over` (a partial TcacParams / AcParams object) read onto `base`, its
// ranges checked (the key named) and the parameters validated.
template <class Params>
Params applyOverride(const Params& base, const Json& over, const std::string& key) {
  Params p = base;
  readConfig(over, p, "config", key);  // only the keys present; phihat0 follows phi_lo
  checkSpecs(p, key);
  try {
    p.validate();
  } catch (const std::exception& e) {
    throw ConfigError("config: '" + key + "': " + e.what());
  }
  return p;
}

}  // namespace

StewartFault parseStewartFault(const std::string& name) {
  if (name == "none") return StewartFault::kNone;
  if (name == "jacobian") return StewartFault::kJacobian;
  if (name == "platform_inertia") return StewartFault::kPlatformInertia;
  if (name == "regressor_sign") return StewartFault::kRegressorSign;
  throw ConfigError("config: 'fault': unknown fault '" + name + "' (none, jacobian, platform_inertia, regressor_sign)");
}

std::string toString(StewartFault fault) {
  switch (fault) {
    case StewartFault::kNone: return "none";
    case StewartFault::kJacobian: return "jacobian";
    case StewartFault::kPlatformInertia: return "platform_inertia";
    case StewartFault::kRegressorSign: return "regressor_sign";
  }
  return "none";
}

std::vector<StewartGainSet> defaultStewartGainSets() {
  StewartGainSet table1;
  table1.name = "table1";
  table1.note = "Table 1 of the paper, unchanged (the base tcac / ac)";
  StewartGainSet scaled;
  scaled.name = "scaled";
  scaled.note =
      "CHOSEN, not in the paper: Table 1 with the proportional gains / 10 and every ratio kept (TCAC L_P1 = L_P2 = "
      "1e5 N, AC L_P = 2e5 N = L_P1 + L_P2); with Table 1's gains the Bullet platform does not settle "
      "(docs/stewart.md)";
  const std::vector<double> tenth_tcac(6, 1e5), tenth_ac(6, 2e5);  // [N]
  scaled.tcac = {{"L_P1", tenth_tcac}, {"L_P2", tenth_tcac}};
  scaled.ac = {{"L_P", tenth_ac}};
  return {table1, scaled};
}

const StewartGainSet& StewartScenarioConfig::gainSet(const std::string& name) const {
  for (const auto& g : gain_set_overrides)
    if (g.name == name) return g;
  std::ostringstream known;
  for (const auto& g : gain_set_overrides) known << (known.tellp() > 0 ? ", " : "") << g.name;
  throw ConfigError("config: gain set '" + name + "' is not defined in '" + kGainSetsKey + "' (defined: " +
                    known.str() + ")");
}

control::TcacParams StewartScenarioConfig::tcacParams(const std::string& gain_set) const {
  return applyOverride(tcac, gainSet(gain_set).tcac, std::string(kGainSetsKey) + "." + gain_set + ".tcac");
}

control::AcParams StewartScenarioConfig::acParams(const std::string& gain_set) const {
  return applyOverride(ac, gainSet(gain_set).ac, std::string(kGainSetsKey) + "." + gain_set + ".ac");
}

Json resolveStewartConfig(const std::filesystem::path& file, const std::vector<std::string>& settings) {
  const StewartScenarioConfig defaults;
  return toJson(resolveConfigStruct(defaults, file, settings));
}

engine::Camera StewartScenarioConfig::defaultCamera() {
  engine::Camera c;
  c.p_WC = Eigen::Vector3d(9.0, -9.0, 5.5);
  c.p_WT = Eigen::Vector3d(0.0, 0.0, 1.8);
  c.fov_y_deg = 40.0;
  return c;
}

void StewartScenarioConfig::validate() const {
  // Every field's range and finiteness, as declared in serialize() (the key named).
  checkSpecs(*this);
  // The base parameters check themselves (before the gain sets built on them).
  const std::pair<const char*, std::function<void()>> checks[] = {
      {"tcac", [this] { tcac.validate(); }},
      {"ac", [this] { ac.validate(); }},
      {"camera", [this] { engine::validateCamera(camera); }}};
  for (const auto& [key, check] : checks) {
    try {
      check();
    } catch (const std::exception& e) {
      throw ConfigError(std::string("config: '") + key + "': " + e.what());
    }
  }
  if (geometry.empty()) throw ConfigError("config: 'geometry' must name a preset");
  require(std::isfinite(dt) && dt > 0.0 && dt <= 0.01, "dt", "be in (0, 0.01] s", dt);
  require(std::isfinite(t_end) && t_end > 0.0 && t_end <= 1e4, "t_end", "be in (0, 1e4] s", t_end);
  requireWholeSteps(t_end, dt, "t_end");
  requireVector6(q0, "q0");
  requireVector6(qd, "qd");
  require(std::isfinite(gravity) && gravity >= 0.0 && gravity < 100.0, "gravity", "be in [0, 100) m/s^2", gravity);
  if (runs.empty()) throw ConfigError("config: 'runs' must name at least one run");
  if (gain_sets.empty()) throw ConfigError("config: 'gain_sets' must name at least one gain set");
  {
    std::set<std::string> names;
    for (const auto& g : gain_set_overrides) {
      if (!validSetName(g.name))
        throw ConfigError(std::string("config: '") + kGainSetsKey + "': gain set name '" + g.name +
                          "' must be letters, digits, '_' or '-' (it names a folder)");
      if (!names.insert(g.name).second)
        throw ConfigError(std::string("config: '") + kGainSetsKey + "': gain set '" + g.name + "' appears twice");
      (void)tcacParams(g.name);  // every definition must resolve, also one that is not run
      (void)acParams(g.name);
    }
    std::set<std::string> seen_sets;
    for (const auto& name : gain_sets) {
      if (names.count(name) == 0)
        throw ConfigError("config: 'gain_sets': '" + name + "' is not defined in '" + kGainSetsKey + "'");
      if (!seen_sets.insert(name).second) throw ConfigError("config: 'gain_sets': '" + name + "' appears twice");
    }
  }
  std::set<std::string> seen;
  for (const auto& r : runs) {
    if (r != "tcac" && r != "ac" && r != "tcac_impulse" && r != "ac_impulse")
      throw ConfigError("config: 'runs': unknown run '" + r + "' (tcac, ac, tcac_impulse, ac_impulse)");
    if (!seen.insert(r).second) throw ConfigError("config: 'runs': '" + r + "' appears twice");
  }
  require(std::isfinite(impulse.amplitude), "impulse.amplitude", "be finite", impulse.amplitude);
  require(std::isfinite(impulse.t_on) && impulse.t_on >= 0.0, "impulse.t_on", "be >= 0 and finite", impulse.t_on);
  require(std::isfinite(impulse.t_off) && impulse.t_off > impulse.t_on, "impulse.t_off",
          "be later than impulse.t_on and finite", impulse.t_off);
  require(solver_iterations >= 1 && solver_iterations <= 10000, "solver_iterations", "be in [1, 10000]",
          solver_iterations);
  require(erp >= 0.0 && erp <= 1.0, "erp", "be in [0, 1]", erp);
  if (leg_stroke_limits && solver == engine::ConstraintSolverType::kDirect)
    throw ConfigError(
        "config: 'leg_stroke_limits' = true needs 'solver' sequential_impulse or mlcp_dantzig (the direct solver "
        "solves the platform joints' equality rows only, a stroke limit is unilateral): add --set "
        "solver=sequential_impulse");
  requirePositiveFinite(max_applied_impulse, "max_applied_impulse");
  requirePositiveFinite(loop_error_limit, "loop_error_limit");
  requirePositiveFinite(divergence_limit, "divergence_limit");
  require(std::isfinite(condition_warning) && condition_warning >= 1.0, "condition_warning", "be >= 1 and finite",
          condition_warning);
  require(csv_stride >= 1, "csv_stride", "be >= 1", csv_stride);
  recovery_band.validate("recovery_band");
  {
    const auto& m = model_check;
    requireVector6(m.amplitude, "model_check.amplitude");
    for (double a : m.amplitude) require(std::abs(a) <= 0.5, "model_check.amplitude", "be within +-0.5 m or rad", a);
    require(std::isfinite(m.frequency) && m.frequency > 0.0 && m.frequency <= 10.0, "model_check.frequency",
            "be in (0, 10] Hz", m.frequency);
    require(std::isfinite(m.t_end) && m.t_end > 0.0 && m.t_end <= 100.0, "model_check.t_end", "be in (0, 100] s",
            m.t_end);
    requireWholeSteps(m.t_end, dt, "model_check.t_end");
    require(std::isfinite(m.settle_time) && m.settle_time >= 0.0 && m.settle_time < m.t_end,
            "model_check.settle_time", "be in [0, model_check.t_end)", m.settle_time);
    requirePositiveFinite(m.tracking_tolerance, "model_check.tracking_tolerance");
    requirePositiveFinite(m.jacobian_tolerance, "model_check.jacobian_tolerance");
    requirePositiveFinite(m.residual_tolerance, "model_check.residual_tolerance");
    try {
      m.computed_torque.validate();
    } catch (const std::exception& e) {
      throw ConfigError(std::string("config: 'model_check.computed_torque': ") + e.what());
    }
  }
  {
    const double runs_kept = static_cast<double>(gain_sets.size() * runs.size());
    char why[320];
    std::snprintf(why, sizeof why,
                  "%g run(s) x %.6g samples (t_end / dt + 1) x %g bytes kept + %g bytes of metrics temporaries per "
                  "sample of the running one%s",
                  runs_kept, samplesOf(t_end, dt), kStewartBytesPerSampleKept, kStewartBytesPerSampleRunning,
                  model_check.enabled ? " + the model check's run (model_check.t_end)" : "");
    requireWithinMemoryLimit(estimatedMemoryBytes(), keyValue("t_end", t_end) + " with " + keyValue("dt", dt), why,
                             "shorten t_end, lengthen dt or make fewer runs (--run, --gain-set)");
  }
}

double StewartScenarioConfig::estimatedMemoryBytes() const {
  const double runs_kept = static_cast<double>(gain_sets.size() * runs.size());
  const double samples = samplesOf(t_end, dt);
  double bytes = runs_kept * samples * kStewartBytesPerSampleKept + samples * kStewartBytesPerSampleRunning;
  if (model_check.enabled) {
    const double mc = samplesOf(model_check.t_end, dt);
    bytes += mc * kStewartBytesPerSampleKept + std::max(0.0, mc - samples) * kStewartBytesPerSampleRunning;
  }
  return bytes;
}

Json toJson(const StewartScenarioConfig& c) { return toConfigJson(c); }

StewartScenarioConfig stewartConfigFromJson(const Json& j) {
  StewartScenarioConfig c;
  // A written config lists every gain set it has: the sets are its, not the defaults'.
  if (j.is_object() && j.contains(kGainSetsKey)) c.gain_set_overrides.clear();
  readConfig(j, c, "config");
  c.validate();
  return c;
}

}  // namespace fbsim::scenario
