#pragma once
// The archives of the one config mechanism (control/model/serialize.hpp): each config or
// parameter struct declares its fields once in serialize(Archive&), and
//   - ConfigWriter  writes it to the ordered Json, keys in declaration order (config.json,
//                   --print-config);
//   - ConfigReader  reads a (partial) Json object into it: only the keys present change,
//                   an unknown key, a wrong type or a wrong length is a ConfigError naming
//                   the source and the full dotted key; a diagonal gain takes a single
//                   number s for s*I;
//   - ConfigChecker checks every field's Spec (range, finiteness), naming the dotted key
//                   in the message format of require() ("config: 'a.b[1]' must be positive
//                   and finite (got -5)"); the structs' validate() call it and add their
//                   cross-field rules.
// resolveConfigStruct() is the whole path of a scenario binary: defaults, then --config
// FILE, then each --set KEY=VALUE, every source checked for keys and types on its own
// (so the message names it) and then read in one pass, so that rules such as "phihat0
// follows phi_lo when only phi_lo is given" see every source. The limits of config.hpp
// (nesting depth, file size, 1e400, UTF-8) apply to every source.

#include "control/model/serialize.hpp"
#include "scenarios/common/config.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace fbsim::scenario {

using control::Serializable;
using control::Spec;

/// A std::vector<T> whose elements are written as an object keyed by their `name`
/// (T::kKeyedByName): {"<name>": {...}, ...}. Read key by key: an existing name is
/// read into, a new one appended, null removes it.
template <class T>
concept KeyedByName = requires { T::kKeyedByName; } && requires(T t) { t.name; };

namespace archive_detail {

template <class T>
struct IsStdVector : std::false_type {};
template <class T, class A>
struct IsStdVector<std::vector<T, A>> : std::true_type {};
template <class T>
struct IsKeyedVector : std::false_type {};
template <class T, class A>
  requires KeyedByName<T>
struct IsKeyedVector<std::vector<T, A>> : std::true_type {};
template <class T>
struct IsStdArray : std::false_type {};
template <class T, std::size_t N>
struct IsStdArray<std::array<T, N>> : std::true_type {};
template <class T>
concept EigenFixed = std::is_base_of_v<Eigen::MatrixBase<T>, T> && T::RowsAtCompileTime > 0 && T::ColsAtCompileTime > 0;

inline std::string indexPath(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }
inline std::string childPath(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

// "a number", "an array of 3 numbers", ... for messages.
template <class T>
std::string describe(bool plural = false);

template <class T>
std::string describe(bool plural) {
  if constexpr (std::is_same_v<T, bool>) {
    return plural ? "true/false values" : "true or false";
  } else if constexpr (std::is_integral_v<T>) {
    return plural ? "integers" : "an integer";
  } else if constexpr (std::is_floating_point_v<T>) {
    return plural ? "numbers" : "a number";
  } else if constexpr (std::is_same_v<T, std::string>) {
    return plural ? "strings" : "a string";
  } else if constexpr (IsStdVector<T>::value) {
    return (plural ? "arrays of " : "an array of ") + describe<typename T::value_type>(true);
  } else if constexpr (IsStdArray<T>::value) {
    return (plural ? "arrays of " : "an array of ") + std::to_string(std::tuple_size_v<T>) + " " +
           describe<typename T::value_type>(true);
  } else if constexpr (EigenFixed<T>) {
    if constexpr (T::ColsAtCompileTime == 1) {
      return (plural ? "arrays of " : "an array of ") + std::to_string(T::RowsAtCompileTime) + " numbers";
    } else {
      return (plural ? "arrays of " : "an array of ") + std::to_string(T::RowsAtCompileTime) + " arrays of " +
             std::to_string(T::ColsAtCompileTime) + " numbers";
    }
  } else {
    return plural ? "objects" : "an object";
  }
}

}  // namespace archive_detail

// ---- writer -----------------------------------------------------------------------------

class ConfigWriter {
 public:
  explicit ConfigWriter(Json& out) : out_(out) { out_ = Json::object(); }

  template <class T>
  bool visit(const char* name, T& value, Spec = {}) {
    out_[name] = write(value);
    return false;
  }
  template <class E, class ToString, class Parse>
  bool visitEnum(const char* name, E& value, ToString to_string, Parse) {
    out_[name] = std::string(to_string(value));
    return false;
  }

  template <class T>
  static Json write(const T& value) {
    using archive_detail::EigenFixed;
    if constexpr (std::is_same_v<T, Json>) {
      return value;
    } else if constexpr (std::is_arithmetic_v<T> || std::is_same_v<T, std::string>) {
      return Json(value);
    } else if constexpr (archive_detail::IsStdVector<T>::value || archive_detail::IsStdArray<T>::value) {
      if constexpr (KeyedByName<typename T::value_type>) {
        Json j = Json::object();
        for (const auto& e : value) j[e.name] = write(e);
        return j;
      } else {
        Json j = Json::array();
        for (const auto& e : value) j.push_back(write(e));
        return j;
      }
    } else if constexpr (EigenFixed<T>) {
      Json j = Json::array();
      if constexpr (T::ColsAtCompileTime == 1) {
        for (Eigen::Index i = 0; i < value.rows(); ++i) j.push_back(value(i));
      } else {
        for (Eigen::Index r = 0; r < value.rows(); ++r) {
          Json row = Json::array();
          for (Eigen::Index c = 0; c < value.cols(); ++c) row.push_back(value(r, c));
          j.push_back(row);
        }
      }
      return j;
    } else {
      static_assert(Serializable<T>, "a config field type needs serialize(Archive&)");
      Json j;
      ConfigWriter w(j);
      const_cast<T&>(value).serialize(w);  // serialize() only reads through a writer
      return j;
    }
  }

 private:
  Json& out_;
};

/// `value` as ordered Json, keys in declaration order.
template <Serializable T>
Json toConfigJson(const T& value) {
  return ConfigWriter::write(value);
}

// ---- reader -----------------------------------------------------------------------------

class ConfigReader {
 public:
  /// Reads the object `in` (its path `prefix`, "" at the top), naming `where` in errors.
  ConfigReader(const Json& in, std::string where, std::string prefix)
      : in_(in), where_(std::move(where)), prefix_(std::move(prefix)) {}

  template <class T>
  bool visit(const char* name, T& value, Spec spec = {}) {
    seen_.insert(name);
    const auto it = in_.find(name);
    if (it == in_.end()) return false;
    read(*it, value, spec, archive_detail::childPath(prefix_, name), where_);
    return true;
  }
  template <class E, class ToString, class Parse>
  bool visitEnum(const char* name, E& value, ToString, Parse parse) {
    seen_.insert(name);
    const auto it = in_.find(name);
    if (it == in_.end()) return false;
    const std::string path = archive_detail::childPath(prefix_, name);
    if (!it->is_string()) fail(where_, path, "must be a string", *it);
    try {
      value = parse(it->template get<std::string>());
    } catch (const ConfigError&) {
      throw;
    } catch (const std::exception& e) {
      throw ConfigError(where_ + ": '" + path + "': " + e.what());
    }
    return true;
  }

  /// Throws for the first key of the input that serialize() did not visit.
  void rejectUnknown() const {
    for (auto it = in_.begin(); it != in_.end(); ++it) {
      if (seen_.count(it.key()) == 0) {
        throw ConfigError(where_ + ": unknown key '" + archive_detail::childPath(prefix_, it.key()) + "'");
      }
    }
  }

  [[noreturn]] static void fail(const std::string& where, const std::string& path, const std::string& must,
                                const Json& got) {
    throw ConfigError(where + ": '" + path + "' " + must + " (got " + jsonForMessage(got) + ")");
  }

  template <class T>
  static void read(const Json& j, T& value, Spec spec, const std::string& path, const std::string& where) {
    using archive_detail::describe;
    using archive_detail::indexPath;
    if constexpr (std::is_same_v<T, Json>) {
      if (value.is_object()) {
        if (!j.is_object()) fail(where, path, "must be an object", j);
        mergeFree(value, j);
      } else {
        value = j;
      }
    } else if constexpr (std::is_same_v<T, bool>) {
      if (!j.is_boolean()) fail(where, path, "must be true or false", j);
      value = j.template get<bool>();
    } else if constexpr (std::is_integral_v<T>) {
      if (!j.is_number_integer()) fail(where, path, "must be an integer", j);
      if (j.is_number_unsigned() ? j.template get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<T>::max())
                                 : (j.template get<std::int64_t>() < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
                                    j.template get<std::int64_t>() > static_cast<std::int64_t>(std::numeric_limits<T>::max()))) {
        fail(where, path, "must be an integer in the range of " + std::string(sizeof(T) == 4 ? "a 32-bit int" : "its type"), j);
      }
      value = j.template get<T>();
    } else if constexpr (std::is_floating_point_v<T>) {
      if (!j.is_number()) fail(where, path, "must be a number", j);
      value = j.template get<T>();  // finiteness and range: ConfigChecker (validate())
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (!j.is_string()) fail(where, path, "must be a string", j);
      value = j.template get<std::string>();
    } else if constexpr (archive_detail::IsKeyedVector<T>::value) {
      if (!j.is_object()) fail(where, path, "must be an object {name: {...}}", j);
      for (auto it = j.begin(); it != j.end(); ++it) {
        auto found = value.begin();
        while (found != value.end() && found->name != it.key()) ++found;
        if (it->is_null()) {
          if (found != value.end()) value.erase(found);
          continue;
        }
        if (found == value.end()) {
          typename T::value_type e{};
          e.name = it.key();
          read(*it, e, spec, archive_detail::childPath(path, it.key()), where);
          value.push_back(std::move(e));
        } else {
          read(*it, *found, spec, archive_detail::childPath(path, it.key()), where);
        }
      }
    } else if constexpr (archive_detail::IsStdVector<T>::value) {
      if (!j.is_array()) fail(where, path, "must be " + describe<T>(), j);
      T out;
      out.reserve(j.size());
      for (std::size_t i = 0; i < j.size(); ++i) {
        typename T::value_type e{};
        read(j[i], e, spec, indexPath(path, i), where);
        out.push_back(std::move(e));
      }
      value = std::move(out);
    } else if constexpr (archive_detail::IsStdArray<T>::value) {
      constexpr std::size_t n = std::tuple_size_v<T>;
      if constexpr (std::is_arithmetic_v<typename T::value_type>) {
        if (spec.diagonal && j.is_number()) {
          typename T::value_type s{};
          read(j, s, spec, path, where);
          value.fill(s);
          return;
        }
      }
      if (!j.is_array() || j.size() != n) {
        fail(where, path, std::string("must be ") + (spec.diagonal ? "a number s (for s*I) or " : "") + describe<T>(), j);
      }
      T out = value;
      for (std::size_t i = 0; i < n; ++i) read(j[i], out[i], spec, indexPath(path, i), where);
      value = out;
    } else if constexpr (archive_detail::EigenFixed<T>) {
      constexpr Eigen::Index rows = T::RowsAtCompileTime, cols = T::ColsAtCompileTime;
      if (spec.diagonal && j.is_number()) {
        double s = 0.0;
        read(j, s, spec, path, where);
        value.setConstant(s);
        return;
      }
      const std::string must =
          std::string("must be ") + (spec.diagonal ? "a number s (for s*I) or " : "") + describe<T>();
      if (!j.is_array() || j.size() != static_cast<std::size_t>(rows)) fail(where, path, must, j);
      T out = value;
      for (Eigen::Index r = 0; r < rows; ++r) {
        const Json& row = j[static_cast<std::size_t>(r)];
        if constexpr (cols == 1) {
          read(row, out(r), spec, indexPath(path, static_cast<std::size_t>(r)), where);
        } else {
          const std::string rpath = indexPath(path, static_cast<std::size_t>(r));
          if (!row.is_array() || row.size() != static_cast<std::size_t>(cols)) {
            fail(where, rpath, "must be an array of " + std::to_string(cols) + " numbers", row);
          }
          for (Eigen::Index c = 0; c < cols; ++c) {
            read(row[static_cast<std::size_t>(c)], out(r, c), spec, indexPath(rpath, static_cast<std::size_t>(c)), where);
          }
        }
      }
      value = out;
    } else {
      static_assert(Serializable<T>, "a config field type needs serialize(Archive&)");
      if (!j.is_object()) fail(where, path, "must be an object", j);
      ConfigReader r(j, where, path);
      value.serialize(r);
      r.rejectUnknown();
    }
  }

  /// Objects key by key, anything else (a null too) replaces: the sources of one run merged.
  static void mergeKeep(Json& target, const Json& patch) {
    for (auto it = patch.begin(); it != patch.end(); ++it) {
      if (target.contains(it.key()) && target[it.key()].is_object() && it->is_object()) {
        mergeKeep(target[it.key()], *it);
      } else {
        target[it.key()] = *it;
      }
    }
  }

  /// Objects key by key, a null removes the key, anything else replaces.
  static void mergeFree(Json& target, const Json& patch) {
    for (auto it = patch.begin(); it != patch.end(); ++it) {
      if (it->is_null()) {
        target.erase(it.key());
      } else if (target.contains(it.key()) && target[it.key()].is_object() && it->is_object()) {
        mergeFree(target[it.key()], *it);
      } else {
        target[it.key()] = *it;
      }
    }
  }

 private:
  const Json& in_;
  std::string where_;
  std::string prefix_;
  std::set<std::string> seen_;
};

/// Reads the object `j` into `value` (only the keys present change). `where` names the
/// source in errors, `prefix` is the dotted key of `value` ("" at the top).
/// @throws ConfigError naming `where` and the full dotted key.
template <Serializable T>
void readConfig(const Json& j, T& value, const std::string& where, const std::string& prefix = "") {
  if (jsonDepth(j) > kMaxConfigDepth) {
    throw ConfigError(where + ": arrays/objects nested deeper than " + std::to_string(kMaxConfigDepth) +
                      " levels (the limit for a config)");
  }
  if (!j.is_object()) {
    if (prefix.empty()) throw ConfigError(where + ": the config must be a JSON object");
    ConfigReader::fail(where, prefix, "must be an object", j);
  }
  ConfigReader::read(j, value, Spec{}, prefix, where);
}

// ---- checker ----------------------------------------------------------------------------

class ConfigChecker {
 public:
  explicit ConfigChecker(std::string prefix) : prefix_(std::move(prefix)) {}

  template <class T>
  bool visit(const char* name, T& value, Spec spec = {}) {
    check(value, spec, archive_detail::childPath(prefix_, name));
    return false;
  }
  template <class E, class ToString, class Parse>
  bool visitEnum(const char*, E&, ToString, Parse) {
    return false;
  }

  template <class T>
  static void check(const T& value, Spec spec, const std::string& path) {
    using archive_detail::indexPath;
    if constexpr (std::is_same_v<T, Json> || std::is_same_v<T, std::string> || std::is_same_v<T, bool>) {
      // no numeric constraint
    } else if constexpr (std::is_arithmetic_v<T>) {
      require(spec.ok(static_cast<double>(value)), path, spec.must, static_cast<double>(value));
    } else if constexpr (archive_detail::IsStdVector<T>::value || archive_detail::IsStdArray<T>::value) {
      if constexpr (KeyedByName<typename T::value_type>) {
        for (const auto& e : value) check(e, spec, archive_detail::childPath(path, e.name));
      } else {
        for (std::size_t i = 0; i < value.size(); ++i) check(value[i], spec, indexPath(path, i));
      }
    } else if constexpr (archive_detail::EigenFixed<T>) {
      for (Eigen::Index r = 0; r < value.rows(); ++r) {
        for (Eigen::Index c = 0; c < value.cols(); ++c) {
          const std::string p = value.cols() == 1 ? indexPath(path, static_cast<std::size_t>(r))
                                                  : indexPath(indexPath(path, static_cast<std::size_t>(r)),
                                                              static_cast<std::size_t>(c));
          require(spec.ok(value(r, c)), p, spec.must, value(r, c));
        }
      }
    } else {
      ConfigChecker c(path);
      const_cast<T&>(value).serialize(c);  // serialize() only reads through a checker
    }
  }

 private:
  std::string prefix_;
};

/// Checks every field's Spec of `value` (dotted keys below `prefix`).
/// @throws ConfigError("config: '<key>' must <...> (got v)") for the first field that fails.
template <Serializable T>
void checkSpecs(const T& value, const std::string& prefix = "") {
  if (prefix.empty()) {
    ConfigChecker c("");
    const_cast<T&>(value).serialize(c);
  } else {
    ConfigChecker::check(value, Spec{}, prefix);
  }
}

// ---- the path of a scenario binary -------------------------------------------------------

/// Defaults, then `file` (if not empty), then each "a.b=VALUE" of `settings`. Each source
/// is read on its own first (errors name the file or the setting and the dotted key),
/// then all of them, merged in order (objects key by key, later wins), are read into
/// `defaults` in one pass. Ranges are not checked here: the struct's validate() does.
/// @throws ConfigError.
template <Serializable T>
T resolveConfigStruct(const T& defaults, const std::filesystem::path& file, const std::vector<std::string>& settings) {
  Json overrides = Json::object();
  T scratch = defaults;
  if (!file.empty()) {
    const Json j = loadJsonFile(file);
    readConfig(j, scratch, file.string());
    ConfigReader::mergeKeep(overrides, j);
  }
  for (const auto& assignment : settings) {
    std::string where;
    const Json patch = settingPatch(assignment, where);
    readConfig(patch, scratch, where);
    ConfigReader::mergeKeep(overrides, patch);
  }
  T out = defaults;
  readConfig(overrides, out, "config");
  return out;
}

}  // namespace fbsim::scenario
