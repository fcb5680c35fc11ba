#include "scenarios/stewart/stewart_config.hpp"

#include <cmath>
#include <set>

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

void requireVector6(const std::vector<double>& v, const std::string& key) {
  if (v.size() != 6) throw ConfigError("config: '" + key + "' must have 6 entries [X, Y, Z, beta, gamma, delta]");
  for (double x : v) require(std::isfinite(x), key, "be finite", x);
}

}  // namespace

engine::Camera StewartScenarioConfig::defaultCamera() {
  engine::Camera c;
  c.p_WC = Eigen::Vector3d(9.0, -9.0, 5.5);
  c.p_WT = Eigen::Vector3d(0.0, 0.0, 1.8);
  c.fov_y_deg = 40.0;
  return c;
}

void StewartScenarioConfig::validate() const {
  if (geometry.empty()) throw ConfigError("config: 'geometry' must name a preset");
  require(dt > 0.0 && dt <= 0.01, "dt", "be in (0, 0.01] s", dt);
  require(t_end > 0.0 && t_end <= 1e4, "t_end", "be in (0, 1e4] s", t_end);
  requireVector6(q0, "q0");
  requireVector6(qd, "qd");
  require(gravity >= 0.0 && gravity < 100.0, "gravity", "be in [0, 100) m/s^2", gravity);
  if (runs.empty()) throw ConfigError("config: 'runs' must name at least one run");
  std::set<std::string> seen;
  for (const auto& r : runs) {
    if (r != "tcac" && r != "ac" && r != "tcac_impulse" && r != "ac_impulse")
      throw ConfigError("config: 'runs': unknown run '" + r + "' (tcac, ac, tcac_impulse, ac_impulse)");
    if (!seen.insert(r).second) throw ConfigError("config: 'runs': '" + r + "' appears twice");
  }
  require(std::isfinite(impulse.amplitude), "impulse.amplitude", "be finite", impulse.amplitude);
  require(impulse.t_on >= 0.0 && impulse.t_off > impulse.t_on, "impulse.t_off", "be later than impulse.t_on >= 0",
          impulse.t_off);
  require(solver_iterations >= 1 && solver_iterations <= 10000, "solver_iterations", "be in [1, 10000]",
          solver_iterations);
  require(erp >= 0.0 && erp <= 1.0, "erp", "be in [0, 1]", erp);
  require(max_applied_impulse > 0.0, "max_applied_impulse", "be positive", max_applied_impulse);
  require(loop_error_limit > 0.0, "loop_error_limit", "be positive", loop_error_limit);
  require(divergence_limit > 0.0, "divergence_limit", "be positive", divergence_limit);
  require(condition_warning >= 1.0, "condition_warning", "be >= 1", condition_warning);
  require(csv_stride >= 1, "csv_stride", "be >= 1", csv_stride);
  try {
    tcac.validate();
    ac.validate();
    engine::validateCamera(camera);
  } catch (const std::exception& e) {
    throw ConfigError(std::string("config: ") + e.what());
  }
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
  j["solver"] = engine::toString(c.solver);
  j["solver_iterations"] = c.solver_iterations;
  j["erp"] = c.erp;
  j["max_applied_impulse"] = c.max_applied_impulse;
  j["loop_projection"] = engine::toString(c.loop_projection);
  j["loop_error_limit"] = c.loop_error_limit;
  j["divergence_limit"] = c.divergence_limit;
  j["condition_warning"] = c.condition_warning;
  j["enforce_leg_limits"] = c.enforce_leg_limits;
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
    c.solver_iterations = j.at("solver_iterations").get<int>();
    c.erp = j.at("erp").get<double>();
    c.max_applied_impulse = j.at("max_applied_impulse").get<double>();
    c.loop_error_limit = j.at("loop_error_limit").get<double>();
    c.divergence_limit = j.at("divergence_limit").get<double>();
    c.condition_warning = j.at("condition_warning").get<double>();
    c.enforce_leg_limits = j.at("enforce_leg_limits").get<bool>();
    c.csv_stride = j.at("csv_stride").get<int>();
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(std::string("config: ") + e.what());
  }
  try {
    c.solver = engine::parseConstraintSolver(j.at("solver").get<std::string>());
  } catch (const std::invalid_argument& e) {
    throw ConfigError(std::string("config: ") + e.what());
  }
  c.tcac = fromOrdered<control::TcacParams>(j.at("tcac"), "tcac");
  c.ac = fromOrdered<control::AcParams>(j.at("ac"), "ac");
  c.camera = fromOrdered<engine::Camera>(j.at("camera"), "camera");
  c.validate();
  return c;
}

}  // namespace fbsim::scenario
    c.loop_projection = engine::parseLoopProjection(j.at("loop_projection").get<std::string>());
