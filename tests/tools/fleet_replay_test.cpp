// `latctl replay --manifest`: per-trace outputs equal to the single-trace replay of the same trace, the same bytes
// for any --jobs and any sharding, failures recorded per trace (the others go on, nothing half-written or stale
// left), the inputs CSV against the values the hand-made trace encodes, and the manifest's and --shard's errors
// naming file:line and the bad value.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "fleet_corpus.hpp"
#include "latctl/config/toml_section.hpp"
#include "latctl/fleet/manifest.hpp"
#include "support/test_paths.hpp"

namespace fs = std::filesystem;
namespace fleet = latctl::fleet;
namespace hf = latctl::apptest;
using latctl::test::run_command;

using namespace latctl::fleettest;  // NOLINT(google-build-using-namespace): the corpus helpers

TEST(FleetReplay, EachTraceGetsTheSingleReplaysOutputsAndFailuresAreRecordedPerTrace) {
  const Corpus c = make_corpus("single");
  int rc = 0;
  const std::string out = run_fleet(c, c.dir / "out", "--jobs 2", &rc);
  EXPECT_EQ(rc, 1) << out;  // two traces failed, the others went on
  for (const std::string& id : c.good) {
    const fs::path single = c.dir / ("single_" + id);
    const std::string trace = (c.dir / "traces" / (id + ".log")).string();
    const auto r =
        run_command(latctl_bin() + " replay --config " + fw_config() + " --in " + trace + " --out " + single.string() +
                    ".log --summary " + single.string() + ".json --inputs-csv " + single.string() + ".csv");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(slurp(c.dir / "out" / (id + ".log")), slurp(single.string() + ".log")) << id;
    EXPECT_EQ(slurp(c.dir / "out" / (id + ".inputs.csv")), slurp(single.string() + ".csv")) << id;
    const std::string summary = slurp(c.dir / "out" / (id + ".summary.json"));
    EXPECT_NE(summary.find("\"id\": \"" + id + "\""), std::string::npos) << summary;
    EXPECT_NE(summary.find("\"status\": \"ok\""), std::string::npos) << summary;
    EXPECT_NE(summary.find("\"tags\": [\"hand\", "), std::string::npos) << summary;
    // The single replay's summary, as the "replay" member (its "input" is the same resolved path).
    std::string single_json = slurp(single.string() + ".json");
    single_json.pop_back();  // newline
    EXPECT_NE(summary.find("\"replay\": " + single_json + "}"), std::string::npos) << summary << "\n" << single_json;
  }
  // Failed traces: a summary with the reason naming the file (and line), no log, no CSV.
  const std::string missing = slurp(c.dir / "out" / "missing.summary.json");
  EXPECT_NE(missing.find("\"status\": \"failed\""), std::string::npos) << missing;
  EXPECT_NE(missing.find("traces/missing.log"), std::string::npos) << missing;
  const std::string malformed = slurp(c.dir / "out" / "malformed.summary.json");
  EXPECT_NE(malformed.find("\"status\": \"failed\""), std::string::npos) << malformed;
  EXPECT_NE(malformed.find("malformed.log:" + std::to_string(120 * 2 + 120 / 5 * 5 + 1) + ":"), std::string::npos)
      << malformed;  // 2 frames per tick, 5 more every 5th tick (lines 1..N), then the bad line N + 1
  for (const std::string& id : c.bad) {
    EXPECT_FALSE(fs::exists(c.dir / "out" / (id + ".log"))) << id;
    EXPECT_FALSE(fs::exists(c.dir / "out" / (id + ".inputs.csv"))) << id;
  }
  // Nothing else in the folder: no temporary left behind.
  EXPECT_EQ(files_of(c.dir / "out").size(), c.good.size() * 3 + c.bad.size());
  EXPECT_NE(out.find("8 traces (6 ok, 2 failed)"), std::string::npos) << out;
  fs::remove_all(c.dir);
}

TEST(FleetReplay, SameBytesForAnyJobsAndAnySharding) {
  const Corpus c = make_corpus("shards");
  int rc = 0;
  run_fleet(c, c.dir / "j1", "--jobs 1", &rc);
  EXPECT_EQ(rc, 1);
  const auto reference = files_of(c.dir / "j1");
  ASSERT_EQ(reference.size(), c.good.size() * 3 + c.bad.size());
  for (const std::string jobs : {"2", "5"}) {
    run_fleet(c, c.dir / ("j" + jobs), std::string("--jobs ") + jobs, &rc);
    EXPECT_EQ(files_of(c.dir / ("j" + jobs)), reference) << "--jobs " << jobs;
  }
  for (const int k : {1, 2, 3, 8, 11}) {
    const fs::path dir = c.dir / ("k" + std::to_string(k));
    std::set<std::string> seen;
    for (int i = 0; i < k; ++i) {
      const fs::path shard_dir = dir / std::to_string(i);
      run_fleet(c, shard_dir, "--jobs 2 --shard " + std::to_string(i) + "/" + std::to_string(k), &rc);
      // Shard i of k holds entries i, i+k, ... of the manifest's 8 (three files each, one for a failure).
      std::size_t entries = 0;
      for (int e = i; e < 8; e += k) ++entries;
      std::size_t summaries = 0;
      for (const auto& [name, text] : files_of(shard_dir)) {
        EXPECT_EQ(reference.at(name), text) << name << " in shard " << i << "/" << k;
        EXPECT_TRUE(seen.insert(name).second) << name << " in two shards";
        if (name.size() > 13 && name.substr(name.size() - 13) == ".summary.json") ++summaries;
      }
      EXPECT_EQ(summaries, entries) << "shard " << i << "/" << k;
    }
    EXPECT_EQ(seen.size(), reference.size()) << "k = " << k;
  }
  fs::remove_all(c.dir);
}

TEST(FleetReplay, AFailedRerunLeavesNoStaleOutputAndAnOutputIsNeverItsOwnInput) {
  const Corpus c = make_corpus("stale");
  int rc = 0;
  run_fleet(c, c.dir / "out", "", &rc);
  ASSERT_TRUE(fs::exists(c.dir / "out" / "drive_300.log"));
  // The same trace, now cut in the middle of a line: the earlier run's log and CSV must go.
  const std::string text = slurp(c.dir / "traces" / "drive_300.log");
  spit(c.dir / "traces" / "drive_300.log", text.substr(0, text.size() / 2) + "(17000");
  run_fleet(c, c.dir / "out", "", &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_FALSE(fs::exists(c.dir / "out" / "drive_300.log"));
  EXPECT_FALSE(fs::exists(c.dir / "out" / "drive_300.inputs.csv"));
  EXPECT_NE(slurp(c.dir / "out" / "drive_300.summary.json").find("\"status\": \"failed\""), std::string::npos);
  // A manifest whose trace is in the output folder under its own output's name.
  fs::copy_file(c.dir / "traces" / "drive_120.log", c.dir / "self.log");
  spit(c.dir / "self.csv", "trace,config\nself.log," + fw_config() + "\n");
  const std::string before = slurp(c.dir / "self.log");
  const auto r = run_command(latctl_bin() + " replay --manifest " + (c.dir / "self.csv").string() + " --out-dir " +
                             c.dir.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(slurp(c.dir / "self.log"), before);
  EXPECT_NE(slurp(c.dir / "self.summary.json").find("own output"), std::string::npos);
  fs::remove_all(c.dir);
}

TEST(FleetReplay, InputsCsvHoldsTheValuesTheTraceEncodes) {
  const Corpus c = make_corpus("inputs");
  int rc = 0;
  run_fleet(c, c.dir / "out", "", &rc);
  std::ifstream in(c.dir / "out" / "drive_120.inputs.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line,
            "t_s,speed_mps,yaw_rate_rad_s,swa_rad,swa_rate_rad_s,driver_torque_nm,eps_state,engage_request,"
            "speed_health,yaw_rate_health,eps_health,request_health,left_c0_m,left_c1_rad,left_health,right_c0_m,"
            "right_c1_rad,right_health");
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string x;
    while (std::getline(ss, x, ',')) f.push_back(x);
    ASSERT_EQ(f.size(), 18u) << line;
    rows.push_back(f);
  }
  // One row per cycle: ticks every 10 ms from the first frame (t0 + 3 ms) until the tick that takes the last frame.
  const std::string summary = slurp(c.dir / "out" / "drive_120.summary.json");
  ASSERT_NE(summary.find("\"cycles\": " + std::to_string(rows.size()) + ", "), std::string::npos) << summary;
  EXPECT_EQ(rows.front()[0], "1700000000.003000000");
  EXPECT_EQ(rows[1][0], "1700000000.013000000");
  // The last tick is the one at the last frame's stamp: (120 - 1) * 10 ms + 3 ms.
  EXPECT_EQ(rows.back()[0], "1700000001.193000000");
  // Once every message has arrived: 20 m/s, 0 rad/s, wheel at 0, no torque, EPS ready (1), switch on, all fresh,
  // lines at +1.5 m (left) and -2.1 m (right) in ISO 8855 (the camera's frame has them the other way round).
  const auto& r = rows[20];
  EXPECT_EQ(r[1], "20");
  EXPECT_EQ(r[2], "0");
  EXPECT_EQ(r[3], "0");
  EXPECT_EQ(r[5], "0");
  EXPECT_EQ(r[6], "1");
  EXPECT_EQ(r[7], "1");
  for (int k : {8, 9, 10, 11, 14, 17}) EXPECT_EQ(r[static_cast<std::size_t>(k)], "0") << "column " << k;
  // On the wire at 1/256 m: +1.5 exactly, -2.1 as round(-2.1 * 256) / 256.
  EXPECT_EQ(std::stod(r[12]), 1.5);
  EXPECT_EQ(std::stod(r[15]), std::round(-2.1 * 256.0) / 256.0);
  fs::remove_all(c.dir);
}

TEST(FleetManifest, ErrorsNameFileLineAndValue) {
  const fs::path dir = temp_dir("manifest_errors");
  struct Case {
    std::string text;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {"trace,config\n", ": lists no trace"},
      {"# only a comment\n", ": no header line"},
      {"trace,config,colour\na.log,fw.toml,red\n", ":1: unknown column \"colour\""},
      {"trace,trace,config\n", ":1: column \"trace\" twice"},
      {"id,trace\nx,a.log\n", ":1: the header lacks the required column \"config\""},
      {"trace,config\n\n# c\na.log,fw.toml,extra\n", ":4: 3 fields, the header has 2"},
      {"trace,config\na.log\n", ":2: 1 fields, the header has 2"},
      {"trace,config\n,fw.toml\n", ":2: column \"trace\": empty"},
      {"trace,config\na.log, \n", ":2: column \"config\": empty"},
      {"id,trace,config\nbad id,a.log,fw.toml\n", ":2: column \"id\": \"bad id\" is not a valid id"},
      {"id,trace,config\n.hidden,a.log,fw.toml\n", ":2: column \"id\": \".hidden\" is not a valid id"},
      {"trace,config\ndir/a b.log,fw.toml\n", ":2: column \"id\": \"a b\" is not a valid id"},
      {"trace,config,tags\na.log,fw.toml,x;;y\n", ":2: column \"tags\": \"\" is not a valid tag"},
      {"trace,config,tags\na.log,fw.toml,x;\x01\n", ":2: column \"tags\": \"\\x01\" is not a valid tag"},
      {"trace,config\na.log,fw.toml\nother/a.log,fw.toml\n", ":3: column \"id\": \"a\" already used on line 2"},
  };
  int n = 0;
  for (const Case& k : cases) {
    const fs::path p = dir / ("m" + std::to_string(n++) + ".csv");
    spit(p, k.text);
    try {
      (void)fleet::read_manifest(p.string());
      ADD_FAILURE() << "accepted: " << k.text;
    } catch (const latctl::config::ConfigError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(p.string(), 0), 0u) << what;
      EXPECT_NE(what.find(k.expect), std::string::npos) << "got: " << what << "\nwanted: " << k.expect;
    }
  }
  EXPECT_THROW((void)fleet::read_manifest((dir / "absent.csv").string()), latctl::config::ConfigError);
  EXPECT_THROW((void)fleet::read_manifest(dir.string()), latctl::config::ConfigError);
  // Through the CLI: exit 2 and the message on stderr.
  const auto r = run_command(latctl_bin() + " replay --manifest " + (dir / "m2.csv").string() + " --out-dir " +
                             (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("m2.csv:1: unknown column \"colour\""), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(FleetManifest, ReadsColumnsInAnyOrderAndResolvesPathsAgainstItsFolder) {
  const fs::path dir = temp_dir("manifest_ok");
  spit(dir / "m.csv",
       "  # header follows\n tags , config,trace ,interface\n"
       "a;b , ../fw.toml , sub/x.log , can1\n , /abs/fw.toml, /data/y.log,\n");
  const fleet::Manifest m = fleet::read_manifest((dir / "m.csv").string());
  ASSERT_EQ(m.entries.size(), 2u);
  EXPECT_EQ(m.entries[0].id, "x");
  EXPECT_EQ(m.entries[0].trace, "sub/x.log");
  EXPECT_EQ(m.entries[0].trace_path, (dir / "sub/x.log").string());
  EXPECT_EQ(m.entries[0].config_path, (dir.parent_path() / "fw.toml").string());
  EXPECT_EQ(m.entries[0].interface, "can1");
  EXPECT_EQ(m.entries[0].tags, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(m.entries[0].line, 3u);
  EXPECT_EQ(m.entries[1].id, "y");
  EXPECT_EQ(m.entries[1].trace_path, "/data/y.log");
  EXPECT_TRUE(m.entries[1].tags.empty());
  EXPECT_TRUE(m.entries[1].interface.empty());
  fs::remove_all(dir);
}

TEST(FleetShard, SelectsEveryKthEntryAndRefusesBadText) {
  fleet::Manifest m;
  for (int i = 0; i < 10; ++i) m.entries.push_back({std::to_string(i), "", "", "", "", "", {}, 0});
  const auto ids = [&](const char* text) {
    std::string s;
    for (const auto& e : fleet::select_shard(m, fleet::parse_shard(text))) s += e.id;
    return s;
  };
  EXPECT_EQ(ids("0/1"), "0123456789");
  EXPECT_EQ(ids("0/3"), "0369");
  EXPECT_EQ(ids("1/3"), "147");
  EXPECT_EQ(ids("2/3"), "258");
  EXPECT_EQ(ids("11/12"), "");
  for (const char* bad : {"3/3", "1", "a/2", "0/0", "-1/2", "1/", "/2", "1/2/3", " 1/2", "99999999999999999999/2"}) {
    try {
      (void)fleet::parse_shard(bad);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const latctl::config::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("--shard \"") + bad + "\""), std::string::npos) << e.what();
    }
  }
}
