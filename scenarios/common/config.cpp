#include "scenarios/common/config.hpp"

#include <algorithm>
#include <fstream>
#include <limits>
#include <iterator>
#include <optional>
#include <sstream>
#include <system_error>
#include <utility>

namespace fbsim::scenario {
namespace {

std::string typeName(const Json& j) {
  if (j.is_number_integer()) return "an integer";
  if (j.is_number()) return "a number";
  if (j.is_boolean()) return "true or false";
  if (j.is_string()) return "a string";
  if (j.is_array()) return "an array";
  if (j.is_object()) return "an object";
  return "null";
}

// What a value must be to stand for the default `def`: "a number", "an array of numbers",
// "an array of arrays of integers" (the element type is the defaults' first element's).
std::string expected(const Json& def);

std::string plural(const Json& def) {
  if (def.is_number_integer()) return "integers";
  if (def.is_number()) return "numbers";
  if (def.is_boolean()) return "true/false values";
  if (def.is_string()) return "strings";
  if (def.is_array()) return def.empty() ? "arrays" : "arrays of " + plural(def.front());
  if (def.is_object()) return "objects";
  return "values";
}

std::string expected(const Json& def) {
  if (def.is_array() && !def.empty()) return "an array of " + plural(def.front());
  return typeName(def);
}

// Where `val` fails to stand for `def`: the offending element's path below `path` (the
// value itself, or element [i], or [i][j] ...) and what it is; nullopt when compatible.
struct Mismatch {
  std::string path;
  const Json* value;
};

std::optional<Mismatch> firstMismatch(const Json& def, const Json& val, const std::string& path) {
  if (def.is_null()) return std::nullopt;  // a null default takes anything
  if (def.is_number_integer()) {
    if (val.is_number_integer()) return std::nullopt;
    return Mismatch{path, &val};
  }
  if (def.is_number()) {
    if (val.is_number()) return std::nullopt;
    return Mismatch{path, &val};
  }
  if (def.is_array()) {
    if (!val.is_array()) return Mismatch{path, &val};
    // Elements must match the defaults' element type when the defaults have one.
    if (!def.empty()) {
      for (std::size_t i = 0; i < val.size(); ++i) {
        if (auto m = firstMismatch(def.front(), val[i], path + "[" + std::to_string(i) + "]")) return m;
      }
    }
    return std::nullopt;
  }
  if (def.type() == val.type()) return std::nullopt;
  return Mismatch{path, &val};
}

// Nesting depth of an object or array reached from `j`, computed with an explicit stack
// (a recursive walk is what overflows on deep input); stops early once above `limit`.
int depthUpTo(const Json& j, int limit) {
  if (!j.is_structured()) return 0;
  int deepest = 0;
  std::vector<std::pair<const Json*, int>> stack{{&j, 1}};
  while (!stack.empty()) {
    const auto [node, depth] = stack.back();
    stack.pop_back();
    deepest = std::max(deepest, depth);
    if (deepest > limit) return deepest;
    for (const auto& child : *node) {
      if (child.is_structured()) stack.emplace_back(&child, depth + 1);
    }
  }
  return deepest;
}

// Line (1-based) of byte `offset` in `text`.
std::size_t lineOf(const std::string& text, std::size_t offset) {
  std::size_t line = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) line += text[i] == '\n' ? 1 : 0;
  return line;
}

// Refuses arrays/objects nested deeper than kMaxConfigDepth before nlohmann sees the text
// (the parser itself copes, but every later copy, comparison and dump recurses per level).
// Brackets inside strings do not count.
void checkTextDepth(const std::string& text, const std::string& source) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;  // the escaped character cannot end the string
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxConfigDepth) {
        throw ConfigError(source + ": line " + std::to_string(lineOf(text, i)) +
                          ": arrays/objects nested deeper than " + std::to_string(kMaxConfigDepth) +
                          " levels (the limit for a config)");
      }
    } else if (c == ']' || c == '}') {
      if (depth > 0) --depth;
    }
  }
}

// nlohmann reports a number beyond the range of a double (out_of_range.406, "number
// overflow parsing '1e400'") without a position: find the literal to name its line.
std::string overflowMessage(const std::string& text, const std::string& source, const std::string& what) {
  const std::string marker = "parsing '";
  const auto start = what.find(marker);
  std::string literal;
  if (start != std::string::npos) {
    const auto end = what.find('\'', start + marker.size());
    if (end != std::string::npos) literal = what.substr(start + marker.size(), end - start - marker.size());
  }
  std::string where = source + ": ";
  if (!literal.empty()) {
    const auto at = text.find(literal);
    if (at != std::string::npos) where += "line " + std::to_string(lineOf(text, at)) + ": ";
    return where + "number " + literal + " is out of the range of a double (at most about 1.8e308)";
  }
  return where + "number out of the range of a double: " + what;
}

// Name of `key` below `prefix` in messages: "a.b", or "a[2]" for an element.
std::string childPath(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

void mergeInto(Json& target, const Json& overrides, const std::string& where, const std::string& prefix) {
  for (auto it = overrides.begin(); it != overrides.end(); ++it) {
    const std::string key = childPath(prefix, it.key());
    if (!target.contains(it.key())) throw ConfigError(where + ": unknown key '" + key + "'");
    Json& slot = target[it.key()];
    if (slot.is_object()) {
      if (!it.value().is_object())
        throw ConfigError(where + ": '" + key + "' must be an object (got " + jsonForMessage(it.value()) + ")");
      mergeInto(slot, it.value(), where, key);
    } else {
      if (const auto m = firstMismatch(slot, it.value(), key)) {
        std::string msg = where + ": '" + key + "' must be " + expected(slot);
        if (m->value == &it.value()) {
          msg += " (got " + jsonForMessage(it.value()) + ")";
        } else {
          msg += ": '" + m->path + "' is " + typeName(*m->value) + " (" + jsonForMessage(*m->value) + ")";
        }
        throw ConfigError(msg);
      }
      slot = it.value();
    }
  }
}

// The dotted key of a --set split into its parts, without the quadratic substr loop.
std::vector<std::string> splitKey(const std::string& key, const std::string& where) {
  std::vector<std::string> parts;
  std::size_t begin = 0;
  for (;;) {
    const auto dot = key.find('.', begin);
    parts.push_back(key.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin));
    if (parts.back().empty()) throw ConfigError(where + ": empty key component in '" + key + "'");
    if (static_cast<int>(parts.size()) > kMaxConfigDepth) {
      throw ConfigError(where + ": key has more than " + std::to_string(kMaxConfigDepth) +
                        " components (the nesting limit for a config)");
    }
    if (dot == std::string::npos) break;
    begin = dot + 1;
  }
  return parts;
}

// A setting's name for messages: its key, cut when absurdly long.
std::string settingName(const std::string& key) {
  constexpr std::size_t kMax = 120;
  return key.size() <= kMax ? key : key.substr(0, kMax) + "...";
}

}  // namespace

int jsonDepth(const Json& j) { return depthUpTo(j, std::numeric_limits<int>::max()); }

std::string jsonForMessage(const Json& j, std::size_t max_chars) {
  // Depth is bounded by the readers; guard anyway: dump recurses per level.
  if (depthUpTo(j, kMaxConfigDepth) > kMaxConfigDepth) return typeName(j) + " nested deeper than the limit";
  std::string text = j.dump(-1, ' ', false, Json::error_handler_t::replace);
  if (text.size() > max_chars) text = text.substr(0, max_chars) + "...";
  return text;
}

Json parseJsonText(const std::string& text, const std::string& source) {
  checkTextDepth(text, source);
  try {
    return Json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw ConfigError(source + ": invalid JSON: " + e.what());
  } catch (const nlohmann::json::out_of_range& e) {
    throw ConfigError(overflowMessage(text, source, e.what()));
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(source + ": invalid JSON: " + e.what());
  }
}

Json loadJsonFile(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw ConfigError(name + ": cannot open config file (no such file)");
  if (std::filesystem::is_directory(status)) throw ConfigError(name + ": is a folder, not a config file");
  if (!std::filesystem::is_regular_file(status)) throw ConfigError(name + ": is not a regular file");
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxConfigFileBytes) {
    throw ConfigError(name + ": config file is " + std::to_string(size) + " bytes, more than the limit of " +
                      std::to_string(kMaxConfigFileBytes) + " bytes");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(name + ": cannot open config file");
  std::string text;
  try {
    // Read at most one byte beyond the limit (the file may grow after the size check).
    text.resize(static_cast<std::size_t>(std::min<std::uintmax_t>(ec ? kMaxConfigFileBytes : size, kMaxConfigFileBytes)) + 1);
    in.read(text.data(), static_cast<std::streamsize>(text.size()));
    text.resize(static_cast<std::size_t>(in.gcount()));
  } catch (const std::exception& e) {
    throw ConfigError(name + ": cannot read config file: " + e.what());
  }
  if (in.bad()) throw ConfigError(name + ": cannot read config file (read error)");
  if (text.size() > kMaxConfigFileBytes) {
    throw ConfigError(name + ": config file is more than the limit of " + std::to_string(kMaxConfigFileBytes) + " bytes");
  }
  return parseJsonText(text, name);
}

Json parseSettingValue(const std::string& text, const std::string& where) {
  checkTextDepth(text, where);
  Json value;
  try {
    value = Json::parse(text);
  } catch (const nlohmann::json::parse_error&) {
    value = text;  // not JSON: the text itself, as a string
  } catch (const nlohmann::json::out_of_range& e) {
    throw ConfigError(overflowMessage(text, where, e.what()));
  }
  if (value.is_string()) {
    // nlohmann checks UTF-8 in JSON strings, but not in a std::string assigned to it;
    // the resolved config is written out as JSON later, which would throw then.
    try {
      (void)value.dump();
    } catch (const nlohmann::json::type_error&) {
      throw ConfigError(where + ": the value is not valid UTF-8 text");
    }
  }
  return value;
}

Json mergeConfig(const Json& defaults, const Json& overrides, const std::string& where) {
  if (!overrides.is_object()) throw ConfigError(where + ": the config must be a JSON object");
  if (depthUpTo(overrides, kMaxConfigDepth) > kMaxConfigDepth) {
    throw ConfigError(where + ": arrays/objects nested deeper than " + std::to_string(kMaxConfigDepth) +
                      " levels (the limit for a config)");
  }
  Json out = defaults;
  mergeInto(out, overrides, where, "");
  return out;
}

Json settingPatch(const std::string& assignment, std::string& where) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError("--set '" + settingName(assignment) + "': expected KEY=VALUE");
  }
  const std::string key = assignment.substr(0, eq);
  where = "--set " + settingName(key);
  const std::vector<std::string> parts = splitKey(key, where);
  Json patch = parseSettingValue(assignment.substr(eq + 1), where);
  // Build {"a": {"b": {"c": value}}}.
  for (auto it = parts.rbegin(); it != parts.rend(); ++it) {
    Json wrap = Json::object();
    wrap[*it] = std::move(patch);
    patch = std::move(wrap);
  }
  return patch;
}

void applySetting(Json& config, const std::string& assignment) {
  std::string where;
  const Json patch = settingPatch(assignment, where);
  config = mergeConfig(config, patch, where);
}

Json resolveConfig(const Json& defaults, const std::filesystem::path& file, const std::vector<std::string>& settings) {
  Json config = defaults;
  if (!file.empty()) config = mergeConfig(config, loadJsonFile(file), file.string());
  for (const auto& s : settings) applySetting(config, s);
  return config;
}

void require(bool ok, const std::string& key, const std::string& must, double got) {
  if (ok) return;
  std::ostringstream os;
  os << "config: '" << key << "' must " << must << " (got " << got << ")";
  throw ConfigError(os.str());
}

namespace detail {
namespace {

struct Candidate {
  Json::json_pointer pointer;
  std::string name;
  std::size_t got = 0, want = 0;
};

// Arrays in `resolved` whose length differs from the same array in `defaults`, in order.
void lengthCandidates(const Json& resolved, const Json& defaults, const Json::json_pointer& pointer,
                      const std::string& name, int depth, std::vector<Candidate>& out) {
  if (depth > kMaxConfigDepth) return;
  if (resolved.is_object() && defaults.is_object()) {
    for (auto it = resolved.begin(); it != resolved.end(); ++it) {
      const auto d = defaults.find(it.key());
      if (d != defaults.end()) lengthCandidates(it.value(), *d, pointer / it.key(), childPath(name, it.key()), depth + 1, out);
    }
  } else if (resolved.is_array() && defaults.is_array()) {
    if (resolved.size() != defaults.size()) {
      out.push_back({pointer, name, resolved.size(), defaults.size()});
    } else {
      for (std::size_t i = 0; i < resolved.size(); ++i)
        lengthCandidates(resolved[i], defaults[i], pointer / i, name + "[" + std::to_string(i) + "]", depth + 1, out);
    }
  }
}

}  // namespace

std::string diagnoseConversion(const Json& resolved, const Json& defaults, const std::string& error,
                               void (*convert)(const Json&)) {
  std::vector<Candidate> candidates;
  lengthCandidates(resolved, defaults, Json::json_pointer(), "", 0, candidates);
  for (const auto& c : candidates) {
    Json trial = resolved;
    trial[c.pointer] = defaults[c.pointer];
    bool same = false;
    try {
      convert(trial);
    } catch (const nlohmann::json::exception& e) {
      same = error == e.what();
    } catch (const std::exception&) {
    }
    if (!same) {
      return "'" + c.name + "' has " + std::to_string(c.got) + (c.got == 1 ? " entry" : " entries") +
             ", the defaults have " + std::to_string(c.want) + " (" + error + ")";
    }
  }
  return {};
}

}  // namespace detail

}  // namespace fbsim::scenario
