// The simulator's independent limit audit (sim::LimitModel) and the HIL command audit (scripts/hil/command_audit.py)
// against the golden table of the steering limits (tests/data/steering_limits_golden.csv); and the table itself
// against the script that produces it from the published formulas (scripts/gen_limits_golden.py), so a changed
// vehicle file or declared limit cannot leave a stale table behind.
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "latctl/config/vehicle_file.hpp"
#include "latctl/sim/metrics.hpp"
#include "support/limits_golden.hpp"
#include "support/test_paths.hpp"

namespace latctl::sim {
namespace {

TEST(LimitsGolden, SimulatorLimitAuditAgrees) {
  std::map<std::string, core::VehicleParams> vehicles;
  const auto rows = test::read_limits_golden();
  for (const auto& r : rows) {
    if (!vehicles.contains(r.vehicle_file)) {
      vehicles[r.vehicle_file] = config::load_vehicle_file((test::source_dir() / r.vehicle_file).string()).vehicle;
    }
    const LimitModel m{vehicles[r.vehicle_file], r.max_lateral_accel_mps2, r.max_lateral_jerk_mps3};
    const std::string where = r.vehicle + " a_max " + std::to_string(r.max_lateral_accel_mps2) + " j_max " +
                              std::to_string(r.max_lateral_jerk_mps3) + " at " + std::to_string(r.speed_mps) + " m/s";
    EXPECT_TRUE(test::limits_agree(m.angle_deg(r.speed_mps), r.angle_limit_deg))
        << where << ": angle " << m.angle_deg(r.speed_mps) << ", golden " << r.angle_limit_deg;
    EXPECT_TRUE(test::limits_agree(m.rate_deg_s(r.speed_mps), r.rate_limit_deg_s))
        << where << ": rate " << m.rate_deg_s(r.speed_mps) << ", golden " << r.rate_limit_deg_s;
  }
}

TEST(LimitsGolden, HilCommandAuditAgrees) {
  const auto script = test::source_dir() / "tests" / "tools" / "command_audit_golden.py";
  const auto r = test::run_command(test::python() + " " + script.string() + " " + test::limits_golden_path().string() +
                                   " " + test::params_json().string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find(" 0 bounds disagree"), std::string::npos) << r.output;
}

TEST(LimitsGolden, TableIsWhatTheIndependentScriptProduces) {
  const auto script = test::source_dir() / "scripts" / "gen_limits_golden.py";
  const auto r = test::run_command(test::python() + " " + script.string() + " --params " +
                                   test::params_json().string() + " --check " + test::limits_golden_path().string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

}  // namespace
}  // namespace latctl::sim
