// C++ header generation from a Database (see codegen.hpp). The output is deterministic: same DBC, same bytes.
#include "latctl/dbc/codegen.hpp"

#include <array>
#include <charconv>
#include <cstddef>
#include <set>
#include <sstream>
#include <string_view>
#include <utility>
#include <vector>

#include "latctl/dbc/text.hpp"

// GCC 12 reports a false -Wrestrict inside libstdc++ for `"literal" + std::string` at -O3 (GCC bug 105329);
// this file builds many such strings, so the warning is off here only.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Wrestrict"
#endif

namespace latctl::dbc {

namespace {

// DBC unit -> suffix of the generated field name. Units are part of the names at every boundary.
constexpr std::array<std::pair<std::string_view, std::string_view>, 14> kUnitSuffix = {{
    {"", ""},
    {"m", "_m"},
    {"m/s", "_mps"},
    {"m/s2", "_mps2"},
    {"rad", "_rad"},
    {"rad/s", "_rad_s"},
    {"deg", "_deg"},
    {"deg/s", "_deg_s"},
    {"Nm", "_nm"},
    {"1/m", "_per_m"},
    {"1/m2", "_per_m2"},
    {"us", "_us"},
    {"ms", "_ms"},
    {"s", "_s"},
}};

bool is_identifier(std::string_view s) {
  if (s.empty()) return false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    const bool alpha = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_';
    const bool digit = c >= '0' && c <= '9';
    if (!(alpha || (digit && i > 0))) return false;
  }
  return true;
}

// FOO_BAR_2 -> FooBar2
std::string pascal(std::string_view name) {
  std::string out;
  bool up = true;
  for (const char c : name) {
    if (c == '_') {
      up = true;
      continue;
    }
    if (up && c >= 'a' && c <= 'z') {
      out.push_back(static_cast<char>(c - 'a' + 'A'));
    } else if (!up && c >= 'A' && c <= 'Z') {
      out.push_back(static_cast<char>(c - 'A' + 'a'));
    } else {
      out.push_back(c);
    }
    up = false;
  }
  return out;
}

std::string lower(std::string_view name) {
  std::string out(name);
  for (auto& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

// Shortest text that reads back as the same double, always with a '.' or exponent so it is a double literal.
std::string number(double v) {
  std::array<char, 64> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  std::string s(buf.data(), res.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string hex(std::uint64_t v) {
  std::array<char, 32> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v, 16);
  return "0x" + std::string(buf.data(), res.ptr);
}

std::string comment_text(std::string_view s) {
  std::string out = to_utf8(s);
  for (auto& c : out) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  // A "*/" or trailing backslash cannot end up inside a // comment in a way that matters, but keep it plain.
  return out;
}

enum class FieldKind { kDouble, kBool, kEnum, kUnsigned, kSigned };

struct Field {
  const Signal* signal = nullptr;
  std::size_t index = 0;
  FieldKind kind = FieldKind::kDouble;
  std::string name;       // member name
  std::string type;       // C++ type
  std::string enum_name;  // for kEnum
};

std::string int_type(unsigned bits, bool is_signed) {
  const unsigned w = bits <= 8 ? 8 : bits <= 16 ? 16 : bits <= 32 ? 32 : 64;
  return std::string("std::") + (is_signed ? "int" : "uint") + std::to_string(w) + "_t";
}

std::vector<Field> fields_of(const Message& m) {
  std::vector<Field> fields;
  std::set<std::string> names;
  for (std::size_t i = 0; i < m.signals.size(); ++i) {
    const Signal& s = m.signals[i];
    const bool e2e = m.e2e.profile != E2EProfile::kNone;
    if (e2e && (s.name == "CHECKSUM" || s.name == "COUNTER")) continue;  // owned by e2e.hpp
    if (!is_identifier(s.name)) throw CodegenError("signal name '" + to_utf8(s.name) + "' is not an identifier");
    std::string_view suffix;
    bool unit_known = false;
    for (const auto& [unit, suf] : kUnitSuffix) {
      if (unit == s.unit) {
        suffix = suf;
        unit_known = true;
      }
    }
    if (!unit_known) {
      throw CodegenError("signal " + m.name + "." + s.name + ": unit '" + to_utf8(s.unit) +
                         "' has no field-name suffix (add it to kUnitSuffix in dbc/src/codegen.cpp)");
    }
    Field f;
    f.signal = &s;
    f.index = i;
    f.name = lower(s.name) + std::string(suffix);
    const SignalLayout& l = s.desc.layout;
    const bool plain_int = l.value_type == ValueType::kInteger && s.desc.factor == 1.0 && s.desc.offset == 0.0;
    if (plain_int && l.length == 1 && !l.is_signed) {
      f.kind = FieldKind::kBool;
      f.type = "bool";
    } else if (plain_int && !s.values.empty()) {
      if (l.is_signed) throw CodegenError("signal " + m.name + "." + s.name + ": signed enums are not supported");
      f.kind = FieldKind::kEnum;
      f.enum_name = pascal(s.name);
      f.type = f.enum_name;
    } else if (plain_int) {
      f.kind = l.is_signed ? FieldKind::kSigned : FieldKind::kUnsigned;
      f.type = int_type(l.length, l.is_signed);
    } else {
      f.type = "double";
    }
    if (!names.insert(f.name).second) throw CodegenError("message " + m.name + ": two fields named " + f.name);
    fields.push_back(std::move(f));
  }
  return fields;
}

void emit_layout(std::ostringstream& o, const SignalLayout& l) {
  o << "{" << l.start_bit << ", " << static_cast<unsigned>(l.length) << ", "
    << (l.order == ByteOrder::kIntel ? "ByteOrder::kIntel" : "ByteOrder::kMotorola") << ", "
    << (l.is_signed ? "true" : "false") << ", "
    << (l.value_type == ValueType::kInteger   ? "ValueType::kInteger"
        : l.value_type == ValueType::kFloat32 ? "ValueType::kFloat32"
                                              : "ValueType::kFloat64")
    << "}";
}

void emit_message(std::ostringstream& o, const Message& m) {
  if (m.is_multiplexed()) throw CodegenError("message " + m.name + " is multiplexed; codegen does not support that");
  if (m.signals.size() > 32) throw CodegenError("message " + m.name + " has more than 32 signals");
  if (!is_identifier(m.name)) throw CodegenError("message name '" + to_utf8(m.name) + "' is not an identifier");
  const std::string type = pascal(m.name);
  const std::vector<Field> fields = fields_of(m);
  const bool e2e = m.e2e.profile != E2EProfile::kNone;

  if (!m.comment.empty()) o << "// " << comment_text(m.comment) << "\n";
  o << "struct " << type << " {\n";
  o << "  static constexpr std::string_view kName = \"" << m.name << "\";\n";
  o << "  static constexpr std::uint32_t kId = " << hex(m.id) << ";\n";
  o << "  static constexpr bool kExtended = " << (m.extended ? "true" : "false") << ";\n";
  o << "  static constexpr std::uint8_t kLength = " << static_cast<unsigned>(m.length) << ";\n";
  o << "  static constexpr std::uint32_t kCycleTimeMs = " << m.cycle_time_ms.value_or(0) << ";\n";
  o << "  static constexpr bool kHasE2E = " << (e2e ? "true" : "false") << ";\n";
  o << "  enum Signal : std::size_t {";
  for (std::size_t i = 0; i < m.signals.size(); ++i)
    o << (i ? ", " : " ") << "k" << pascal(m.signals[i].name) << " = " << i;
  o << " };\n";
  o << "  [[nodiscard]] static constexpr std::uint32_t bit(Signal s) noexcept { return std::uint32_t{1} << s; }\n";
  o << "  static constexpr std::array<SignalDesc, " << m.signals.size() << "> kSignals{{\n";
  for (const auto& s : m.signals) {
    o << "      {";
    emit_layout(o, s.desc.layout);
    o << ", " << number(s.desc.factor) << ", " << number(s.desc.offset) << ", " << number(s.desc.minimum) << ", "
      << number(s.desc.maximum) << "},  // " << s.name << (s.unit.empty() ? "" : " [" + to_utf8(s.unit) + "]") << "\n";
  }
  o << "  }};\n";
  o << "  static constexpr std::array<std::string_view, " << m.signals.size() << "> kSignalNames{{";
  for (std::size_t i = 0; i < m.signals.size(); ++i) o << (i ? ", " : "") << "\"" << m.signals[i].name << "\"";
  o << "}};\n";
  o << "  static constexpr MessageDesc kDesc{kId, kExtended, kLength, kCycleTimeMs, kSignals, E2EDesc{";
  if (e2e) {
    o << "E2EProfile::kCrc8J1850Counter4, " << static_cast<unsigned>(m.e2e.checksum_byte) << ", SignalLayout";
    emit_layout(o, m.e2e.counter);
  } else {
    o << "E2EProfile::kNone, 0, SignalLayout{}";
  }
  o << "}};\n\n";

  for (const auto& f : fields) {
    if (f.kind != FieldKind::kEnum) continue;
    const auto bits = f.signal->desc.layout.length;
    o << "  enum class " << f.enum_name << " : " << int_type(bits, false) << " {";
    std::set<std::string> seen;
    bool first = true;
    for (const auto& v : f.signal->values) {
      if (!is_identifier(v.label)) {
        throw CodegenError("VAL_ label '" + to_utf8(v.label) + "' of " + m.name + "." + f.signal->name +
                           " is not an identifier");
      }
      const std::string e = "k" + pascal(v.label);
      if (!seen.insert(e).second)
        throw CodegenError("VAL_ of " + m.name + "." + f.signal->name + ": label " + v.label + " twice");
      o << (first ? " " : ", ") << e << " = " << v.value;
      first = false;
    }
    o << " };\n";
  }
  for (const auto& f : fields) {
    if (!f.signal->comment.empty()) o << "  // " << comment_text(f.signal->comment) << "\n";
    o << "  " << f.type << " " << f.name << "{};\n";
  }
  o << "};\n\n";

  // encode
  o << "[[nodiscard]] constexpr EncodeReport encode(const " << type << "& m, " << (e2e ? "std::uint8_t counter, " : "")
    << "std::span<std::uint8_t> payload) noexcept {\n";
  o << "  constexpr const MessageDesc& d = " << type << "::kDesc;\n";
  o << "  EncodeReport r = begin_encode(d, payload);\n";
  o << "  if (!r.ok()) return r;\n";
  for (const auto& f : fields) {
    const std::string idx = type + "::k" + pascal(f.signal->name);
    std::string value;
    switch (f.kind) {
      case FieldKind::kDouble: value = "m." + f.name; break;
      case FieldKind::kBool: value = "m." + f.name + " ? 1.0 : 0.0"; break;
      default: value = "static_cast<double>(m." + f.name + ")"; break;
    }
    o << "  encode_field(d, " << idx << ", " << value << ", payload, r);\n";
  }
  if (e2e) o << "  finish_encode(d, counter, payload, r);\n";
  o << "  return r;\n}\n\n";

  // decode
  o << "[[nodiscard]] constexpr DecodeReport decode(std::span<const std::uint8_t> payload, " << type
    << "& m) noexcept {\n";
  o << "  constexpr const MessageDesc& d = " << type << "::kDesc;\n";
  o << "  DecodeReport r = begin_decode(d, payload);\n";
  o << "  if (!r.length_ok) return r;\n";
  for (const auto& f : fields) {
    const std::string idx = type + "::k" + pascal(f.signal->name);
    const std::string call = "decode_field(d, " + idx + ", payload, r)";
    switch (f.kind) {
      case FieldKind::kDouble: o << "  m." << f.name << " = " << call << ";\n"; break;
      case FieldKind::kBool: o << "  m." << f.name << " = " << call << " != 0.0;\n"; break;
      case FieldKind::kEnum:
        o << "  m." << f.name << " = static_cast<" << type << "::" << f.enum_name << ">(static_cast<"
          << int_type(f.signal->desc.layout.length, false) << ">(" << call << "));\n";
        break;
      default: o << "  m." << f.name << " = static_cast<" << f.type << ">(" << call << ");\n"; break;
    }
  }
  o << "  return r;\n}\n\n";
}

}  // namespace

std::string generate_cpp_header(const Database& db, const CodegenOptions& options) {
  std::ostringstream o;
  o << "// Generated by `latctl dbc codegen` from " << options.source_name
    << " (FNV-1a 64 of its bytes: " << hex(options.source_hash) << ").\n"
    << "// Do not edit: change the DBC. Descriptor tables and typed wrappers for the " << options.node
    << " node; all encoding goes\n// through latctl/dbc/message_codec.hpp (codec engine, saturation, E2E).\n"
    << "#pragma once\n\n#include <array>\n#include <cstddef>\n#include <cstdint>\n#include <span>\n"
    << "#include <string_view>\n\n#include \"latctl/dbc/message_codec.hpp\"\n#include "
       "\"latctl/dbc/signal_desc.hpp\"\n\n"
    << "namespace " << options.cpp_namespace << " {\n\n"
    << "using ::latctl::dbc::ByteOrder;\nusing ::latctl::dbc::DecodeReport;\nusing ::latctl::dbc::E2EDesc;\n"
    << "using ::latctl::dbc::E2EProfile;\nusing ::latctl::dbc::EncodeReport;\nusing ::latctl::dbc::MessageDesc;\n"
    << "using ::latctl::dbc::SignalDesc;\nusing ::latctl::dbc::SignalLayout;\nusing ::latctl::dbc::ValueType;\n\n"
    << "inline constexpr std::uint64_t kSourceHash = " << hex(options.source_hash) << "ULL;\n\n";
  std::set<std::string> types;
  for (const auto& m : db.messages) {
    if (!types.insert(pascal(m.name)).second) throw CodegenError("two messages map to type " + pascal(m.name));
    emit_message(o, m);
  }
  std::vector<const Message*> rx;
  std::vector<const Message*> tx;
  for (const auto& m : db.messages) (m.transmitter == options.node ? tx : rx).push_back(&m);
  o << "// Every message, and the ids " << options.node << " receives (RX) and transmits (TX).\n";
  o << "inline constexpr std::array<const MessageDesc*, " << db.messages.size() << "> kMessages{{";
  for (std::size_t i = 0; i < db.messages.size(); ++i)
    o << (i ? ", " : "") << "&" << pascal(db.messages[i].name) << "::kDesc";
  o << "}};\n";
  const auto ids = [&](const char* name, const std::vector<const Message*>& list) {
    o << "inline constexpr std::array<std::uint32_t, " << list.size() << "> " << name << "{{";
    for (std::size_t i = 0; i < list.size(); ++i) o << (i ? ", " : "") << pascal(list[i]->name) << "::kId";
    o << "}};\n";
  };
  ids("kRxIds", rx);
  ids("kTxIds", tx);
  o << "\n[[nodiscard]] constexpr const MessageDesc* find_message(std::uint32_t id, bool extended) noexcept {\n"
    << "  for (const MessageDesc* d : kMessages) {\n"
    << "    if (d->id == id && d->extended == extended) return d;\n"
    << "  }\n  return nullptr;\n}\n\n"
    << "}  // namespace " << options.cpp_namespace << "\n";
  return o.str();
}

}  // namespace latctl::dbc
