// The scenario suite's invariants: every scenario x controller on the default vehicle, then
//  - no command outside the speed-dependent limits in any run (the independent audit of metrics.cpp),
//  - lqr settles both offsets (inside the 0.05 m band at the end, with a settle time),
//  - lqr follows the supervisor's mode sequence in the fault scenarios, with no command jump,
// and determinism: the same seed gives a byte-identical trace.csv, another seed a different one. The expected
// mode sequences are written out here from the rules of docs/controller.md (the table "Modes and transitions") and
// the scenario files' events, not taken from a run.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "latctl/plant/scenario.hpp"
#include "latctl/sim/suite.hpp"
#include "support/test_paths.hpp"

namespace latctl::sim {
namespace {

using core::Mode;

const SimSetup& setup() {
  static const SimSetup s = load_sim_setup(test::vehicle_config("lincoln_mkz").string());
  return s;
}

const SuiteResult& suite() {
  static const SuiteResult r = [] {
    SuiteOptions o;
    o.jobs = 2;
    return run_suite(setup(), o);
  }();
  return r;
}

std::string names(const std::vector<Mode>& seq) {
  std::string s;
  for (Mode m : seq) s += std::string(s.empty() ? "" : " ") + core::to_string(m);
  return s;
}

TEST(Suite, RunsEveryShippedScenarioWithEveryController) {
  const std::vector<std::string> shipped = plant::list_scenarios();
  ASSERT_GE(shipped.size(), 11u);
  EXPECT_EQ(suite().runs.size(), shipped.size() * all_controllers().size());
  for (const RunResult& r : suite().runs) {
    const plant::Scenario* sc = nullptr;
    for (const auto& s : suite().scenarios) sc = s.name == r.scenario ? &s : sc;
    ASSERT_NE(sc, nullptr);
    // One row per 10 ms cycle, t = 0 included.
    EXPECT_EQ(r.trace.size(), static_cast<std::size_t>(std::llround(sc->duration_s / 0.01)) + 1) << r.scenario;
    // Every frame the vehicle sent reached the controller and passed its checks; every command reached the EPS.
    EXPECT_EQ(r.stats.ecu_rx.rejected, 0u) << r.scenario << " " << to_string(r.controller);
    EXPECT_EQ(r.stats.ecu_frames.commands, r.stats.cycles) << r.scenario << " " << to_string(r.controller);
    EXPECT_EQ(r.stats.ecu_frames.counter_errors, 0u);
    // The firmware cycle's per-cycle frame limit (every controller has it) is never reached by the plant's traffic.
    EXPECT_EQ(r.stats.ecu_rx.cycles_with_backlog, 0u) << r.scenario << " " << to_string(r.controller);
  }
}

TEST(Suite, NoCommandOutsideTheLimitsInAnyRun) {
  for (const RunResult& r : suite().runs) {
    EXPECT_EQ(r.summary.angle_violations, 0u) << r.scenario << " / " << to_string(r.controller);
    EXPECT_EQ(r.summary.rate_violations, 0u) << r.scenario << " / " << to_string(r.controller);
  }
}

TEST(Suite, LqrSettlesBothOffsets) {
  for (const char* name : {"offset_left_20mps", "offset_right_20mps"}) {
    const RunResult* r = suite().find(name, ControllerKind::kLqr);
    ASSERT_NE(r, nullptr) << name;
    EXPECT_TRUE(r->summary.settle_time_s.has_value()) << name << ": never settled in the 0.05 m band";
    EXPECT_LE(r->summary.final_abs_lateral_error_m, 0.05) << name;
    // And it steered towards the centre first (the sign): the first ACTIVE commands point to the centre.
    const double start = r->trace.front().e_lat_true_m;
    for (const TraceRow& row : r->trace) {
      if (row.steer_request && std::fabs(row.swa_cmd_deg) > 0.5) {
        EXPECT_LT(row.swa_cmd_deg * start, 0.0) << name << ": first steering away from the centre";
        break;
      }
    }
  }
}

// From the rules: the first cycle sees the switch on (OFF -> STANDBY), the engage conditions hold once the first
// lane frames are in (STANDBY -> ACTIVE). Then per scenario:
//  lane_loss_left: one line left is a degraded centre, still usable: no transition.
//  lane_loss_both (1.5 s): no usable line -> dead-reckoning hold for lane_hold_time_s = 1 s -> RAMP_OUT; ramp-out
//    ends (agreement or 1 s) in STANDBY since the switch stays on; the lines come back -> ACTIVE.
//  driver_override (3 N m for 1 s, threshold 2 N m for 0.2 s): RAMP_OUT -> STANDBY; no engage while the torque is
//    above the threshold; after it -> ACTIVE.
//  eps_fault (latched from 5 s): EPS reports fault -> FAULT, which stays while the switch is on.
std::vector<Mode> expected(const std::string& scenario) {
  if (scenario == "lane_loss_left") return {Mode::kStandby, Mode::kActive};
  if (scenario == "lane_loss_both")
    return {Mode::kStandby, Mode::kActive, Mode::kRampOut, Mode::kStandby, Mode::kActive};
  if (scenario == "driver_override")
    return {Mode::kStandby, Mode::kActive, Mode::kRampOut, Mode::kStandby, Mode::kActive};
  if (scenario == "eps_fault") return {Mode::kStandby, Mode::kActive, Mode::kFault};
  return {};
}

TEST(Suite, LqrFollowsTheSupervisorsModeSequenceInTheFaultScenarios) {
  for (const char* name : {"lane_loss_left", "lane_loss_both", "driver_override", "eps_fault"}) {
    const RunResult* r = suite().find(name, ControllerKind::kLqr);
    ASSERT_NE(r, nullptr) << name;
    const std::vector<Mode> got = without_leading_off(mode_sequence(r->summary));
    EXPECT_EQ(names(got), names(expected(name))) << name;
    EXPECT_EQ(r->summary.command_jumps, 0u) << name;
  }
  // Timing of the driver override: detected 0.2 s after the torque crossed 2 N m (t = 5.133 s on the 0.2 s ramp
  // to 3 N m), so RAMP_OUT starts within [5.33, 5.36] s (the torque reaches the bus with the EPS frames);
  // re-engage only after the torque fell to the 0.5 N m engage threshold (t = 5.967 s on the ramp down).
  const RunResult* r = suite().find("driver_override", ControllerKind::kLqr);
  ASSERT_NE(r, nullptr);
  const auto& tr = r->summary.mode_transitions;
  for (std::size_t i = 0; i < tr.size(); ++i) {
    if (tr[i].mode == Mode::kRampOut) {
      EXPECT_GE(tr[i].t_s, 5.33);
      EXPECT_LE(tr[i].t_s, 5.36);
    }
    if (tr[i].mode == Mode::kActive && i > 1) {
      EXPECT_GE(tr[i].t_s, 5.966);
    }
  }
  // The EPS fault comes at t = 5 s; the status frame of that very cycle already says FAULT.
  const RunResult* f = suite().find("eps_fault", ControllerKind::kLqr);
  ASSERT_NE(f, nullptr);
  EXPECT_NEAR(f->summary.mode_transitions.back().t_s, 5.0, 0.011);
}

TEST(Suite, TargetsAreReportedNotAsserted) {
  const std::vector<TargetCheck> t = evaluate_targets(suite(), ControllerKind::kLqr);
  // Every section-5 target appears once per scenario it applies to: the offsets' settle time and overshoot, the
  // three tracking bounds, the ISO bounds on the ten non-stress scenarios, and the fault checks.
  std::size_t settle = 0;
  std::size_t accel = 0;
  std::size_t modes = 0;
  for (const auto& c : t) {
    settle += c.target.rfind("settle_time_s", 0) == 0;
    accel += c.target.rfind("max_lateral_accel_mps2", 0) == 0;
    modes += c.target.rfind("modes", 0) == 0;
    EXPECT_FALSE(c.measured.empty());
  }
  EXPECT_EQ(settle, 2u);
  EXPECT_EQ(accel, 10u);
  EXPECT_EQ(modes, 4u);
}

std::string trace_text(const RunResult& r) {
  std::ostringstream os;
  write_trace_csv(os, r.trace);
  return os.str();
}

TEST(Sim, SameSeedSameTraceOtherSeedOtherTrace) {
  const plant::Scenario sc = plant::load_scenario_file(plant::resolve_scenario("lane_loss_both"));
  for (ControllerKind k : {ControllerKind::kLqr, ControllerKind::kApollo}) {
    const std::string a = trace_text(run_scenario(setup(), sc, k, 7));
    const std::string b = trace_text(run_scenario(setup(), sc, k, 7));
    const std::string c = trace_text(run_scenario(setup(), sc, k, 8));
    EXPECT_EQ(a, b) << to_string(k);
    EXPECT_NE(a, c) << to_string(k);
  }
}

TEST(SimCli, WritesTraceAndSummaryWithTheDocumentedNames) {
  const auto dir = std::filesystem::temp_directory_path() / ("latctl_sim_cli_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const std::string cmd = (test::bin_dir() / "latctl").string() +
                          " sim --scenario offset_right_20mps --controller pure_pursuit --seed 3 --out " + dir.string();
  const test::CommandResult res = test::run_command(cmd);
  ASSERT_EQ(res.exit_code, 0) << res.output;
  std::ifstream trace(dir / "trace.csv");
  std::string header;
  std::getline(trace, header);
  EXPECT_EQ(header.rfind("t,x,y,psi,e_lat_true_m,e_heading_true_rad,swa_cmd_deg,swa_meas_deg,speed_mps,a_y_mps2,"
                         "jerk_y_mps3,mode",
                         0),
            0u)
      << header;
  std::ifstream js(dir / "summary.json");
  const std::string summary((std::istreambuf_iterator<char>(js)), std::istreambuf_iterator<char>());
  for (const char* key : {"max_abs_lateral_error_m", "rms_lateral_error_m", "steady_state_lateral_error_m",
                          "settle_time_s", "overshoot_m", "max_abs_heading_error_rad", "max_lateral_accel_mps2",
                          "max_lateral_jerk_mps3", "max_swa_rate_deg_s", "limit_violations", "mode_transitions"}) {
    EXPECT_NE(summary.find(std::string("\"") + key + "\""), std::string::npos) << key;
  }
  EXPECT_NE(summary.find("\"seed\": 3"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(SimCli, BadInputsExitTwoNamingTheProblem) {
  const std::string latctl = (test::bin_dir() / "latctl").string();
  const test::CommandResult c =
      test::run_command(latctl + " sim --scenario offset_left_20mps --controller mpc --out /tmp/x");
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_NE(c.output.find("mpc"), std::string::npos) << c.output;
  const test::CommandResult s = test::run_command(latctl + " sim --scenario no_such_road --out /tmp/x");
  EXPECT_EQ(s.exit_code, 2);
  EXPECT_NE(s.output.find("no_such_road"), std::string::npos) << s.output;
  const test::CommandResult v =
      test::run_command(latctl + " sim --vehicle /nonexistent.toml --scenario offset_left_20mps --out /tmp/x");
  EXPECT_EQ(v.exit_code, 2);
  EXPECT_NE(v.output.find("/nonexistent.toml"), std::string::npos) << v.output;
}

}  // namespace
}  // namespace latctl::sim
