// libFuzzer target: the scenario config reader (scenarios/common/config): a config file's
// text, then --set assignments, then the conversion to a struct.
//
// Input: the config file's text, then zero or more "--set" assignments, each after a NUL
// byte ("{...}\0a.b=1\0c=[2]"). Every step may refuse the input with ConfigError; anything
// else escaping, a crash, or a merged config that no longer has the defaults' shape is a
// finding.

#include "scenarios/common/config.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

using fbsim::scenario::Json;

// Defaults with every kind of value the scenarios use, nested as they nest.
const Json& defaults() {
  static const Json d = Json::parse(R"({
    "t_end": 10.0,
    "steps": 100,
    "name": "run",
    "verbose": false,
    "gains": [1.0, 2.0, 3.0],
    "counts": [1, 2],
    "matrix": [[1.0, 0.0], [0.0, 1.0]],
    "names": ["a", "b"],
    "empty": [],
    "anything": null,
    "controller": {"k_p": 5.0, "law": "pd", "q0": [0.1, 0.2, 0.3], "inner": {"eps": 0.1, "n": 3, "deep": {"x": 1.0}}}
  })");
  return d;
}

// A struct read from the resolved config, with a fixed-size array (std::array: nlohmann
// throws "array index 2 is out of range" on a shorter one) as the scenarios have.
struct Inner {
  double eps = 0.1;
  int n = 3;
};
struct Controller {
  double k_p = 5.0;
  std::string law = "pd";
  std::array<double, 3> q0{0.1, 0.2, 0.3};
  Inner inner;
};
struct FuzzConfig {
  double t_end = 10.0;
  int steps = 100;
  std::vector<double> gains{1.0, 2.0, 3.0};
  std::array<std::array<double, 2>, 2> matrix{{{1.0, 0.0}, {0.0, 1.0}}};
  Controller controller;
};

void to_json(Json& j, const Inner& v) { j = Json{{"eps", v.eps}, {"n", v.n}, {"deep", {{"x", 1.0}}}}; }
void from_json(const Json& j, Inner& v) {
  j.at("eps").get_to(v.eps);
  j.at("n").get_to(v.n);
}
void to_json(Json& j, const Controller& v) { j = Json{{"k_p", v.k_p}, {"law", v.law}, {"q0", v.q0}, {"inner", v.inner}}; }
void from_json(const Json& j, Controller& v) {
  j.at("k_p").get_to(v.k_p);
  j.at("law").get_to(v.law);
  j.at("q0").get_to(v.q0);
  j.at("inner").get_to(v.inner);
}
void to_json(Json& j, const FuzzConfig& v) {
  j = Json{{"t_end", v.t_end}, {"steps", v.steps}, {"gains", v.gains}, {"matrix", v.matrix}, {"controller", v.controller}};
}
void from_json(const Json& j, FuzzConfig& v) {
  j.at("t_end").get_to(v.t_end);
  j.at("steps").get_to(v.steps);
  j.at("gains").get_to(v.gains);
  j.at("matrix").get_to(v.matrix);
  j.at("controller").get_to(v.controller);
}

// The merge keeps the defaults' keys and kinds of value (the type rules of mergeConfig).
bool sameShape(const Json& def, const Json& got) {
  if (def.is_null()) return true;
  if (def.is_object()) {
    if (!got.is_object() || got.size() != def.size()) return false;
    for (auto it = def.begin(); it != def.end(); ++it) {
      const auto g = got.find(it.key());
      if (g == got.end() || !sameShape(it.value(), *g)) return false;
    }
    return true;
  }
  if (def.is_number_integer()) return got.is_number_integer();
  if (def.is_number()) return got.is_number();
  if (def.is_array()) {
    if (!got.is_array()) return false;
    if (!def.empty())
      for (const auto& e : got)
        if (!sameShape(def.front(), e)) return false;
    return true;
  }
  return def.type() == got.type();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts;
  for (std::size_t begin = 0;;) {
    const auto nul = input.find('\0', begin);
    parts.push_back(input.substr(begin, nul == std::string::npos ? std::string::npos : nul - begin));
    if (nul == std::string::npos) break;
    begin = nul + 1;
  }
  try {
    Json config = fbsim::scenario::mergeConfig(defaults(), fbsim::scenario::parseJsonText(parts[0], "fuzz.json"), "fuzz.json");
    for (std::size_t k = 1; k < parts.size(); ++k) fbsim::scenario::applySetting(config, parts[k]);
    if (!sameShape(defaults(), config)) std::abort();
    (void)config.dump(2);  // as config.json is written: must not throw (UTF-8)
    (void)fbsim::scenario::configFromJson<FuzzConfig>(config, "fuzz config");
  } catch (const fbsim::scenario::ConfigError& e) {
    // Refused, as it should be: the message must name where.
    const std::string msg = e.what();
    if (msg.find("fuzz") == std::string::npos && msg.find("--set") == std::string::npos) std::abort();
  }
  return 0;
}
