// `latctl sim`: one closed-loop run (trace.csv, summary.json, optional plots), the whole scenario suite
// (suite.json, a run directory per scenario x controller, the comparison table and the suite's targets), or the
// robustness campaign (campaign.json, campaign.md, plots; docs/sim.md).
// Exit codes: 0 done, 1 an invariant broke (a command outside the limits in some run), 2 bad input.
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "latctl/app/port_file.hpp"
#include "latctl/config/file_checks.hpp"
#include "latctl/config/printable.hpp"
#include "latctl/config/staged_files.hpp"
#include "latctl/config/toml_section.hpp"
#include "latctl/hal/candump.hpp"
#include "latctl/plant/scenario.hpp"
#include "latctl/sim/campaign.hpp"
#include "latctl/sim/report.hpp"
#include "latctl/sim/sim_run.hpp"
#include "latctl/sim/suite.hpp"

#ifndef LATCTL_DEFAULT_VEHICLE
#error "LATCTL_DEFAULT_VEHICLE must name the default vehicle file"
#endif
#ifndef LATCTL_PYTHON
#error "LATCTL_PYTHON must name the Debian python"
#endif
#ifndef LATCTL_SCRIPTS_DIR
#error "LATCTL_SCRIPTS_DIR must name the source tree's scripts/"
#endif

namespace latctl::cli {

namespace {

namespace fs = std::filesystem;

struct SimOptions {
  std::string vehicle;
  std::string scenario;
  std::string controller = "lqr";
  std::string seed;  // parsed by parse_seed: CLI11 would wrap "-1" to 2^64 - 1
  std::string out;
  std::string can_log;  // single run: the bus as a candump -l trace
  bool plot = false;
  bool suite = false;
  bool campaign_given = false;  // --campaign on the command line (with or without N)
  std::size_t campaign = 200;   // cases
  std::string campaign_case;    // one case of the campaign, with its traces
  unsigned jobs = 2;
  std::string scenarios;    // suite subset, comma-separated
  std::string controllers;  // suite subset, comma-separated
  std::string gain_table;   // lqr runs on this `latctl gaingen --table` file instead of solving [lqr]
  std::string port;         // a car port: the firmware and the vehicle side speak that car's matrix
  // Baseline parameters (defaults and the sweep behind them: docs/sim.md).
  sim::BaselineSettings baselines{};
};

// Every file `latctl sim` reads, for the same-file refusal.
std::vector<config::NamedPath> sim_inputs(const SimOptions& o) {
  std::vector<config::NamedPath> in{{"--vehicle", o.vehicle}, {"--gain-table", o.gain_table}, {"--port", o.port}};
  if (!o.scenario.empty()) in.push_back({"--scenario", plant::resolve_scenario(o.scenario)});
  return in;
}

// The names a run, the suite or the campaign writes inside --out (and its run folders).
const std::vector<std::string>& sim_output_names() {
  static const std::vector<std::string> names{"trace.csv",     "summary.json", "suite.json", "comparison.md",
                                              "campaign.json", "campaign.md",  "timing.txt", "campaign.png"};
  return names;
}

sim::SimSetup setup_for(const SimOptions& o) {
  config::refuse_directory("--vehicle", o.vehicle);
  if (plant::is_scenario_path(o.scenario)) config::refuse_directory("--scenario", o.scenario);
  config::refuse_directory("--gain-table", o.gain_table);
  config::refuse_same_files(sim_inputs(o), {{"--can-log", o.can_log}});
  config::refuse_inputs_in_output_dir(sim_inputs(o), {"--out", o.out}, sim_output_names());
  sim::SimSetupOptions so;
  if (!o.gain_table.empty()) so.gain_table = o.gain_table;
  sim::SimSetup setup = sim::load_sim_setup(o.vehicle, so);
  std::fprintf(stderr, "latctl sim: lqr runs on %s\n", setup.table_description.c_str());
  if (!o.port.empty()) {
    for (const std::string& w : sim::attach_car_port(setup, o.port))
      std::fprintf(stderr, "latctl sim: warning: %s\n", w.c_str());
    std::fprintf(stderr, "latctl sim: on the port %s (%s, %s)\n", std::string(setup.port->port_name()).c_str(),
                 setup.port->tx_message.message.name.data(),
                 setup.port->tx == app::PortTxKind::kTorque ? "torque EPS" : "angle EPS");
  }
  sim::ApolloParams apollo = o.baselines.apollo;  // Apollo's own Q, R, schedule and look-ahead; T from [lqr]
  apollo.lqr = setup.baselines.apollo.lqr;
  apollo.enable_look_ahead = apollo.lookahead_station_m > 0.0;
  setup.baselines = o.baselines;
  setup.baselines.apollo = apollo;
  if (!(apollo.lookahead_station_m >= 0.0)) throw config::ConfigError("--apollo-lookahead: must be >= 0");
  if (!(apollo.matrix_r > 0.0)) throw config::ConfigError("--apollo-r: must be > 0");
  if (!(setup.baselines.stanley.gain_k > 0.0)) throw config::ConfigError("--stanley-k: must be > 0");
  if (!(setup.baselines.stanley.soft_speed_mps >= 0.0)) throw config::ConfigError("--stanley-soft-speed: must be >= 0");
  if (!(setup.baselines.stanley.yaw_damping_s >= 0.0)) throw config::ConfigError("--stanley-yaw-damping: must be >= 0");
  if (!(setup.baselines.stanley.steer_damping >= 0.0)) {
    throw config::ConfigError("--stanley-steer-damping: must be >= 0");
  }
  if (!(setup.baselines.pure_pursuit.lookahead_min_m > 0.0)) {
    throw config::ConfigError("--pp-lookahead-min: must be > 0");
  }
  if (!(setup.baselines.pure_pursuit.lookahead_gain_s >= 0.0)) {
    throw config::ConfigError("--pp-lookahead-gain: must be >= 0");
  }
  return setup;
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::vector<std::string> split_list(const std::string& s, const char* option) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) throw config::ConfigError(std::string(option) + ": empty entry in \"" + s + "\"");
    out.push_back(item);
  }
  return out;
}

std::optional<std::uint64_t> parse_seed(const std::string& text) {
  if (text.empty()) return std::nullopt;
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc{} || end != text.data() + text.size()) {
    throw config::ConfigError("--seed " + text + ": expected an unsigned integer (0 .. 2^64-1)");
  }
  return v;
}

void make_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw config::ConfigError("--out " + dir + ": cannot create directory");
}

bool run_script(const std::string& script, const std::string& args) {
  const std::string cmd =
      shell_quote(LATCTL_PYTHON) + " " + shell_quote(std::string(LATCTL_SCRIPTS_DIR) + "/" + script) + " " + args;
  std::fflush(stdout);
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "latctl sim: plotting failed: %s\n", cmd.c_str());
    return false;
  }
  return true;
}

// The run's bus as `candump -l` lines on interface "sim", stamped on the simulated clock (scenario time 0 = 0 s): the
// vehicle's frames and the controller's, what a candump on the car would have recorded. Staged with the run's other
// outputs, so a failed run leaves no trace that looks complete.
void write_can_log(const std::string& path, const std::vector<hal::CanFrame>& frames, config::StagedFiles& staged) {
  try {
    hal::candump::LogWriter w(staged.stage(path, "--can-log"));
    for (const hal::CanFrame& f : frames) w.write(f, "sim");
    w.flush();
  } catch (const hal::candump::CandumpError& e) {
    throw config::ConfigError("--can-log " + path + ": " + e.what());
  }
}

int run_single(const SimOptions& o) {
  if (o.scenario.empty()) throw config::ConfigError("--scenario is required (or --suite)");
  const sim::ControllerKind kind = sim::parse_controller(o.controller);
  const sim::SimSetup setup = setup_for(o);
  const plant::Scenario scenario = plant::load_scenario_file(plant::resolve_scenario(o.scenario));
  make_dir(o.out);
  const sim::RunResult r = sim::run_scenario(setup, scenario, kind, parse_seed(o.seed), !o.can_log.empty());
  config::StagedFiles staged;
  sim::write_run(o.out, r, setup.vehicle_name, staged);
  if (!o.can_log.empty()) write_can_log(o.can_log, r.bus_log, staged);
  staged.commit();
  if (!o.can_log.empty()) std::printf("wrote %s (%zu frames)\n", o.can_log.c_str(), r.bus_log.size());
  const sim::Summary& s = r.summary;
  std::printf(
      "sim %s / %s (seed %llu): max|e| %.3f m, rms %.3f m, settle %s, a_y %.2f m/s^2, jerk %.2f m/s^3, "
      "limit violations %llu, %.0fx real time\n",
      config::printable(r.scenario).c_str(), sim::to_string(kind), static_cast<unsigned long long>(r.seed),
      s.max_abs_lateral_error_m, s.rms_lateral_error_m,
      s.settle_time_s ? (std::to_string(*s.settle_time_s) + " s").c_str() : "not settled", s.max_lateral_accel_mps2,
      s.max_lateral_jerk_mps3, static_cast<unsigned long long>(s.limit_violations),
      r.stats.wall_time_s > 0.0 ? s.duration_s / r.stats.wall_time_s : 0.0);
  std::printf("wrote %s/trace.csv, %s/summary.json\n", o.out.c_str(), o.out.c_str());
  if (o.plot && !run_script("plot_sim.py", "--run " + shell_quote(o.out))) return kExitFailure;
  return s.limit_violations == 0 ? kExitOk : kExitFailure;
}

int run_suite(const SimOptions& o) {
  sim::SuiteOptions so;
  if (!o.scenarios.empty()) so.scenarios = split_list(o.scenarios, "--scenarios");
  if (!o.controllers.empty()) {
    so.controllers.clear();
    for (const std::string& c : split_list(o.controllers, "--controllers"))
      so.controllers.push_back(sim::parse_controller(c));
  }
  if (!o.can_log.empty()) throw config::ConfigError("--can-log: one run only (not with --suite)");
  if (o.jobs == 0) throw config::ConfigError("--jobs: must be >= 1");
  so.jobs = o.jobs;
  so.seed = parse_seed(o.seed);
  const sim::SimSetup setup = setup_for(o);
  make_dir(o.out);
  const sim::SuiteResult suite = sim::run_suite(setup, so);
  std::uint64_t violations = 0;
  double simulated_s = 0.0;
  config::StagedFiles staged;  // every run's files and the suite's, renamed together once all are written
  for (const sim::RunResult& r : suite.runs) {
    sim::write_run(o.out + "/" + r.scenario + "/" + sim::to_string(r.controller), r, setup.vehicle_name, staged);
    violations += r.summary.limit_violations;
    simulated_s += r.summary.duration_s;
  }
  const std::vector<sim::TargetCheck> targets = sim::evaluate_targets(suite, sim::ControllerKind::kLqr);
  staged.stage_text(o.out + "/suite.json", sim::suite_json(suite, targets, setup));
  const std::string table = sim::comparison_markdown(suite);
  const std::string target_table = sim::targets_markdown(targets);
  std::size_t met = 0;
  for (const sim::TargetCheck& t : targets) met += t.met ? 1 : 0;
  staged.stage_text(o.out + "/comparison.md", table + "\n" + target_table);
  staged.commit();
  std::printf(
      "## Suite: %s, %zu scenarios x %zu controllers\n\n%s\n## Targets (lqr, docs/sim.md): %zu of %zu "
      "met\n\n%s\n",
      setup.vehicle_name.c_str(), suite.scenarios.size(), so.controllers.size(), table.c_str(), met, targets.size(),
      target_table.c_str());
  std::printf("suite: %zu runs, %.0f s simulated in %.2f s wall (%u threads, %.0fx real time); wrote %s/suite.json\n",
              suite.runs.size(), simulated_s, suite.wall_time_s, so.jobs,
              suite.wall_time_s > 0.0 ? simulated_s / suite.wall_time_s : 0.0, o.out.c_str());
  if (o.plot && !run_script("plot_suite.py", "--suite " + shell_quote(o.out))) return kExitFailure;
  if (violations != 0) {
    std::fprintf(stderr, "latctl sim: %llu commands outside the limits (invariant broken)\n",
                 static_cast<unsigned long long>(violations));
    return kExitFailure;
  }
  return kExitOk;
}

int run_campaign(const SimOptions& o) {
  if (o.campaign == 0) throw config::ConfigError("--campaign 0: expected at least one case");
  if (o.suite) throw config::ConfigError("--campaign and --suite: choose one");
  sim::CampaignOptions co;
  co.cases = o.campaign;
  if (!o.controllers.empty()) {
    co.controllers.clear();
    for (const std::string& c : split_list(o.controllers, "--controllers")) {
      co.controllers.push_back(sim::parse_controller(c));
    }
  }
  if (o.jobs == 0) throw config::ConfigError("--jobs: must be >= 1");
  co.jobs = o.jobs;
  co.seed = parse_seed(o.seed).value_or(1);
  if (!o.scenarios.empty() || !o.scenario.empty()) {
    throw config::ConfigError("--campaign draws its own roads: --scenario/--scenarios do not apply");
  }
  const sim::SimSetup setup = setup_for(o);
  make_dir(o.out);
  if (!o.campaign_case.empty()) {
    std::size_t index = 0;
    const char* first = o.campaign_case.data();
    const char* last = first + o.campaign_case.size();
    const auto [end, ec] = std::from_chars(first, last, index);
    if (ec != std::errc{} || end != last || index >= co.cases) {
      throw config::ConfigError("--case " + o.campaign_case + ": expected a case index below --campaign " +
                                std::to_string(co.cases));
    }
    const sim::CampaignCase c = sim::draw_campaign(index + 1, co.seed).back();
    std::uint64_t violations = 0;
    for (sim::ControllerKind k : co.controllers) {
      const sim::CampaignCaseRuns runs = sim::run_campaign_case(setup, c, k);
      const std::string dir = o.out + "/case_" + std::to_string(index) + "/" + sim::to_string(k);
      config::StagedFiles staged;
      sim::write_run(dir + "/road", runs.road, setup.vehicle_name, staged);
      sim::write_run(dir + "/straight", runs.straight, setup.vehicle_name, staged);
      staged.commit();
      const sim::CampaignMetrics m = sim::campaign_metrics(runs.road, runs.straight, runs.limits);
      violations += m.limit_violations;
      char steady[32] = "-";
      if (m.steady_offset_m) std::snprintf(steady, sizeof steady, "%.1f mm", *m.steady_offset_m * 1000.0);
      std::printf(
          "case %zu (%s) %s: steady offset %s, peak after 5 s %.3f m, straight command rate %.2f deg/s rms "
          "(rate-limited %.0f %%), steering %.0f %% of the time (%.0f %% of it at the angle limit, %.0f %% "
          "rate-limited), limit violations %llu; wrote %s\n",
          index, c.road.c_str(), sim::to_string(k), steady, m.peak_error_m, m.straight_swa_rate_rms_deg_s,
          100.0 * m.straight_rate_limited_share, 100.0 * m.steering_share, 100.0 * m.angle_limited_share,
          100.0 * m.rate_limited_share, static_cast<unsigned long long>(m.limit_violations), dir.c_str());
      if (o.plot && !run_script("plot_sim.py", "--run " + shell_quote(dir + "/road"))) return kExitFailure;
    }
    return violations == 0 ? kExitOk : kExitFailure;
  }
  // A previous run's files would look like this run's if it fails: they go first.
  for (const char* f : {"/campaign.json", "/campaign.md", "/timing.txt", "/campaign.png"}) {
    std::error_code rm;
    fs::remove(o.out + f, rm);
  }
  const sim::CampaignResult r = sim::run_campaign(setup, co);
  // Staged and renamed together: a failed run never leaves a valid-looking campaign.json.
  config::StagedFiles staged;
  staged.stage_text(o.out + "/campaign.json", sim::campaign_json(r, setup));
  const std::string table = sim::campaign_markdown(r);
  std::string targets = "| target (lqr) | measured | |\n|---|---|---|\n";
  std::size_t met = 0;
  const std::vector<sim::CampaignTarget> t = sim::campaign_targets(r);
  for (const sim::CampaignTarget& x : t) {
    targets += "| " + x.target + " | " + x.measured + " | " + (x.met ? "met" : "**missed**") + " |\n";
    met += x.met ? 1 : 0;
  }
  char timing[200];
  std::snprintf(timing, sizeof timing, "%zu cases x %zu controllers, %.0f s simulated in %.1f s wall (%u threads)",
                r.cases.size(), r.controllers.size(), r.simulated_s, r.wall_time_s, co.jobs);
  staged.stage_text(o.out + "/campaign.md", table + "\n" + targets);
  staged.stage_text(o.out + "/timing.txt", std::string(timing) + "\n");
  staged.commit();
  std::printf(
      "## Campaign: %s, seed %llu\n\n%s\n## Targets (lqr): %zu of %zu met\n\n%s\ncampaign: %s; wrote "
      "%s/campaign.json\n",
      setup.vehicle_name.c_str(), static_cast<unsigned long long>(r.seed), table.c_str(), met, t.size(),
      targets.c_str(), timing, o.out.c_str());
  if (o.plot && !run_script("plot_campaign.py", "--campaign " + shell_quote(o.out))) return kExitFailure;
  std::uint64_t violations = 0;
  for (const sim::CampaignMetrics& m : r.metrics) violations += m.limit_violations;
  if (violations != 0) {
    std::fprintf(stderr, "latctl sim: %llu commands outside the limits (invariant broken)\n",
                 static_cast<unsigned long long>(violations));
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

void add_sim_command(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand("sim", "Closed-loop simulation: one scenario, or the whole suite with --suite");
  auto o = std::make_shared<SimOptions>();
  cmd->add_option("--vehicle", o->vehicle, "Vehicle TOML file")->default_val(std::string(LATCTL_DEFAULT_VEHICLE));
  cmd->add_option("--scenario", o->scenario, "Scenario name (tools/scenarios) or .toml file");
  cmd->add_option("--controller", o->controller, "lqr (the firmware), apollo, stanley or pure_pursuit")
      ->default_val("lqr");
  cmd->add_option("--seed", o->seed, "Noise seed (default: the scenario's)");
  cmd->add_option("--out", o->out, "Output directory")->required();
  cmd->add_option("--can-log", o->can_log,
                  "Also write the run's bus (vehicle and controller frames) as a candump -l trace, e.g. for replay");
  cmd->add_flag("--plot", o->plot, "Also write PNG plots (matplotlib)");
  cmd->add_flag("--suite", o->suite, "Run every scenario x controller; write suite.json and the tables");
  auto* campaign = cmd->add_option("--campaign", o->campaign,
                                   "Robustness campaign of N cases (default 200): perturbed cars, conditions and "
                                   "roads, every controller; writes campaign.json, campaign.md")
                       ->expected(0, 1)
                       ->default_val(o->campaign);
  cmd->add_option("--case", o->campaign_case,
                  "With --campaign: run only this case (index), keeping its traces under DIR/case_I/");
  cmd->add_option("--jobs", o->jobs, "Suite / campaign worker threads")->default_val(2);
  cmd->add_option("--scenarios", o->scenarios, "Suite: only these scenarios (comma-separated)");
  cmd->add_option("--controllers", o->controllers, "Suite: only these controllers (comma-separated)");
  cmd->add_option("--port", o->port,
                  "A car port file (firmware/config/ports/*.toml, transmit angle or torque): the firmware and the "
                  "simulated car speak its matrix; a torque port steers the plant's torque EPS");
  cmd->add_option("--gain-table", o->gain_table,
                  "lqr runs on this binary gain table (latctl gaingen --table) instead of solving [lqr]; refused "
                  "unless made from --vehicle");
  cmd->add_option("--apollo-lookahead", o->baselines.apollo.lookahead_station_m,
                  "Apollo lookahead_station (m; 0: look-ahead off)")
      ->default_val(o->baselines.apollo.lookahead_station_m);
  cmd->add_option("--apollo-r", o->baselines.apollo.matrix_r, "Apollo's R (its default: 1)")
      ->default_val(o->baselines.apollo.matrix_r);
  cmd->add_flag("!--apollo-no-gain-scheduler", o->baselines.apollo.enable_gain_scheduler,
                "Apollo with its constant matrix_q (the scheduler off)");
  cmd->add_option("--stanley-k", o->baselines.stanley.gain_k, "Stanley gain k (1/s)")
      ->default_val(o->baselines.stanley.gain_k);
  cmd->add_option("--stanley-soft-speed", o->baselines.stanley.soft_speed_mps, "Stanley soft-speed constant (m/s)")
      ->default_val(o->baselines.stanley.soft_speed_mps);
  cmd->add_option("--stanley-yaw-damping", o->baselines.stanley.yaw_damping_s, "Stanley yaw-rate damping k_d,yaw (s)")
      ->default_val(o->baselines.stanley.yaw_damping_s);
  cmd->add_option("--stanley-steer-damping", o->baselines.stanley.steer_damping,
                  "Stanley steering-delay damping k_d,steer (-)")
      ->default_val(o->baselines.stanley.steer_damping);
  cmd->add_option("--pp-lookahead-min", o->baselines.pure_pursuit.lookahead_min_m, "Pure pursuit L_min (m)")
      ->default_val(o->baselines.pure_pursuit.lookahead_min_m);
  cmd->add_option("--pp-lookahead-gain", o->baselines.pure_pursuit.lookahead_gain_s,
                  "Pure pursuit look-ahead gain k (s): L_d = max(L_min, k v)")
      ->default_val(o->baselines.pure_pursuit.lookahead_gain_s);
  cmd->callback([o, campaign, &ctx] {
    o->campaign_given = campaign->count() > 0;
    run_guarded(ctx, "sim", [&] {
      if (!o->campaign_given && !o->campaign_case.empty()) throw config::ConfigError("--case: only with --campaign");
      if (o->campaign_given) return run_campaign(*o);
      return o->suite ? run_suite(*o) : run_single(*o);
    });
  });
}

}  // namespace latctl::cli
