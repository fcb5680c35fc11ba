#pragma once
// Scenario configuration: every scenario keeps its defaults (the paper's numbers and the
// documented choices) in one C++ struct whose fields are declared once in serialize()
// (control/model/serialize.hpp; the archives: scenarios/common/config_archive.hpp). A
// user file or command-line settings override them, key by key; a key that the defaults
// do not have, or a value of another type, is an error that names the key. The Json
// functions below (parsing with the limits, the generic merge) are what the archives
// build on.
//
// Hostile input (docs/reliability.md, "Parsers"): a config file larger than
// kMaxConfigFileBytes, arrays/objects nested deeper than kMaxConfigDepth (in a file, a
// --set value, or a --set key's dotted path), a number beyond the range of a double
// (1e400), text that is not UTF-8, and a folder given as a file are refused with a
// ConfigError that names the file or setting, and the key or line where it can.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace fbsim::scenario {

using Json = nlohmann::ordered_json;

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Deepest nesting of arrays and objects accepted in a config (file, --set value, and the
/// dotted path of a --set key). The scenarios' defaults nest at most 4 levels; nlohmann's
/// copy, compare and dump recurse once per level, and 100k levels overflow the stack, so
/// the limit is generous for real configs and tiny for the stack.
inline constexpr int kMaxConfigDepth = 64;

/// Largest config file read [bytes]. The project's configs are a few kB.
inline constexpr std::uintmax_t kMaxConfigFileBytes = 16u << 20;  // 16 MiB

/// Parses JSON text; `source` names it in errors. @throws ConfigError naming `source` and
/// the problem: a syntax error (with nlohmann's line and column), nesting deeper than
/// kMaxConfigDepth (with the line), a number out of the range of a double (with the line).
Json parseJsonText(const std::string& text, const std::string& source);

/// Reads a JSON file. @throws ConfigError naming the file and the problem: missing, not a
/// regular file (a folder), larger than kMaxConfigFileBytes, unreadable, or as parseJsonText.
Json loadJsonFile(const std::filesystem::path& path);

/// The VALUE of a --set KEY=VALUE: parsed as JSON when it is JSON, else taken as a string.
/// `where` names the setting in errors. @throws ConfigError when it is JSON nested deeper
/// than kMaxConfigDepth, a number out of the range of a double (1e400), or not UTF-8.
Json parseSettingValue(const std::string& text, const std::string& where);

/// Returns `defaults` with `overrides` merged in: objects key by key, everything else
/// replaced whole. @throws ConfigError ("<where>: unknown key 'a.b'" or "... must be a
/// number (got ...)", "'a' must be an array of numbers: 'a[2]' is a string ("x")") when a
/// key is not in the defaults or its type differs (integers and reals may stand for each
/// other; a real may not stand for an integer), or when `overrides` nests deeper than
/// kMaxConfigDepth.
Json mergeConfig(const Json& defaults, const Json& overrides, const std::string& where);

/// Applies one "a.b.c=VALUE" setting (VALUE as parseSettingValue) to `config`, with the
/// same checks as mergeConfig. @throws ConfigError naming the setting.
void applySetting(Json& config, const std::string& assignment);

/// The patch {"a": {"b": {"c": VALUE}}} of one "a.b.c=VALUE" setting (VALUE as
/// parseSettingValue); `where` is set to its name in messages ("--set a.b.c").
/// @throws ConfigError naming the setting (no '=', an empty key component, a key of more
/// than kMaxConfigDepth components, a value as parseSettingValue refuses).
Json settingPatch(const std::string& assignment, std::string& where);

/// Defaults, then the file (if not empty), then the settings, in that order.
Json resolveConfig(const Json& defaults, const std::filesystem::path& file, const std::vector<std::string>& settings);

/// Depth of `j`: 0 for a scalar, 1 for an array or object of scalars, and so on
/// (iterative: safe on any input).
int jsonDepth(const Json& j);

/// `j` as one-line JSON for a message: invalid UTF-8 replaced, cut after `max_chars`.
std::string jsonForMessage(const Json& j, std::size_t max_chars = 80);

namespace detail {
/// When converting a resolved config to its struct fails, finds the key responsible:
/// each array whose length differs from the defaults' is put back to the defaults' value
/// in a copy, and the first one whose restoring changes the outcome is named, e.g.
/// "'controller.q0' has 2 entries, the defaults have 3 (array index 2 is out of range)".
/// Empty when no such key is found. `convert` throws as the conversion does.
std::string diagnoseConversion(const Json& resolved, const Json& defaults, const std::string& error,
                               void (*convert)(const Json&));
}  // namespace detail

/// Converts a resolved JSON config to its struct, turning nlohmann's type errors into
/// ConfigError naming `where` (and, for a struct that also converts to JSON, the key whose
/// array length the struct does not accept).
template <class T>
T configFromJson(const Json& j, const std::string& where) {
  try {
    return j.get<T>();
  } catch (const nlohmann::json::exception& e) {
    std::string key;
    if constexpr (requires { Json(T{}); }) {
      key = detail::diagnoseConversion(j, Json(T{}), e.what(), [](const Json& x) { (void)x.get<T>(); });
    }
    throw ConfigError(where + ": " + (key.empty() ? std::string(e.what()) : key));
  }
}

/// Throws ConfigError("<key> must ... (got v)") unless `ok`.
void require(bool ok, const std::string& key, const std::string& must, double got);

}  // namespace fbsim::scenario
