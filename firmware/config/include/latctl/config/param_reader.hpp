// Reads one TOML section into a struct from its parameter declarations (latctl/params/*.def): every declared key
// is optional and takes its declared default; a present key must have the declared type (a number, an integer or a
// bool), be finite and satisfy its range and its rules against the other keys. Any problem is a ConfigError that
// names the file, the key, the bad value and the rule; a key that is not declared is an error too. The text of the
// rules (in errors and in the docs tables) is written here, from the declaration.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "latctl/config/toml_section.hpp"
#include "latctl/params/param_spec.hpp"

namespace latctl::config {

// Which way a rule is written: in an error message (ASCII, with the values of the other keys) or in a docs table
// (Markdown: ≥, keys in backticks).
enum class RuleStyle { kMessage, kMarkdown };

// "> 0", ">= nominal_period_s = 0.01", "in [lane_width_min_m, lane_width_max_m] = [2, 6]", "an integer in 1..1000",
// ... for key i; `values` are the section's values in the keys' units (ignored for markdown), empty when i has no
// rule.
[[nodiscard]] std::string rule_text(params::Section section, std::size_t i, std::span<const double> values,
                                    RuleStyle style);

// Shortest text that reads back to the same double (integers without a fraction).
[[nodiscard]] std::string number_text(double v, bool integer);

// A key's value as the docs show it: shortest text that reads back to the same double; booleans true/false.
[[nodiscard]] std::string value_text(const params::ParamInfo& p, double key_value);

namespace detail {
// The value of key `p` in `s` in the key's unit, or its default when absent; type errors throw.
[[nodiscard]] double read_key(const TomlSection& s, const params::ParamInfo& p);
// Throws the ConfigError for key i of `section` breaking its rules (message from rule_text).
[[noreturn]] void fail_rule(const TomlSection& s, params::Section section, std::size_t i,
                            std::span<const double> values);
}  // namespace detail

// Reads every declared key of `section` from `s` into `out` (fields not declared are left alone), then checks
// the rules in declaration order and finally rejects undeclared keys (s.finish()).
template <class S>
void read_params(const TomlSection& s, params::Section section, std::span<const params::Access<S>> access, S& out) {
  std::vector<double> values(section.size());
  for (std::size_t i = 0; i < section.size(); ++i) {
    values[i] = detail::read_key(s, section[i]);
    // Constant bounds first: an integer field is only ever given a value that fits it.
    if (!params::within_constant_bounds(section[i], values[i])) detail::fail_rule(s, section, i, values);
  }
  for (std::size_t i = 0; i < section.size(); ++i) access[i].set(out, values[i] * section[i].to_si);
  // The rules against other keys, on what the fields now hold (the check the core itself makes).
  const std::size_t bad = params::first_violation(section, access, out);
  if (bad < section.size()) {
    for (std::size_t i = 0; i < section.size(); ++i) values[i] = params::key_value(section, access, out, i);
    detail::fail_rule(s, section, bad, values);
  }
  s.finish();
}

}  // namespace latctl::config
