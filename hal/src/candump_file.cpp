// candump file reader and writer. The reader reads any input (file, pipe, stdin) in large read() chunks and hands
// out lines as views into its buffer (only a line crossing a chunk end is moved), so reading costs no copy and no
// allocation per line; every bad line is reported with file, line number and text. (Not mmap: a mapped file that
// another process truncates raises SIGBUS, a crash on external input; the chunked reads measured as fast.) The writer
// formats into one large buffer and writes it in big chunks.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>

#include "latctl/hal/candump.hpp"

namespace latctl::hal::candump {
namespace {

std::string quote_text(std::string_view text) {
  constexpr std::size_t kShown = 200;  // keep messages readable for absurd lines
  std::string q;
  q.reserve(std::min(text.size(), kShown) + 8);
  for (std::size_t i = 0; i < text.size() && i < kShown; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\r' || c == '\n') continue;
    if (c < 0x20 || c >= 0x7F) {
      constexpr char kHex[] = "0123456789abcdef";
      q += "\\x";
      q += kHex[c >> 4];
      q += kHex[c & 0xF];
    } else {
      q += static_cast<char>(c);
    }
  }
  if (text.size() > kShown) q += "...";
  return q;
}

std::string compose(const std::string& file, std::size_t line, const std::string& what, const std::string& text) {
  // Built with append(): GCC 12 warns falsely (-Wrestrict) on `const char* + std::string&&`.
  std::string m = file;
  if (line > 0) {
    m.append(":");
    m.append(std::to_string(line));
  }
  m.append(": ");
  m.append(what);
  if (!text.empty()) {
    m.append(": '");
    m.append(quote_text(text));
    m.append("'");
  }
  return m;
}

}  // namespace

CandumpError::CandumpError(const std::string& file, std::size_t line, const std::string& what_went_wrong,
                           const std::string& text)
    : std::runtime_error(compose(file, line, what_went_wrong, text)), file_(file), line_(line) {}

struct LogReader::Impl {
  static constexpr std::size_t kChunk = std::size_t{1} << 18;  // read() size
  static constexpr std::size_t kPrefetchAhead = 512;

  std::string name;
  int fd = -1;
  bool owns_fd = false;
  BadLinePolicy policy = BadLinePolicy::kThrow;
  // The read buffer: bytes [begin, end) of `data` are not yet consumed.
  const char* data = nullptr;
  std::unique_ptr<char[]> stream;  // kChunk + kMaxLineLength + 1 bytes
  std::size_t begin = 0;
  std::size_t end = 0;
  bool eof = false;
  std::string long_line;      // an overlong line, cut at kMaxLineLength + 1 (the parser then reports it)
  bool in_long_line = false;  // the rest of the overlong line is still to be skipped
  std::string_view line;
  std::size_t line_number = 0;
  ReaderStats stats;
  ParsedLine parsed;  // reused: a fresh one per call cost a 128-byte clear

  ~Impl() {
    if (owns_fd && fd >= 0) ::close(fd);
  }

  // Keeps the unconsumed tail, moved to the front, and appends one read. False at end of input.
  bool fill() {
    if (eof) return false;
    const std::size_t tail = end - begin;
    if (tail > 0 && begin > 0) std::memmove(stream.get(), stream.get() + begin, tail);
    begin = 0;
    end = tail;
    data = stream.get();
    for (;;) {
      const ::ssize_t n = ::read(fd, stream.get() + end, kChunk);
      if (n > 0) {
        end += static_cast<std::size_t>(n);
        return true;
      }
      if (n == 0) {
        eof = true;
        return false;
      }
      if (errno == EINTR) continue;
      throw CandumpError(name, line_number + 1, std::string("read error: ") + std::strerror(errno), "");
    }
  }

  // Skips the rest of an overlong line, up to and past its '\n'. Only called for the next line, so an overlong line
  // is reported as soon as it passes the limit, even when no newline ever comes (/dev/zero); and an input that
  // goes on for kMaxSkippedLine bytes without a line break is not a log at all, whatever the bad-line policy.
  void discard_to_newline() {
    std::size_t skipped = 0;
    for (;;) {
      const auto* nl = static_cast<const char*>(std::memchr(data + begin, '\n', end - begin));
      if (nl != nullptr) {
        begin = static_cast<std::size_t>(nl - data) + 1;
        in_long_line = false;
        return;
      }
      skipped += end - begin;
      begin = end;
      if (skipped > kMaxSkippedLine) {
        throw CandumpError(name, line_number,
                           "no line break in " + std::to_string(skipped) + " bytes: not a candump log", "");
      }
      if (!fill()) {
        in_long_line = false;
        return;
      }
    }
  }
  static constexpr std::size_t kMaxSkippedLine = std::size_t{16} << 20;

  // Next raw line (without its '\n') into `line`; false at end of input. A line longer than the parser accepts
  // is cut at one byte past the limit (the parser then reports it) and the rest is discarded.
  bool read_line() {
    if (in_long_line) discard_to_newline();
    for (;;) {
      const std::size_t avail = end - begin;
      const char* start = data + begin;
      const auto* nl = avail > 0 ? static_cast<const char*>(std::memchr(start, '\n', avail)) : nullptr;
      if (nl != nullptr) {
        const auto len = static_cast<std::size_t>(nl - start);
        begin += len + 1;
        line = std::string_view(start, len > kMaxLineLength + 1 ? kMaxLineLength + 1 : len);
        return true;
      }
      if (avail > kMaxLineLength) {
        // Overlong: keep the cut text where the next read cannot overwrite it.
        long_line.assign(start, kMaxLineLength + 1);
        line = long_line;
        begin = end;
        in_long_line = true;
        return true;
      }
      if (!fill()) {
        if (begin == end) return false;
        line = std::string_view(data + begin, end - begin);  // last line without a trailing newline
        begin = end;
        return true;
      }
    }
  }

  void bad_line(const ParseResult& r) {
    std::string what = describe(r.error);
    if (r.column > 0) {
      what.append(" (column ");
      what.append(std::to_string(r.column));
      what.append(")");
    }
    ++stats.bad_lines;
    const std::string text(line);
    if (policy == BadLinePolicy::kThrow) throw CandumpError(name, line_number, what, text);
    if (stats.first_bad_line.empty()) stats.first_bad_line = compose(name, line_number, what, text);
  }

  enum class Got : std::uint8_t { kEnd, kFast, kGeneral };

  // The next frame line. kFast: parsed straight into (frame, iface), so no copy of a just-written frame follows
  // (that copy stalled on store forwarding); kGeneral: parsed into `parsed`.
  Got next_frame(CanFrame& frame, std::string_view& iface) {
    // Dominant lines: one pass parses the line and finds its end. A line that runs to the end of the buffer may
    // continue in the next read, so it is taken only at the end of the input; else the general path below.
    if (begin < end && !in_long_line) {
      // The buffer is read once, front to back; the hardware prefetcher stops at each 4 KiB page, and the first
      // touch of each line was a quarter of the parse (measured on a mapping). A few lines ahead hides it.
      if (end - begin > kPrefetchAhead) __builtin_prefetch(data + begin + kPrefetchAhead);
      const std::size_t len = detail::parse_fast_frame(data + begin, end - begin, frame, iface);
      if (len != detail::kNotFast && (begin + len < end || eof)) {
        begin += len + 1;
        if (begin > end) begin = end;  // the last line had no newline
        ++line_number;
        ++stats.lines;
        ++stats.frames;
        return Got::kFast;
      }
    }
    return next_general() ? Got::kGeneral : Got::kEnd;
  }

  bool next_general() {
    while (read_line()) {
      ++line_number;
      ++stats.lines;
      const ParseResult result = parse_line(line, parsed);
      if (!result.ok()) {
        bad_line(result);
        continue;
      }
      switch (parsed.kind) {
        case LineKind::kBlank: ++stats.blank_lines; continue;
        case LineKind::kCanXl: ++stats.can_xl_lines; continue;
        case LineKind::kDropCount:
          ++stats.dropcount_lines;
          stats.dropped_frames += parsed.dropped_frames;
          continue;
        case LineKind::kFrame: break;
      }
      ++stats.frames;
      return true;
    }
    return false;
  }
};

LogReader::LogReader(const std::filesystem::path& path, BadLinePolicy policy) : impl_(std::make_unique<Impl>()) {
  impl_->policy = policy;
  // The one read buffer, taken here so that reading allocates nothing.
  impl_->stream = std::make_unique<char[]>(Impl::kChunk + kMaxLineLength + 1);
  if (path == "-") {
    impl_->name = "<stdin>";
    impl_->fd = STDIN_FILENO;
    return;  // its offset belongs to whoever opened it
  }
  impl_->name = path.string();
  if (std::filesystem::is_directory(path)) throw CandumpError(impl_->name, 0, "is a directory, not a log file", "");
  impl_->fd = ::open(impl_->name.c_str(), O_RDONLY | O_CLOEXEC);
  if (impl_->fd < 0) {
    throw CandumpError(impl_->name, 0, std::string("cannot open: ") + std::strerror(errno), "");
  }
  impl_->owns_fd = true;
}

LogReader::~LogReader() = default;
LogReader::LogReader(LogReader&&) noexcept = default;
LogReader& LogReader::operator=(LogReader&&) noexcept = default;

bool LogReader::next(LogRecord& out) {
  std::string_view name;
  switch (impl_->next_frame(out.frame, name)) {
    case Impl::Got::kEnd: return false;
    case Impl::Got::kFast: out.direction = Direction::kUnknown; break;
    case Impl::Got::kGeneral:
      out.frame = impl_->parsed.frame;
      name = impl_->parsed.interface_name;
      out.direction = impl_->parsed.direction;
      break;
  }
  out.interface_name.assign(name);
  out.line = impl_->line_number;
  return true;
}

bool LogReader::next(LogView& out) {
  switch (impl_->next_frame(out.frame, out.interface_name)) {
    case Impl::Got::kEnd: return false;
    case Impl::Got::kFast: out.direction = Direction::kUnknown; break;
    case Impl::Got::kGeneral:
      out.frame = impl_->parsed.frame;
      out.interface_name = impl_->parsed.interface_name;
      out.direction = impl_->parsed.direction;
      break;
  }
  out.line = impl_->line_number;
  return true;
}

const ReaderStats& LogReader::stats() const noexcept { return impl_->stats; }
const std::string& LogReader::file_name() const noexcept { return impl_->name; }

namespace {
constexpr std::size_t kWriteBuffer = std::size_t{1} << 16;
}  // namespace

LogWriter::LogWriter(const std::filesystem::path& path, FormatOptions options)
    : options_(options), buffer_(std::make_unique<char[]>(kWriteBuffer)) {
  if (path == "-") {
    path_ = "<stdout>";
    file_ = stdout;
    return;
  }
  path_ = path.string();
  file_ = std::fopen(path_.c_str(), "wb");
  if (file_ == nullptr) throw CandumpError(path_, 0, std::string("cannot create: ") + std::strerror(errno), "");
  owns_file_ = true;
}

LogWriter::~LogWriter() {
  // Errors here have no one to report to; callers that care call flush() first.
  if (file_ != nullptr && used_ > 0) (void)std::fwrite(buffer_.get(), 1, used_, file_);
  if (owns_file_ && file_ != nullptr) (void)std::fclose(file_);
}

void LogWriter::drain() {
  if (used_ == 0) return;
  const std::size_t n = used_;
  used_ = 0;
  if (std::fwrite(buffer_.get(), 1, n, file_) != n) {
    throw CandumpError(path_, lines_ + 1, std::string("write error: ") + std::strerror(errno), "");
  }
}

void LogWriter::write(const CanFrame& frame, std::string_view interface_name) {
  // The interface padding is the only unbounded part of a line: a line that would not fit even an empty buffer
  // goes through a temporary of its own size.
  const std::size_t need = kMaxFormattedLine + options_.interface_width;
  if (kWriteBuffer - used_ < need) drain();
  std::size_t n = 0;
  if (need <= kWriteBuffer) {
    n = format_line(frame, interface_name, std::span<char>(buffer_.get() + used_, kWriteBuffer - used_), options_);
    used_ += n;
  } else {
    std::string big(need, '\0');
    n = format_line(frame, interface_name, std::span<char>(big.data(), big.size()), options_);
    if (n > 0 && std::fwrite(big.data(), 1, n, file_) != n) {
      throw CandumpError(path_, lines_ + 1, std::string("write error: ") + std::strerror(errno), "");
    }
  }
  if (n == 0) {
    throw CandumpError(path_, lines_ + 1,
                       "frame cannot be written in candump form (negative time, id or length out of range, "
                       "or bad interface name)",
                       std::string(interface_name));
  }
  ++lines_;
}

void LogWriter::write_dropcount(std::string_view interface_name, std::uint32_t dropped, std::uint32_t total) {
  drain();
  const std::string name(interface_name);
  if (std::fprintf(file_, "DROPCOUNT: dropped %u CAN frame%s on '%s' socket (total drops %u)\n", dropped,
                   dropped > 1 ? "s" : "", name.c_str(), total) < 0) {
    throw CandumpError(path_, lines_ + 1, std::string("write error: ") + std::strerror(errno), "");
  }
  ++lines_;
}

void LogWriter::flush() {
  drain();
  if (std::fflush(file_) != 0) throw CandumpError(path_, 0, std::string("write error: ") + std::strerror(errno), "");
}

}  // namespace latctl::hal::candump
