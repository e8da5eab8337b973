// DBC tokeniser (see lexer.hpp).
#include "lexer.hpp"

#include <cstdint>
#include <utility>

#include "latctl/dbc/database.hpp"

namespace latctl::dbc::detail {

namespace {
bool is_ident_start(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_ident_char(char c) { return is_ident_start(c) || is_digit(c); }

// Longest string body accepted; real comments are a few kB, this only stops absurd inputs early.
constexpr std::size_t kMaxStringBytes = 1U << 20U;
}  // namespace

Lexer::Lexer(std::string_view text, const std::string& file) : text_(text), file_(file) {}

void Lexer::fail(std::size_t line, std::size_t column, const std::string& message) const {
  throw DbcError(file_, line, column, message);
}

void Lexer::advance() {
  if (text_[pos_] == '\n') {
    ++line_;
    column_ = 1;
  } else {
    ++column_;
  }
  ++pos_;
}

void Lexer::skip_space_and_comments(bool& newline_seen) {
  while (pos_ < text_.size()) {
    const char c = text_[pos_];
    if (c == '\n') {
      newline_seen = true;
      advance();
    } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
      advance();
    } else if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '/') {
      while (pos_ < text_.size() && text_[pos_] != '\n') advance();
    } else {
      return;
    }
  }
}

const Token& Lexer::peek() {
  if (!has_peek_) {
    peeked_ = scan();
    has_peek_ = true;
  }
  return peeked_;
}

Token Lexer::next() {
  if (has_peek_) {
    has_peek_ = false;
    return std::move(peeked_);
  }
  return scan();
}

Token Lexer::scan() {
  bool newline = false;
  skip_space_and_comments(newline);
  if (newline) at_line_start_ = true;
  Token t;
  t.line = line_;
  t.column = column_;
  t.first_on_line = at_line_start_;
  at_line_start_ = false;
  if (pos_ >= text_.size()) {
    t.kind = TokenKind::kEnd;
    return t;
  }
  const std::size_t begin = pos_;
  const char c = text_[pos_];
  if (is_ident_start(c)) {
    while (pos_ < text_.size() && is_ident_char(text_[pos_])) advance();
    t.kind = TokenKind::kIdent;
    t.text = text_.substr(begin, pos_ - begin);
    return t;
  }
  if (is_digit(c) || (c == '.' && pos_ + 1 < text_.size() && is_digit(text_[pos_ + 1]))) {
    while (pos_ < text_.size() && is_digit(text_[pos_])) advance();
    if (pos_ < text_.size() && text_[pos_] == '.') {
      advance();
      while (pos_ < text_.size() && is_digit(text_[pos_])) advance();
    }
    if (pos_ < text_.size() && (text_[pos_] == 'e' || text_[pos_] == 'E')) {
      std::size_t look = pos_ + 1;
      if (look < text_.size() && (text_[look] == '+' || text_[look] == '-')) ++look;
      if (look < text_.size() && is_digit(text_[look])) {
        while (pos_ < look) advance();
        while (pos_ < text_.size() && is_digit(text_[pos_])) advance();
      }
    }
    if (pos_ < text_.size() && is_ident_start(text_[pos_])) {
      fail(line_, column_, "malformed number '" + std::string(text_.substr(begin, pos_ - begin + 1)) + "'");
    }
    t.kind = TokenKind::kNumber;
    t.text = text_.substr(begin, pos_ - begin);
    return t;
  }
  if (c == '"') {
    advance();
    std::string body;
    while (true) {
      if (pos_ >= text_.size()) fail(t.line, t.column, "unterminated string");
      const char s = text_[pos_];
      if (s == '"') {
        advance();
        break;
      }
      if (s == '\\' && pos_ + 1 < text_.size() && (text_[pos_ + 1] == '"' || text_[pos_ + 1] == '\\')) {
        advance();
        body.push_back(text_[pos_]);
        advance();
        continue;
      }
      // CRLF inside a multi-line string becomes LF, so comments read the same whatever the line ending.
      if (!(s == '\r' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '\n')) body.push_back(s);
      advance();
      if (body.size() > kMaxStringBytes) fail(t.line, t.column, "string longer than 1 MiB");
    }
    t.kind = TokenKind::kString;
    t.text = text_.substr(begin, pos_ - begin);
    t.value = std::move(body);
    return t;
  }
  static constexpr std::string_view kPunct = ":;,|@()[]+-";
  if (kPunct.find(c) != std::string_view::npos) {
    advance();
    t.kind = TokenKind::kPunct;
    t.text = text_.substr(begin, 1);
    return t;
  }
  const auto byte = static_cast<unsigned>(static_cast<unsigned char>(c));
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string shown;
  if (byte >= 0x20 && byte < 0x7F) {
    shown.append(1, '\'').append(1, c).append(1, '\'');
  } else {
    shown.append("byte 0x").append(1, kHex[byte >> 4U]).append(1, kHex[byte & 0xFU]);
  }
  fail(line_, column_, "unexpected character " + shown);
}

std::string describe(const Token& t) {
  // Built with append: GCC 12 raises a false -Wrestrict on "'" + std::string(...) + "'".
  std::string r;
  switch (t.kind) {
    case TokenKind::kEnd: return "end of file";
    case TokenKind::kString: return "a string";
    case TokenKind::kNumber: return r.append("number ").append(t.text);
    case TokenKind::kIdent:
    case TokenKind::kPunct: return r.append(1, '\'').append(t.text).append(1, '\'');
  }
  return "token";
}

}  // namespace latctl::dbc::detail
