// The suite runner and its reports.
#include "latctl/sim/suite.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>

#include "latctl/sim/report.hpp"

namespace latctl::sim {

namespace {

// Fixed decimals; decimals < 0: shortest form (%g).
std::string fmt(double v, int decimals = 3) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  if (decimals < 0) {
    std::snprintf(buf, sizeof buf, "%g", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  }
  return buf;
}

std::string fmt(const std::optional<double>& v, int decimals = 3) { return v ? fmt(*v, decimals) : "-"; }

std::string sequence_text(const std::vector<core::Mode>& seq) {
  std::string s;
  for (core::Mode m : seq) s += (s.empty() ? "" : " > ") + std::string(core::to_string(m));
  return s;
}

// A scenario's [targets] value on the summary: the measured number, or empty when undefined for the run.
std::optional<double> metric_value(const Summary& s, const std::string& name) {
  if (name == "max_abs_lateral_error_m") return s.max_abs_lateral_error_m;
  if (name == "rms_lateral_error_m") return s.rms_lateral_error_m;
  if (name == "steady_state_lateral_error_m") return s.steady_state_lateral_error_m;
  if (name == "settle_time_s") return s.settle_time_s;
  if (name == "overshoot_m") return s.overshoot_m;
  if (name == "max_abs_heading_error_rad") return s.max_abs_heading_error_rad;
  if (name == "max_lateral_accel_mps2") return s.max_lateral_accel_mps2;
  if (name == "max_lateral_jerk_mps3") return s.max_lateral_jerk_mps3;
  if (name == "max_swa_rate_deg_s") return s.max_swa_rate_deg_s;
  if (name == "limit_violations") return static_cast<double>(s.limit_violations);
  return std::nullopt;
}

}  // namespace

const RunResult* SuiteResult::find(const std::string& scenario, ControllerKind k) const noexcept {
  for (const RunResult& r : runs) {
    if (r.scenario == scenario && r.controller == k) return &r;
  }
  return nullptr;
}

SuiteResult run_suite(const SimSetup& setup, const SuiteOptions& options) {
  const auto wall0 = std::chrono::steady_clock::now();
  SuiteResult out;
  const std::vector<std::string> names = options.scenarios.empty() ? plant::list_scenarios() : options.scenarios;
  for (const std::string& n : names) out.scenarios.push_back(plant::load_scenario_file(plant::resolve_scenario(n)));
  const std::size_t nc = options.controllers.size();
  const std::size_t total = out.scenarios.size() * nc;
  out.runs.resize(total);

  // Longest runs first, so that two workers finish together.
  std::vector<std::size_t> order(total);
  for (std::size_t i = 0; i < total; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return out.scenarios[a / nc].duration_s > out.scenarios[b / nc].duration_s;
  });
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto worker = [&] {
    for (;;) {
      const std::size_t slot = next.fetch_add(1);
      if (slot >= total) return;
      const std::size_t i = order[slot];
      try {
        RunResult r = run_scenario(setup, out.scenarios[i / nc], options.controllers[i % nc], options.seed);
        if (!options.keep_traces) r.trace = {};
        out.runs[i] = std::move(r);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next.store(total);
      }
    }
  };
  const unsigned jobs = std::max(1U, std::min<unsigned>(options.jobs, static_cast<unsigned>(total)));
  std::vector<std::thread> threads;
  for (unsigned j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

bool is_fault_scenario(const std::string& name) {
  return name == "lane_loss_left" || name == "lane_loss_both" || name == "driver_override" || name == "eps_fault";
}

std::vector<core::Mode> expected_mode_sequence(const std::string& scenario) {
  using core::Mode;
  // docs/sim.md, "Fault scenarios", gives the reasoning for each from the supervisor rules.
  if (scenario == "lane_loss_left") return {Mode::kStandby, Mode::kActive};
  if (scenario == "lane_loss_both" || scenario == "driver_override") {
    return {Mode::kStandby, Mode::kActive, Mode::kRampOut, Mode::kStandby, Mode::kActive};
  }
  if (scenario == "eps_fault") return {Mode::kStandby, Mode::kActive, Mode::kFault};
  return {};
}

std::vector<core::Mode> without_leading_off(std::vector<core::Mode> seq) {
  while (!seq.empty() && seq.front() == core::Mode::kOff) seq.erase(seq.begin());
  return seq;
}

std::vector<TargetCheck> evaluate_targets(const SuiteResult& suite, ControllerKind k) {
  std::vector<TargetCheck> checks;
  const std::string cname = to_string(k);
  for (const plant::Scenario& sc : suite.scenarios) {
    const RunResult* r = suite.find(sc.name, k);
    if (r == nullptr) continue;
    const Summary& s = r->summary;
    // The scenario file's own bounds.
    for (const auto& [name, bound] : sc.targets) {
      const std::optional<double> v = metric_value(s, name);
      TargetCheck c{sc.name, cname, name + " <= " + fmt(bound, -1), fmt(v), v && *v <= bound + 1e-12};
      if (!v) c.measured = name == "settle_time_s" ? "not settled" : "undefined";
      checks.push_back(c);
    }
    // ISO 11270 bounds on every non-stress scenario (the files name them for most; required of all).
    if (!sc.stress) {
      for (const auto& [name, bound] : {std::pair<std::string, double>{"max_lateral_accel_mps2", 3.0},
                                        std::pair<std::string, double>{"max_lateral_jerk_mps3", 5.0}}) {
        if (sc.targets.count(name)) continue;
        const double v = *metric_value(s, name);
        checks.push_back({sc.name, cname, name + " <= " + fmt(bound, -1), fmt(v), v <= bound});
      }
    }
    if (!sc.targets.count("limit_violations")) {
      checks.push_back(
          {sc.name, cname, "limit_violations <= 0", std::to_string(s.limit_violations), s.limit_violations == 0});
    }
    if (is_fault_scenario(sc.name)) {
      const std::vector<core::Mode> want = expected_mode_sequence(sc.name);
      const std::vector<core::Mode> got = without_leading_off(mode_sequence(s));
      checks.push_back({sc.name, cname, "modes " + sequence_text(want), sequence_text(got), got == want});
      checks.push_back({sc.name, cname, "command_jumps <= 0", std::to_string(s.command_jumps), s.command_jumps == 0});
    } else if (std::fabs(sc.initial.lateral_offset_m) <= sc.settle_band_m) {
      // Tracking scenarios (the offsets excluded: there max |e| is the start offset for every controller).
      double best = std::numeric_limits<double>::infinity();
      std::string best_name;
      for (const RunResult& b : suite.runs) {
        if (b.scenario != sc.name || b.controller == k) continue;
        if (b.summary.max_abs_lateral_error_m < best) {
          best = b.summary.max_abs_lateral_error_m;
          best_name = to_string(b.controller);
        }
      }
      if (std::isfinite(best)) {
        const double ratio = s.max_abs_lateral_error_m / best;
        checks.push_back({sc.name, cname, "max \\|e\\| <= 0.5 x best baseline (" + best_name + " " + fmt(best) + " m)",
                          fmt(s.max_abs_lateral_error_m) + " m (" + fmt(ratio, 2) + "x)", ratio <= 0.5});
      }
    }
  }
  return checks;
}

std::string suite_json(const SuiteResult& suite, const std::vector<TargetCheck>& targets, const SimSetup& setup) {
  config::JsonWriter w = summary_writer();
  w.begin_object();
  w.key("vehicle").value(setup.vehicle_name);
  w.key("vehicle_file").value(setup.vehicle_path);
  w.key("wall_time_s").value(suite.wall_time_s);
  w.key("results").begin_array();
  for (const RunResult& r : suite.runs) {
    w.begin_object();
    w.key("scenario").value(r.scenario);
    w.key("controller").value(to_string(r.controller));
    w.key("seed").value(r.seed);
    w.key("stress").value(r.stress);
    w.key("fault_scenario").value(is_fault_scenario(r.scenario));
    w.key("metrics");
    write_metrics(w, r.summary);
    w.key("wall_time_s").value(r.stats.wall_time_s);
    w.end_object();
  }
  w.end_array();
  w.key("targets").begin_array();
  for (const TargetCheck& t : targets) {
    w.begin_object();
    w.key("scenario").value(t.scenario);
    w.key("controller").value(t.controller);
    w.key("target").value(t.target);
    w.key("measured").value(t.measured);
    w.key("met").value(t.met);
    w.end_object();
  }
  w.end_array();
  w.end_object();
  return w.str();
}

std::string comparison_markdown(const SuiteResult& suite) {
  std::string md =
      "| scenario | controller | max \\|e\\| m | rms e m | steady \\|e\\| m | settle s | overshoot m | max \\|e_psi\\| "
      "rad | max a_y m/s^2 | max jerk m/s^3 | max swa rate deg/s | limit viol. | modes |\n"
      "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (const RunResult& r : suite.runs) {
    const Summary& s = r.summary;
    const std::string settle = s.settle_time_s ? fmt(*s.settle_time_s, 2) : "not settled";
    md += "| " + r.scenario + " | " + to_string(r.controller) + " | " + fmt(s.max_abs_lateral_error_m) + " | " +
          fmt(s.rms_lateral_error_m) + " | " + fmt(s.steady_state_lateral_error_m) + " | " + settle + " | " +
          fmt(s.overshoot_m) + " | " + fmt(s.max_abs_heading_error_rad, 4) + " | " + fmt(s.max_lateral_accel_mps2, 2) +
          " | " + fmt(s.max_lateral_jerk_mps3, 2) + " | " + fmt(s.max_swa_rate_deg_s, 1) + " | " +
          std::to_string(s.limit_violations) + " | " + sequence_text(without_leading_off(mode_sequence(s))) + " |\n";
  }
  return md;
}

std::string targets_markdown(const std::vector<TargetCheck>& targets) {
  std::string md = "| scenario | controller | target | measured | |\n|---|---|---|---|---|\n";
  for (const TargetCheck& t : targets) {
    md += "| " + t.scenario + " | " + t.controller + " | " + t.target + " | " + t.measured + " | " +
          (t.met ? "met" : "**missed**") + " |\n";
  }
  return md;
}

}  // namespace latctl::sim
