// Docs tables and params.json from the parameter declarations.
#include "latctl/config/param_docs.hpp"

#include <algorithm>
#include <set>

#include "latctl/config/json_writer.hpp"
#include "latctl/config/param_reader.hpp"
#include "latctl/config/toml_section.hpp"
#include "latctl/params/controller.hpp"
#include "latctl/params/firmware.hpp"
#include "latctl/params/vehicle.hpp"

namespace latctl::config {
namespace {

using params::Cmp;
using params::Kind;
using params::ParamInfo;

constexpr NamedSection kSections[] = {
    {"controller", "vehicle file or firmware file", params::kController},
    {"rx", "firmware file", params::kRx},
    {"rt", "firmware file", params::kRt},
    {"watchdog", "firmware file", params::kWatchdog},
    {"vehicle", "vehicle file", params::kVehicle},
};

std::string escape_cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::kReal: return "real";
    case Kind::kInteger: return "integer";
    case Kind::kBoolean: return "bool";
  }
  return "?";
}

const char* cmp_name(Cmp c) {
  switch (c) {
    case Cmp::kGt: return ">";
    case Cmp::kGe: return ">=";
    case Cmp::kLt: return "<";
    case Cmp::kLe: return "<=";
    case Cmp::kNone: break;
  }
  return "";
}

std::string json_bound(const params::Bound& b, bool integer) {
  if (b.cmp == Cmp::kNone) return "null";
  std::string out = "{\"op\": \"" + std::string(cmp_name(b.cmp)) + "\", \"value\": ";
  out += number_text(b.constant, integer);
  if (b.ref != nullptr) {
    out += ", \"key\": " + JsonWriter::escape(b.ref) + ", \"coef\": " + (b.coef > 0.0 ? std::string("1") : "-1");
  }
  return out + "}";
}

}  // namespace

std::span<const NamedSection> declared_sections() noexcept { return kSections; }

std::string markdown_table(const NamedSection& s) {
  std::string out = "| key | unit | default | rule | meaning |\n|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < s.keys.size(); ++i) {
    const ParamInfo& p = s.keys[i];
    out += "| `" + std::string(p.key) + "` | " + escape_cell(p.unit) + " | " + value_text(p, p.default_value) + " | " +
           escape_cell(rule_text(s.keys, i, {}, RuleStyle::kMarkdown)) + " | " + escape_cell(p.doc) + " |\n";
  }
  return out;
}

std::string params_json() {
  std::string out = "{\n  \"latctl_params\": 1,\n  \"generated_by\": \"latctl params --json\",\n  \"sections\": {";
  bool first_section = true;
  for (const NamedSection& s : kSections) {
    out += first_section ? "\n" : ",\n";
    first_section = false;
    out += "    " + JsonWriter::escape(s.name) + ": {";
    for (std::size_t i = 0; i < s.keys.size(); ++i) {
      const ParamInfo& p = s.keys[i];
      const bool integer = p.kind == Kind::kInteger;
      out += i == 0 ? "\n" : ",\n";
      out += "      " + JsonWriter::escape(p.key) + ": {\"type\": \"" + kind_name(p.kind) +
             "\", \"unit\": " + JsonWriter::escape(p.unit) + ", \"to_si\": " + number_text(p.to_si, false) +
             ", \"default\": " + (p.is_required() ? std::string("null") : value_text(p, p.default_value)) +
             ", \"required\": " + (p.is_required() ? "true" : "false") + ", \"min\": " + json_bound(p.lo, integer) +
             ", \"max\": " + json_bound(p.hi, integer) +
             ", \"rule\": " + JsonWriter::escape(rule_text(s.keys, i, {}, RuleStyle::kMarkdown)) +
             ", \"doc\": " + JsonWriter::escape(p.doc) + "}";
    }
    out += "\n    }";
  }
  return out + "\n  }\n}\n";
}

DocBlocks regenerate_doc_blocks(const std::string& text, const std::string& file) {
  static const std::string kBegin = "<!-- BEGIN params:";
  static const std::string kEndPrefix = "<!-- END params:";
  DocBlocks r;
  std::set<std::string> seen;
  std::size_t pos = 0;
  while (true) {
    const std::size_t begin = text.find(kBegin, pos);
    if (begin == std::string::npos) break;
    const std::size_t name_at = begin + kBegin.size();
    std::size_t name_end = name_at;
    while (name_end < text.size() && text[name_end] != ' ' && text[name_end] != '\n' && text[name_end] != '-') {
      ++name_end;
    }
    const std::string name = text.substr(name_at, name_end - name_at);
    const auto line_of = [&](std::size_t at) {
      const auto newlines = std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n');
      return std::to_string(newlines + 1);
    };
    const NamedSection* section = nullptr;
    for (const NamedSection& s : kSections) {
      if (name == s.name) section = &s;
    }
    if (section == nullptr) {
      throw ConfigError(file + ":" + line_of(begin) + ": params block '" + name + "' names no declared section");
    }
    if (!seen.insert(name).second) {
      throw ConfigError(file + ":" + line_of(begin) + ": a second params block for [" + name + "]");
    }
    const std::size_t body = text.find('\n', begin);
    const std::string end_marker = kEndPrefix + name + " -->";
    const std::size_t end = body == std::string::npos ? std::string::npos : text.find(end_marker, body);
    if (end == std::string::npos) {
      throw ConfigError(file + ":" + line_of(begin) + ": params block [" + name + "] has no '" + end_marker + "'");
    }
    const std::string table = markdown_table(*section);
    if (r.first_stale.empty() && text.compare(body + 1, end - body - 1, table) != 0) r.first_stale = name;
    r.text += text.substr(pos, body + 1 - pos) + table;
    pos = end;
    ++r.blocks;
  }
  r.text += text.substr(pos);
  return r;
}

}  // namespace latctl::config
