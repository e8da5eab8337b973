// JSON output.
#include "latctl/config/json_writer.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace latctl::config {

std::string JsonWriter::escape(std::string_view s) {
  std::string o;
  o.reserve(s.size() + 2);
  o += '"';
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\r': o += "\\r"; break;
      case '\t': o += "\\t"; break;
      default:
        if (c < 0x20) {
          std::array<char, 8> buf{};
          (void)std::snprintf(buf.data(), buf.size(), "\\u%04x", static_cast<unsigned>(c));
          o += buf.data();
        } else {
          o += ch;
        }
    }
  }
  o += '"';
  return o;
}

void JsonWriter::newline() {
  out_ += '\n';
  out_.append(2 * has_element_.size(), ' ');
}

void JsonWriter::separate() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (has_element_.empty()) return;
  if (has_element_.back()) out_ += layout_ == Layout::kIndented ? "," : ", ";
  has_element_.back() = true;
  if (layout_ == Layout::kIndented) newline();
}

JsonWriter& JsonWriter::begin_object() {
  separate();
  out_ += '{';
  has_element_.push_back(false);
  return *this;
}

JsonWriter& JsonWriter::begin_array() {
  separate();
  out_ += '[';
  has_element_.push_back(false);
  return *this;
}

JsonWriter& JsonWriter::close(char bracket) {
  const bool any = has_element_.back();
  has_element_.pop_back();
  if (layout_ == Layout::kIndented && any) newline();
  out_ += bracket;
  if (layout_ == Layout::kIndented && has_element_.empty()) out_ += '\n';
  return *this;
}

JsonWriter& JsonWriter::end_object() { return close('}'); }

JsonWriter& JsonWriter::end_array() { return close(']'); }

JsonWriter& JsonWriter::key(std::string_view k) {
  separate();
  out_ += escape(k);
  out_ += ": ";
  after_key_ = true;
  return *this;
}

JsonWriter& JsonWriter::value(double v) {
  separate();
  if (!std::isfinite(v)) {
    out_ += "null";
    return *this;
  }
  std::array<char, 32> buf{};
  if (numbers_ == Numbers::kShortest) {
    const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);  // 32 bytes hold any shortest double
    out_.append(buf.data(), r.ptr);
  } else {
    (void)std::snprintf(buf.data(), buf.size(), "%.10g", v);  // at most 17 characters
    out_ += buf.data();
  }
  return *this;
}

JsonWriter& JsonWriter::value(const std::optional<double>& v) { return v ? value(*v) : null(); }

JsonWriter& JsonWriter::value(std::uint64_t v) {
  separate();
  out_ += std::to_string(v);
  return *this;
}

JsonWriter& JsonWriter::value(std::int64_t v) {
  separate();
  out_ += std::to_string(v);
  return *this;
}

JsonWriter& JsonWriter::value(int v) { return value(static_cast<std::int64_t>(v)); }

JsonWriter& JsonWriter::value(bool v) {
  separate();
  out_ += v ? "true" : "false";
  return *this;
}

JsonWriter& JsonWriter::value(std::string_view v) {
  separate();
  out_ += escape(v);
  return *this;
}

JsonWriter& JsonWriter::null() {
  separate();
  out_ += "null";
  return *this;
}

JsonWriter& JsonWriter::raw(std::string_view json) {
  separate();
  out_ += json;
  return *this;
}

}  // namespace latctl::config
