#pragma once
// One declaration of a parameter struct's fields, in the style of Drake's
// `Serialize(Archive*)`: every struct that is read from or written to a config has
//
//   template <class Archive>
//   void serialize(Archive& a) {
//     a.visit("name", field, <Spec>);   // in the order the keys are written
//     ...
//   }
//
// and that one list drives reading (scenarios/common/config_archive.hpp: unknown keys,
// wrong types, wrong lengths, each named by its dotted key), writing (config.json,
// --print-config) and the range checks (checkSpecs: "config: 'a.b[2]' must be positive
// and finite (got -1)"). Header only, no JSON and no Bullet: the controllers' parameter
// structs in control/ use it.
//
// visit() returns true when a reading archive found the key in its input (false for every
// other archive), so a struct can express a rule such as "phihat0 follows phi_lo when only
// phi_lo is given" in its serialize() without knowing which archive runs it.
//
// Field types an archive must support: double, int, bool, std::string, std::vector<T>,
// std::array<T, N>, Eigen fixed-size vectors and matrices, enums (visitEnum with its
// to-string and parse functions), and nested structs with their own serialize().

#include <limits>

namespace fbsim::control {

/// What a field's value must satisfy, and how it may be written.
struct Spec {
  enum class Check { kNone, kFinite, kRange };
  Check check = Check::kNone;
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;  ///< lo excluded
  bool hi_open = false;  ///< hi excluded
  /// Text after "must" in a message ("be positive and finite"); for kRange required.
  const char* must = "";
  /// A vector or matrix field that is a diagonal gain: a single number s stands for s*I
  /// (every entry s) when read.
  bool diagonal = false;

  /// The same constraint, marked as a diagonal gain.
  [[nodiscard]] constexpr Spec diag() const {
    Spec s = *this;
    s.diagonal = true;
    return s;
  }
  /// Whether `v` satisfies the constraint (NaN never satisfies kFinite or kRange).
  [[nodiscard]] constexpr bool ok(double v) const {
    if (check == Check::kNone) return true;
    if (!(v == v) || v == std::numeric_limits<double>::infinity() || v == -std::numeric_limits<double>::infinity()) {
      return false;
    }
    if (check == Check::kFinite) return true;
    if (lo_open ? !(v > lo) : !(v >= lo)) return false;
    if (hi_open ? !(v < hi) : !(v <= hi)) return false;
    return true;
  }
};

namespace spec {
/// No constraint (strings, bools, values checked only by a cross-field rule).
constexpr Spec any() { return {}; }
/// Finite.
constexpr Spec finite() { return {Spec::Check::kFinite, 0, 0, false, false, "be finite", false}; }
/// Finite and > 0.
constexpr Spec positive() {
  return {Spec::Check::kRange, 0.0, std::numeric_limits<double>::infinity(), true, true, "be positive and finite", false};
}
/// Finite and >= 0.
constexpr Spec nonNegative(const char* must = "be >= 0 and finite") {
  return {Spec::Check::kRange, 0.0, std::numeric_limits<double>::infinity(), false, true, must, false};
}
/// In [lo, hi] (finite); `must` says it in words with the unit, e.g. "be in [0, 1]".
constexpr Spec inRange(double lo, double hi, const char* must, bool lo_open = false, bool hi_open = false) {
  return {Spec::Check::kRange, lo, hi, lo_open, hi_open, must, false};
}
/// An integer >= n; `must` e.g. "be >= 1".
constexpr Spec atLeast(double n, const char* must) {
  return {Spec::Check::kRange, n, std::numeric_limits<double>::infinity(), false, true, must, false};
}
/// A diagonal gain, every entry > 0 and finite; a single number s means s*I.
constexpr Spec positiveDiagonal() { return positive().diag(); }
}  // namespace spec

/// Calls `serialize(a)` of `value` (for archives that walk a struct).
template <class Archive, class T>
void serializeStruct(Archive& a, T& value) {
  value.serialize(a);
}

/// Whether T declares its fields with serialize(Archive&) (checked with a probe archive).
struct SerializeProbe {
  template <class T>
  bool visit(const char*, T&, Spec = {}) {
    return false;
  }
  template <class E, class ToString, class Parse>
  bool visitEnum(const char*, E&, ToString, Parse) {
    return false;
  }
};
template <class T>
concept Serializable = requires(T& t, SerializeProbe& p) { t.serialize(p); };

}  // namespace fbsim::control
