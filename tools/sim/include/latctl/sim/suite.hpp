// The scenario suite: every scenario x controller on the same plant, sensors, bus and limiter, in parallel worker
// threads; suite.json, the markdown comparison table, and the suite's targets for lqr (docs/sim.md, "Targets")
// judged against the measured numbers (reported, never asserted).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "latctl/plant/scenario.hpp"
#include "latctl/sim/sim_run.hpp"

namespace latctl::sim {

struct SuiteOptions {
  std::vector<std::string> scenarios;  // names or files; empty: every shipped scenario
  std::vector<ControllerKind> controllers = all_controllers();
  unsigned jobs = 2;                  // worker threads
  std::optional<std::uint64_t> seed;  // empty: each scenario's own seed
  bool keep_traces = true;            // false: drop the traces after summarising (saves memory)
};

struct SuiteResult {
  std::vector<plant::Scenario> scenarios;
  std::vector<RunResult> runs;  // scenario-major, controllers in SuiteOptions order
  double wall_time_s = 0.0;

  [[nodiscard]] const RunResult* find(const std::string& scenario, ControllerKind k) const noexcept;
};

// Throws (ConfigError for a bad scenario file, runtime_error from a run) after all workers stopped.
[[nodiscard]] SuiteResult run_suite(const SimSetup& setup, const SuiteOptions& options);

// Scenarios whose purpose is a supervisor reaction, not tracking.
[[nodiscard]] bool is_fault_scenario(const std::string& name);

// The supervisor mode sequence a fault scenario must produce (docs/sim.md derives each from the supervisor's rules
// in docs/controller.md); empty for other scenarios. A leading OFF (before the first cycle saw the switch) is not part
// of it: compare with leading OFFs removed.
[[nodiscard]] std::vector<core::Mode> expected_mode_sequence(const std::string& scenario);
[[nodiscard]] std::vector<core::Mode> without_leading_off(std::vector<core::Mode> seq);

struct TargetCheck {
  std::string scenario;  // "*" for a target over several scenarios
  std::string controller;
  std::string target;    // e.g. "settle_time_s <= 4"
  std::string measured;  // the value, formatted
  bool met = false;
};

// The targets for `controller` (lqr): the scenario files' [targets], the ISO bounds on every non-stress
// scenario, limit_violations = 0 everywhere, max |e| <= 0.5 x the best baseline on each tracking scenario, and the
// fault scenarios' mode sequences and jump-free commands.
[[nodiscard]] std::vector<TargetCheck> evaluate_targets(const SuiteResult& suite, ControllerKind controller);

[[nodiscard]] std::string suite_json(const SuiteResult& suite, const std::vector<TargetCheck>& targets,
                                     const SimSetup& setup);
[[nodiscard]] std::string comparison_markdown(const SuiteResult& suite);
[[nodiscard]] std::string targets_markdown(const std::vector<TargetCheck>& targets);

}  // namespace latctl::sim
