#include "scenarios/stewart/stewart_config.hpp"

#include "scenarios/common/memory_limit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

namespace fbsim::scenario {
namespace {

// The controllers' and camera's own (de)serialisers speak nlohmann::json; the scenario
// config is ordered (keys print in declaration order), so convert through text.
template <class T>
Json toOrdered(const T& value) {
  return Json::parse(nlohmann::json(value).dump());
}

template <class T>
T fromOrdered(const Json& j, const std::string& key) {
  try {
    return nlohmann::json::parse(j.dump()).get<T>();
  } catch (const std::exception& e) {
    throw ConfigError("config: '" + key + "': " + e.what());
  }
}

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

// The override `over` (a partial TcacParams / AcParams object) applied on top of `base`.
template <class Params>
Params applyOverride(const Params& base, const Json& over, const std::string& key) {
  Params p = base;
  try {
    from_json(nlohmann::json::parse(over.dump()), p);  // only the keys present; validates
  } catch (const std::exception& e) {
    throw ConfigError("config: '" + key + "': " + e.what());
  }
  return p;
}

// Free merge under gain_set_overrides: objects key by key, null removes, anything else replaces.
void mergeFree(Json& target, const Json& patch) {
  if (!patch.is_object() || !target.is_object()) {
    target = patch;
    return;
  }
  for (auto it = patch.begin(); it != patch.end(); ++it) {
    if (it.value().is_null()) {
      target.erase(it.key());
    } else if (target.contains(it.key()) && target[it.key()].is_object() && it.value().is_object()) {
      mergeFree(target[it.key()], it.value());
    } else {
      target[it.key()] = it.value();
    }
  }
}

// Merges `overrides` into `config`: gain_set_overrides freely, the rest by mergeConfig's rules.
void mergeStewart(Json& config, Json overrides, const std::string& where) {
  if (!overrides.is_object()) throw ConfigError(where + ": the config must be a JSON object");
  if (overrides.contains(kGainSetsKey)) {
    const Json patch = overrides[kGainSetsKey];
    if (!patch.is_object())
      throw ConfigError(where + ": '" + std::string(kGainSetsKey) + "' must be an object {name: {tcac, ac}}");
    mergeFree(config[kGainSetsKey], patch);
    overrides.erase(kGainSetsKey);
  }
  config = mergeConfig(config, overrides, where);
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
  Json config = toJson(StewartScenarioConfig{});
  if (!file.empty()) mergeStewart(config, loadJsonFile(file), file.string());
  for (const auto& assignment : settings) {
    const auto eq = assignment.find('=');
    const std::string key = eq == std::string::npos ? assignment : assignment.substr(0, eq);
    if (key != kGainSetsKey && key.rfind(std::string(kGainSetsKey) + ".", 0) != 0) {
      applySetting(config, assignment);  // the common rules
      continue;
    }
    if (eq == std::string::npos) throw ConfigError("--set '" + assignment + "': expected KEY=VALUE");
    Json value;
    try {
      value = Json::parse(assignment.substr(eq + 1));
    } catch (const nlohmann::json::parse_error&) {
      value = assignment.substr(eq + 1);
    }
    // {"gain_set_overrides": {"a": {"b": value}}} from "gain_set_overrides.a.b".
    std::vector<std::string> parts;
    std::string rest = key;
    for (std::size_t pos; (pos = rest.find('.')) != std::string::npos; rest = rest.substr(pos + 1))
      parts.push_back(rest.substr(0, pos));
    parts.push_back(rest);
    for (const auto& part : parts)
      if (part.empty()) throw ConfigError("--set " + key + ": empty key component");
    Json patch = std::move(value);
    for (auto it = parts.rbegin(); it != parts.rend(); ++it) {
      Json wrap = Json::object();
      wrap[*it] = std::move(patch);
      patch = std::move(wrap);
    }
    mergeStewart(config, patch, "--set " + key);
  }
  return config;
}

engine::Camera StewartScenarioConfig::defaultCamera() {
  engine::Camera c;
  c.p_WC = Eigen::Vector3d(9.0, -9.0, 5.5);
  c.p_WT = Eigen::Vector3d(0.0, 0.0, 1.8);
  c.fov_y_deg = 40.0;
  return c;
}

void StewartScenarioConfig::validate() const {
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
      throw ConfigError(std::string("config: model_check.computed_torque: ") + e.what());
    }
  }
  try {
    tcac.validate();
    ac.validate();
    engine::validateCamera(camera);
  } catch (const std::exception& e) {
    throw ConfigError(std::string("config: ") + e.what());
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

Json toJson(const StewartScenarioConfig& c) {
  Json j;
  j["geometry"] = c.geometry;
  j["dt"] = c.dt;
  j["t_end"] = c.t_end;
  j["q0"] = c.q0;
  j["qd"] = c.qd;
  j["gravity"] = c.gravity;
  j["runs"] = c.runs;
  j["impulse"] = {{"amplitude", c.impulse.amplitude}, {"t_on", c.impulse.t_on}, {"t_off", c.impulse.t_off}};
  j["tcac"] = toOrdered(c.tcac);
  j["ac"] = toOrdered(c.ac);
  j["gain_sets"] = c.gain_sets;
  Json sets = Json::object();
  for (const auto& g : c.gain_set_overrides) sets[g.name] = {{"note", g.note}, {"tcac", g.tcac}, {"ac", g.ac}};
  j[kGainSetsKey] = sets;
  j["recovery_band"] = {{"position_m", c.recovery_band.position_m}, {"angle_rad", c.recovery_band.angle_rad}};
  {
    const auto& m = c.model_check;
    j["model_check"] = {{"enabled", m.enabled},
                        {"computed_torque", toOrdered(m.computed_torque)},
                        {"amplitude", m.amplitude},
                        {"frequency", m.frequency},
                        {"t_end", m.t_end},
                        {"settle_time", m.settle_time},
                        {"tracking_tolerance", m.tracking_tolerance},
                        {"jacobian_tolerance", m.jacobian_tolerance},
                        {"residual_tolerance", m.residual_tolerance}};
  }
  j["fault"] = toString(c.fault);
  j["solver"] = engine::toString(c.solver);
  j["solver_iterations"] = c.solver_iterations;
  j["erp"] = c.erp;
  j["max_applied_impulse"] = c.max_applied_impulse;
  j["loop_projection"] = engine::toString(c.loop_projection);
  j["loop_error_limit"] = c.loop_error_limit;
  j["divergence_limit"] = c.divergence_limit;
  j["condition_warning"] = c.condition_warning;
  j["enforce_leg_limits"] = c.enforce_leg_limits;
  j["leg_stroke_limits"] = c.leg_stroke_limits;
  j["csv_stride"] = c.csv_stride;
  j["camera"] = toOrdered(c.camera);
  return j;
}

StewartScenarioConfig stewartConfigFromJson(const Json& j) {
  StewartScenarioConfig c;
  try {
    c.geometry = j.at("geometry").get<std::string>();
    c.dt = j.at("dt").get<double>();
    c.t_end = j.at("t_end").get<double>();
    c.q0 = j.at("q0").get<std::vector<double>>();
    c.qd = j.at("qd").get<std::vector<double>>();
    c.gravity = j.at("gravity").get<double>();
    c.runs = j.at("runs").get<std::vector<std::string>>();
    c.impulse.amplitude = j.at("impulse").at("amplitude").get<double>();
    c.impulse.t_on = j.at("impulse").at("t_on").get<double>();
    c.impulse.t_off = j.at("impulse").at("t_off").get<double>();
    c.gain_sets = j.at("gain_sets").get<std::vector<std::string>>();
    c.recovery_band.position_m = j.at("recovery_band").at("position_m").get<double>();
    c.recovery_band.angle_rad = j.at("recovery_band").at("angle_rad").get<double>();
    c.solver_iterations = j.at("solver_iterations").get<int>();
    c.erp = j.at("erp").get<double>();
    c.max_applied_impulse = j.at("max_applied_impulse").get<double>();
    c.loop_error_limit = j.at("loop_error_limit").get<double>();
    c.divergence_limit = j.at("divergence_limit").get<double>();
    c.condition_warning = j.at("condition_warning").get<double>();
    c.enforce_leg_limits = j.at("enforce_leg_limits").get<bool>();
    c.leg_stroke_limits = j.at("leg_stroke_limits").get<bool>();
    c.csv_stride = j.at("csv_stride").get<int>();
    const Json& m = j.at("model_check");
    c.model_check.enabled = m.at("enabled").get<bool>();
    c.model_check.amplitude = m.at("amplitude").get<std::vector<double>>();
    c.model_check.frequency = m.at("frequency").get<double>();
    c.model_check.t_end = m.at("t_end").get<double>();
    c.model_check.settle_time = m.at("settle_time").get<double>();
    c.model_check.tracking_tolerance = m.at("tracking_tolerance").get<double>();
    c.model_check.jacobian_tolerance = m.at("jacobian_tolerance").get<double>();
    c.model_check.residual_tolerance = m.at("residual_tolerance").get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(std::string("config: ") + e.what());
  }
  try {
    c.solver = engine::parseConstraintSolver(j.at("solver").get<std::string>());
    c.loop_projection = engine::parseLoopProjection(j.at("loop_projection").get<std::string>());
  } catch (const std::invalid_argument& e) {
    throw ConfigError(std::string("config: ") + e.what());
  }
  c.fault = parseStewartFault(j.at("fault").get<std::string>());
  c.model_check.computed_torque =
      fromOrdered<control::StewartComputedTorqueParams>(j.at("model_check").at("computed_torque"), "model_check.computed_torque");
  c.tcac = fromOrdered<control::TcacParams>(j.at("tcac"), "tcac");
  c.ac = fromOrdered<control::AcParams>(j.at("ac"), "ac");
  c.camera = fromOrdered<engine::Camera>(j.at("camera"), "camera");
  c.gain_set_overrides.clear();
  const Json& sets = j.at(kGainSetsKey);
  if (!sets.is_object()) throw ConfigError(std::string("config: '") + kGainSetsKey + "' must be an object");
  for (auto it = sets.begin(); it != sets.end(); ++it) {
    const std::string key = std::string(kGainSetsKey) + "." + it.key();
    if (!it.value().is_object()) throw ConfigError("config: '" + key + "' must be an object {note, tcac, ac}");
    StewartGainSet g;
    g.name = it.key();
    for (auto f = it.value().begin(); f != it.value().end(); ++f) {
      if (f.key() == "note") {
        if (!f.value().is_string()) throw ConfigError("config: '" + key + ".note' must be a string");
        g.note = f.value().get<std::string>();
      } else if (f.key() == "tcac" || f.key() == "ac") {
        if (!f.value().is_object())
          throw ConfigError("config: '" + key + "." + f.key() + "' must be an object (an override of '" + f.key() +
                            "')");
        (f.key() == "tcac" ? g.tcac : g.ac) = f.value();
      } else {
        throw ConfigError("config: unknown key '" + key + "." + f.key() + "' (a gain set has note, tcac, ac)");
      }
    }
    c.gain_set_overrides.push_back(std::move(g));
  }
  c.validate();
  return c;
}

}  // namespace fbsim::scenario
