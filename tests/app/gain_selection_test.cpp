// The gain table a firmware configuration runs with must belong to its vehicle file: the input hash of the table
// (built-in or file) against the hash of the vehicle file, and the table's period against the loop's. Every
// refusal names both hashes, both files and the `latctl gaingen` command that makes a matching table, and there is
// no fallback. Tables are made by the real `latctl gaingen`; the hashes in the expected messages are taken from
// those files' own headers (bytes 16..23), not from the code under test.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "latctl/app/fw_config.hpp"
#include "latctl/builtin_gains/builtin_gains.hpp"
#include "latctl/config/gain_identity.hpp"
#include "latctl/config/toml_section.hpp"
#include "support/scratch.hpp"
#include "support/test_paths.hpp"

namespace app = latctl::app;
namespace fs = std::filesystem;
using latctl::config::ConfigError;

namespace {

fs::path dir() {
  static const fs::path d = latctl::test::process_scratch_dir("latctl_app_gains");
  return d;
}

// A copy of a shipped vehicle file with some keys' values replaced, in this binary's folder.
fs::path vehicle_copy(const std::string& name, const char* shipped,
                      const std::vector<std::pair<std::string, std::string>>& values, const std::string& extra = "") {
  return latctl::test::vehicle_copy(dir() / (name + ".toml"), shipped, values, extra);
}

fs::path firmware_file(const std::string& name, const fs::path& vehicle, const std::string& more_keys = "") {
  const fs::path p = dir() / (name + ".fw.toml");
  std::ofstream(p) << "[firmware]\nvehicle = \"" << vehicle.string() << "\"\n" << more_keys << "\n";
  return p;
}

fs::path gaingen(const fs::path& vehicle, const std::string& table_name) {
  const fs::path table = dir() / table_name;
  const auto r = latctl::test::run_command(latctl::test::program("latctl") + " gaingen --vehicle " + vehicle.string() +
                                           " --table " + table.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return table;
}

// The input hash a table file carries, read from its header by hand: "0x" + 16 hex digits.
std::string hash_of_file(const fs::path& table) {
  const std::string b = latctl::test::read_text(table);
  EXPECT_GE(b.size(), 24u);
  std::uint64_t h = 0;
  for (int i = 7; i >= 0; --i) h = (h << 8) | static_cast<unsigned char>(b[16 + static_cast<std::size_t>(i)]);
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string refusal(const fs::path& firmware) {
  try {
    const app::FwConfig cfg = app::load_fw_config(firmware.string());
    (void)app::select_gain_table(cfg);
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << firmware << " was accepted";
  return "";
}

void expect_mentions(const std::string& msg, const std::vector<std::string>& parts) {
  for (const auto& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' in: " << msg;
}

std::string gaingen_command(const fs::path& vehicle, const fs::path& table) {
  return "latctl gaingen --vehicle " + vehicle.string() + " --table " + table.string();
}

TEST(GainSelection, TheBuiltInTableIsRefusedForAHeavierCarOfTheSameName) {
  // Named lincoln_mkz, but 3500 kg and a steering ratio of 9: the built-in table was solved for 2080 kg and 16.
  const fs::path heavy = vehicle_copy("heavy_mkz", "lincoln_mkz", {{"mass_kg", "3500.0"}, {"steering_ratio", "9.0"}});
  const std::string msg = refusal(firmware_file("heavy", heavy));
  const fs::path heavy_table = gaingen(heavy, "heavy_for_hash.bin");
  const fs::path mkz_table = gaingen(latctl::test::vehicle_config("lincoln_mkz"), "mkz_for_hash.bin");
  const fs::path remake = dir() / "heavy_mkz.gains.bin";
  expect_mentions(msg, {"built-in gain table", "lincoln_mkz.toml", heavy.string(), hash_of_file(mkz_table),
                        hash_of_file(heavy_table), gaingen_command(heavy, remake), "[firmware] gain_table"});
  // The table gaingen makes for it is accepted.
  const app::GainSelection g = app::select_gain_table(
      app::load_fw_config(firmware_file("heavy_ok", heavy, "gain_table = \"" + heavy_table.string() + "\"").string()));
  EXPECT_EQ(g.source, app::GainSource::kFile);
  EXPECT_EQ(latctl::config::hash_text(g.table->identity().input_hash), hash_of_file(heavy_table));
}

TEST(GainSelection, AnotherVehiclesTableIsRefused) {
  const fs::path rajamani_table = gaingen(latctl::test::vehicle_config("rajamani_sedan"), "rajamani.bin");
  const fs::path mkz = latctl::test::vehicle_config("lincoln_mkz");
  const std::string msg =
      refusal(firmware_file("mkz_with_rajamani", mkz, "gain_table = \"" + rajamani_table.string() + "\""));
  const fs::path mkz_table = gaingen(mkz, "mkz_reference.bin");
  expect_mentions(msg, {rajamani_table.string(), mkz.lexically_normal().string(), hash_of_file(rajamani_table),
                        hash_of_file(mkz_table), gaingen_command(mkz.lexically_normal(), rajamani_table)});
}

TEST(GainSelection, TheBuiltInTableIsChosenByItsHashNotByName) {
  // The shipped numbers under another name: the built-in table belongs to them.
  const fs::path renamed = vehicle_copy("renamed", "lincoln_mkz", {{"name", "\"not_an_mkz\""}});
  const app::GainSelection g = app::select_gain_table(app::load_fw_config(firmware_file("renamed", renamed).string()));
  EXPECT_EQ(g.source, app::GainSource::kBuiltin);
  EXPECT_EQ(g.table->identity().input_hash, latctl::builtin_gains::info().input_hash);
}

TEST(GainSelection, AConfiguredTableThatIsMissingOrBadStopsStartUp) {
  // The vehicle is the built-in table's own: a fallback would be possible, and must not happen.
  const fs::path mkz = latctl::test::vehicle_config("lincoln_mkz");
  const fs::path missing = dir() / "none.bin";
  expect_mentions(refusal(firmware_file("missing", mkz, "gain_table = \"" + missing.string() + "\"")),
                  {missing.string(), "cannot open", gaingen_command(mkz.lexically_normal(), missing)});
  const fs::path garbage = dir() / "garbage.bin";
  std::ofstream(garbage) << "this is not a gain table, and longer than any table header";
  expect_mentions(refusal(firmware_file("garbage", mkz, "gain_table = \"" + garbage.string() + "\"")),
                  {garbage.string(), "rejected", "bad magic"});
  // A table cut short, and one with a flipped bit.
  std::string good = latctl::test::read_text(gaingen(mkz, "mkz_good.bin"));
  std::ofstream(dir() / "cut.bin", std::ios::binary) << good.substr(0, good.size() / 2);
  expect_mentions(refusal(firmware_file("cut", mkz, "gain_table = \"" + (dir() / "cut.bin").string() + "\"")),
                  {"cut.bin", "truncated"});
  good[100] = static_cast<char>(good[100] ^ 0x01);
  std::ofstream(dir() / "flipped.bin", std::ios::binary) << good;
  expect_mentions(refusal(firmware_file("flipped", mkz, "gain_table = \"" + (dir() / "flipped.bin").string() + "\"")),
                  {"flipped.bin", "CRC-32"});
  // A FIFO would block a reader for ever: refused at once.
  const fs::path fifo = dir() / "fifo.bin";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expect_mentions(refusal(firmware_file("fifo", mkz, "gain_table = \"" + fifo.string() + "\"")),
                  {"fifo.bin", "not a regular file"});
}

TEST(GainSelection, AnOldFormatTableNamesTheCommandThatRemakesIt) {
  // Version 1 (24-byte header, no period) as the previous format wrote it, valid CRC included: patch a current
  // file's header down to version 1 and drop its period field; the reader refuses it for the version.
  const fs::path mkz = latctl::test::vehicle_config("lincoln_mkz");
  const std::string v2 = latctl::test::read_text(gaingen(mkz, "mkz_v2.bin"));
  std::string v1 = v2.substr(0, 24) + v2.substr(32, v2.size() - 32 - 4);
  v1[8] = 1;
  std::uint32_t crc = 0xFFFFFFFFu;  // zlib's CRC-32, written out here
  for (unsigned char c : v1) {
    crc ^= c;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  crc ^= 0xFFFFFFFFu;
  for (int i = 0; i < 4; ++i) v1.push_back(static_cast<char>((crc >> (8 * i)) & 0xFF));
  const fs::path old = dir() / "old.bin";
  std::ofstream(old, std::ios::binary) << v1;
  expect_mentions(refusal(firmware_file("old", mkz, "gain_table = \"" + old.string() + "\"")),
                  {old.string(), "version 1", "version 2", gaingen_command(mkz.lexically_normal(), old)});
}

TEST(GainSelection, ATableForAnotherPeriodThanTheLoopsIsRefused) {
  // The loop runs at 20 ms, the table (its hash matches: [lqr] is unchanged) was solved for 10 ms.
  const fs::path slow = vehicle_copy("slow_loop", "lincoln_mkz", {}, "\n[controller]\nnominal_period_s = 0.02\n");
  const fs::path table = gaingen(slow, "slow.bin");
  const std::string msg = refusal(firmware_file("slow", slow, "gain_table = \"" + table.string() + "\""));
  expect_mentions(msg, {table.string(), "0.01", "0.02", "nominal_period_s", gaingen_command(slow, table)});
  // The built-in table (same numbers as the shipped file) is refused for the same reason.
  expect_mentions(refusal(firmware_file("slow_builtin", slow)), {"built-in", "0.02", "nominal_period_s"});
}

TEST(GainSelection, TheKeyThatAllowedAFallbackIsGone) {
  const fs::path mkz = latctl::test::vehicle_config("lincoln_mkz");
  for (const char* value : {"false", "true"}) {
    const fs::path f =
        firmware_file(std::string("required_") + value, mkz, std::string("gain_table_required = ") + value);
    try {
      (void)app::load_fw_config(f.string());
      ADD_FAILURE() << "accepted gain_table_required = " << value;
    } catch (const ConfigError& e) {
      expect_mentions(e.what(), {f.string(), "gain_table_required", "no fallback"});
    }
  }
}

}  // namespace
