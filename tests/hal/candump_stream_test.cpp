// The reader's two input paths (mapped regular file, chunked stream for pipes / FIFOs / stdin) must see the same
// lines: the RAV4 log through a FIFO in odd-sized writes (so lines straddle every read), overlong lines across
// chunk ends, files without a final newline, CRLF, and the zero-copy LogView against LogRecord. Also the
// buffered writer: nothing lost without flush(), oversized padding.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "latctl/hal/candump.hpp"
#include "support/test_paths.hpp"

namespace cd = latctl::hal::candump;
namespace fs = std::filesystem;

namespace {

fs::path temp_path(const std::string& name) {
  return fs::temp_directory_path() / ("latctl_hal_stream_" + std::to_string(::getpid()) + "_" + name);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_file(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// Writes `text` into fd in pieces of 1, 7, 4093, 65537, ... bytes, then closes it.
void feed(int fd, const std::string& text) {
  static constexpr std::size_t kSizes[] = {1, 7, 4093, 65537, 13, 262147, 333};
  std::size_t pos = 0;
  for (std::size_t k = 0; pos < text.size(); ++k) {
    const std::size_t n = std::min(kSizes[k % std::size(kSizes)], text.size() - pos);
    const ::ssize_t w = ::write(fd, text.data() + pos, n);
    if (w <= 0) break;
    pos += static_cast<std::size_t>(w);
  }
  ::close(fd);
}

struct Line {
  latctl::hal::CanFrame frame;
  std::string name;
  std::size_t line;
  bool operator==(const Line& o) const {
    return frame.timestamp_ns == o.frame.timestamp_ns && frame.id == o.frame.id && frame.len == o.frame.len &&
           frame.data == o.frame.data && frame.extended == o.frame.extended && name == o.name && line == o.line;
  }
};

struct ReadAll {
  std::vector<Line> lines;
  cd::ReaderStats stats;
};

ReadAll read_views(const fs::path& p) {
  ReadAll r;
  cd::LogReader reader(p, cd::BadLinePolicy::kSkipAndCount);
  cd::LogView v;
  while (reader.next(v)) r.lines.push_back({v.frame, std::string(v.interface_name), v.line});
  r.stats = reader.stats();
  return r;
}

ReadAll read_records(const fs::path& p) {
  ReadAll r;
  cd::LogReader reader(p, cd::BadLinePolicy::kSkipAndCount);
  cd::LogRecord v;
  while (reader.next(v)) r.lines.push_back({v.frame, v.interface_name, v.line});
  r.stats = reader.stats();
  return r;
}

// The same text through a FIFO: the reader cannot map it and streams.
ReadAll read_through_fifo(const std::string& text, const std::string& tag) {
  const fs::path fifo = temp_path(tag + ".fifo");
  fs::remove(fifo);
  EXPECT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::thread writer([&] {
    const int fd = ::open(fifo.c_str(), O_WRONLY);
    if (fd >= 0) feed(fd, text);
  });
  ReadAll r = read_views(fifo);
  writer.join();
  fs::remove(fifo);
  return r;
}

void expect_same_stats(const cd::ReaderStats& a, const cd::ReaderStats& b) {
  EXPECT_EQ(a.lines, b.lines);
  EXPECT_EQ(a.frames, b.frames);
  EXPECT_EQ(a.blank_lines, b.blank_lines);
  EXPECT_EQ(a.bad_lines, b.bad_lines);
  EXPECT_EQ(a.dropcount_lines, b.dropcount_lines);
}

}  // namespace

TEST(CandumpStream, Rav4ThroughAFifoEqualsTheMappedFile) {
  const auto dir = latctl::test::can_data_dir();
  if (!dir) GTEST_SKIP() << latctl::test::can_data_missing_message();
  const fs::path log = *dir / "comma2k19_rav4" / "toyota_rav4_comma2k19.log";
  const ReadAll mapped = read_views(log);
  const ReadAll records = read_records(log);
  const ReadAll streamed = read_through_fifo(slurp(log), "rav4");
  ASSERT_EQ(mapped.lines.size(), 49404U);  // SOURCES.md
  EXPECT_TRUE(mapped.lines == records.lines);
  EXPECT_TRUE(mapped.lines == streamed.lines);
  expect_same_stats(mapped.stats, streamed.stats);
  EXPECT_EQ(mapped.lines.front().line, 1U);
  EXPECT_EQ(mapped.lines.back().line, 49404U);
  EXPECT_EQ(mapped.lines.front().frame.timestamp_ns, 1533226487584930000LL);  // "(1533226487.584930) can0 260#..."
  EXPECT_EQ(mapped.lines.front().name, "can0");
}

TEST(CandumpStream, OverlongLinesAcrossChunkEndsAreCutAndCountedOnBothPaths) {
  // Line 1 longer than several read chunks, line 2 a blank, line 3 just over the limit, line 4 a good frame
  // without a final newline, in CRLF.
  std::string text = "(1.000000) can0 123#" + std::string(700000, 'A') + "\n";
  text += "   \n";
  text += std::string(cd::kMaxLineLength + 1, 'B') + "\n";
  text += "(2.000001) vcan7 7FF#0102\r";
  const fs::path file = temp_path("long.log");
  write_file(file, text);
  const ReadAll mapped = read_views(file);
  const ReadAll streamed = read_through_fifo(text, "long");
  fs::remove(file);
  for (const ReadAll* r : {&mapped, &streamed}) {
    ASSERT_EQ(r->lines.size(), 1U);
    EXPECT_EQ(r->lines[0].line, 4U);
    EXPECT_EQ(r->lines[0].name, "vcan7");
    EXPECT_EQ(r->lines[0].frame.id, 0x7FFU);
    EXPECT_EQ(r->lines[0].frame.timestamp_ns, 2'000'001'000LL);
    EXPECT_EQ(r->lines[0].frame.len, 2U);
    EXPECT_EQ(r->stats.lines, 4U);
    EXPECT_EQ(r->stats.blank_lines, 1U);
    EXPECT_EQ(r->stats.bad_lines, 2U);
    EXPECT_NE(r->stats.first_bad_line.find(":1: line too long"), std::string::npos) << r->stats.first_bad_line;
  }
}

TEST(CandumpStream, BadLineThrowsWithTheSameLineNumberWhenStreamed) {
  std::string text;
  for (int i = 0; i < 20000; ++i) text += "(1.000000) can0 123#1122\n";  // 25 bytes a line: crosses chunk ends
  text += "(1.000000) can0 123#11X2\n";
  const fs::path fifo = temp_path("bad.fifo");
  fs::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::thread writer([&] {
    const int fd = ::open(fifo.c_str(), O_WRONLY);
    if (fd >= 0) feed(fd, text);
  });
  std::string message;
  std::size_t frames = 0;
  try {
    cd::LogReader reader(fifo);
    cd::LogView v;
    while (reader.next(v)) ++frames;
  } catch (const cd::CandumpError& e) {
    message = e.what();
  }
  writer.join();
  fs::remove(fifo);
  EXPECT_EQ(frames, 20000U);
  EXPECT_NE(message.find(":20001: data has a non-hex digit (column 23): '(1.000000) can0 123#11X2'"), std::string::npos)
      << message;
}

TEST(CandumpStream, StandardInputIsStreamed) {
  const std::string text = "(1.000000) can0 123#11\n\n(1.000002) can1 00000456#\n";
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const int saved = ::dup(STDIN_FILENO);
  ASSERT_GE(saved, 0);
  ASSERT_EQ(::dup2(fds[0], STDIN_FILENO), STDIN_FILENO);
  ::close(fds[0]);
  std::thread writer([&] { feed(fds[1], text); });
  ReadAll r;
  {
    cd::LogReader reader("-");
    EXPECT_EQ(reader.file_name(), "<stdin>");
    cd::LogView v;
    while (reader.next(v)) r.lines.push_back({v.frame, std::string(v.interface_name), v.line});
    r.stats = reader.stats();
  }
  writer.join();
  ::dup2(saved, STDIN_FILENO);
  ::close(saved);
  ASSERT_EQ(r.lines.size(), 2U);
  EXPECT_EQ(r.lines[0].name, "can0");
  EXPECT_EQ(r.lines[1].name, "can1");
  EXPECT_EQ(r.lines[1].line, 3U);
  EXPECT_TRUE(r.lines[1].frame.extended);
  EXPECT_EQ(r.lines[1].frame.id, 0x456U);
  EXPECT_EQ(r.stats.blank_lines, 1U);
}

TEST(CandumpStream, EmptyFileAndFileWithoutNewline) {
  const fs::path empty = temp_path("empty.log");
  write_file(empty, "");
  EXPECT_TRUE(read_views(empty).lines.empty());
  EXPECT_EQ(read_views(empty).stats.lines, 0U);
  const fs::path one = temp_path("one.log");
  write_file(one, "(1.000000) can0 123#11");
  const ReadAll r = read_views(one);
  ASSERT_EQ(r.lines.size(), 1U);
  EXPECT_EQ(r.lines[0].frame.data[0], 0x11U);
  fs::remove(empty);
  fs::remove(one);
}

TEST(CandumpWriterBuffer, EverythingReachesTheFileWithoutFlushAndPaddingBeyondTheBufferWorks) {
  const fs::path p = temp_path("w.log");
  latctl::hal::CanFrame f;
  f.id = 0x123;
  f.len = 1;
  f.data[0] = 0xAB;
  f.timestamp_ns = 1'000'000'000;
  {
    cd::LogWriter w(p);
    for (int i = 0; i < 10000; ++i) w.write(f, "can0");  // ~330 kB: several buffer drains
    w.write_dropcount("can0", 2, 5);                     // must come after the buffered lines
  }
  const std::string text = slurp(p);
  const std::string line = "(0000000001.000000) can0 123#AB\n";
  EXPECT_EQ(text.size(), 10000 * line.size() +
                             std::string("DROPCOUNT: dropped 2 CAN frames on 'can0' socket (total drops 5)\n").size());
  EXPECT_EQ(text.substr(0, line.size()), line);
  EXPECT_EQ(text.substr(9999 * line.size(), line.size()), line);
  EXPECT_EQ(text.substr(10000 * line.size(), 10), "DROPCOUNT:");
  {
    cd::FormatOptions o;
    o.interface_width = 100000;
    cd::LogWriter w(p, o);
    w.write(f, "can0");
    w.flush();
  }
  const std::string padded = slurp(p);
  // The name is right-aligned to 100000 columns: 100000 - 4 spaces replace nothing of the normal line.
  EXPECT_EQ(padded.size(), line.size() + 100000 - 4);
  EXPECT_EQ(padded.substr(0, 21), "(0000000001.000000)  ");
  EXPECT_EQ(padded.substr(padded.size() - 14), "  can0 123#AB\n");
  fs::remove(p);
}
