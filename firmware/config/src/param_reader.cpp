// The text of the declared rules, and reading one key by its declared kind.
#include "latctl/config/param_reader.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>

namespace latctl::config {
namespace {

using params::Bound;
using params::Cmp;
using params::Kind;
using params::ParamInfo;

const char* op_text(Cmp c, RuleStyle style) {
  const bool md = style == RuleStyle::kMarkdown;
  switch (c) {
    case Cmp::kGt: return ">";
    case Cmp::kGe: return md ? "≥" : ">=";
    case Cmp::kLt: return "<";
    case Cmp::kLe: return md ? "≤" : "<=";
    case Cmp::kNone: break;
  }
  return "";
}

bool is_sum(const Bound& b) { return b.ref != nullptr && b.coef > 0.0; }

}  // namespace

std::string number_text(double v, bool integer) {
  if (integer && std::fabs(v) < 9.0e15) return std::to_string(static_cast<std::int64_t>(v));
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string value_text(const ParamInfo& p, double key_value) {
  if (!(key_value == key_value)) return "(required)";
  if (p.kind == Kind::kBoolean) return key_value != 0.0 ? "true" : "false";
  return number_text(key_value, p.kind == Kind::kInteger);
}

std::string rule_text(params::Section section, std::size_t i, std::span<const double> values, RuleStyle style) {
  const ParamInfo& p = section[i];
  const bool md = style == RuleStyle::kMarkdown;
  const bool integer = p.kind == Kind::kInteger;
  auto name = [&](const char* k) {
    std::string n = md ? "`" : "";
    n += k;
    if (md) n += '`';
    return n;
  };
  auto num = [&](double v) { return number_text(v, integer); };
  auto ref_value = [&](const Bound& b) { return num(values[params::index_of(section, b.ref)]); };
  auto operand = [&](const Bound& b) { return b.ref != nullptr ? name(b.ref) : num(b.constant); };
  auto operand_value = [&](const Bound& b) { return b.ref != nullptr ? ref_value(b) : num(b.constant); };
  const Bound& lo = p.lo;
  const Bound& hi = p.hi;

  if (lo.cmp != Cmp::kNone && hi.cmp != Cmp::kNone && !is_sum(lo) && !is_sum(hi)) {
    if (integer && lo.ref == nullptr && hi.ref == nullptr && lo.cmp == Cmp::kGe && hi.cmp == Cmp::kLe) {
      std::string text = md ? "integer " : "an integer in ";
      text += num(lo.constant);
      text += "..";
      text += num(hi.constant);
      return text;
    }
    const char* open = lo.cmp == Cmp::kGt ? "(" : "[";
    const char* close = hi.cmp == Cmp::kLt ? ")" : "]";
    std::string text = md ? "" : "in ";
    text += open;
    text += operand(lo) + ", " + operand(hi) + close;
    if (!md && (lo.ref != nullptr || hi.ref != nullptr)) {
      text += " = " + std::string(open) + operand_value(lo) + ", " + operand_value(hi) + close;
    }
    return text;
  }
  std::string text;
  for (const Bound* b : {&lo, &hi}) {
    if (b->cmp == Cmp::kNone) continue;
    if (!text.empty()) text += ", ";
    if (is_sum(*b) && md) {
      text += "+ ";
      text += name(b->ref) + " " + op_text(b->cmp, style) + " " + num(b->constant);
    } else if (is_sum(*b)) {
      text += "with ";
      text += p.key;
      text += " + " + name(b->ref) + " " + op_text(b->cmp, style) + " " + num(b->constant) + " (" + b->ref + " = " +
              ref_value(*b) + ")";
    } else {
      text += std::string(op_text(b->cmp, style)) + " " + operand(*b);
      if (!md && b->ref != nullptr) text += " = " + ref_value(*b);
    }
  }
  return text;
}

namespace detail {

double read_key(const TomlSection& s, const ParamInfo& p) {
  switch (p.kind) {
    case Kind::kBoolean: return s.boolean_or(p.key, p.default_value != 0.0) ? 1.0 : 0.0;
    case Kind::kInteger: return static_cast<double>(s.integer_or(p.key, static_cast<std::int64_t>(p.default_value)));
    case Kind::kReal: break;
  }
  return p.is_required() ? s.number(p.key) : s.number_or(p.key, p.default_value);
}

void fail_rule(const TomlSection& s, params::Section section, std::size_t i, std::span<const double> values) {
  const ParamInfo& p = section[i];
  std::string message;
  if (!s.has(p.key)) message += "the default " + value_text(p, p.default_value) + " ";
  message += "must be ";
  message += rule_text(section, i, values, RuleStyle::kMessage);
  s.fail_value(p.key, message);
}

}  // namespace detail
}  // namespace latctl::config
