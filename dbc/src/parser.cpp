// DBC parser driver: token helpers, statement dispatch, the header statements (VERSION, NS_, BS_, BU_) and the
// message/signal definitions (BO_, SG_).
#include "latctl/dbc/parser.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <fstream>
#include <sstream>
#include <system_error>

#include "latctl/dbc/codec.hpp"
#include "parser_impl.hpp"

namespace latctl::dbc {

namespace detail {

namespace {
// Every keyword that starts a statement (or names an object in one). A list of node names or receivers ends
// at any of these.
constexpr std::string_view kKeywords[] = {"VERSION",
                                          "NS_",
                                          "NS_DESC_",
                                          "BS_",
                                          "BU_",
                                          "VAL_TABLE_",
                                          "BO_",
                                          "SG_",
                                          "BO_TX_BU_",
                                          "CM_",
                                          "BA_DEF_",
                                          "BA_DEF_REL_",
                                          "BA_DEF_DEF_",
                                          "BA_DEF_DEF_REL_",
                                          "BA_",
                                          "BA_REL_",
                                          "VAL_",
                                          "SIG_VALTYPE_",
                                          "SIG_GROUP_",
                                          "SG_MUL_VAL_",
                                          "EV_",
                                          "ENVVAR_DATA_",
                                          "SGTYPE_",
                                          "SGTYPE_VAL_",
                                          "BA_DEF_SGTYPE_",
                                          "BA_SGTYPE_",
                                          "SIG_TYPE_REF_",
                                          "SIGTYPE_VALTYPE_",
                                          "CAT_DEF_",
                                          "CAT_",
                                          "FILTER",
                                          "EV_DATA_",
                                          "BU_SG_REL_",
                                          "BU_EV_REL_",
                                          "BU_BO_REL_"};

// Statements latctl has no use for; their syntax is checked only up to the closing ';'.
constexpr std::string_view kSkipped[] = {
    "EV_",        "ENVVAR_DATA_",  "SGTYPE_",          "SGTYPE_VAL_", "BA_DEF_SGTYPE_",
    "BA_SGTYPE_", "SIG_TYPE_REF_", "SIGTYPE_VALTYPE_", "CAT_DEF_",    "CAT_",
    "FILTER",     "EV_DATA_",      "BU_SG_REL_"};

constexpr std::size_t kMaxWarnings = 1000;
}  // namespace

bool is_statement_keyword(std::string_view word) {
  for (const auto k : kKeywords) {
    if (k == word) return true;
  }
  return false;
}

Parser::Parser(std::string_view text, const std::string& file, bool strict)
    : lex_(text, file),
      strict_(strict),
      text_ends_with_newline_(!text.empty() && (text.back() == '\n' || text.back() == '\r')) {
  db_.file = file;
}

Token Parser::expect_ident(const char* what) {
  Token t = lex_.next();
  if (t.kind != TokenKind::kIdent) lex_.fail(t, std::string("expected ") + what + ", found " + describe(t));
  return t;
}

Token Parser::expect_keyword(std::string_view keyword) {
  Token t = lex_.next();
  if (t.kind != TokenKind::kIdent || t.text != keyword) {
    lex_.fail(t, "expected '" + std::string(keyword) + "', found " + describe(t));
  }
  return t;
}

Token Parser::expect_string(const char* what) {
  Token t = lex_.next();
  if (t.kind != TokenKind::kString)
    lex_.fail(t, std::string("expected ") + what + " (a quoted string), found " + describe(t));
  return t;
}

Token Parser::expect_number(const char* what) {
  Token t = lex_.next();
  if (t.kind != TokenKind::kNumber) lex_.fail(t, std::string("expected ") + what + ", found " + describe(t));
  return t;
}

void Parser::expect_punct(char c) {
  Token t = lex_.next();
  if (t.kind != TokenKind::kPunct || t.text[0] != c) {
    lex_.fail(t, std::string("expected '") + c + "', found " + describe(t));
  }
}

bool Parser::peek_is_punct(char c) {
  const Token& t = lex_.peek();
  return t.kind == TokenKind::kPunct && t.text[0] == c;
}

bool Parser::accept_punct(char c) {
  if (!peek_is_punct(c)) return false;
  lex_.next();
  return true;
}

bool Parser::peek_is_list_ident() {
  const Token& t = lex_.peek();
  return t.kind == TokenKind::kIdent && !is_statement_keyword(t.text);
}

std::uint64_t Parser::parse_uint(const Token& t, std::uint64_t max, const char* what) const {
  std::uint64_t v = 0;
  const char* b = t.text.data();
  const char* e = b + t.text.size();
  const auto [ptr, ec] = std::from_chars(b, e, v);
  if (ec == std::errc::result_out_of_range || (ec == std::errc{} && ptr == e && v > max)) {
    lex_.fail(t, std::string(what) + " " + std::string(t.text) + " out of range (max " + std::to_string(max) + ")");
  }
  if (ec != std::errc{} || ptr != e)
    lex_.fail(t, std::string("expected an integer ") + what + ", found " + describe(t));
  return v;
}

double Parser::parse_double(const Token& t) const {
  double v = 0.0;
  const char* b = t.text.data();
  const char* e = b + t.text.size();
  const auto [ptr, ec] = std::from_chars(b, e, v);
  if (ec != std::errc{} || ptr != e || !detail::is_finite(v)) {
    lex_.fail(t, "number " + std::string(t.text) + " is not a finite double");
  }
  return v;
}

double Parser::signed_double(const char* what) {
  bool negative = false;
  if (peek_is_punct('-')) {
    negative = true;
    lex_.next();
  } else if (peek_is_punct('+')) {
    lex_.next();
  }
  const double v = parse_double(expect_number(what));
  return negative ? -v : v;
}

std::int64_t Parser::signed_int(const char* what) {
  bool negative = false;
  if (peek_is_punct('-')) {
    negative = true;
    lex_.next();
  } else if (peek_is_punct('+')) {
    lex_.next();
  }
  const Token t = expect_number(what);
  constexpr std::uint64_t kMaxMagnitude = std::uint64_t{1} << 63U;
  const std::uint64_t m = parse_uint(t, negative ? kMaxMagnitude : kMaxMagnitude - 1U, what);
  if (negative) return m == kMaxMagnitude ? INT64_MIN : -static_cast<std::int64_t>(m);
  return static_cast<std::int64_t>(m);
}

AttributeValue Parser::attribute_value() {
  AttributeValue v;
  if (lex_.peek().kind == TokenKind::kString) {
    v.is_string = true;
    v.text = lex_.next().value;
  } else {
    v.number = signed_double("an attribute value");
  }
  return v;
}

void Parser::skip_statement(const Token& start) {
  while (true) {
    const Token t = lex_.next();
    if (t.kind == TokenKind::kEnd) lex_.fail(start, "statement '" + std::string(start.text) + "' has no closing ';'");
    if (t.kind == TokenKind::kPunct && t.text[0] == ';') return;
  }
}

void Parser::warn(const Token& at, std::string message) { warn(at.line, at.column, std::move(message)); }

void Parser::warn(std::size_t line, std::size_t column, std::string message) {
  if (strict_) lex_.fail(line, column, message + " (refused: strict)");
  if (db_.warnings.size() >= kMaxWarnings) {
    ++warnings_dropped_;
    return;
  }
  db_.warnings.push_back({line, column, std::move(message)});
}

Database Parser::run() {
  while (true) {
    const Token t = lex_.next();
    if (t.kind == TokenKind::kEnd) break;
    if (t.kind != TokenKind::kIdent) lex_.fail(t, "expected a statement keyword, found " + describe(t));
    statement(t);
  }
  resolve();
  if (warnings_dropped_ > 0) {
    db_.warnings.push_back({0, 0, std::to_string(warnings_dropped_) + " further warnings not listed"});
  }
  db_.reindex();
  return std::move(db_);
}

void Parser::statement(const Token& kw) {
  const std::string_view k = kw.text;
  if (k == "VERSION") return version();
  if (k == "NS_") return new_symbols(kw);
  if (k == "BS_") return bit_timing();
  if (k == "BU_") return nodes();
  if (k == "VAL_TABLE_") return value_table();
  if (k == "BO_") return message(kw);
  if (k == "BO_TX_BU_") return message_transmitters();
  if (k == "CM_") return comment();
  if (k == "BA_DEF_") return attribute_definition(false);
  if (k == "BA_DEF_REL_") return attribute_definition(true);
  if (k == "BA_DEF_DEF_") return attribute_default(false);
  if (k == "BA_DEF_DEF_REL_") return attribute_default(true);
  if (k == "BA_") return attribute_value_statement();
  if (k == "BA_REL_") return attribute_relation_value(kw);
  if (k == "VAL_") return value_descriptions();
  if (k == "SIG_VALTYPE_") return signal_value_type();
  if (k == "SIG_GROUP_") return signal_group();
  if (k == "SG_MUL_VAL_") return extended_multiplexing();
  for (const auto s : kSkipped) {
    if (k == s) return skip_statement(kw);
  }
  if (k == "SG_") lex_.fail(kw, "signal definition 'SG_' outside a message (no 'BO_' before it)");
  lex_.fail(kw, "unknown statement '" + std::string(k) + "'");
}

void Parser::version() { db_.version = expect_string("the version").value; }

// NS_ : followed by the list of new symbols, one per (indented) line. The list ends at the first token that is
// at the start of an unindented line, or that is not an identifier.
void Parser::new_symbols(const Token& keyword) {
  expect_punct(':');
  while (true) {
    const Token& t = lex_.peek();
    if (t.kind != TokenKind::kIdent) return;
    if (t.first_on_line && t.column == 1) return;
    if (!t.first_on_line && t.line != keyword.line) return;
    lex_.next();
  }
}

// BS_: [baudrate : btr1 , btr2]
void Parser::bit_timing() {
  expect_punct(':');
  if (lex_.peek().kind == TokenKind::kNumber && !lex_.peek().first_on_line) {
    static_cast<void>(parse_uint(lex_.next(), UINT32_MAX, "baud rate"));
    expect_punct(':');
    static_cast<void>(parse_uint(expect_number("BTR1"), UINT32_MAX, "BTR1"));
    expect_punct(',');
    static_cast<void>(parse_uint(expect_number("BTR2"), UINT32_MAX, "BTR2"));
  }
}

void Parser::nodes() {
  expect_punct(':');
  while (peek_is_list_ident()) {
    const Token t = lex_.next();
    std::string name(t.text);
    if (node_by_name_.count(name) != 0) {
      warn(t, "node '" + name + "' listed twice");
      continue;
    }
    node_by_name_.emplace(name, db_.nodes.size());
    db_.nodes.push_back(Node{std::move(name), {}, {}});
  }
}

// BO_ <id> <name> : <length> <transmitter>
void Parser::message(const Token& keyword) {
  const Token id_tok = expect_number("a message id");
  const auto file_id = static_cast<std::uint32_t>(parse_uint(id_tok, UINT32_MAX, "message id"));
  const Token name_tok = expect_ident("a message name");
  expect_punct(':');
  const Token len_tok = expect_number("the message length");
  const auto length = static_cast<std::uint8_t>(parse_uint(len_tok, kMaxPayloadBytes, "message length"));
  std::string transmitter;
  if (peek_is_list_ident() && lex_.peek().line == len_tok.line) {
    transmitter = std::string(lex_.next().text);
  } else {
    warn(len_tok, "message '" + std::string(name_tok.text) +
                      "' names no transmitter (Vector__XXX when there is none): the line may be cut");
  }

  Message m;
  m.file_id = file_id;
  m.name = std::string(name_tok.text);
  m.length = length;
  m.transmitter = transmitter == "Vector__XXX" ? std::string() : transmitter;
  m.line = keyword.line;
  const bool flag = (file_id & 0x80000000U) != 0;
  m.id = file_id & 0x7FFFFFFFU;
  if (m.name == "VECTOR__INDEPENDENT_SIG_MSG") {
    // Vector's container for signals not placed in any frame: not a frame, parsed and dropped.
    pseudo_message_ids_.insert(file_id);
    const std::size_t dummy = db_.messages.size();
    db_.messages.push_back(std::move(m));
    signal_by_name_.emplace_back();
    while (lex_.peek().kind == TokenKind::kIdent && lex_.peek().text == "SG_") signal(dummy, lex_.next());
    db_.messages.pop_back();
    signal_by_name_.pop_back();
    return;
  }
  if (m.id > 0x1FFFFFFFU) lex_.fail(id_tok, "message id " + std::string(id_tok.text) + " does not fit 29 bits");
  if (flag) {
    m.extended = true;
  } else if (m.id > 0x7FFU) {
    m.extended = true;
    warn(id_tok, "message id " + std::to_string(m.id) +
                     " exceeds 11 bits without the extended flag (bit 31); treated as a 29-bit id");
  }
  if (length > 8 && length != 12 && length != 16 && length != 20 && length != 24 && length != 32 && length != 48 &&
      length != 64) {
    warn(len_tok, "message length " + std::to_string(length) + " is not a CAN FD payload length");
  }
  if (const auto it = message_by_file_id_.find(file_id); it != message_by_file_id_.end()) {
    lex_.fail(id_tok, "duplicate message id " + std::to_string(file_id) + " (first defined at line " +
                          std::to_string(db_.messages[it->second].line) + ")");
  }
  const std::size_t index = db_.messages.size();
  if (const auto it = message_by_name_.find(m.name); it != message_by_name_.end()) {
    warn(name_tok, "message name '" + m.name + "' is used again (first by id " +
                       std::to_string(db_.messages[it->second].file_id) + " at line " +
                       std::to_string(db_.messages[it->second].line) + "); a lookup by name finds the first");
  } else {
    message_by_name_.emplace(m.name, index);
  }
  message_by_file_id_.emplace(file_id, index);
  db_.messages.push_back(std::move(m));
  signal_by_name_.emplace_back();
  while (lex_.peek().kind == TokenKind::kIdent && lex_.peek().text == "SG_") signal(index, lex_.next());
}

// SG_ <name> [M|mN|mNM] : <start>|<length>@<order><sign> (<factor>,<offset>) [<min>|<max>] "<unit>" <receivers>
void Parser::signal(std::size_t message_index, const Token& keyword) {
  Signal s;
  s.line = keyword.line;
  const Token name_tok = expect_ident("a signal name");
  s.name = std::string(name_tok.text);
  if (lex_.peek().kind == TokenKind::kIdent) {
    const Token mux = lex_.next();
    const std::string_view t = mux.text;
    std::size_t digits_end = 1;
    while (digits_end < t.size() && t[digits_end] >= '0' && t[digits_end] <= '9') ++digits_end;
    if (t == "M") {
      s.is_multiplexer = true;
    } else if (t == "m") {
      warn(mux, "signal '" + s.name + "' has a multiplexer marker 'm' without a value; read as an ordinary signal");
    } else if (t.size() >= 2 && t[0] == 'm' && digits_end > 1 &&
               (digits_end == t.size() || (digits_end + 1 == t.size() && t.back() == 'M'))) {
      Token digits = mux;
      digits.text = t.substr(1, digits_end - 1);
      s.mux_value = parse_uint(digits, UINT64_MAX, "multiplexer value");
      s.mux_ranges.push_back({*s.mux_value, *s.mux_value});
      s.is_multiplexer = digits_end != t.size();
    } else {
      lex_.fail(mux, "expected ':' or a multiplexer indicator (M, mN, mNM) after signal '" + s.name + "', found " +
                         describe(mux));
    }
  }
  expect_punct(':');
  const Token start_tok = expect_number("the start bit");
  s.desc.layout.start_bit = static_cast<std::uint16_t>(parse_uint(start_tok, 8 * kMaxPayloadBytes - 1, "start bit"));
  expect_punct('|');
  const Token len_tok = expect_number("the signal length");
  const auto length = parse_uint(len_tok, kMaxSignalBits, "signal length");
  if (length == 0) lex_.fail(len_tok, "signal length 0");
  s.desc.layout.length = static_cast<std::uint8_t>(length);
  expect_punct('@');
  const Token order_tok = expect_number("the byte order (0 or 1)");
  if (order_tok.text != "0" && order_tok.text != "1") {
    lex_.fail(order_tok, "byte order must be 0 (Motorola) or 1 (Intel), found " + describe(order_tok));
  }
  s.desc.layout.order = order_tok.text == "1" ? ByteOrder::kIntel : ByteOrder::kMotorola;
  const Token sign_tok = lex_.next();
  if (sign_tok.kind != TokenKind::kPunct || (sign_tok.text[0] != '+' && sign_tok.text[0] != '-')) {
    lex_.fail(sign_tok, "expected '+' (unsigned) or '-' (signed), found " + describe(sign_tok));
  }
  s.desc.layout.is_signed = sign_tok.text[0] == '-';
  expect_punct('(');
  const Token& factor_at = lex_.peek();
  const std::size_t factor_line = factor_at.line;
  const std::size_t factor_col = factor_at.column;
  s.desc.factor = signed_double("the factor");
  if (s.desc.factor == 0.0) lex_.fail(factor_line, factor_col, "factor 0 of signal '" + s.name + "'");
  expect_punct(',');
  s.desc.offset = signed_double("the offset");
  expect_punct(')');
  const Token min_at = lex_.peek();
  expect_punct('[');
  s.desc.minimum = signed_double("the minimum");
  expect_punct('|');
  s.desc.maximum = signed_double("the maximum");
  expect_punct(']');
  if (s.desc.minimum > s.desc.maximum) {
    warn(min_at, "signal '" + s.name + "' has [min|max] with min > max; its range is ignored (as for [0|0])");
  }
  const Token unit_tok = expect_string("the unit");
  s.unit = unit_tok.value;
  receivers(s, unit_tok);

  Message& m = db_.messages[message_index];
  const std::size_t need = bytes_needed(s.desc.layout);
  if (need == 0) lex_.fail(start_tok, "signal '" + s.name + "' runs past the largest CAN FD payload (64 bytes)");
  if (need > m.length && m.name != "VECTOR__INDEPENDENT_SIG_MSG") {
    warn(start_tok, "signal '" + s.name + "' needs " + std::to_string(need) + " bytes but message '" + m.name +
                        "' has " + std::to_string(m.length));
  }
  auto& names = signal_by_name_[message_index];
  if (const auto it = names.find(s.name); it != names.end()) {
    lex_.fail(name_tok, "duplicate signal '" + s.name + "' in message '" + m.name + "' (first at line " +
                            std::to_string(m.signals[it->second].line) + ")");
  }
  names.emplace(s.name, m.signals.size());
  if (lex_.peek().kind == TokenKind::kEnd && !text_ends_with_newline_) {
    warn(keyword, "the file ends on the line of signal '" + s.name + "' without a line break: it may be cut");
  }
  m.signals.push_back(std::move(s));
}

// Receivers: `node {, node}` on the signal's own line (Vector__XXX for none). Anything else left on that line
// is reported and skipped; an identifier on a later line is never taken as a receiver.
void Parser::receivers(Signal& s, const Token& unit) {
  const std::size_t line = unit.line + static_cast<std::size_t>(std::count(unit.text.begin(), unit.text.end(), '\n'));
  auto on_line = [&] { return lex_.peek().kind != TokenKind::kEnd && lex_.peek().line == line; };
  bool any = false;
  while (on_line() && peek_is_list_ident()) {
    std::string r(lex_.next().text);
    any = true;
    if (r != "Vector__XXX") s.receivers.push_back(std::move(r));
    if (!on_line() || !accept_punct(',')) break;
    if (!on_line() || !peek_is_list_ident()) {
      lex_.fail(lex_.peek(), "expected a receiver after ',', found " + describe(lex_.peek()));
    }
  }
  if (!any) {
    warn(unit, "signal '" + s.name + "' names no receiver (Vector__XXX when there is none): the line may be cut");
  }
  bool reported = false;
  while (on_line() && !(lex_.peek().kind == TokenKind::kIdent && is_statement_keyword(lex_.peek().text))) {
    const Token stray = lex_.next();
    if (!reported) warn(stray, "stray " + describe(stray) + " after the receivers of signal '" + s.name + "'");
    reported = true;
  }
}

}  // namespace detail

Database parse_dbc(std::string_view text, const std::string& file, const ParseOptions& options) {
  if (text.size() > kMaxDbcFileBytes) {
    throw DbcError(file, 0, 0, "file of " + std::to_string(text.size()) + " bytes exceeds the 64 MiB limit");
  }
  detail::Parser p(text, file, options.strict);
  return p.run();
}

Database load_dbc_file(const std::filesystem::path& path, const ParseOptions& options) {
  const std::string name = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw DbcError(name, 0, 0, "is a directory");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw DbcError(name, 0, 0, "cannot read: " + ec.message());
  if (size > kMaxDbcFileBytes) {
    throw DbcError(name, 0, 0, "file of " + std::to_string(size) + " bytes exceeds the 64 MiB limit");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DbcError(name, 0, 0, "cannot open for reading");
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.gcount() != static_cast<std::streamsize>(text.size())) throw DbcError(name, 0, 0, "read error");
  return parse_dbc(text, name, options);
}

}  // namespace latctl::dbc
