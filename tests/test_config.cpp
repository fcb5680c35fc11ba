// scenarios/common/config: merging user overrides into defaults key by key, the type
// rules, "--set a.b=VALUE", resolving defaults + file + settings, and JSON files.

#include "scenarios/common/config.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

#include <array>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace fbsim::scenario {
namespace {

namespace fs = std::filesystem;

using fbsim::testing::TempDir;
using fbsim::testing::writeFile;

// Defaults with every kind of value, nested twice.
Json defaults() {
  return Json::parse(R"({
    "t_end": 10.0,
    "steps": 100,
    "name": "run",
    "verbose": false,
    "gains": [1.0, 2.0, 3.0],
    "counts": [1, 2],
    "anything": null,
    "controller": {"k_p": 5.0, "law": "pd", "inner": {"eps": 0.1, "n": 3}}
  })");
}

std::string mergeError(const Json& overrides, const std::string& where = "user.json") {
  try {
    (void)mergeConfig(defaults(), overrides, where);
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected ConfigError for " << overrides.dump();
  return {};
}

TEST(MergeConfig, EmptyOverridesKeepDefaults) {
  EXPECT_EQ(mergeConfig(defaults(), Json::object(), "x"), defaults());
}

TEST(MergeConfig, NestedKeysReplacedOneByOne) {
  const Json out = mergeConfig(defaults(), Json::parse(R"({"controller": {"inner": {"eps": 0.5}}, "steps": 7})"), "x");
  EXPECT_EQ(out["controller"]["inner"]["eps"], 0.5);
  EXPECT_EQ(out["controller"]["inner"]["n"], 3);  // sibling kept
  EXPECT_EQ(out["controller"]["k_p"], 5.0);
  EXPECT_EQ(out["controller"]["law"], "pd");
  EXPECT_EQ(out["steps"], 7);
  EXPECT_EQ(out["t_end"], 10.0);
  // Key order of the defaults is kept (the resolved config prints in a fixed order).
  std::vector<std::string> keys;
  for (auto it = out.begin(); it != out.end(); ++it) keys.push_back(it.key());
  std::vector<std::string> expected;
  const Json d = defaults();
  for (auto it = d.begin(); it != d.end(); ++it) expected.push_back(it.key());
  EXPECT_EQ(keys, expected);
}

TEST(MergeConfig, ArraysReplacedWhole) {
  const Json out = mergeConfig(defaults(), Json::parse(R"({"gains": [4.0], "counts": [5, 6, 7]})"), "x");
  EXPECT_EQ(out["gains"], Json::parse("[4.0]"));
  EXPECT_EQ(out["counts"], Json::parse("[5, 6, 7]"));
  EXPECT_EQ(mergeConfig(defaults(), Json::parse(R"({"gains": []})"), "x")["gains"], Json::array());
}

TEST(MergeConfig, UnknownKeyNamesTheDottedPath) {
  std::string msg = mergeError(Json::parse(R"({"controller": {"inner": {"epsilon": 1.0}}})"));
  EXPECT_CONTAINS(msg, "user.json");
  EXPECT_CONTAINS(msg, "unknown key 'controller.inner.epsilon'");
  msg = mergeError(Json::parse(R"({"t_stop": 1.0})"));
  EXPECT_CONTAINS(msg, "unknown key 't_stop'");
}

TEST(MergeConfig, TypeMismatchesNameKeyAndType) {
  struct Case {
    const char* overrides;
    const char* key;
    const char* must;
  };
  const Case cases[] = {
      {R"({"t_end": "long"})", "'t_end'", "must be a number"},
      {R"({"t_end": true})", "'t_end'", "must be a number"},
      {R"({"steps": 2.5})", "'steps'", "must be an integer"},  // a real may not stand for an integer
      {R"({"steps": 2.0})", "'steps'", "must be an integer"},
      {R"({"name": 3})", "'name'", "must be a string"},
      {R"({"verbose": 1})", "'verbose'", "must be true or false"},
      {R"({"gains": 1.0})", "'gains'", "must be an array"},
      {R"({"gains": ["a"]})", "'gains'", "must be an array"},  // element type checked
      {R"({"counts": [1, 2.5]})", "'counts'", "must be an array"},
      {R"({"controller": 5})", "'controller'", "must be an object"},
      {R"({"controller": {"inner": {"n": "three"}}})", "'controller.inner.n'", "must be an integer"},
      {R"({"controller": {"inner": {"eps": {}}}})", "'controller.inner.eps'", "must be a number"},
  };
  for (const auto& c : cases) {
    const std::string msg = mergeError(Json::parse(c.overrides));
    EXPECT_CONTAINS(msg, c.key);
    EXPECT_CONTAINS(msg, c.must);
    EXPECT_CONTAINS(msg, "user.json");
  }
}

TEST(MergeConfig, IntegerMayStandForReal) {
  const Json out = mergeConfig(defaults(), Json::parse(R"({"t_end": 3, "gains": [1, 2.5]})"), "x");
  EXPECT_EQ(out["t_end"].get<double>(), 3.0);
  EXPECT_EQ(out["gains"][0].get<double>(), 1.0);
  EXPECT_EQ(out["gains"][1].get<double>(), 2.5);
}

TEST(MergeConfig, NullDefaultTakesAnyValue) {
  EXPECT_EQ(mergeConfig(defaults(), Json::parse(R"({"anything": [1, "a"]})"), "x")["anything"], Json::parse(R"([1, "a"])"));
  EXPECT_EQ(mergeConfig(defaults(), Json::parse(R"({"anything": "text"})"), "x")["anything"], "text");
}

TEST(MergeConfig, OverridesMustBeAnObject) {
  for (const char* bad : {"[1, 2]", "3", "\"x\"", "null"}) {
    try {
      (void)mergeConfig(defaults(), Json::parse(bad), "bad.json");
      FAIL() << bad;
    } catch (const ConfigError& e) {
      EXPECT_CONTAINS(e.what(), "bad.json");
      EXPECT_CONTAINS(e.what(), "JSON object");
    }
  }
}

TEST(MergeConfig, FailedMergeLeavesDefaultsUntouched) {
  const Json d = defaults();
  EXPECT_THROW((void)mergeConfig(d, Json::parse(R"({"steps": 5, "nope": 1})"), "x"), ConfigError);
  EXPECT_EQ(d, defaults());
}

// ---------------------------------------------------------------------------------------

TEST(ApplySetting, NestedNumber) {
  Json c = defaults();
  applySetting(c, "controller.inner.eps=3");  // an integer for a real: allowed
  EXPECT_EQ(c["controller"]["inner"]["eps"].get<double>(), 3.0);
  applySetting(c, "controller.inner.n=4");
  EXPECT_EQ(c["controller"]["inner"]["n"], 4);
  applySetting(c, "t_end=0.25");
  EXPECT_EQ(c["t_end"], 0.25);
  EXPECT_EQ(c["controller"]["k_p"], 5.0);  // others untouched
}

TEST(ApplySetting, ValuesParsedAsJson) {
  Json c = defaults();
  applySetting(c, "verbose=true");
  EXPECT_EQ(c["verbose"], true);
  applySetting(c, "gains=[0.5, 1e-3]");
  EXPECT_EQ(c["gains"], Json::parse("[0.5, 0.001]"));
  applySetting(c, "name=\"quoted\"");
  EXPECT_EQ(c["name"], "quoted");
  applySetting(c, "controller={\"law\": \"pid\"}");
  EXPECT_EQ(c["controller"]["law"], "pid");
  EXPECT_EQ(c["controller"]["k_p"], 5.0);
}

TEST(ApplySetting, StringFallback) {
  Json c = defaults();
  applySetting(c, "controller.law=pre_feedback");  // not JSON: taken as a string
  EXPECT_EQ(c["controller"]["law"], "pre_feedback");
  applySetting(c, "name=/tmp/a b=c.urdf");  // only the first '=' splits
  EXPECT_EQ(c["name"], "/tmp/a b=c.urdf");
  applySetting(c, "name=");
  EXPECT_EQ(c["name"], "");
}

TEST(ApplySetting, StringFallbackStillTypeChecked) {
  Json c = defaults();
  try {
    applySetting(c, "t_end=long");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(e.what(), "--set t_end");
    EXPECT_CONTAINS(e.what(), "'t_end' must be a number");
  }
  EXPECT_THROW(applySetting(c, "steps=1.5"), ConfigError);
  EXPECT_THROW(applySetting(c, "verbose=yes"), ConfigError);
}

TEST(ApplySetting, UnknownKeyNamesPath) {
  Json c = defaults();
  try {
    applySetting(c, "controller.inner.gamma=1");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(e.what(), "unknown key 'controller.inner.gamma'");
  }
  // A scalar cannot be descended into.
  EXPECT_THROW(applySetting(c, "t_end.x=1"), ConfigError);
  EXPECT_EQ(c, defaults());  // failed settings change nothing
}

TEST(ApplySetting, BadSyntax) {
  Json c = defaults();
  for (const char* bad : {"t_end", "=3", ""}) {
    try {
      applySetting(c, bad);
      FAIL() << "'" << bad << "'";
    } catch (const ConfigError& e) {
      EXPECT_CONTAINS(e.what(), "expected KEY=VALUE");
      EXPECT_CONTAINS(e.what(), "'" + std::string(bad) + "'");
    }
  }
  EXPECT_EQ(c, defaults());
}

// ---------------------------------------------------------------------------------------

TEST(ResolveConfig, DefaultsThenFileThenSettings) {
  const TempDir tmp;
  const fs::path file = tmp.path() / "user.json";
  writeFile(file, R"({"t_end": 2.0, "steps": 50, "controller": {"law": "pid"}})");
  const Json out = resolveConfig(defaults(), file, {"steps=60", "controller.inner.n=9"});
  EXPECT_EQ(out["t_end"], 2.0);              // from the file
  EXPECT_EQ(out["steps"], 60);               // the setting wins over the file
  EXPECT_EQ(out["controller"]["law"], "pid");
  EXPECT_EQ(out["controller"]["inner"]["n"], 9);
  EXPECT_EQ(out["name"], "run");             // default
  // Later settings win over earlier ones.
  EXPECT_EQ(resolveConfig(defaults(), file, {"steps=1", "steps=2"})["steps"], 2);
}

TEST(ResolveConfig, NoFile) {
  EXPECT_EQ(resolveConfig(defaults(), {}, {}), defaults());
  EXPECT_EQ(resolveConfig(defaults(), {}, {"name=x"})["name"], "x");
}

TEST(ResolveConfig, FileErrorsNameTheFile) {
  const TempDir tmp;
  const fs::path file = tmp.path() / "typo.json";
  writeFile(file, R"({"controller": {"kp": 1.0}})");
  try {
    (void)resolveConfig(defaults(), file, {});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(e.what(), file.string());
    EXPECT_CONTAINS(e.what(), "unknown key 'controller.kp'");
  }
}

TEST(LoadJsonFile, ReadsValidFile) {
  const TempDir tmp;
  const fs::path file = tmp.path() / "ok.json";
  writeFile(file, R"({"b": 1, "a": [true, null]})");
  const Json j = loadJsonFile(file);
  EXPECT_EQ(j["b"], 1);
  EXPECT_EQ(j["a"], Json::parse("[true, null]"));
  EXPECT_EQ(j.begin().key(), "b");  // ordered: file order kept
}

TEST(LoadJsonFile, InvalidJsonNamesTheFile) {
  const TempDir tmp;
  const fs::path file = tmp.path() / "broken.json";
  writeFile(file, "{\"t_end\": 2.0,\n \"steps\": }\n");
  try {
    (void)loadJsonFile(file);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(e.what(), file.string());
    EXPECT_CONTAINS(e.what(), "invalid JSON");
    EXPECT_CONTAINS(e.what(), "line 2");  // nlohmann's parse error says where
  }
}

TEST(LoadJsonFile, MissingFileNamesTheFile) {
  const TempDir tmp;
  const fs::path file = tmp.path() / "absent.json";
  try {
    (void)loadJsonFile(file);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(e.what(), file.string());
    EXPECT_CONTAINS(e.what(), "cannot open");
  }
}

TEST(Require, MessageNamesKeyAndValue) {
  EXPECT_NO_THROW(require(true, "x", "be positive", -1.0));
  try {
    require(false, "controller.gamma", "be positive", -2.5);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(e.what(), "'controller.gamma' must be positive (got -2.5)");
  }
}

// ---------------------------------------------------------------------------------------
// Hostile input (issue 13, items 3 and 10; docs/reliability.md, "Parsers").

std::string nested(int levels, const std::string& inner = "") {
  return std::string(static_cast<std::size_t>(levels), '[') + inner + std::string(static_cast<std::size_t>(levels), ']');
}

template <class F>
std::string configError(F&& f) {
  return fbsim::testing::requiredMessage<ConfigError>(f, "ConfigError");
}

TEST(ConfigLimits, ValueNested100kLevelsInAFileIsRefusedNamingFileAndLine) {
  // Used to crash stewart and arm2_delay: the type error's message dumped the value
  // recursively and overflowed the stack.
  const TempDir tmp;
  const fs::path file = tmp.path() / "deep.json";
  writeFile(file, "{\n  \"t_end\": 1.0,\n  \"gains\": " + nested(100000, "1.0") + "\n}\n");
  const std::string msg = configError([&] { (void)resolveConfig(defaults(), file, {}); });
  EXPECT_CONTAINS(msg, file.string());
  EXPECT_CONTAINS(msg, "line 3");
  EXPECT_CONTAINS(msg, "nested deeper than 64 levels");
}

TEST(ConfigLimits, NestingUpToTheLimitIsRead) {
  const Json j = parseJsonText("{\"anything\": " + nested(kMaxConfigDepth - 1) + "}", "ok.json");
  EXPECT_EQ(jsonDepth(j), kMaxConfigDepth);
  EXPECT_EQ(jsonDepth(mergeConfig(defaults(), j, "ok.json")["anything"]), kMaxConfigDepth - 1);
  EXPECT_NE(configError([] { (void)parseJsonText("{\"anything\": " + nested(kMaxConfigDepth) + "}", "x.json"); }), "");
  // Brackets inside strings do not count.
  EXPECT_EQ(parseJsonText("{\"name\": \"" + std::string(1000, '[') + "\\\"\"}", "s.json")["name"].get<std::string>().size(), 1001u);
}

TEST(ConfigLimits, DeepSettingValueIsRefusedNamingTheSetting) {
  Json c = defaults();
  const std::string msg = configError([&] { applySetting(c, "gains=" + nested(100000, "1")); });
  EXPECT_CONTAINS(msg, "--set gains");
  EXPECT_CONTAINS(msg, "nested deeper than 64 levels");
  EXPECT_EQ(c, defaults());
}

TEST(ConfigLimits, SettingKeyWithTooManyPartsIsRefusedQuickly) {
  Json c = defaults();
  std::string key = "controller.inner.eps";
  for (int i = 0; i < 100000; ++i) key += ".x";
  const auto start = std::chrono::steady_clock::now();
  std::string msg = configError([&] { applySetting(c, key + "=1"); });
  EXPECT_CONTAINS(msg, "--set controller.inner.eps");
  EXPECT_CONTAINS(msg, "more than 64 components");
  msg = configError([&] { applySetting(c, std::string(1000000, '.') + "=1"); });
  EXPECT_CONTAINS(msg, "empty key component");
  msg = configError([&] { applySetting(c, "controller..law=pid"); });
  EXPECT_CONTAINS(msg, "empty key component in 'controller..law'");
  // The key parts used to be split by repeated substr: quadratic in the key's length.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
}

TEST(ConfigLimits, DeepOverridesBuiltInCodeAreRefused) {
  // mergeConfig is public: a caller that parsed text itself gets the same protection.
  Json deep = Json::array();
  Json* cur = &deep;
  for (int i = 0; i < 100000; ++i) {
    cur->push_back(Json::array());
    cur = &cur->back();
  }
  Json overrides = Json::object();
  overrides["anything"] = std::move(deep);
  const std::string msg = configError([&] { (void)mergeConfig(defaults(), overrides, "code"); });
  EXPECT_CONTAINS(msg, "code: arrays/objects nested deeper than 64 levels");
}

TEST(ConfigLimits, NumberBeyondADoubleNamesFileLineAndNumber) {
  // nlohmann throws out_of_range (not parse_error) for 1e400: it escaped without the file.
  const TempDir tmp;
  const fs::path file = tmp.path() / "huge.json";
  writeFile(file, "{\n  \"steps\": 5,\n  \"t_end\": 1e400\n}\n");
  const std::string msg = configError([&] { (void)resolveConfig(defaults(), file, {}); });
  EXPECT_CONTAINS(msg, file.string());
  EXPECT_CONTAINS(msg, "line 3");
  EXPECT_CONTAINS(msg, "1e400 is out of the range of a double");
}

TEST(ConfigLimits, SettingNumberBeyondADoubleIsRefused) {
  Json c = defaults();
  const std::string msg = configError([&] { applySetting(c, "t_end=-1e400"); });
  EXPECT_CONTAINS(msg, "--set t_end");
  EXPECT_CONTAINS(msg, "-1e400 is out of the range of a double");
}

TEST(ConfigLimits, SettingThatIsNotUtf8IsRefused) {
  // A std::string value is not checked by nlohmann; config.json's dump would throw later.
  Json c = defaults();
  const std::string msg = configError([&] { applySetting(c, "name=caf\xe9"); });
  EXPECT_CONTAINS(msg, "--set name");
  EXPECT_CONTAINS(msg, "not valid UTF-8");
  // In a file, nlohmann's parser refuses it; the message names the file.
  const TempDir tmp;
  const fs::path file = tmp.path() / "latin1.json";
  writeFile(file, "{\"name\": \"caf\xe9\"}");
  EXPECT_CONTAINS(configError([&] { (void)loadJsonFile(file); }), file.string());
}

TEST(ConfigLimits, FolderGivenAsConfigFileIsNamed) {
  const TempDir tmp;
  const std::string msg = configError([&] { (void)loadJsonFile(tmp.path()); });
  EXPECT_CONTAINS(msg, tmp.path().string());
  EXPECT_CONTAINS(msg, "is a folder, not a config file");
}

TEST(ConfigLimits, FileLargerThanTheLimitIsRefusedBeforeReading) {
  const TempDir tmp;
  const fs::path file = tmp.path() / "big.json";
  writeFile(file, "{}");
  fs::resize_file(file, kMaxConfigFileBytes + 1);  // sparse: nothing is written
  const std::string msg = configError([&] { (void)loadJsonFile(file); });
  EXPECT_CONTAINS(msg, file.string());
  EXPECT_CONTAINS(msg, "more than the limit of 16777216 bytes");
}

TEST(ConfigMessages, ArrayHoldingAStringNamesTheElement) {
  // Was "'gains' must be an array" for an array that is one.
  std::string msg = mergeError(Json::parse(R"({"gains": [1.0, "a"]})"));
  EXPECT_CONTAINS(msg, "user.json");
  EXPECT_CONTAINS(msg, "'gains' must be an array of numbers: 'gains[1]' is a string (\"a\")");
  msg = mergeError(Json::parse(R"({"counts": [1, 2.5]})"));
  EXPECT_CONTAINS(msg, "'counts' must be an array of integers: 'counts[1]' is a number (2.5)");
  msg = mergeError(Json::parse(R"({"gains": 1.0})"));
  EXPECT_CONTAINS(msg, "'gains' must be an array of numbers (got 1.0)");
  const Json matrix = Json::parse(R"({"m": [[1.0, 2.0]]})");
  try {
    (void)mergeConfig(matrix, Json::parse(R"({"m": [[1.0], [2.0, true]]})"), "m.json");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(e.what(), "'m' must be an array of arrays of numbers: 'm[1][1]' is true or false (true)");
  }
}

TEST(ConfigMessages, LongValuesAreCutInMessages) {
  const std::string msg = mergeError(Json::parse(R"({"t_end": ")" + std::string(100000, 'x') + R"("})"));
  EXPECT_CONTAINS(msg, "'t_end' must be a number");
  EXPECT_LT(msg.size(), 300u);
}

// A config struct that also converts to JSON (as every scenario's does), with fixed-size
// arrays: nlohmann says only "array index 2 is out of range" for a short one.
struct Fixed {
  std::array<double, 3> q0{0.0, 0.0, 0.0};
  std::vector<double> gains{1.0, 2.0};
};
void to_json(Json& j, const Fixed& f) { j = Json{{"plant", {{"q0", f.q0}}}, {"gains", f.gains}}; }
void from_json(const Json& j, Fixed& f) {
  j.at("plant").at("q0").get_to(f.q0);
  j.at("gains").get_to(f.gains);
}

TEST(ConfigMessages, ShortFixedArrayNamesTheKey) {
  const Json d = Json(Fixed{});
  // The free-length array differs too: only the key that breaks the conversion is named.
  const Json resolved = mergeConfig(d, Json::parse(R"({"plant": {"q0": [1.0, 2.0]}, "gains": [5.0]})"), "user.json");
  const std::string msg = configError([&] { (void)configFromJson<Fixed>(resolved, "config"); });
  EXPECT_CONTAINS(msg, "config: 'plant.q0' has 2 entries, the defaults have 3");
  EXPECT_CONTAINS(msg, "array index 2 is out of range");
  EXPECT_EQ(configFromJson<Fixed>(mergeConfig(d, Json::parse(R"({"gains": [5.0]})"), "u"), "config").gains.size(), 1u);
}

// configFromJson turns nlohmann's errors into ConfigError naming where.
struct Small {
  double a = 0.0;
};
void from_json(const Json& j, Small& s) { j.at("a").get_to(s.a); }

TEST(ConfigFromJson, ErrorsNameWhere) {
  EXPECT_EQ(configFromJson<Small>(Json::parse(R"({"a": 1.5})"), "cfg").a, 1.5);
  try {
    (void)configFromJson<Small>(Json::parse(R"({"b": 1.5})"), "cfg.small");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(e.what(), "cfg.small");
  }
}

}  // namespace
}  // namespace fbsim::scenario
