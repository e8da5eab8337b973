// The project's one JSON writer (output only: latctl never parses its own JSON with this). Every machine-readable
// report goes through it: the simulator's summary.json and suite.json, the campaign and HIL summaries, the replay
// summary, latctl-fw's exit statistics and the corpus-replay reports. Streaming: values are written in call order,
// so keys stay in the order the caller writes them and reports are byte-stable. Strings are escaped per RFC 8259
// (control characters as \u00XX); non-finite numbers are written as null. Host side: it allocates, so it lives in
// latctl_config (linked by the firmware's host side and every tool), never in the core.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace latctl::config {

class JsonWriter {
 public:
  enum class Layout {
    // One element per line, two spaces per level of nesting, a newline after the outermost value: files people
    // read (summary.json, suite.json).
    kIndented,
    // One line: ", " between elements, no newline at the end: one record per line (replay summaries, latctl-fw's
    // statistics, the corpus reports).
    kOneLine,
  };
  enum class Numbers {
    // The shortest text that reads back as the same double (std::to_chars): exact.
    kShortest,
    // printf's %.10g: ten significant digits, for metrics a person compares.
    kTenDigits,
  };

  JsonWriter(Layout layout, Numbers numbers) : layout_(layout), numbers_(numbers) {}

  JsonWriter& begin_object();
  JsonWriter& end_object();
  JsonWriter& begin_array();
  JsonWriter& end_array();
  JsonWriter& key(std::string_view k);
  JsonWriter& value(double v);
  JsonWriter& value(const std::optional<double>& v);  // nullopt -> null
  JsonWriter& value(std::uint64_t v);
  JsonWriter& value(std::int64_t v);
  JsonWriter& value(int v);
  JsonWriter& value(bool v);
  JsonWriter& value(std::string_view v);
  JsonWriter& value(const char* v) { return value(std::string_view(v)); }
  JsonWriter& null();
  // An already-encoded JSON value, written as it is (another writer's one-line output, for a report that embeds
  // one).
  JsonWriter& raw(std::string_view json);

  [[nodiscard]] const std::string& str() const noexcept { return out_; }

  // `s` as a JSON string literal, quotes included.
  [[nodiscard]] static std::string escape(std::string_view s);

 private:
  void separate();
  void newline();
  JsonWriter& close(char bracket);

  Layout layout_;
  Numbers numbers_;
  std::string out_;
  // Per open container: whether it already holds an element.
  std::vector<bool> has_element_;
  bool after_key_ = false;
};

}  // namespace latctl::config
