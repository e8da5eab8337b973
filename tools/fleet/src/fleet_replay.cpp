// Corpus replay: per-trace outputs, worker threads, write-then-rename.
#include "latctl/fleet/fleet_replay.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "latctl/app/fw_config.hpp"
#include "latctl/app/fw_report.hpp"
#include "latctl/app/inputs_csv.hpp"
#include "latctl/app/replay.hpp"
#include "latctl/config/staged_files.hpp"
#include "latctl/config/toml_section.hpp"

namespace latctl::fleet {

namespace fs = std::filesystem;

namespace {

// Opens the trace's summary object with what the manifest says of the trace: id, trace, config, interface, tags.
void write_head(config::JsonWriter& w, const ManifestEntry& e) {
  w.begin_object();
  w.key("id").value(e.id);
  w.key("trace").value(e.trace);
  w.key("config").value(e.config);
  w.key("interface").value(e.interface);
  w.key("tags").begin_array();
  for (const std::string& tag : e.tags) w.value(tag);
  w.end_array();
}

struct TraceOutcome {
  bool ok = false;
  std::string error;
  std::uint64_t frames_in = 0;
  std::uint64_t cycles = 0;
  double duration_s = 0.0;
};

TraceOutcome replay_one(const ManifestEntry& e, const FleetOptions& o) {
  const fs::path dir(o.out_dir);
  const std::string log = (dir / log_name(e.id)).string();
  const std::string csv = (dir / inputs_csv_name(e.id)).string();
  const std::string summary = (dir / summary_name(e.id)).string();
  TraceOutcome out;
  bool output_is_input = false;  // then the "stale output" is the trace itself: keep it
  try {
    std::error_code ec;
    for (const std::string& output : {log, csv, summary}) {
      if (fs::exists(output, ec) && fs::equivalent(e.trace_path, output, ec)) {
        output_is_input = true;
        throw std::runtime_error(e.trace_path + ": is this trace's own output " + output +
                                 " (choose another --out-dir)");
      }
    }
    const app::FwConfig cfg = app::load_fw_config(e.config_path);
    app::ConfiguredCycle cc = app::build_cycle(cfg);
    if (!fs::is_regular_file(e.trace_path, ec)) {
      throw std::runtime_error(e.trace_path + ": not a regular file (missing, a directory or a device)");
    }
    config::StagedFiles staged;  // the log, the inputs and the summary: renamed together, the summary last
    const std::string log_tmp = staged.stage(log, "--out-dir");
    const std::string csv_tmp = staged.stage(csv, "--out-dir");
    std::optional<app::InputsCsvWriter> inputs;
    inputs.emplace(csv_tmp);
    app::ReplayOptions ro;
    ro.in = e.trace_path;
    ro.out = log_tmp;
    ro.interface_filter = e.interface;
    ro.bus_interfaces = app::replay_bus_interfaces(cfg, cc.cycle->port(), e.interface);
    ro.tx_interface = o.tx_interface;
    ro.max_gap_s = o.max_gap_s;
    ro.on_cycle = [&inputs](std::int64_t tick_ns, const app::FwCycle& fw) { inputs->row(tick_ns, fw.inputs()); };
    const app::ReplaySummary s = app::run_replay(*cc.cycle, ro);
    inputs->close();
    if (s.frames_in == 0) throw std::runtime_error(e.trace_path + ": holds no frame");
    config::JsonWriter head = app::report_writer();
    write_head(head, e);
    head.key("status").value("ok");
    head.key("replay");
    app::write_replay_summary(head, s, *cc.cycle);
    head.end_object();
    out.frames_in = s.frames_in;
    out.cycles = cc.cycle->counters().cycles;
    out.duration_s = static_cast<double>(s.last_ns - s.first_ns) * 1e-9;
    staged.stage_text(summary, head.str() + "\n", "--out-dir");
    staged.commit();
    out.ok = true;
    return out;
  } catch (const std::exception& ex) {
    out.error = ex.what();
  }
  // Failed: nothing of this trace may look valid, including what an earlier run left.
  std::error_code ec;
  if (!output_is_input) {
    for (const std::string& f : {log, csv}) fs::remove(f, ec);
  }
  config::JsonWriter failed = app::report_writer();
  write_head(failed, e);
  failed.key("status").value("failed");
  failed.key("error").value(out.error);
  failed.end_object();
  try {
    config::write_file_atomically(summary, failed.str() + "\n");
  } catch (const std::exception& ex) {
    out.error += std::string("; and the failure summary could not be written: ") + ex.what();
  }
  return out;
}

}  // namespace

std::string log_name(const std::string& id) { return id + ".log"; }
std::string inputs_csv_name(const std::string& id) { return id + ".inputs.csv"; }
std::string summary_name(const std::string& id) { return id + ".summary.json"; }

FleetRunStats run_fleet(const Manifest& manifest, const FleetOptions& o) {
  if (o.jobs == 0) throw config::ConfigError("--jobs: must be >= 1");
  if (o.out_dir.empty()) throw config::ConfigError("--out-dir: empty");
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (!fs::is_directory(o.out_dir, ec)) throw config::ConfigError("--out-dir " + o.out_dir + ": cannot create it");
  const std::vector<ManifestEntry> entries = select_shard(manifest, o.shard);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<TraceOutcome> outcomes(entries.size());
  std::atomic<std::size_t> next{0};
  const auto worker = [&] {
    for (std::size_t i = next.fetch_add(1); i < entries.size(); i = next.fetch_add(1)) {
      outcomes[i] = replay_one(entries[i], o);
    }
  };
  const unsigned n = static_cast<unsigned>(std::min<std::size_t>(o.jobs, std::max<std::size_t>(entries.size(), 1)));
  std::vector<std::thread> threads;
  for (unsigned k = 1; k < n; ++k) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  FleetRunStats st;
  st.traces = entries.size();
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const TraceOutcome& r = outcomes[i];
    if (r.ok) {
      ++st.ok;
      st.frames_in += r.frames_in;
      st.cycles += r.cycles;
      st.trace_duration_s += r.duration_s;
    } else {
      ++st.failed;
      st.failures.push_back(entries[i].id + ": " + r.error);
    }
  }
  st.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return st;
}

}  // namespace latctl::fleet
