// `latctl replay-report`: byte-identical whatever the sharding and the order of the folders; totals against the
// counts the hand-made corpus was built with (frames, bad checksums, traces, failures) and against sums formed
// here from the per-trace summaries; the TX guard's interventions summed where a summary carries them and null
// where none does; and the input errors (a folder without summaries, a broken summary, a trace in two folders).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <string>
#include <vector>

#include "fleet_corpus.hpp"

using namespace latctl::fleettest;  // NOLINT(google-build-using-namespace): the corpus helpers
using nlohmann::json;

namespace {

struct ReportOut {
  int rc = -1;
  std::string output;
  std::string json;
  std::string markdown;
};

ReportOut report(const std::vector<fs::path>& dirs, const fs::path& out) {
  std::string cmd = latctl_bin() + " replay-report";
  for (const auto& d : dirs) cmd.append(" ").append(d.string());
  cmd += " --json " + out.string() + ".json --markdown " + out.string() + ".md";
  const auto r = run_command(cmd);
  return {r.exit_code, r.output, slurp(out.string() + ".json"), slurp(out.string() + ".md")};
}

// Frames of a hand trace of `ticks` ticks: 2 per tick and 5 more on every 5th.
std::uint64_t frames_of(int ticks) { return static_cast<std::uint64_t>(ticks * 2 + (ticks + 4) / 5 * 5); }

}  // namespace

TEST(FleetReport, ByteIdenticalForEveryShardingAndFolderOrder) {
  const Corpus c = make_corpus("report_shards");
  int rc = 0;
  run_fleet(c, c.dir / "all", "--jobs 2", &rc);
  const ReportOut ref = report({c.dir / "all"}, c.dir / "ref");
  ASSERT_EQ(ref.rc, 0) << ref.output;
  ASSERT_FALSE(ref.json.empty());
  for (const int k : {2, 3, 5, 8}) {
    std::vector<fs::path> dirs;
    for (int i = 0; i < k; ++i) {
      std::string folder = "k";
      folder.append(std::to_string(k));
      dirs.push_back(c.dir / folder / std::to_string(i));
      std::string shard = "--shard ";
      shard.append(std::to_string(i)).append("/").append(std::to_string(k));
      run_fleet(c, dirs.back(), shard, &rc);
    }
    const ReportOut fwd = report(dirs, c.dir / ("fwd" + std::to_string(k)));
    EXPECT_EQ(fwd.rc, 0) << fwd.output;
    EXPECT_EQ(fwd.json, ref.json) << k << " shards";
    EXPECT_EQ(fwd.markdown, ref.markdown) << k << " shards";
    // Checked against the manifest: the same report with every shard; an error naming the traces without one.
    const auto checked = run_command(
        latctl_bin() + " replay-report " +
            [&] {
              std::string all;
              for (const auto& d : dirs) all.append(d.string()).append(" ");
              return all;
            }() +
            "--manifest " + c.manifest.string(),
        false);
    EXPECT_EQ(checked.exit_code, 0);
    EXPECT_EQ(checked.output, ref.markdown);
    const auto lost =
        run_command(latctl_bin() + " replay-report " + dirs.front().string() + " --manifest " + c.manifest.string());
    EXPECT_EQ(lost.exit_code, 2) << lost.output;
    EXPECT_NE(lost.output.find("corpus.csv: " + std::to_string(8 - (8 + k - 1) / k) + " traces have no summary"),
              std::string::npos)
        << lost.output;
    std::reverse(dirs.begin(), dirs.end());
    std::rotate(dirs.begin(), dirs.begin() + 1, dirs.end());
    const ReportOut rev = report(dirs, c.dir / ("rev" + std::to_string(k)));
    EXPECT_EQ(rev.json, ref.json) << k << " shards, folders reordered";
    EXPECT_EQ(rev.markdown, ref.markdown) << k << " shards, folders reordered";
  }
  fs::remove_all(c.dir);
}

TEST(FleetReport, TotalsAreTheCorpusCounts) {
  const Corpus c = make_corpus("report_totals");
  int rc = 0;
  run_fleet(c, c.dir / "all", "", &rc);
  const ReportOut r = report({c.dir / "all"}, c.dir / "rep");
  ASSERT_EQ(r.rc, 0) << r.output;
  const json j = json::parse(r.json);
  const json& t = j["totals"];
  EXPECT_EQ(t["traces"], 8);
  EXPECT_EQ(t["ok"], 6);
  EXPECT_EQ(t["failed"], 2);
  // Frames as make_corpus wrote them: four clean traces, bad_crc (+ one corrupted VEHICLE_DYNAMICS on every tick
  // k % 7 == 3 of 250), override (+ one EPS_STATUS with driver torque on each tick > 150 of 250).
  const std::uint64_t corrupted = (249 - 3) / 7 + 1;
  const std::uint64_t torque_frames = 250 - 151;
  const std::uint64_t frames = frames_of(120) + frames_of(300) + frames_of(450) + frames_of(200) +
                               (frames_of(250) + corrupted) + (frames_of(250) + torque_frames);
  EXPECT_EQ(t["frames_in"], frames);
  EXPECT_EQ(t["rejected_by_class"]["bad_checksum"], corrupted);
  // One cycle per 10 ms tick from the first frame's stamp until a tick has taken the last frame: the ticks of each
  // trace, and one more for override, whose last frame is stamped 2 us after its last tick.
  EXPECT_EQ(t["cycles"], 120 + 300 + 450 + 200 + 250 + (250 + 1));
  EXPECT_NEAR(t["trace_duration_s"].get<double>(), (119 + 299 + 449 + 199 + 249 + 249) * 0.01 + 2e-6, 1e-9);
  // Sums formed here from the per-trace summaries.
  std::uint64_t rejected = 0, accepted = 0, transitions = 0;
  double active = 0.0;
  for (const auto& id : c.good) {
    const json s = json::parse(slurp(c.dir / "all" / (id + ".summary.json")))["replay"];
    rejected += s["frames_rejected"].get<std::uint64_t>();
    accepted += s["frames_accepted"].get<std::uint64_t>();
    transitions += s["mode_transitions"].get<std::uint64_t>();
    active += s["time_in_mode_s"]["ACTIVE"].get<double>();
  }
  EXPECT_EQ(t["frames_rejected"], rejected);
  EXPECT_EQ(t["frames_accepted"], accepted);
  EXPECT_EQ(t["mode_transitions"], transitions);
  EXPECT_NEAR(t["time_in_mode_s"]["ACTIVE"].get<double>(), active, 1e-9);
  EXPECT_EQ(t["frames_accepted"].get<std::uint64_t>() + t["frames_rejected"].get<std::uint64_t>() +
                t["frames_ignored"].get<std::uint64_t>(),
            frames);
  // Per tag: "clean" is the four drive_* traces, "special" the other four (two of them failed).
  EXPECT_EQ(j["by_tag"]["clean"]["traces"], 4);
  EXPECT_EQ(j["by_tag"]["clean"]["failed"], 0);
  EXPECT_EQ(j["by_tag"]["clean"]["frames_rejected"], 0);
  EXPECT_EQ(j["by_tag"]["special"]["traces"], 4);
  EXPECT_EQ(j["by_tag"]["special"]["failed"], 2);
  EXPECT_EQ(j["by_tag"]["hand"]["traces"], 8);
  // Failures with their reason, per trace in id order.
  ASSERT_EQ(j["failures"].size(), 2u);
  EXPECT_EQ(j["failures"][0]["id"], "malformed");
  EXPECT_EQ(j["failures"][1]["id"], "missing");
  ASSERT_EQ(j["per_trace"].size(), 8u);
  EXPECT_EQ(j["per_trace"][0]["id"], "bad_crc");
  // The TX guard's interventions: the sum over the summaries that report them, null ("n/a") when none does.
  std::uint64_t guard = 0;
  bool any_guard = false;
  for (const auto& id : c.good) {
    const json s = json::parse(slurp(c.dir / "all" / (id + ".summary.json")))["replay"];
    if (s.contains("tx_guard")) {
      any_guard = true;
      guard += s["tx_guard"]["interventions"].get<std::uint64_t>();
    }
  }
  if (any_guard) {
    EXPECT_EQ(t["limit_guard"]["tx_guard_interventions"], guard);
  } else {
    EXPECT_TRUE(t["limit_guard"]["tx_guard_interventions"].is_null());
    EXPECT_NE(r.markdown.find("n/a (no summary reports tx_guard)"), std::string::npos);
  }
  EXPECT_NE(r.markdown.find("8 traces: 6 replayed, 2 failed"), std::string::npos) << r.markdown;
  // Without --json/--markdown: the Markdown on stdout.
  const auto plain = run_command(latctl_bin() + " replay-report " + (c.dir / "all").string(), false);
  EXPECT_EQ(plain.output, r.markdown);
  fs::remove_all(c.dir);
}

TEST(FleetReport, SumsTheTxGuardWhereSummariesCarryIt) {
  const fs::path dir = temp_dir("report_guard");
  const auto summary = [&](const std::string& id, const std::string& guard) {
    spit(dir / (id + ".summary.json"),
         "{\"id\": \"" + id + "\", \"status\": \"ok\", \"replay\": {\"cycles\": 10" + guard + "}}\n");
  };
  summary("a", ", \"tx_guard\": {\"interventions\": 3, \"by_reason\": {\"angle\": 2, \"rate\": 1}}");
  summary("b", "");
  summary("c", ", \"tx_guard\": {\"interventions\": 4, \"by_reason\": {\"rate\": 4}}");
  const ReportOut r = report({dir}, dir / "rep");
  ASSERT_EQ(r.rc, 0) << r.output;
  const json j = json::parse(r.json);
  EXPECT_EQ(j["totals"]["limit_guard"]["tx_guard_interventions"], 7);
  EXPECT_EQ(j["totals"]["limit_guard"]["tx_guard_by_reason"]["angle"], 2);
  EXPECT_EQ(j["totals"]["limit_guard"]["tx_guard_by_reason"]["rate"], 5);
  EXPECT_EQ(j["totals"]["cycles"], 30);
  EXPECT_TRUE(j["per_trace"][1]["tx_guard_interventions"].is_null());
  EXPECT_EQ(j["per_trace"][2]["tx_guard_interventions"], 4);
  fs::remove_all(dir);
}

TEST(FleetReport, RefusesWhatIsNotACorpusRunNamingTheFile) {
  const fs::path dir = temp_dir("report_errors");
  fs::create_directories(dir / "empty");
  fs::create_directories(dir / "a");
  fs::create_directories(dir / "b");
  spit(dir / "a" / "x.summary.json", "{\"id\": \"x\", \"status\": \"failed\", \"error\": \"e\"}\n");
  spit(dir / "b" / "x.summary.json", "{\"id\": \"x\", \"status\": \"failed\", \"error\": \"e\"}\n");
  struct Case {
    std::vector<fs::path> dirs;
    std::string file;
    std::string text;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {{dir / "empty"}, "", "", "empty: holds no *.summary.json"},
      {{dir / "absent"}, "", "", "absent: not a folder"},
      {{dir / "a", dir / "b"}, "", "", "is also in"},
      {{dir / "c"}, "y.summary.json", "{\"id\": \"y\", \"status\": ", "y.summary.json: not valid JSON"},
      {{dir / "d"}, "y.summary.json", "{\"status\": \"ok\"}", "y.summary.json: key \"id\": missing"},
      {{dir / "e"}, "y.summary.json", "{\"id\": \"z\", \"status\": \"ok\"}", "does not match the file name"},
      {{dir / "f"}, "y.summary.json", "{\"id\": \"y\", \"status\": \"maybe\"}", "key \"status\""},
      {{dir / "g"}, "y.summary.json", "{\"id\": \"y\", \"status\": \"ok\"}", "key \"replay\": missing"},
      {{dir / "h"},
       "y.summary.json",
       "{\"id\": \"y\", \"status\": \"ok\", \"replay\": {\"cycles\": -4}}",
       "key \"replay.cycles\": expected a count, got -4"},
      {{dir / "i"},
       "y.summary.json",
       "{\"id\": \"y\", \"status\": \"ok\", \"replay\": {\"trace_duration_s\": \"1\"}}",
       "key \"replay.trace_duration_s\": expected a number"},
  };
  for (const Case& k : cases) {
    if (!k.file.empty()) {
      fs::create_directories(k.dirs[0]);
      spit(k.dirs[0] / k.file, k.text);
    }
    const ReportOut r = report(k.dirs, dir / "out");
    EXPECT_EQ(r.rc, 2) << k.expect;
    EXPECT_NE(r.output.find(k.expect), std::string::npos) << "got: " << r.output << "\nwanted: " << k.expect;
    EXPECT_FALSE(fs::exists(dir / "out.json")) << k.expect;
  }
  fs::remove_all(dir);
}
