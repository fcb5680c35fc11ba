#include "scenarios/sweep/sweep_scenarios.hpp"

#include "scenarios/arm2_delay/arm2_delay_config.hpp"
#include "scenarios/arm2_delay/arm2_delay_run.hpp"
#include "scenarios/arm3_coupled/arm3_coupled_config.hpp"
#include "scenarios/arm3_coupled/arm3_coupled_run.hpp"
#include "scenarios/common/config_archive.hpp"
#include "scenarios/common/interrupt.hpp"
#include "scenarios/common/output.hpp"
#include "scenarios/stewart/stewart_config.hpp"
#include "scenarios/stewart/stewart_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <exception>
#include <limits>
#include <mutex>
#include <stdexcept>

namespace fbsim::scenario::sweep {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// A number of a summary (null or absent -> NaN).
double num(const Json& j) { return j.is_number() ? j.get<double>() : kNaN; }
double numAt(const Json& j, std::initializer_list<const char*> path) {
  const Json* n = &j;
  for (const char* k : path) {
    if (!n->is_object() || !n->contains(k)) return kNaN;
    n = &(*n)[k];
  }
  return num(*n);
}
double maxOf(const Json& arr) {
  double m = kNaN;
  if (!arr.is_array()) return m;
  for (const auto& v : arr)
    if (v.is_number()) m = std::isnan(m) ? v.get<double>() : std::max(m, v.get<double>());
  return m;
}

/// The scenario's config mechanism for the points: defaults, the base, then the patches,
/// each source read on its own first (errors name it), then all in one pass (as
/// resolveConfigStruct does for --config and --set).
template <class T>
class PointConfigs {
 public:
  PointConfigs(const Json& base, const std::string& source) {
    T scratch = defaults_;
    readConfig(base, scratch, source + ": base");
    ConfigReader::mergeKeep(base_, base);
    T b = defaults_;
    readConfig(base_, b, source + ": base");
    resolved_ = toConfigJson(b);
  }
  [[nodiscard]] const Json& resolved() const { return resolved_; }
  [[nodiscard]] T build(const Patches& patches) const {
    Json overrides = base_;
    for (const auto& [where, patch] : patches) {
      T scratch = defaults_;
      readConfig(patch, scratch, where);
      ConfigReader::mergeKeep(overrides, patch);
    }
    T out = defaults_;
    readConfig(overrides, out, "config");
    return out;
  }

 private:
  T defaults_{};
  Json base_ = Json::object();
  Json resolved_;
};

/// What every adapter does around its runs: time the point, turn a failing run into a
/// recorded outcome (Interrupted passes: it is not a std::exception).
struct PointTimer {
  std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
  double cpu = threadCpuSeconds();
  void finish(PointResult& r) const {
    r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall).count();
    r.cpu_seconds = threadCpuSeconds() - cpu;
  }
};

void addReason(PointResult& r, const std::string& who, const std::string& why) {
  if (!r.stop_reason.empty()) r.stop_reason += "; ";
  r.stop_reason += who.empty() ? why : who + ": " + why;
}

/// One point's result while its runs go: every metric NaN until a run fills it; a run (or
/// the point's config) that throws fails the point, its reason recorded under the run's
/// name, and the other runs still go. Interrupted passes through (not a std::exception).
class PointRun {
 public:
  explicit PointRun(std::size_t metric_count) { result_.metrics.assign(metric_count, kNaN); }
  PointResult& result() { return result_; }
  /// The metrics of run `run` (`per_run` of them from column per_run * run).
  double* metrics(std::size_t run, std::size_t per_run) { return &result_.metrics[per_run * run]; }
  /// Runs `body`; a std::exception fails the point, recorded as "<who>: <what>" (who "":
  /// the whole point), and gives false.
  template <class Body>
  bool attempt(const std::string& who, Body&& body) {
    try {
      body();
      return true;
    } catch (const std::exception& e) {
      failed_ = true;
      addReason(result_, who, e.what());
      return false;
    }
  }
  /// A run that ended early (a stop, not an error): the point is "stopped".
  void stopped(const std::string& who, const std::string& why) {
    stopped_ = true;
    addReason(result_, who, why);
  }
  PointResult finish() {
    result_.outcome = failed_ ? "failed" : stopped_ ? "stopped" : "completed";
    timer_.finish(result_);
    return std::move(result_);
  }

 private:
  PointTimer timer_;  // started first: the point's time includes building its config
  PointResult result_;
  bool failed_ = false, stopped_ = false;
};

// ---- arm2_delay ---------------------------------------------------------------------------

class Arm2Sweep final : public SweepScenario {
 public:
  explicit Arm2Sweep(const SweepSpec& spec) : configs_(spec.base, spec.source) {
    const arm2::Arm2DelayConfig base = configs_.build({});
    for (const auto& c : base.cases) {
      cases_.push_back(c.name);
      for (const char* m : {"settling_time_s", "l2_ratio", "final_error_rad", "max_abs_tau_Nm", "thetahat_final_kg",
                            "sharp_max_residual"})
        metrics_.push_back(c.name + "." + m);
    }
  }
  const Json& resolvedBase() const override { return configs_.resolved(); }
  const std::vector<std::string>& metricNames() const override { return metrics_; }
  void check(const Patches& patches) const override { checked(patches); }
  PointResult run(const Patches& patches, bool keep_summaries) const override {
    PointRun p(metrics_.size());
    p.attempt("", [&] {
      const arm2::Arm2DelayConfig cfg = checked(patches);
      for (std::size_t i = 0; i < cfg.cases.size(); ++i) {
        const auto& c = cfg.cases[i];
        p.attempt(c.name, [&] {
          const arm2::Arm2CaseResult res = arm2::runArm2Case(cfg, c, {}, /*progress=*/false);
          const Json& s = res.summary;
          double* m = p.metrics(i, 6);
          m[0] = numAt(s, {"settling_time_s", "value"});
          m[1] = numAt(s, {"l2_gain", "ratio_sqrt_int_z2_over_int_w2"});
          m[2] = numAt(s, {"final_position_error_rad", "max_abs"});
          m[3] = maxOf(s["max_abs_tau_Nm"]["joint"]);
          m[4] = numAt(s, {"thetahat_kg", "final"});
          m[5] = numAt(s, {"dissipation_4_11", "sharp_max_residual"});
          if (keep_summaries) p.result().summaries.emplace_back(c.name + "/summary.json", s);
        });
      }
    });
    return p.finish();
  }

 private:
  arm2::Arm2DelayConfig checked(const Patches& patches) const {
    arm2::Arm2DelayConfig cfg = configs_.build(patches);
    arm2::validateArm2DelayConfig(cfg);
    std::vector<std::string> names;
    for (const auto& c : cfg.cases) names.push_back(c.name);
    if (names != cases_) throw ConfigError("config: the point's cases differ from the base's (a sweep varies numbers only)");
    return cfg;
  }
  PointConfigs<arm2::Arm2DelayConfig> configs_;
  std::vector<std::string> cases_;
  std::vector<std::string> metrics_;
};

// ---- arm3_coupled -------------------------------------------------------------------------

class Arm3Sweep final : public SweepScenario {
 public:
  explicit Arm3Sweep(const SweepSpec& spec) : configs_(spec.base, spec.source) {
    const Arm3CoupledConfig base = configs_.build({});
    controllers_ = base.evaluation.controllers;
    for (const auto& c : controllers_)
      for (const char* m : {"rms_error_rad", "max_error_rad", "rms_second_half_rad", "final_error_rad", "int_tau2_N2m2s",
                            "max_abs_tau_Nm"})
        metrics_.push_back(c + "." + m);
  }
  const Json& resolvedBase() const override { return configs_.resolved(); }
  const std::vector<std::string>& metricNames() const override { return metrics_; }
  void check(const Patches& patches) const override { checked(patches); }
  PointResult run(const Patches& patches, bool keep_summaries) const override {
    PointRun p(metrics_.size());
    p.attempt("", [&] {
      const Arm3CoupledConfig cfg = checked(patches);
      for (std::size_t i = 0; i < controllers_.size(); ++i) {
        const std::string& name = controllers_[i];
        p.attempt(name, [&] {
          const Arm3RunResult res = runArm3Coupled(cfg, control::parseArm3ControllerKind(name), std::nullopt, false);
          const Json& s = res.summary;
          double* m = p.metrics(i, 6);
          m[0] = numAt(s, {"tracking", "rms_norm_after_t_start_rad"});
          m[1] = numAt(s, {"tracking", "max_norm_after_t_start_rad"});
          m[2] = numAt(s, {"tracking", "rms_norm_second_half_rad"});
          m[3] = numAt(s, {"tracking", "final_error_norm_rad"});
          m[4] = numAt(s, {"effort", "integral_tau_squared_N2m2s"});
          m[5] = maxOf(s["effort"]["max_abs_tau_Nm"]);
          if (keep_summaries) p.result().summaries.emplace_back(name + "/summary.json", s);
        });
      }
    });
    return p.finish();
  }

 private:
  Arm3CoupledConfig checked(const Patches& patches) const {
    Arm3CoupledConfig cfg = configs_.build(patches);
    cfg.validate();
    if (cfg.evaluation.controllers != controllers_)
      throw ConfigError("config: the point's evaluation.controllers differ from the base's");
    return cfg;
  }
  PointConfigs<Arm3CoupledConfig> configs_;
  std::vector<std::string> controllers_;
  std::vector<std::string> metrics_;
};

// ---- stewart --------------------------------------------------------------------------------

std::mutex& dantzigMutex() {
  static std::mutex m;
  return m;
}

class StewartSweep final : public SweepScenario {
 public:
  static constexpr int kPerRun = 8;
  explicit StewartSweep(const SweepSpec& spec) : configs_(spec.base, spec.source) {
    const StewartScenarioConfig base = configs_.build({});
    const bool one_set = base.gain_sets.size() == 1;
    for (const auto& set : base.gain_sets) {
      for (const auto& run : base.runs) {
        const std::string prefix = one_set ? run : set + "/" + run;
        runs_.push_back({set, run, prefix});
        for (const char* m : {"completed", "stopped_at_s", "convergence_1pct_s", "convergence_1mm_1mrad_s",
                              "final_error_norm", "iae_sum", "commanded_max_abs_tau_N", "saturation_steps"})
          metrics_.push_back(prefix + "." + m);
      }
    }
    for (const auto& set : base.gain_sets) {
      const auto has = [&](const char* r) { return std::find(base.runs.begin(), base.runs.end(), r) != base.runs.end(); };
      if (has("tcac") && has("ac")) {
        differences_.push_back(set);
        metrics_.push_back((one_set ? std::string() : set + ".") + "tcac_minus_ac_convergence_1pct_s");
      }
    }
  }
  const Json& resolvedBase() const override { return configs_.resolved(); }
  const std::vector<std::string>& metricNames() const override { return metrics_; }
  void check(const Patches& patches) const override { checked(patches); }
  PointResult run(const Patches& patches, bool keep_summaries) const override {
    PointRun p(metrics_.size());
    p.attempt("", [&] {
      const StewartScenarioConfig cfg = checked(patches);
      // Bullet's Dantzig LCP solver reports failure through a global flag (s_error in
      // btDantzigLCP.cpp, written and read by every solve): two such worlds stepping at
      // once in one process could see each other's flag. Points with solver mlcp_dantzig
      // therefore run one at a time per process (MPI ranks are processes: unaffected).
      std::unique_lock<std::mutex> dantzig_lock(dantzigMutex(), std::defer_lock);
      if (cfg.solver == engine::ConstraintSolverType::kMlcpDantzig) dantzig_lock.lock();
      for (std::size_t i = 0; i < runs_.size(); ++i) {
        const RunName& rn = runs_[i];
        double* m = p.metrics(i, kPerRun);
        const bool ran = p.attempt(rn.prefix, [&] {
          const StewartRunResult res = runStewart(cfg, rn.set, rn.run, {}, nullptr, /*show_progress=*/false);
          const Json& s = res.summary;
          const bool completed = s["outcome"] == "completed";
          if (!completed)
            p.stopped(rn.prefix, s["stop_reason"].is_string() ? s["stop_reason"].get<std::string>() : "stopped");
          m[0] = completed ? 1.0 : 0.0;
          m[1] = num(s["stopped_at_s"]);
          m[2] = numAt(s, {"convergence", "to_1_percent_of_initial_error_s", "overall"});
          m[3] = numAt(s, {"convergence", "to_1mm_1mrad_s", "overall"});
          m[4] = num(s["final_error_norm"]);
          double iae = 0.0;
          for (const auto& [k, v] : s["iae"].items()) {
            (void)k;
            iae += num(v);
          }
          m[5] = roundForOutput(iae);
          m[6] = numAt(s, {"forces", "commanded_max_abs_N"});
          m[7] = numAt(s, {"forces", "saturation", "steps_any_leg"});
          if (keep_summaries) p.result().summaries.emplace_back(rn.set + "/" + rn.run + "/summary.json", s);
        });
        if (!ran) m[0] = 0.0;
      }
      // TCAC minus AC, 1 % convergence time, per gain set that ran both.
      std::vector<double>& metrics = p.result().metrics;
      std::size_t col = kPerRun * runs_.size();
      for (const auto& set : differences_) {
        double t_tcac = kNaN, t_ac = kNaN;
        for (std::size_t i = 0; i < runs_.size(); ++i) {
          if (runs_[i].set != set) continue;
          if (runs_[i].run == "tcac") t_tcac = metrics[kPerRun * i + 2];
          if (runs_[i].run == "ac") t_ac = metrics[kPerRun * i + 2];
        }
        metrics[col++] = roundForOutput(t_tcac - t_ac);
      }
    });
    return p.finish();
  }

 private:
  struct RunName {
    std::string set, run, prefix;
  };
  StewartScenarioConfig checked(const Patches& patches) const {
    StewartScenarioConfig cfg = configs_.build(patches);
    cfg.validate();
    for (const auto& set : cfg.gain_sets) {
      (void)cfg.tcacParams(set);
      (void)cfg.acParams(set);
    }
    std::vector<std::string> names;
    for (const auto& set : cfg.gain_sets)
      for (const auto& run : cfg.runs) names.push_back(set + "/" + run);
    std::vector<std::string> expected;
    for (const auto& rn : runs_) expected.push_back(rn.set + "/" + rn.run);
    if (names != expected) throw ConfigError("config: the point's gain_sets / runs differ from the base's");
    return cfg;
  }
  PointConfigs<StewartScenarioConfig> configs_;
  std::vector<RunName> runs_;
  std::vector<std::string> differences_;
  std::vector<std::string> metrics_;
};

}  // namespace

Json toJson(const PointResult& r) {
  Json j;
  j["index"] = r.index;
  j["outcome"] = r.outcome;
  j["stop_reason"] = r.stop_reason;
  Json m = Json::array();
  for (double v : r.metrics) m.push_back(std::isfinite(v) ? Json(v) : Json(nullptr));
  j["metrics"] = m;
  j["wall_seconds"] = r.wall_seconds;
  j["cpu_seconds"] = r.cpu_seconds;
  if (!r.summaries.empty()) {
    Json s = Json::object();
    for (const auto& [path, content] : r.summaries) s[path] = content;
    j["summaries"] = s;
  }
  return j;
}

PointResult pointResultFromJson(const Json& j, std::size_t metric_count) {
  PointResult r;
  try {
    r.index = j.at("index").get<std::int64_t>();
    r.outcome = j.at("outcome").get<std::string>();
    r.stop_reason = j.at("stop_reason").get<std::string>();
    const Json& m = j.at("metrics");
    if (!m.is_array() || m.size() != metric_count)
      throw std::runtime_error("expected " + std::to_string(metric_count) + " metrics");
    for (const auto& v : m) r.metrics.push_back(v.is_null() ? kNaN : v.get<double>());
    r.wall_seconds = j.at("wall_seconds").get<double>();
    r.cpu_seconds = j.at("cpu_seconds").get<double>();
    if (j.contains("summaries"))
      for (const auto& [path, content] : j.at("summaries").items()) r.summaries.emplace_back(path, content);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("not a point result: ") + e.what());
  }
  if (r.outcome != "completed" && r.outcome != "stopped" && r.outcome != "failed")
    throw std::runtime_error("not a point result: outcome '" + r.outcome + "'");
  return r;
}

std::unique_ptr<SweepScenario> makeSweepScenario(const SweepSpec& spec) {
  if (spec.scenario == "arm2_delay") return std::make_unique<Arm2Sweep>(spec);
  if (spec.scenario == "arm3_coupled") return std::make_unique<Arm3Sweep>(spec);
  if (spec.scenario == "stewart") return std::make_unique<StewartSweep>(spec);
  throw ConfigError(spec.source + ": 'scenario' must be one of stewart, arm2_delay, arm3_coupled");
}

}  // namespace fbsim::scenario::sweep
