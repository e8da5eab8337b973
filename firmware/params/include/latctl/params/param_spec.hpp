// The vocabulary every parameter declaration is written in: what a parameter is (key, unit, conversion to SI,
// default, range, one line of doc), the rules a range can state, and the generic check of a set of values against
// a section's declarations. Header-only, constexpr, no heap, no I/O, no dependencies: the core includes it to
// define its parameter struct and to validate it; the config layer reads TOML with it; the `latctl params` command
// prints the docs tables and params.json from it (docs/architecture.md, "One declaration per parameter").
//
// A section (e.g. [controller]) is declared once in a `.def` file beside this header, one X-macro row per key:
//   LATCTL_PARAM(key, type, field, unit, to_si, default, lo, hi, doc)
//     key      the TOML key (an identifier; its units are in its name, e.g. _deg, _mps)
//     type     the C++ type of the field that holds it (double, bool, an integer type)
//     field    the member (path) of the section's struct that holds it, in SI
//     unit     the key's unit as the docs show it
//     to_si    field value = key value x to_si (1, kDeg, 1e9 for seconds held in nanoseconds)
//     default  in the key's unit; `params::required` for a key without a default (the file must give it)
//     lo, hi   range rules (below), in the key's unit; `none` where there is none
//     doc      one line: what the parameter does
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string_view>
#include <type_traits>

namespace latctl::params {

inline constexpr double kDeg = 3.14159265358979323846 / 180.0;  // a key in degrees holds radians in its field
// The "default" of a key the file must give.
// NOLINTNEXTLINE(readability-identifier-naming): a word of the parameter tables' vocabulary, like gt() and ge()
inline constexpr double required = std::numeric_limits<double>::quiet_NaN();

enum class Kind : std::uint8_t { kReal, kInteger, kBoolean };

template <class T>
[[nodiscard]] consteval Kind kind_of() noexcept {
  if constexpr (std::is_same_v<T, bool>) {
    return Kind::kBoolean;
  } else if constexpr (std::is_integral_v<T>) {
    return Kind::kInteger;
  } else {
    static_assert(std::is_floating_point_v<T>, "a parameter is a number or a bool");
    return Kind::kReal;
  }
}

// A field's value from a value in SI: integers round to the nearest (they hold whole counts or nanoseconds).
// (from_si of a required key's NaN "default" is never taken: struct_default gives T{} for it.)
template <class T>
[[nodiscard]] constexpr T from_si(double v) noexcept {
  if constexpr (std::is_same_v<T, bool>) {
    return v != 0.0;
  } else if constexpr (std::is_integral_v<T>) {
    return static_cast<T>(v < 0.0 ? v - 0.5 : v + 0.5);
  } else {
    return static_cast<T>(v);
  }
}

// A member initialiser from a declared default: the default in SI, or T{} (zero) for a required key.
template <class T>
[[nodiscard]] constexpr T struct_default(double def, double to_si) noexcept {
  return def == def ? from_si<T>(def * to_si) : T{};
}

enum class Cmp : std::uint8_t { kNone, kGt, kGe, kLt, kLe };

// One rule of a range: value + coef x (the value of key `ref`) CMP constant, all in the keys' units.
//   gt(0)                          value > 0
//   ge_key("nominal_period_s")     value >= nominal_period_s      (coef -1, constant 0)
//   sum_le("lane_max_age_s", 0.6)  value + lane_max_age_s <= 0.6  (coef +1)
// A difference compared with 0 has the sign of the comparison of the two values, so ge_key is exact.
struct Bound {
  Cmp cmp = Cmp::kNone;
  double constant = 0.0;
  const char* ref = nullptr;
  double coef = 0.0;
};

// NOLINTNEXTLINE(readability-identifier-naming): a word of the parameter tables' vocabulary, like gt() and ge()
inline constexpr Bound none{};
[[nodiscard]] constexpr Bound gt(double c) noexcept { return {Cmp::kGt, c, nullptr, 0.0}; }
[[nodiscard]] constexpr Bound ge(double c) noexcept { return {Cmp::kGe, c, nullptr, 0.0}; }
[[nodiscard]] constexpr Bound lt(double c) noexcept { return {Cmp::kLt, c, nullptr, 0.0}; }
[[nodiscard]] constexpr Bound le(double c) noexcept { return {Cmp::kLe, c, nullptr, 0.0}; }
[[nodiscard]] constexpr Bound gt_key(const char* k) noexcept { return {Cmp::kGt, 0.0, k, -1.0}; }
[[nodiscard]] constexpr Bound ge_key(const char* k) noexcept { return {Cmp::kGe, 0.0, k, -1.0}; }
[[nodiscard]] constexpr Bound lt_key(const char* k) noexcept { return {Cmp::kLt, 0.0, k, -1.0}; }
[[nodiscard]] constexpr Bound le_key(const char* k) noexcept { return {Cmp::kLe, 0.0, k, -1.0}; }
[[nodiscard]] constexpr Bound sum_le(const char* k, double c) noexcept { return {Cmp::kLe, c, k, 1.0}; }

struct ParamInfo {
  const char* key = nullptr;
  Kind kind = Kind::kReal;
  const char* unit = nullptr;
  double to_si = 1.0;
  double default_value = 0.0;  // in the key's unit (booleans: 0 or 1); NaN when required
  Bound lo;
  Bound hi;
  const char* doc = nullptr;
  bool integral_field = false;  // the field is an integer type: from_si rounds, and its range must be declared
  double field_lowest = 0.0;    // the field type's range, in SI (what from_si may be given)
  double field_max = 0.0;

  [[nodiscard]] constexpr bool is_required() const noexcept { return !(default_value == default_value); }
};

// The ParamInfo of one .def row (the field and its path are not needed here, only its type).
template <class T>
[[nodiscard]] constexpr ParamInfo info(const char* key, const char* unit, double to_si, double def, Bound lo, Bound hi,
                                       const char* doc) noexcept {
  // A key is an integer when its field counts in the key's own unit; seconds held in integer nanoseconds are a
  // real key.
  const Kind kind = kind_of<T>() == Kind::kInteger && to_si != 1.0 ? Kind::kReal : kind_of<T>();
  return {key,
          kind,
          unit,
          to_si,
          def,
          lo,
          hi,
          doc,
          std::is_integral_v<T>,
          static_cast<double>(std::numeric_limits<T>::lowest()),
          static_cast<double>(std::numeric_limits<T>::max())};
}

using Section = std::span<const ParamInfo>;

// Reads and writes the field of one declared key in a struct S, in SI.
template <class S>
struct Access {
  double (*get)(const S&);
  void (*set)(S&, double);
};

[[nodiscard]] constexpr bool same_key(const char* a, const char* b) noexcept {
  return std::string_view(a) == std::string_view(b);
}

// Index of `key` in the section, or section.size().
[[nodiscard]] constexpr std::size_t index_of(Section section, const char* key) noexcept {
  for (std::size_t i = 0; i < section.size(); ++i) {
    if (same_key(section[i].key, key)) return i;
  }
  return section.size();
}

// Deliberately not constexpr and never defined: reaching it in a constant evaluation is a compile error.
void key_is_not_declared() noexcept;

// The default of `key` for a field of type T, in SI. Used in constant expressions (struct member initialisers),
// where a key that is not declared fails to compile.
template <class T>
[[nodiscard]] consteval T default_of(Section section, const char* key) noexcept {
  const std::size_t i = index_of(section, key);
  if (i == section.size() || section[i].is_required()) key_is_not_declared();
  return from_si<T>(section[i].default_value * section[i].to_si);
}

// value + coef x ref CMP constant.
[[nodiscard]] constexpr bool satisfies(const Bound& b, double value, double ref_value) noexcept {
  const double lhs = b.ref != nullptr ? value + b.coef * ref_value : value;
  switch (b.cmp) {
    case Cmp::kNone: return true;
    case Cmp::kGt: return lhs > b.constant;
    case Cmp::kGe: return lhs >= b.constant;
    case Cmp::kLt: return lhs < b.constant;
    case Cmp::kLe: return lhs <= b.constant;
  }
  return false;
}

// Whether the key's value satisfies the rules that need no other key (lower and upper constant bounds).
[[nodiscard]] constexpr bool within_constant_bounds(const ParamInfo& p, double value) noexcept {
  for (const Bound* b : {&p.lo, &p.hi}) {
    if (b->ref == nullptr && !satisfies(*b, value, 0.0)) return false;
  }
  return true;
}

// A declaration that cannot be checked is a build error (static_assert beside each table): keys are unique;
// every ref names another key of the section with the same conversion to SI (a rule compares values in the keys'
// units); booleans have no range; a field of an integer type has constant lower and upper bounds inside what the
// type holds, so reading a value that passed them cannot overflow; the default satisfies the constant rules.
[[nodiscard]] constexpr bool well_formed(Section section) noexcept {
  for (std::size_t i = 0; i < section.size(); ++i) {
    const ParamInfo& p = section[i];
    for (std::size_t j = 0; j < i; ++j) {
      if (same_key(section[j].key, p.key)) return false;
    }
    for (const Bound* b : {&p.lo, &p.hi}) {
      if (b->ref == nullptr) continue;
      const std::size_t r = index_of(section, b->ref);
      if (r == section.size() || r == i || section[r].to_si != p.to_si) return false;
    }
    if (p.kind == Kind::kBoolean && (p.lo.cmp != Cmp::kNone || p.hi.cmp != Cmp::kNone)) return false;
    if (p.integral_field && p.kind != Kind::kBoolean) {
      if (p.lo.ref != nullptr || p.hi.ref != nullptr || p.lo.cmp == Cmp::kNone || p.hi.cmp == Cmp::kNone) return false;
      if (!(p.lo.constant * p.to_si >= p.field_lowest) || !(p.hi.constant * p.to_si <= p.field_max)) return false;
    }
    if (p.is_required() && p.kind != Kind::kReal) return false;
    if (!p.is_required() && !within_constant_bounds(p, p.default_value)) return false;
  }
  return true;
}

// The value of declared key i in the key's unit, read from s.
template <class S>
[[nodiscard]] double key_value(Section section, std::span<const Access<S>> access, const S& s, std::size_t i) noexcept {
  return access[i].get(s) / section[i].to_si;
}

// First declared key whose value in s breaks its rules (non-finite, outside its range, a rule against another key
// broken), in declaration order; section.size() when all hold. Real-time safe (no heap, no I/O).
template <class S>
[[nodiscard]] std::size_t first_violation(Section section, std::span<const Access<S>> access, const S& s) noexcept {
  for (std::size_t i = 0; i < section.size(); ++i) {
    const ParamInfo& p = section[i];
    const double v = key_value(section, access, s, i);
    if (!std::isfinite(v)) return i;
    for (const Bound* b : {&p.lo, &p.hi}) {
      const double r = b->ref != nullptr ? key_value(section, access, s, index_of(section, b->ref)) : 0.0;
      if (!satisfies(*b, v, r)) return i;
    }
  }
  return section.size();
}

}  // namespace latctl::params
