// candump file reader and writer against the real RAV4 recording and against can-utils' own converters
// (asc2log, log2asc): the frame counts come from SOURCES.md, the reference conversions from can-utils binaries.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "latctl/hal/candump.hpp"
#include "support/test_paths.hpp"

namespace cd = latctl::hal::candump;
namespace fs = std::filesystem;

namespace {

fs::path temp_path(const std::string& name) {
  return fs::temp_directory_path() / ("latctl_hal_" + std::to_string(::getpid()) + "_" + name);
}

void write_file(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<cd::LogRecord> read_records(const fs::path& p) {
  std::vector<cd::LogRecord> out;
  cd::LogReader reader(p);
  cd::LogRecord r;
  while (reader.next(r)) out.push_back(r);
  return out;
}

bool have_tool(const std::string& name) {
  return latctl::test::run_command("command -v " + name + " >/dev/null").exit_code == 0;
}

fs::path rav4_dir() { return *latctl::test::can_data_dir() / "comma2k19_rav4"; }

#define REQUIRE_CAN_DATA()                                                                       \
  do {                                                                                           \
    if (!latctl::test::can_data_dir()) GTEST_SKIP() << latctl::test::can_data_missing_message(); \
  } while (0)

}  // namespace

TEST(CandumpReader, Rav4LogMatchesTheCountsInSources) {
  REQUIRE_CAN_DATA();
  cd::LogReader reader(rav4_dir() / "toyota_rav4_comma2k19.log");
  cd::LogRecord r;
  std::map<std::string, std::size_t> per_interface;
  std::map<int, std::size_t> dlc_histogram;
  std::size_t extended = 0, special = 0, out_of_order = 0, id_0x228_not_4_bytes = 0;
  std::int64_t last_ns = 0, first_ns = -1;
  while (reader.next(r)) {
    ++per_interface[r.interface_name];
    ++dlc_histogram[r.frame.len];
    if (r.interface_name == "can0" && r.frame.id == 0x228 && r.frame.len != 4) ++id_0x228_not_4_bytes;
    if (r.frame.extended) ++extended;
    if (r.frame.fd || r.frame.remote || r.frame.error) ++special;
    if (first_ns < 0) first_ns = r.frame.timestamp_ns;
    if (r.frame.timestamp_ns < last_ns) ++out_of_order;
    last_ns = r.frame.timestamp_ns;
  }
  EXPECT_EQ(reader.stats().frames, 49404U);
  EXPECT_EQ(reader.stats().bad_lines, 0U);
  EXPECT_EQ(per_interface.size(), 2U);
  EXPECT_EQ(per_interface["can0"], 26904U);
  EXPECT_EQ(per_interface["can1"], 22500U);
  EXPECT_EQ(dlc_histogram.size(), 5U);
  // SOURCES.md lists these 1,243 frames as "2 bytes", but they are all can0 ID 0x228 (VSC1S29), which
  // _toyota_2017.dbc declares as `BO_ 552 VSC1S29: 4` and which the log writes with 4 bytes: the histogram line
  // in SOURCES.md has a typo. The four other bins match it as written.
  EXPECT_EQ(dlc_histogram[4], 1243U);
  EXPECT_EQ(id_0x228_not_4_bytes, 0U);
  EXPECT_EQ(dlc_histogram[5], 750U);
  EXPECT_EQ(dlc_histogram[6], 5421U);
  EXPECT_EQ(dlc_histogram[7], 300U);
  EXPECT_EQ(dlc_histogram[8], 41690U);
  EXPECT_EQ(extended, 0U);  // "All IDs are 11-bit"
  EXPECT_EQ(special, 0U);   // "No FD, RTR or error frames"
  EXPECT_EQ(out_of_order, 0U);
  EXPECT_EQ(first_ns, 1533226487584930000LL);  // "the first frame is 1533226487.584930"
  // "the first 30.0 s of the segment"
  EXPECT_LT(last_ns - first_ns, 30'000'000'000LL);
  EXPECT_GT(last_ns - first_ns, 29'900'000'000LL);
}

TEST(CandumpReader, AgreesWithCanUtilsAsc2logOnTheFirstFiveSeconds) {
  REQUIRE_CAN_DATA();
  if (!have_tool("asc2log")) GTEST_SKIP() << "asc2log (Debian can-utils) not on PATH";
  const fs::path converted = temp_path("asc2log.log");
  const auto res =
      latctl::test::run_command("asc2log -I '" + (rav4_dir() / "toyota_rav4_comma2k19_first5s.asc").string() +
                                "' -O '" + converted.string() + "'");
  ASSERT_EQ(res.exit_code, 0) << res.output;
  {
    // asc2log takes its epoch from the clock, and when a frame's microseconds round up to a whole second it
    // prints the fraction as 1000000 (seven digits: "(1797199167.1000000)"), which is not a candump line; about
    // one run in twenty hits it. Carry that second over before comparing (a can-utils quirk, not our parser's).
    std::ifstream in(converted);
    std::stringstream text;
    text << in.rdbuf();
    const std::string s = text.str();
    std::ostringstream fixed;
    const std::regex seven(R"(\((\d+)\.1000000\))");
    std::size_t last = 0;
    for (auto it = std::sregex_iterator(s.begin(), s.end(), seven); it != std::sregex_iterator(); ++it) {
      fixed << s.substr(last, static_cast<std::size_t>(it->position()) - last) << '(' << std::stoll((*it)[1].str()) + 1
            << ".000000)";
      last = static_cast<std::size_t>(it->position() + it->length());
    }
    fixed << s.substr(last);
    std::ofstream(converted, std::ios::trunc) << fixed.str();
  }
  const auto from_asc = read_records(converted);
  fs::remove(converted);

  cd::LogReader reader(rav4_dir() / "toyota_rav4_comma2k19.log");
  std::vector<cd::LogRecord> from_log;
  cd::LogRecord r;
  while (from_log.size() < from_asc.size() && reader.next(r)) from_log.push_back(r);

  ASSERT_EQ(from_asc.size(), 8233U);  // SOURCES.md: the first 5 s hold 8,233 frames
  ASSERT_EQ(from_log.size(), from_asc.size());
  // asc2log cannot recover the epoch here (it says so and uses the current time), and marks every frame as
  // received (" R"); ASC keeps microseconds relative to the first frame, so compare times relative to it.
  const std::int64_t t0_asc = from_asc.front().frame.timestamp_ns;
  const std::int64_t t0_log = from_log.front().frame.timestamp_ns;
  for (std::size_t i = 0; i < from_asc.size(); ++i) {
    const auto& a = from_asc[i];
    const auto& b = from_log[i];
    ASSERT_EQ(a.frame.id, b.frame.id) << "frame " << i;
    ASSERT_EQ(a.frame.len, b.frame.len) << "frame " << i;
    ASSERT_EQ(a.frame.data, b.frame.data) << "frame " << i;
    ASSERT_EQ(a.frame.extended, b.frame.extended) << "frame " << i;
    ASSERT_EQ(a.interface_name, b.interface_name) << "frame " << i;  // ASC channel 1/2 -> can0/can1
    ASSERT_EQ(a.frame.timestamp_ns - t0_asc, b.frame.timestamp_ns - t0_log) << "frame " << i;
    EXPECT_EQ(a.direction, cd::Direction::kReceived);
    EXPECT_EQ(b.direction, cd::Direction::kUnknown);
  }
}

TEST(CandumpWriter, RewritesTheRav4LogByteForByte) {
  REQUIRE_CAN_DATA();
  const fs::path original = rav4_dir() / "toyota_rav4_comma2k19.log";
  const fs::path written = temp_path("rewrite.log");
  {
    cd::LogWriter writer(written);
    cd::LogReader reader(original);
    cd::LogRecord r;
    while (reader.next(r)) writer.write(r.frame, r.interface_name);
    writer.flush();
    EXPECT_EQ(writer.lines_written(), 49404U);
  }
  const std::string a = read_file(original);
  const std::string b = read_file(written);
  fs::remove(written);
  EXPECT_EQ(a.size(), b.size());
  EXPECT_TRUE(a == b) << "rewritten log differs from the original";
}

TEST(CandumpWriter, Log2ascOfOurOutputIsTheShippedAscFile) {
  // The shipped .asc was made with `TZ=UTC log2asc -I first5s.log ... can0 can1` from the first 8,233 lines;
  // log2asc of our writer's output of those frames must give the same file.
  REQUIRE_CAN_DATA();
  if (!have_tool("log2asc")) GTEST_SKIP() << "log2asc (Debian can-utils) not on PATH";
  const fs::path ours = temp_path("first5s.log");
  const fs::path asc = temp_path("first5s.asc");
  {
    cd::LogWriter writer(ours);
    cd::LogReader reader(rav4_dir() / "toyota_rav4_comma2k19.log");
    cd::LogRecord r;
    for (int i = 0; i < 8233 && reader.next(r); ++i) writer.write(r.frame, r.interface_name);
  }
  const auto res =
      latctl::test::run_command("TZ=UTC log2asc -I '" + ours.string() + "' -O '" + asc.string() + "' can0 can1");
  ASSERT_EQ(res.exit_code, 0) << res.output;
  const std::string expected = read_file(rav4_dir() / "toyota_rav4_comma2k19_first5s.asc");
  const std::string got = read_file(asc);
  fs::remove(ours);
  fs::remove(asc);
  EXPECT_EQ(got.size(), expected.size());
  EXPECT_TRUE(got == expected) << "log2asc output of our log differs from the shipped ASC file";
}

TEST(CandumpWriter, EveryFrameKindSurvivesLog2ascAndAsc2log) {
  // Remote, extended, FD and error frames through can-utils' ASC converters and back (log2asc -f keeps FD).
  if (!have_tool("log2asc") || !have_tool("asc2log")) GTEST_SKIP() << "log2asc/asc2log not on PATH";
  const fs::path ours = temp_path("kinds.log");
  const fs::path asc = temp_path("kinds.asc");
  const fs::path back = temp_path("kinds_back.log");
  write_file(ours,
             "(1700000000.000100) can0 123#DEADBEEF\n"
             "(1700000000.000200) can0 12345678#0102\n"
             "(1700000000.000300) can0 321#R\n"
             "(1700000000.000400) can0 1ABCDEF0#R\n"
             "(1700000000.000500) can0 7FF#\n"
             "(1700000000.000600) can0 456##1" +
                 std::string(24, 'C') + "\n");
  const auto r1 = latctl::test::run_command("TZ=UTC log2asc -I '" + ours.string() + "' -O '" + asc.string() + "' can0");
  ASSERT_EQ(r1.exit_code, 0) << r1.output;
  const auto r2 = latctl::test::run_command("TZ=UTC asc2log -I '" + asc.string() + "' -O '" + back.string() + "'");
  ASSERT_EQ(r2.exit_code, 0) << r2.output;
  const auto a = read_records(ours);
  const auto b = read_records(back);
  fs::remove(ours);
  fs::remove(asc);
  fs::remove(back);
  ASSERT_EQ(a.size(), 6U);
  ASSERT_EQ(b.size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].frame.id, b[i].frame.id) << i;
    EXPECT_EQ(a[i].frame.extended, b[i].frame.extended) << i;
    EXPECT_EQ(a[i].frame.remote, b[i].frame.remote) << i;
    EXPECT_EQ(a[i].frame.fd, b[i].frame.fd) << i;
    EXPECT_EQ(a[i].frame.len, b[i].frame.len) << i;
    EXPECT_EQ(a[i].frame.data, b[i].frame.data) << i;
    EXPECT_EQ(a[i].frame.timestamp_ns - a[0].frame.timestamp_ns, b[i].frame.timestamp_ns - b[0].frame.timestamp_ns)
        << i;
  }
}

TEST(CandumpReader, BadLineThrowsWithFileLineAndText) {
  const fs::path p = temp_path("bad.log");
  write_file(p, "(1.000000) can0 123#11\n\n(1.000001) can0 123#1G\n(1.000002) can0 123#22\n");
  cd::LogReader reader(p);
  cd::LogRecord r;
  ASSERT_TRUE(reader.next(r));
  EXPECT_EQ(r.line, 1U);
  try {
    reader.next(r);
    ADD_FAILURE() << "bad line was accepted";
  } catch (const cd::CandumpError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(p.string() + ":3:"), std::string::npos) << what;
    EXPECT_NE(what.find("non-hex"), std::string::npos) << what;
    EXPECT_NE(what.find("'(1.000001) can0 123#1G'"), std::string::npos) << what;
    EXPECT_EQ(e.line(), 3U);
  }
  fs::remove(p);
}

TEST(CandumpReader, SkipPolicyCountsBadLinesAndKeepsReading) {
  const fs::path p = temp_path("skip.log");
  write_file(p,
             "garbage\n"
             "(1.000000) can0 123#11\n"
             "DROPCOUNT: dropped 2 CAN frames on 'can0' socket (total drops 2)\n"
             "(1.000001) can0 999#11\n"
             "(1.000002) vcan0 12345#80:00:11223344#AA\n"
             "DROPCOUNT: dropped 1 CAN frame on 'can0' socket (total drops 3)\n"
             "(1.000003) can0 124#22");  // no final newline
  cd::LogReader reader(p, cd::BadLinePolicy::kSkipAndCount);
  std::vector<cd::LogRecord> got;
  cd::LogRecord r;
  while (reader.next(r)) got.push_back(r);
  ASSERT_EQ(got.size(), 2U);
  EXPECT_EQ(got[0].frame.id, 0x123U);
  EXPECT_EQ(got[1].frame.id, 0x124U);
  EXPECT_EQ(got[1].line, 7U);
  const auto& s = reader.stats();
  EXPECT_EQ(s.lines, 7U);
  EXPECT_EQ(s.bad_lines, 2U);
  EXPECT_EQ(s.dropcount_lines, 2U);
  EXPECT_EQ(s.dropped_frames, 3U);
  EXPECT_EQ(s.can_xl_lines, 1U);
  EXPECT_NE(s.first_bad_line.find(":1: "), std::string::npos) << s.first_bad_line;
  EXPECT_NE(s.first_bad_line.find("'garbage'"), std::string::npos) << s.first_bad_line;
  fs::remove(p);
}

TEST(CandumpReader, OverlongAndBinaryLinesAreReportedNotCrashedOn) {
  const fs::path p = temp_path("long.log");
  std::string text = "(1.000000) can0 123#" + std::string(100000, 'A') + "\n";
  text += std::string("(1.000000) can0 123#\x01\xff", 22) + "\n";
  text += "(1.000001) can0 123#11\n";
  write_file(p, text);
  cd::LogReader reader(p, cd::BadLinePolicy::kSkipAndCount);
  cd::LogRecord r;
  ASSERT_TRUE(reader.next(r));
  EXPECT_EQ(r.line, 3U);
  EXPECT_EQ(reader.stats().bad_lines, 2U);
  EXPECT_NE(reader.stats().first_bad_line.find("line too long"), std::string::npos);
  fs::remove(p);
}

// A line is known to be too long as soon as it passes the limit: /dev/zero (no line break, ever) is reported at
// its first line instead of being read for ever; under the skip policy the reader gives up after 16 MiB without a
// line break. Neither a timing nor a timeout: both calls end because the reader stops, or the test would hang.
TEST(CandumpReader, EndlessLineIsReportedAtOnce) {
  {
    cd::LogReader reader("/dev/zero");
    cd::LogRecord r;
    try {
      static_cast<void>(reader.next(r));
      ADD_FAILURE() << "/dev/zero gave a frame";
    } catch (const cd::CandumpError& e) {
      EXPECT_EQ(e.line(), 1U);
      EXPECT_NE(std::string(e.what()).find("/dev/zero:1: line too long"), std::string::npos) << e.what();
    }
  }
  {
    cd::LogReader reader("/dev/zero", cd::BadLinePolicy::kSkipAndCount);
    cd::LogRecord r;
    try {
      static_cast<void>(reader.next(r));
      ADD_FAILURE() << "/dev/zero gave a frame";
    } catch (const cd::CandumpError& e) {
      EXPECT_NE(std::string(e.what()).find("not a candump log"), std::string::npos) << e.what();
    }
    EXPECT_EQ(reader.stats().bad_lines, 1U);
  }
}

TEST(CandumpReader, MissingFileIsAClearError) {
  try {
    cd::LogReader reader("/nonexistent/dir/x.log");
    ADD_FAILURE() << "opened a missing file";
  } catch (const cd::CandumpError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.log: cannot open"), std::string::npos) << e.what();
  }
}
