// `latctl replay-diff`: identical runs give no difference (exit 0); the same corpus through a configuration that
// differs in one parameter (the inner angle loop's gain) gives the first differing frame and cycle, the number of
// differing frames, the mode-differing cycles and the largest angle difference that a line-by-line comparison
// written here finds (the angle and mode decoded by hand from the bytes); exit 1 by default and beyond the
// tolerance, 0 within it; a trace missing on one side or failing on one side is a regression; input errors exit 2.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "fleet_corpus.hpp"
#include "latctl/app/fw_report.hpp"

using namespace latctl::fleettest;  // NOLINT(google-build-using-namespace): the corpus helpers
using nlohmann::json;

namespace {

std::vector<std::string> lines_of(const fs::path& p) {
  std::vector<std::string> out;
  std::ifstream in(p);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// "(sec.usec) iface ID#HEX" -> id and bytes, by hand.
struct Raw {
  unsigned id = 0;
  std::vector<unsigned> bytes;
  std::string stamp;
};
Raw parse(const std::string& line) {
  Raw r;
  const auto sp1 = line.find(' ');
  const auto sp2 = line.find(' ', sp1 + 1);
  const auto hash = line.find('#');
  r.stamp = line.substr(1, sp1 - 2);
  r.id = static_cast<unsigned>(std::stoul(line.substr(sp2 + 1, hash - sp2 - 1), nullptr, 16));
  for (std::size_t i = hash + 1; i + 1 < line.size() + 1 && i + 2 <= line.size(); i += 2) {
    r.bytes.push_back(static_cast<unsigned>(std::stoul(line.substr(i, 2), nullptr, 16)));
  }
  return r;
}
// STEER_ANGLE_CMD: 16|16@1- x 0.1 deg. MODE: 0|4. STEER_REQUEST: bit 12. FAULT_BITS: 12|16.
double angle_deg(const Raw& r) { return static_cast<std::int16_t>(r.bytes[2] | (r.bytes[3] << 8)) * 0.1; }
unsigned mode(const Raw& r) { return r.bytes[0] & 0xF; }
bool request(const Raw& r) { return (r.bytes[1] >> 4) & 1; }
unsigned fault_bits(const Raw& r) { return ((r.bytes[1] >> 4) | (r.bytes[2] << 4) | (r.bytes[3] << 12)) & 0xFFFF; }

struct Cli {
  int rc;
  std::string output;
  json j;
};
Cli diff(const fs::path& a, const fs::path& b, const std::string& extra, const fs::path& json_out) {
  const auto r = run_command(latctl_bin() + " replay-diff " + a.string() + " " + b.string() + " " + extra + " --json " +
                             json_out.string());
  Cli c{r.exit_code, r.output, {}};
  if (fs::exists(json_out)) c.j = json::parse(slurp(json_out));
  return c;
}

// The firmware configuration with one parameter changed, the vehicle named by absolute path.
fs::path variant_config(const fs::path& dir, const std::string& controller_line) {
  std::string text = slurp(fw_config());
  const std::string rel = "vehicles/lincoln_mkz.toml";
  text.replace(text.find(rel), rel.size(), latctl::test::vehicle_config("lincoln_mkz").string());
  const fs::path p = dir / "variant.toml";
  spit(p, text + "\n[controller]\n" + controller_line + "\n");
  return p;
}

}  // namespace

TEST(FleetDiff, IdenticalRunsDoNotDiffer) {
  const Corpus c = make_corpus("diff_same");
  int rc = 0;
  run_fleet(c, c.dir / "a", "--jobs 2", &rc);
  run_fleet(c, c.dir / "b", "--jobs 1 --shard 0/1", &rc);
  const Cli r = diff(c.dir / "a", c.dir / "b", "", c.dir / "d.json");
  EXPECT_EQ(r.rc, 0) << r.output;
  EXPECT_EQ(r.j["traces"], 8);
  EXPECT_EQ(r.j["differing"], 0);
  EXPECT_EQ(r.j["regressions"], 0);
  EXPECT_TRUE(r.j["per_trace"].empty());
  fs::remove_all(c.dir);
}

TEST(FleetDiff, AChangedParameterShowsWhereAndHowMuchTheOutputMoved) {
  const Corpus c = make_corpus("diff_param");
  int rc = 0;
  run_fleet(c, c.dir / "base", "", &rc);
  // The same corpus through a configuration with another inner-loop gain (default 0.1).
  std::string m = slurp(c.manifest);
  const std::string cfg = fs::relative(fw_config(), c.dir).string();
  const fs::path variant = variant_config(c.dir, "angle_loop_kp = 0.3");
  for (auto pos = m.find(cfg); pos != std::string::npos; pos = m.find(cfg, pos + 1)) {
    m.replace(pos, cfg.size(), variant.string());
  }
  spit(c.dir / "variant.csv", m);
  const auto run = run_command(latctl_bin() + " replay --manifest " + (c.dir / "variant.csv").string() + " --out-dir " +
                               (c.dir / "new").string());
  ASSERT_EQ(run.exit_code, 1) << run.output;  // the two failing traces fail on both sides
  const Cli r = diff(c.dir / "base", c.dir / "new", "", c.dir / "d.json");
  EXPECT_EQ(r.rc, 1) << r.output;
  double largest = 0.0;
  bool modes_or_requests_differ = false;
  bool other_bits_differ = false;
  unsigned limit_active = 0;
  for (unsigned b = 0; b < 16; ++b) {
    if (std::string(latctl::app::fault_bit_name(b)) == "limit_active") limit_active = 1u << b;
  }
  ASSERT_NE(limit_active, 0u);
  std::size_t checked = 0;
  for (const json& t : r.j["per_trace"]) {
    const std::string id = t["id"];
    const auto a = lines_of(c.dir / "base" / (id + ".log"));
    const auto b = lines_of(c.dir / "new" / (id + ".log"));
    ASSERT_EQ(a.size(), b.size()) << id;
    std::size_t first = a.size(), differing = 0, cycle = 0, first_cycle = 0, mode_cycles = 0;
    double max_diff = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const Raw x = parse(a[i]), y = parse(b[i]);
      if (i > 0 && x.stamp != parse(a[i - 1]).stamp) ++cycle;
      if (a[i] == b[i]) continue;
      ++differing;
      if (first == a.size()) {
        first = i;
        first_cycle = cycle;
      }
      if (x.id == 0x200) {
        max_diff = std::max(max_diff, std::fabs(angle_deg(x) - angle_deg(y)));
        modes_or_requests_differ |= request(x) != request(y);
      }
      if (x.id == 0x210) {
        if (mode(x) != mode(y)) ++mode_cycles;
        other_bits_differ |= ((fault_bits(x) ^ fault_bits(y)) & ~limit_active) != 0;
      }
    }
    modes_or_requests_differ |= mode_cycles > 0;
    EXPECT_EQ(t["state"], "differs") << id;
    EXPECT_EQ(t["differing_frames"], differing) << id;
    EXPECT_EQ(t["first_difference_frame"], first) << id;
    EXPECT_EQ(t["first_difference_cycle"], first_cycle) << id;
    EXPECT_EQ(t["mode_differing_cycles"], mode_cycles) << id;
    EXPECT_NEAR(t["max_angle_diff_deg"].get<double>(), max_diff, 1e-6) << id;
    largest = std::max(largest, max_diff);
    ++checked;
  }
  // Every trace that replays engages and steers, so every one of them moves; the two that fail do so alike.
  EXPECT_EQ(checked, c.good.size());
  EXPECT_EQ(r.j["differing"], c.good.size());
  ASSERT_GT(largest, 0.05);
  // A tolerance below the largest difference: still a regression.
  char below[32];
  std::snprintf(below, sizeof below, "%.3f", largest - 0.05);
  EXPECT_EQ(diff(c.dir / "base", c.dir / "new", std::string("--angle-tolerance-deg ") + below, c.dir / "d2.json").rc,
            1);
  // A tolerance above it: a regression only where a mode, the request or another fault bit moved.
  const Cli wide = diff(c.dir / "base", c.dir / "new", "--angle-tolerance-deg 1000", c.dir / "d3.json");
  EXPECT_EQ(wide.rc, (modes_or_requests_differ || other_bits_differ) ? 1 : 0) << wide.output;
  EXPECT_EQ(wide.j["differing"], c.good.size());
  fs::remove_all(c.dir);
}

TEST(FleetDiff, ATraceMissingOrFailingOnOneSideIsARegression) {
  const Corpus c = make_corpus("diff_presence");
  int rc = 0;
  run_fleet(c, c.dir / "base", "", &rc);
  fs::copy(c.dir / "base", c.dir / "new");
  fs::remove(c.dir / "new" / "drive_120.summary.json");
  fs::remove(c.dir / "new" / "drive_120.log");
  // drive_300 fails in the new run.
  spit(c.dir / "new" / "drive_300.summary.json",
       "{\"id\": \"drive_300\", \"status\": \"failed\", \"error\": \"boom\"}\n");
  fs::remove(c.dir / "new" / "drive_300.log");
  const Cli r = diff(c.dir / "base", c.dir / "new", "--angle-tolerance-deg 1000", c.dir / "d.json");
  EXPECT_EQ(r.rc, 1) << r.output;
  EXPECT_EQ(r.j["regressions"], 2);
  ASSERT_EQ(r.j["per_trace"].size(), 2u);
  EXPECT_EQ(r.j["per_trace"][0]["id"], "drive_120");
  EXPECT_EQ(r.j["per_trace"][0]["state"], "only_in_base");
  EXPECT_EQ(r.j["per_trace"][1]["id"], "drive_300");
  EXPECT_EQ(r.j["per_trace"][1]["state"], "status_changed");
  EXPECT_NE(r.j["per_trace"][1]["detail"].get<std::string>().find("new failed: boom"), std::string::npos);
  // Errors: a folder that is not a run, a bad tolerance, a log missing beside an "ok" summary.
  EXPECT_EQ(diff(c.dir / "absent", c.dir / "new", "", c.dir / "e1.json").rc, 2);
  const Cli neg = diff(c.dir / "base", c.dir / "new", "--angle-tolerance-deg -1", c.dir / "e2.json");
  EXPECT_EQ(neg.rc, 2);
  EXPECT_NE(neg.output.find("--angle-tolerance-deg"), std::string::npos) << neg.output;
  fs::remove(c.dir / "new" / "drive_450.log");
  const Cli lost = diff(c.dir / "base", c.dir / "new", "", c.dir / "e3.json");
  EXPECT_EQ(lost.rc, 2);
  EXPECT_NE(lost.output.find("drive_450.log: missing"), std::string::npos) << lost.output;
  fs::remove_all(c.dir);
}
