// candump log files (can-utils `candump -l` / `-L` form): the allocation-free line parser and formatter, and a
// streaming file reader and writer built on them.
//
// Line forms accepted (can-utils lib.c sprint_canframe/parse_canframe and candump.c, 2020.11 to current):
//   (1533226487.584930) can0 260#08FFFB0000001884        6 fraction digits (9 also accepted: nanoseconds)
//   (0000000012.000001)   vcan10 12345678#DEADBEEF       8-digit 29-bit id, any spacing before/after the name
//   (...) can0 123#R  /  123#R4  /  123#R8_D               remote frame, optional DLC, optional raw DLC 9..F
//   (...) can0 20000004#0004000000000000                   error frame (CAN_ERR_FLAG set in the 8-digit id)
//   (...) can0 123##5112233                                CAN FD: one hex flag nibble (BRS 1, ESI 2, FDF 4)
//   (...) can0 123#1122334455667788_F                      classic 8-byte frame with raw DLC 9..F
//   (...) can0 123#11.22.33                                '.' byte separators (accepted, never written)
//   (...) can0 123#1122 R                                  `-x` direction suffix R (received) / T (sent)
//   DROPCOUNT: dropped 3 CAN frames on 'can0' socket (total drops 7)
// CAN XL lines (`12345#80:00:11223344#...`) are recognised and reported as unsupported: CanFrame has no room
// for XL payloads. Blank lines are skipped. Anything else is a bad line.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

#include "latctl/hal/can_frame.hpp"

namespace latctl::hal::candump {

enum class LineKind : std::uint8_t {
  kFrame,      // a CAN / CAN FD / remote / error frame
  kDropCount,  // a DROPCOUNT line: frames the kernel dropped before candump read them
  kBlank,      // empty or whitespace only
  kCanXl,      // a CAN XL frame line: well-formed, but not representable as CanFrame
};

enum class Direction : std::uint8_t { kUnknown, kReceived, kSent };

// What a line held. String views point into the parsed line (valid while it is).
struct ParsedLine {
  LineKind kind = LineKind::kBlank;
  CanFrame frame{};
  std::string_view interface_name;
  Direction direction = Direction::kUnknown;
  std::uint8_t fraction_digits = 0;  // 6 (microseconds) or 9 (nanoseconds)
  std::uint32_t dropped_frames = 0;  // DROPCOUNT: frames dropped since the previous report
  std::uint32_t total_drops = 0;     // DROPCOUNT: socket total
};

enum class ParseError : std::uint8_t {
  kNone,
  kLineTooLong,
  kBadTimestamp,       // "(sec.frac)" missing, not digits, or seconds overflow
  kBadFractionDigits,  // not 6 or 9 fraction digits
  kMissingInterface,
  kInterfaceTooLong,  // longer than IFNAMSIZ-1 = 15 characters
  kBadInterfaceName,  // control character, '/' or ':' (Linux refuses them in interface names)
  kMissingFrame,
  kMissingHash,  // no '#' between id and data
  kBadIdLength,  // id is not 3 (standard), 8 (extended / error) or 5 (CAN XL) hex digits
  kBadIdDigit,
  kStandardIdTooLarge,  // 3 digits above 0x7FF
  kExtendedIdFlags,     // 8 digits with the RTR/EFF flag bits 30/31 set
  kBadRemote,           // after 'R' only an optional DLC 0..8 (and `_9`..`_F` after 8) may follow
  kBadFdFlags,
  kBadDataDigit,
  kOddDataDigits,
  kTooManyDataBytes,  // > 8 classic / error, > 64 FD
  kBadFdLength,       // FD payload length that no DLC encodes (e.g. 9 bytes)
  kBadRawDlc,         // `_X` suffix not 9..F, or on a frame that is not 8 data bytes
  kErrorFrameForm,    // error frame written as remote or FD
  kBadDirection,      // trailing token other than R / T
  kTrailingText,
  kBadDropCount,
};

struct ParseResult {
  ParseError error = ParseError::kNone;
  std::size_t column = 0;  // 1-based column of the offending character (0 when none)
  [[nodiscard]] bool ok() const noexcept { return error == ParseError::kNone; }
};

// One line, with or without its trailing "\n" / "\r\n". Pure, allocation-free, never throws.
// The dominant `candump -l` form (10.6-digit time, one space, name, one space, 3- or 8-digit data frame) takes a
// fast path; anything else goes to the general parser, so every result (errors and columns included) is the
// general parser's.
[[nodiscard]] ParseResult parse_line(std::string_view line, ParsedLine& out) noexcept;

namespace detail {
// The general parser alone, and the fast path alone (false: not recognised, `out` unspecified). Exposed so tests
// and the fuzz harness can prove parse_line == parse_line_general on any input.
[[nodiscard]] ParseResult parse_line_general(std::string_view line, ParsedLine& out) noexcept;
[[nodiscard]] bool parse_line_fast(std::string_view line, ParsedLine& out) noexcept;
// The fast path on a buffer that starts with a line: the length of that line up to (not including) its '\n', or
// kNotFast. The reader uses it to parse and find the line end in one pass.
inline constexpr std::size_t kNotFast = ~std::size_t{0};
[[nodiscard]] std::size_t parse_fast_prefix(const char* p, std::size_t n, ParsedLine& out) noexcept;
// The same, writing only the frame and the interface name (the rest of a fast line is fixed: kind kFrame, no
// direction, 6 fraction digits), so the reader can parse straight into its caller's record. On kNotFast nothing
// has been written.
[[nodiscard]] std::size_t parse_fast_frame(const char* p, std::size_t n, CanFrame& frame,
                                           std::string_view& name) noexcept;
// The fast path's data step: how many of the 16 characters at q are hex digits before the first that is not (16:
// all), and the bytes of the first pairs (byte k from characters 2k, 2k+1; bytes past the digits are garbage).
// decode_hex16 uses SSE2 where the target has it, else decode_hex16_swar (8 bytes at a time, portable); tests
// and the fuzz harness check the two agree.
[[nodiscard]] std::size_t decode_hex16(const char* q, std::uint64_t& packed) noexcept;
[[nodiscard]] std::size_t decode_hex16_swar(const char* q, std::uint64_t& packed) noexcept;
}  // namespace detail

[[nodiscard]] const char* describe(ParseError error) noexcept;

// Longest line the parser accepts: an FD frame with 64 bytes and a 15-character name is ~170 characters; a CAN XL
// line with 2048 data bytes is ~4140, and must still be recognised (to be counted as unsupported).
inline constexpr std::size_t kMaxLineLength = 4608;
// Longest frame text format_frame writes: 8-digit id, "##F", 64 bytes.
inline constexpr std::size_t kMaxFrameTextLength = 8 + 3 + 128;
// Longest line format_line writes: "(" + 20 digits + "." + 9 + ") " + name + " " + frame + "\n".
inline constexpr std::size_t kMaxFormattedLine = 34 + 15 + 1 + kMaxFrameTextLength + 3;

// The frame token exactly as can-utils' sprint_canframe writes it (upper-case hex, no separators).
// Returns the number of characters written, or 0 when the frame cannot be written (length out of range for
// its kind, id out of range) or `out` is too small.
[[nodiscard]] std::size_t format_frame(const CanFrame& frame, std::span<char> out) noexcept;

struct FormatOptions {
  std::uint8_t fraction_digits = 6;           // 6 = candump -l; 9 = nanoseconds
  std::size_t interface_width = 0;            // right-align the name to this width, as candump pads to its longest name
  Direction direction = Direction::kUnknown;  // kReceived / kSent append " R" / " T" as candump -x does
};

// A whole `candump -l` line including the trailing '\n'. Returns its length, or 0 when the frame cannot be
// written, the timestamp is negative, the interface name is empty, longer than 15 characters or holds white
// space, a control character, '/', ':' or '#', or `out` is too small.
[[nodiscard]] std::size_t format_line(const CanFrame& frame, std::string_view interface_name, std::span<char> out,
                                      const FormatOptions& options = {}) noexcept;

// ---- Files ---------------------------------------------------------------------------------------------------

// A bad line or an I/O problem, naming the file, the 1-based line number and the offending text.
class CandumpError : public std::runtime_error {
 public:
  CandumpError(const std::string& file, std::size_t line, const std::string& what_went_wrong, const std::string& text);
  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  [[nodiscard]] std::size_t line() const noexcept { return line_; }

 private:
  std::string file_;
  std::size_t line_;
};

struct LogRecord {
  CanFrame frame{};
  std::string interface_name;  // at most 15 characters, so it stays in std::string's small buffer
  Direction direction = Direction::kUnknown;
  std::size_t line = 0;  // 1-based line number in the file
};

// The same as LogRecord without a copy of the interface name: the view points into the reader's buffer and is
// valid until the next call to next() or the reader's destruction.
struct LogView {
  CanFrame frame{};
  std::string_view interface_name;
  Direction direction = Direction::kUnknown;
  std::size_t line = 0;
};

enum class BadLinePolicy : std::uint8_t {
  kThrow,         // the first bad line throws CandumpError
  kSkipAndCount,  // bad lines are counted (and the first one remembered), reading goes on
};

struct ReaderStats {
  std::size_t lines = 0;
  std::size_t frames = 0;
  std::size_t blank_lines = 0;
  std::size_t dropcount_lines = 0;
  std::uint64_t dropped_frames = 0;  // sum over DROPCOUNT lines
  std::size_t can_xl_lines = 0;      // well-formed but unsupported; always skipped and counted
  std::size_t bad_lines = 0;
  std::string first_bad_line;  // "FILE:LINE: message: 'text'" for the first bad line, empty if none
};

// Reads a candump log without copying lines: files, pipes and standard input alike are read in large chunks and
// lines are views into the buffer; only a line that crosses a chunk boundary is moved. A path of "-" reads
// standard input.
class LogReader {
 public:
  explicit LogReader(const std::filesystem::path& path, BadLinePolicy policy = BadLinePolicy::kThrow);
  ~LogReader();
  LogReader(const LogReader&) = delete;
  LogReader& operator=(const LogReader&) = delete;
  LogReader(LogReader&&) noexcept;
  LogReader& operator=(LogReader&&) noexcept;

  // The next frame; false at the end of the file. DROPCOUNT, blank and CAN XL lines are counted, not returned.
  // Throws CandumpError on a bad line (kThrow) or a read error.
  bool next(LogRecord& out);
  // The same, zero-copy: out.interface_name is valid until the next call. (Either form: after false, `out`
  // holds nothing meaningful.)
  bool next(LogView& out);

  [[nodiscard]] const ReaderStats& stats() const noexcept;
  [[nodiscard]] const std::string& file_name() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Writes `candump -l` lines. A path of "-" writes standard output. Lines are formatted into an internal buffer
// that goes to the file in large chunks (on flush(), when full, and at destruction).
class LogWriter {
 public:
  explicit LogWriter(const std::filesystem::path& path, FormatOptions options = {});
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  // Throws CandumpError when the frame cannot be written (see format_line) or the write fails.
  void write(const CanFrame& frame, std::string_view interface_name);
  void write_dropcount(std::string_view interface_name, std::uint32_t dropped, std::uint32_t total);
  void flush();  // throws CandumpError on a write error
  [[nodiscard]] std::size_t lines_written() const noexcept { return lines_; }

 private:
  void drain();  // buffered bytes -> file_; throws CandumpError on a write error

  std::string path_;
  std::FILE* file_ = nullptr;
  bool owns_file_ = false;
  FormatOptions options_;
  std::size_t lines_ = 0;
  std::unique_ptr<char[]> buffer_;
  std::size_t used_ = 0;
};

}  // namespace latctl::hal::candump
