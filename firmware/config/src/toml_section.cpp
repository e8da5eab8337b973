// Strict typed TOML access with error messages that name file, key and value.
#include "latctl/config/toml_section.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "latctl/config/file_checks.hpp"

namespace latctl::config {
namespace {

std::string render(const toml::node& node) {
  std::ostringstream os;
  if (const auto* s = node.as_string()) {
    os << '"' << s->get() << '"';
  } else if (const auto* f = node.as_floating_point()) {
    os << f->get();
  } else if (const auto* i = node.as_integer()) {
    os << i->get();
  } else if (const auto* b = node.as_boolean()) {
    os << (b->get() ? "true" : "false");
  } else if (node.is_array()) {
    os << *node.as_array();
  } else if (node.is_table()) {
    os << "{table}";
  } else {
    os << "<" << node.type() << ">";
  }
  return os.str();
}

}  // namespace

TomlSection::TomlSection(std::string file, std::string section, const toml::table* table)
    : file_(std::move(file)), section_(std::move(section)), table_(table) {}

std::string TomlSection::qualified(std::string_view key) const {
  return section_.empty() ? std::string(key) : section_ + "." + std::string(key);
}

void TomlSection::fail_value(std::string_view key, const std::string& message) const {
  const toml::node* node = table_ ? table_->get(key) : nullptr;
  std::string text = file_ + ": " + qualified(key);
  if (node) text += " = " + render(*node);
  throw ConfigError(text + ": " + message);
}

void TomlSection::fail_missing(std::string_view key) const {
  throw ConfigError(file_ + ": " + qualified(key) + ": missing required key" +
                    (table_ ? std::string() : " (section [" + section_ + "] is absent)"));
}

const toml::node* TomlSection::lookup(std::string_view key) const {
  used_.emplace(key);
  return table_ ? table_->get(key) : nullptr;
}

bool TomlSection::has(std::string_view key) const { return table_ && table_->contains(key); }

double TomlSection::number(std::string_view key) const {
  const toml::node* node = lookup(key);
  if (!node) fail_missing(key);
  double value = 0.0;
  if (const auto* f = node->as_floating_point()) {
    value = f->get();
  } else if (const auto* i = node->as_integer()) {
    value = static_cast<double>(i->get());
  } else {
    fail_value(key, "expected a number");
  }
  if (!std::isfinite(value)) fail_value(key, "must be finite");
  return value;
}

double TomlSection::number_or(std::string_view key, double fallback) const {
  return has(key) ? number(key) : (used_.emplace(key), fallback);
}

double TomlSection::positive(std::string_view key) const {
  const double v = number(key);
  if (!(v > 0.0)) fail_value(key, "must be > 0");
  return v;
}

double TomlSection::positive_or(std::string_view key, double fallback) const {
  return has(key) ? positive(key) : (used_.emplace(key), fallback);
}

double TomlSection::non_negative_or(std::string_view key, double fallback) const {
  if (!has(key)) {
    used_.emplace(key);
    return fallback;
  }
  const double v = number(key);
  if (v < 0.0) fail_value(key, "must be >= 0");
  return v;
}

std::int64_t TomlSection::integer_or(std::string_view key, std::int64_t fallback) const {
  const toml::node* node = lookup(key);
  if (!node) return fallback;
  const auto* i = node->as_integer();
  if (!i) fail_value(key, "expected an integer");
  return i->get();
}

bool TomlSection::boolean_or(std::string_view key, bool fallback) const {
  const toml::node* node = lookup(key);
  if (!node) return fallback;
  const auto* b = node->as_boolean();
  if (!b) fail_value(key, "expected true or false");
  return b->get();
}

std::string TomlSection::string(std::string_view key) const {
  const toml::node* node = lookup(key);
  if (!node) fail_missing(key);
  const auto* s = node->as_string();
  if (!s) fail_value(key, "expected a string");
  return s->get();
}

std::string TomlSection::string_or(std::string_view key, std::string fallback) const {
  return has(key) ? string(key) : (used_.emplace(key), std::move(fallback));
}

std::optional<std::string> TomlSection::optional_string(std::string_view key) const {
  if (!has(key)) {
    used_.emplace(key);
    return std::nullopt;
  }
  return string(key);
}

std::string TomlSection::choice(std::string_view key, const std::vector<std::string>& allowed) const {
  std::string value = string(key);
  for (const auto& a : allowed) {
    if (a == value) return value;
  }
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  fail_value(key, "must be one of: " + list);
}

std::string TomlSection::choice_or(std::string_view key, const std::vector<std::string>& allowed,
                                   std::string fallback) const {
  return has(key) ? choice(key, allowed) : (used_.emplace(key), std::move(fallback));
}

std::vector<double> TomlSection::number_array(std::string_view key, std::size_t expected_size) const {
  const toml::node* node = lookup(key);
  if (!node) fail_missing(key);
  const auto* arr = node->as_array();
  if (!arr) fail_value(key, "expected an array of " + std::to_string(expected_size) + " numbers");
  if (arr->size() != expected_size) {
    fail_value(key, "expected " + std::to_string(expected_size) + " elements, got " + std::to_string(arr->size()));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::node& e = *arr->get(i);
    double v = 0.0;
    if (const auto* f = e.as_floating_point()) {
      v = f->get();
    } else if (const auto* n = e.as_integer()) {
      v = static_cast<double>(n->get());
    } else {
      fail_value(key, "element " + std::to_string(i) + " is not a number");
    }
    if (!std::isfinite(v)) fail_value(key, "element " + std::to_string(i) + " must be finite");
    out.push_back(v);
  }
  return out;
}

TomlSection TomlSection::subsection(std::string_view key) const {
  const toml::node* node = lookup(key);
  if (node && !node->is_table()) fail_value(key, "expected a table");
  return TomlSection(file_, qualified(key), node ? node->as_table() : nullptr);
}

void TomlSection::finish() const {
  if (!table_) return;
  for (const auto& [key, node] : *table_) {
    if (!used_.contains(key.str())) {
      throw ConfigError(file_ + ": " + qualified(key.str()) + " = " + render(node) + ": unknown key");
    }
  }
}

toml::table parse_toml_file(const std::string& path) {
  refuse_directory("", path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open file");
  std::ostringstream content;
  content << in.rdbuf();
  try {
    return toml::parse(content.str(), path);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    throw ConfigError(path + ":" + std::to_string(where.line) + ":" + std::to_string(where.column) + ": " +
                      std::string(e.description()));
  }
}

void check_top_level(const std::string& file, const toml::table& root, const std::vector<std::string>& allowed) {
  for (const auto& [key, node] : root) {
    bool ok = false;
    for (const auto& a : allowed) ok = ok || a == key.str();
    if (!ok) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "[" : ", [") + a + "]";
      throw ConfigError(file + ": " + std::string(key.str()) + " = " + render(node) +
                        ": unknown key (allowed sections: " + list + ")");
    }
  }
}

}  // namespace latctl::config
