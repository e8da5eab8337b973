// The standing fault campaign (tools/faults) on the shipped firmware file, judged against the specification table
// of docs/safety.md, which this test parses: the document and the behaviour cannot drift apart. The comparison is
// written out here (not faults::check_row), and every frame the cycle sent is decoded again with the hand-built
// decoder and bitwise CRC of tests/app/hand_frames.hpp and checked against the golden steering limits.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <string>

#include "../app/hand_frames.hpp"
#include "latctl/app/fw_config.hpp"
#include "latctl/faults/campaign.hpp"
#include "latctl/faults/spec.hpp"
#include "support/limits_golden.hpp"
#include "support/test_paths.hpp"

namespace latctl::faults {
namespace {

namespace fs = std::filesystem;

std::string fw_toml() { return (test::source_dir() / "firmware" / "config" / "latctl-fw.toml").string(); }
std::string safety_md() { return (test::source_dir() / "docs" / "safety.md").string(); }

bool has_token(const std::string& joined, const std::string& token) {
  return ("+" + joined + "+").find("+" + token + "+") != std::string::npos;
}

// Per class, what the hand decoder saw on the wire.
struct WireAudit {
  bool have = false;
  int last_cycle = 0;
  unsigned last_counter = 0;
  bool last_request = false;
  double last_angle_deg = 0.0;
  int bad_crc = 0, bad_length = 0, bad_counter = 0, request_outside_active = 0, over_angle = 0, over_rate = 0;
  int cycles = 0;
  double max_abs_requested_deg = 0.0;
};

// The straight road and a 300 m left curve (a steady 9 deg command, so the release and the limits see a real angle).
constexpr double kRoads[] = {0.0, 300.0};
std::string key(double radius, const std::string& c) {
  std::string k = radius == 0.0 ? std::string("straight") : std::string("R") + std::to_string(std::lround(radius));
  k += '/';
  k += c;
  return k;
}
std::string class_of(const std::string& k) { return k.substr(k.find('/') + 1); }

class FaultCampaign : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    cfg_ = new app::FwConfig(app::load_fw_config(fw_toml()));
    app::ConfiguredCycle cc = app::build_cycle(*cfg_);
    // The golden limits of the shipped vehicle at the campaign's 20 m/s, [controller] as the file has it.
    golden_angle_deg_ = golden_rate_deg_s_ = -1.0;
    for (const test::LimitsGoldenRow& g : test::read_limits_golden()) {
      if (fs::path(g.vehicle_file).filename() == fs::path(cfg_->vehicle_path).filename() &&
          g.max_lateral_accel_mps2 == cfg_->controller.max_lateral_accel_mps2 &&
          g.max_lateral_jerk_mps3 == cfg_->controller.max_lateral_jerk_mps3 && g.speed_mps == 20.0) {
        golden_angle_deg_ = g.angle_limit_deg;
        golden_rate_deg_s_ = g.rate_limit_deg_s;
      }
    }
    audits_ = new std::map<std::string, WireAudit>();
    rows_ = new std::vector<FaultRow>();
    for (const double radius : kRoads) {
      CampaignOptions o;
      o.curve_radius_m = radius;
      o.on_cycle = [radius](const std::string& c, int k, const app::TxFrames& tx) {
        WireAudit& a = (*audits_)[key(radius, c)];
        ++a.cycles;
        const hal::CanFrame& f = tx.steering_command;
        const apptest::Command cmd = apptest::read_command(f);
        if (f.id != 0x200 || f.len != 4) ++a.bad_length;
        if (!cmd.crc_ok) ++a.bad_crc;
        if (a.have && cmd.counter != ((a.last_counter + 1) % 16)) ++a.bad_counter;
        const apptest::Status st = apptest::read_status(tx.status);
        if (tx.status.id != 0x210 || tx.status.len != 8 || tx.safety.id != 0x211 || tx.safety.len != 8) ++a.bad_length;
        if (cmd.request && st.mode != 2 && st.mode != 3) ++a.request_outside_active;  // 2 ACTIVE, 3 RAMP_OUT
        if (cmd.request && std::fabs(cmd.angle_deg) > golden_angle_deg_ + 1e-9) ++a.over_angle;
        if (cmd.request) a.max_abs_requested_deg = std::max(a.max_abs_requested_deg, std::fabs(cmd.angle_deg));
        if (cmd.request && a.have && a.last_request) {
          // 0.1 deg wire steps: the step may not exceed the rate limit times the time since the last frame.
          const double dt = (k - a.last_cycle) * 0.01;
          if (std::fabs(cmd.angle_deg - a.last_angle_deg) > golden_rate_deg_s_ * dt + 1e-6) ++a.over_rate;
        }
        a.have = true;
        a.last_cycle = k;
        a.last_counter = cmd.counter;
        a.last_request = cmd.request;
        a.last_angle_deg = cmd.angle_deg;
      };
      for (FaultRow& r : run_campaign(*cc.cycle, *cfg_, o)) {
        r.fault_class = key(radius, r.fault_class);
        rows_->push_back(r);
      }
    }
  }
  static void TearDownTestSuite() {
    delete rows_;
    delete audits_;
    delete cfg_;
  }

  static app::FwConfig* cfg_;
  static std::vector<FaultRow>* rows_;
  static std::map<std::string, WireAudit>* audits_;
  static double golden_angle_deg_;
  static double golden_rate_deg_s_;
};

app::FwConfig* FaultCampaign::cfg_ = nullptr;
std::vector<FaultRow>* FaultCampaign::rows_ = nullptr;
std::map<std::string, WireAudit>* FaultCampaign::audits_ = nullptr;
double FaultCampaign::golden_angle_deg_ = -1.0;
double FaultCampaign::golden_rate_deg_s_ = -1.0;

TEST_F(FaultCampaign, TheTableAndTheCampaignNameTheSameClasses) {
  const std::vector<SpecRow> spec = parse_spec(safety_md());
  std::set<std::string> in_doc, in_code;
  for (const SpecRow& s : spec) in_doc.insert(s.fault_class);
  for (const std::string& c : fault_classes()) in_code.insert(c);
  EXPECT_EQ(in_doc, in_code);
  // At least the classes the safety case names.
  for (const char* c : {"drop_vehicle_dynamics",
                        "intermittent_vehicle_dynamics",
                        "drop_eps_status",
                        "drop_lka_request",
                        "bus_silence",
                        "counter_stuck",
                        "counter_skip",
                        "counter_repeat",
                        "bad_crc_single",
                        "bad_crc_burst",
                        "bad_crc_rate_1in3",
                        "speed_out_of_dbc_range",
                        "speed_negative",
                        "lane_loss_left",
                        "lane_loss_both",
                        "eps_fault",
                        "eps_not_ready",
                        "driver_override",
                        "lka_switch_off",
                        "own_command_id",
                        "out_of_order_stamp",
                        "foreign_flood",
                        "loop_stall"}) {
    EXPECT_TRUE(in_code.count(c) == 1) << c;
  }
}

TEST_F(FaultCampaign, EveryClassMeetsTheTableInSafetyMd) {
  const std::vector<SpecRow> spec = parse_spec(safety_md());
  ASSERT_EQ(rows_->size(), fault_classes().size() * std::size(kRoads));
  for (const FaultRow& r : *rows_) {
    SCOPED_TRACE(r.fault_class);
    const SpecRow* s = nullptr;
    for (const SpecRow& x : spec) {
      if (x.fault_class == class_of(r.fault_class)) s = &x;
    }
    ASSERT_NE(s, nullptr);
    ASSERT_TRUE(r.engaged) << "the baseline never engaged";
    bool token = false;
    for (const std::string& t : s->detected_by) token = token || has_token(r.detected_by, t);
    EXPECT_TRUE(r.detected);
    EXPECT_TRUE(token) << "detected by " << r.detected_by;
    bool mode_ok = false;
    for (const std::string& m : s->modes) mode_ok = mode_ok || r.mode_after == m;
    EXPECT_TRUE(mode_ok) << r.mode_after;
    if (s->mode_change_max < 0) {
      EXPECT_EQ(r.cycles_to_mode_change, -1);
    } else {
      EXPECT_GE(r.cycles_to_mode_change, 1);
      EXPECT_LE(r.cycles_to_mode_change, s->mode_change_max);
    }
    if (s->request_off_max < 0) {
      EXPECT_EQ(r.cycles_to_request_off, -1);
    } else {
      EXPECT_GE(r.cycles_to_request_off, 1);
      EXPECT_LE(r.cycles_to_request_off, s->request_off_max);
      EXPECT_GE(r.cycles_to_request_off, r.cycles_to_mode_change);  // the request drops in or after the change
    }
    switch (s->recovery) {
      case Recovery::kNone:
        EXPECT_TRUE(r.recovered);
        EXPECT_EQ(r.recovery_cycles, 0);
        break;
      case Recovery::kAutomatic:
        EXPECT_TRUE(r.recovered);
        EXPECT_FALSE(r.needed_toggle);
        EXPECT_GE(r.recovery_cycles, 1);
        EXPECT_LE(r.recovery_cycles, s->recovery_max);
        break;
      case Recovery::kToggle:
        EXPECT_TRUE(r.recovered);
        EXPECT_TRUE(r.needed_toggle) << "re-engaged without a fresh rising edge";
        EXPECT_GE(r.recovery_cycles, 1);
        EXPECT_LE(r.recovery_cycles, s->recovery_max);
        break;
      case Recovery::kLatched: EXPECT_FALSE(r.recovered); break;
    }
    EXPECT_EQ(r.reengagements_during_fault, 0) << "engaged again while the fault was on";
    EXPECT_TRUE(r.limits_held);
    EXPECT_EQ(r.limit_violations, 0U);
    EXPECT_EQ(r.guard_interventions, 0U);
    EXPECT_TRUE(r.well_formed);
  }
}

TEST_F(FaultCampaign, EveryFrameSentIsWellFormedAndInsideTheGoldenLimits) {
  ASSERT_GT(golden_angle_deg_, 0.0) << "no golden row for the shipped vehicle at 20 m/s";
  for (const FaultRow& row : *rows_) {
    const std::string& c = row.fault_class;
    SCOPED_TRACE(c);
    const WireAudit& a = audits_->at(c);
    const FaultRow* r = nullptr;
    for (const FaultRow& x : *rows_) {
      if (x.fault_class == c) r = &x;
    }
    ASSERT_NE(r, nullptr);
    EXPECT_EQ(static_cast<std::uint64_t>(a.cycles), r->commands);
    EXPECT_GT(a.cycles, 250);  // baseline + fault + recovery (the stall runs no cycles for 10 periods)
    EXPECT_EQ(a.bad_length, 0);
    EXPECT_EQ(a.bad_crc, 0);
    EXPECT_EQ(a.bad_counter, 0);
    EXPECT_EQ(a.request_outside_active, 0);
    EXPECT_EQ(a.over_angle, 0);
    EXPECT_EQ(a.over_rate, 0);
    // On the curve the command is far from 0 (steady state: ratio x (L + K_us v^2) / R, about 9 deg for the
    // shipped car), so the angle and rate checks judge real values.
    if (c.rfind("R", 0) == 0) {
      EXPECT_GT(a.max_abs_requested_deg, 5.0);
    }
  }
}

// The judgement the CLI applies with --spec notices what the test above checks: a row that re-engages on its own
// where the table demands a toggle, a slow mode change, a guard intervention.
TEST_F(FaultCampaign, TheSpecJudgementFlagsAMissedRow) {
  const std::vector<SpecRow> spec = parse_spec(safety_md());
  const SpecRow* silence = nullptr;
  for (const SpecRow& s : spec) {
    if (s.fault_class == "bus_silence") silence = &s;
  }
  ASSERT_NE(silence, nullptr);
  FaultRow row;
  for (const FaultRow& r : *rows_) {
    if (r.fault_class == key(0.0, "bus_silence")) row = r;
  }
  EXPECT_TRUE(check_row(*silence, row).empty());
  FaultRow on_its_own = row;
  on_its_own.needed_toggle = false;
  EXPECT_EQ(check_row(*silence, on_its_own).size(), 1U);
  FaultRow slow = row;
  slow.cycles_to_mode_change = silence->mode_change_max + 1;
  EXPECT_EQ(check_row(*silence, slow).size(), 1U);
  FaultRow guarded = row;
  guarded.guard_interventions = 1;
  EXPECT_EQ(check_row(*silence, guarded).size(), 1U);
}

TEST(FaultSpec, AMalformedTableNamesFileAndLine) {
  const fs::path dir = fs::temp_directory_path() / ("latctl_faults_spec_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / "spec.md";
  {
    std::ofstream out(p);
    out << "text\n<!-- fault-campaign-spec: begin -->\n| class | mode | by | m | r | rec | rb "
           "|\n|---|---|---|---|---|---|---|\n"
           "| bus_silence | RAMP_OUT | mode | six | 106 | toggle | 2 |\n<!-- fault-campaign-spec: end -->\n";
  }
  try {
    (void)parse_spec(p.string());
    ADD_FAILURE() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p.string() + ":5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("six"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(FaultCli, WritesBothFilesAndJudgesAgainstTheDocument) {
  const fs::path dir = fs::temp_directory_path() / ("latctl_faults_cli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const test::CommandResult r = test::run_command(test::program("latctl") + " faults --config " + fw_toml() +
                                                  " --out " + dir.string() + " --spec " + safety_md());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("0 misses"), std::string::npos) << r.output;
  std::ifstream csv(dir / "faults.csv");
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, static_cast<int>(fault_classes().size()) + 1);
  EXPECT_TRUE(fs::exists(dir / "faults.md"));
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();  // no temporary left behind
  }
  // A bad --out (a file where the directory should be) fails with exit 2 and writes nothing.
  const fs::path file = dir / "faults.csv";
  const test::CommandResult bad =
      test::run_command(test::program("latctl") + " faults --config " + fw_toml() + " --out " + file.string());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find(file.string()), std::string::npos) << bad.output;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace latctl::faults
