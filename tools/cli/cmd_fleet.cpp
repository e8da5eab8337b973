// Front ends of the corpus commands: `latctl replay --manifest`, `latctl replay-report`, `latctl replay-diff`
// (tools/fleet, docs/fleet.md).
#include "cmd_fleet.hpp"
#include "commands.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "latctl/config/file_checks.hpp"
#include "latctl/config/staged_files.hpp"
#include "latctl/config/toml_section.hpp"
#include "latctl/fleet/diff.hpp"
#include "latctl/fleet/fleet_replay.hpp"
#include "latctl/fleet/manifest.hpp"
#include "latctl/fleet/report.hpp"

namespace latctl::fleet {

namespace fs = std::filesystem;

void add_fleet_replay_options(CLI::App& replay, FleetCliOptions& o) {
  replay.add_option("--manifest", o.manifest, "corpus manifest (id,trace,config,interface,tags; docs/fleet.md)");
  replay.add_option("--out-dir", o.out_dir, "with --manifest: per-trace ID.log, ID.inputs.csv, ID.summary.json");
  replay.add_option("--jobs", o.jobs, "with --manifest: traces replayed in parallel (threads)")->capture_default_str();
  replay.add_option("--shard", o.shard, "with --manifest: replay entries I, I+K, I+2K, ... (I/K, 0 <= I < K)");
}

int run_fleet_command(const FleetCliOptions& o) {
  if (o.out_dir.empty()) throw config::ConfigError("--manifest needs --out-dir");
  config::refuse_directory("--manifest", o.manifest);
  const Manifest m = read_manifest(o.manifest);
  FleetOptions fo;
  fo.out_dir = o.out_dir;
  fo.jobs = o.jobs;
  if (!o.shard.empty()) fo.shard = parse_shard(o.shard);
  fo.tx_interface = o.tx_interface;
  fo.max_gap_s = o.max_gap_s;
  const FleetRunStats st = run_fleet(m, fo);
  for (const std::string& f : st.failures) std::cerr << "latctl replay: FAILED " << f << "\n";
  const double wall = st.wall_s > 0.0 ? st.wall_s : 1e-9;
  std::fprintf(stderr,
               "latctl replay: shard %zu/%zu: %zu traces (%zu ok, %zu failed), %llu frames, %llu cycles, %.1f s of "
               "driving in %.3f s wall with %u jobs (%.1f traces/s, %.0f frames/s)\n",
               fo.shard.index, fo.shard.count, st.traces, st.ok, st.failed,
               static_cast<unsigned long long>(st.frames_in), static_cast<unsigned long long>(st.cycles),
               st.trace_duration_s, st.wall_s, fo.jobs, static_cast<double>(st.traces) / wall,
               static_cast<double>(st.frames_in) / wall);
  return st.failed == 0 ? cli::kExitOk : cli::kExitFailure;
}

}  // namespace latctl::fleet

namespace latctl::cli {

namespace {

struct ReportCliOptions {
  std::vector<std::string> dirs;
  std::string manifest;
  std::string json;
  std::string markdown;
};

int run_report_command(const ReportCliOptions& o) {
  config::refuse_directory("--manifest", o.manifest);
  const fleet::Report r = fleet::build_report(o.dirs, o.manifest);
  if (!o.json.empty()) config::write_file_atomically(o.json, r.json, false, "--json");
  if (!o.markdown.empty()) config::write_file_atomically(o.markdown, r.markdown, false, "--markdown");
  if (o.json.empty() && o.markdown.empty()) std::cout << r.markdown;
  std::fprintf(stderr, "latctl replay-report: %zu traces from %zu folders, %zu failed\n", r.traces, o.dirs.size(),
               r.failed);
  return kExitOk;
}

struct DiffCliOptions {
  std::string base;
  std::string next;
  std::optional<double> tolerance;
  std::string json;
  std::string markdown;
};

int run_diff_command(const DiffCliOptions& o) {
  fleet::DiffOptions d;
  d.angle_tolerance_deg = o.tolerance;
  const fleet::DiffResult r = fleet::diff_runs(o.base, o.next, d);
  if (!o.json.empty()) config::write_file_atomically(o.json, r.json, false, "--json");
  if (!o.markdown.empty()) config::write_file_atomically(o.markdown, r.markdown, false, "--markdown");
  if (o.json.empty() && o.markdown.empty()) std::cout << r.markdown;
  std::fprintf(stderr, "latctl replay-diff: %zu traces, %zu differ, %zu beyond the tolerance\n", r.traces, r.differing,
               r.regressions);
  return r.regressions == 0 ? kExitOk : kExitFailure;
}

}  // namespace

void add_replay_diff_command(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<DiffCliOptions>();
  auto* cmd = app.add_subcommand("replay-diff",
                                 "per trace, what differs between two corpus replays; exit 1 beyond the tolerance");
  cmd->add_option("base", o->base, "folder of the reference run (latctl replay --manifest --out-dir)")->required();
  cmd->add_option("new", o->next, "folder of the run under test")->required();
  cmd->add_option("--angle-tolerance-deg", o->tolerance,
                  "accept commanded angles that differ by at most this (default: byte-identical output required)");
  cmd->add_option("--json", o->json, "diff as JSON (written to a temporary, then renamed)");
  cmd->add_option("--markdown", o->markdown, "diff as Markdown (default: Markdown on stdout)");
  cmd->callback([&ctx, o] { run_guarded(ctx, "replay-diff", [&] { return run_diff_command(*o); }); });
}

void add_replay_report_command(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<ReportCliOptions>();
  auto* cmd = app.add_subcommand("replay-report", "merge the per-trace summaries of corpus-replay folders");
  cmd->add_option("dirs", o->dirs, "folders written by latctl replay --manifest --out-dir (one per shard)")->required();
  cmd->add_option("--manifest", o->manifest, "require exactly this manifest's traces (none missing, none extra)");
  cmd->add_option("--json", o->json, "report as JSON (written to a temporary, then renamed)");
  cmd->add_option("--markdown", o->markdown, "report as Markdown (default: Markdown on stdout)");
  cmd->callback([&ctx, o] { run_guarded(ctx, "replay-report", [&] { return run_report_command(*o); }); });
}

}  // namespace latctl::cli
