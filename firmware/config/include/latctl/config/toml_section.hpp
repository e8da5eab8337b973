// Strict reader for one TOML table: typed getters whose errors name the file, the key and the bad value,
// and a finish() that rejects every key nobody asked for. Shared by every section parser in the project.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

namespace latctl::config {

// Every configuration problem is reported as this; command-line front ends print what() and exit 2.
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class TomlSection {
 public:
  // `table` may be null (section absent): then every getter with a default returns the default and every
  // required getter reports the key as missing.
  TomlSection(std::string file, std::string section, const toml::table* table);

  [[nodiscard]] bool present() const noexcept { return table_ != nullptr; }
  [[nodiscard]] bool has(std::string_view key) const;

  // Numbers: integers are accepted where a float is expected. Every number must be finite.
  [[nodiscard]] double number(std::string_view key) const;
  [[nodiscard]] double number_or(std::string_view key, double fallback) const;
  [[nodiscard]] double positive(std::string_view key) const;  // finite and > 0
  [[nodiscard]] double positive_or(std::string_view key, double fallback) const;
  [[nodiscard]] double non_negative_or(std::string_view key, double fallback) const;
  [[nodiscard]] std::int64_t integer_or(std::string_view key, std::int64_t fallback) const;
  [[nodiscard]] bool boolean_or(std::string_view key, bool fallback) const;
  [[nodiscard]] std::string string(std::string_view key) const;
  [[nodiscard]] std::string string_or(std::string_view key, std::string fallback) const;
  [[nodiscard]] std::optional<std::string> optional_string(std::string_view key) const;
  // One of `allowed`; the error lists them.
  [[nodiscard]] std::string choice(std::string_view key, const std::vector<std::string>& allowed) const;
  [[nodiscard]] std::string choice_or(std::string_view key, const std::vector<std::string>& allowed,
                                      std::string fallback) const;
  template <std::size_t N>
  [[nodiscard]] std::array<double, N> positive_array(std::string_view key) const {
    const auto values = number_array(key, N);
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) {
      if (!(values[i] > 0.0)) fail_value(key, "every element must be > 0 (element " + std::to_string(i) + ")");
      out[i] = values[i];
    }
    return out;
  }
  [[nodiscard]] std::vector<double> number_array(std::string_view key, std::size_t expected_size) const;

  // The raw node of a key (nullptr when absent), marked as read: for shapes the getters above do not cover.
  [[nodiscard]] const toml::node* node(std::string_view key) const { return lookup(key); }

  // Sub-table (e.g. [plant.eps]); absent gives a section whose getters fall back to their defaults.
  [[nodiscard]] TomlSection subsection(std::string_view key) const;

  // Throws for the first key that no getter asked for. Call once after reading everything.
  void finish() const;

  // "file: section.key = value: message"
  [[noreturn]] void fail_value(std::string_view key, const std::string& message) const;
  [[noreturn]] void fail_missing(std::string_view key) const;
  [[nodiscard]] std::string qualified(std::string_view key) const;
  [[nodiscard]] const std::string& file() const noexcept { return file_; }

 private:
  const toml::node* lookup(std::string_view key) const;
  std::string file_;
  std::string section_;
  const toml::table* table_;
  mutable std::set<std::string, std::less<>> used_;
};

// Parses a TOML file; a syntax error becomes a ConfigError "file:line:column: message".
[[nodiscard]] toml::table parse_toml_file(const std::string& path);

// Rejects top-level keys/tables of `root` that are not in `allowed` (names the file and the key).
void check_top_level(const std::string& file, const toml::table& root, const std::vector<std::string>& allowed);

}  // namespace latctl::config
