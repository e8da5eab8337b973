// The golden table of the steering limits (tests/data/steering_limits_golden.csv, written by
// scripts/gen_limits_golden.py from the published formulas): every implementation of the speed-dependent angle and
// rate bounds is tested against it. Reading it needs nothing but the standard library.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace latctl::test {

struct LimitsGoldenRow {
  std::string vehicle_file;  // relative to the source tree
  std::string vehicle;
  double max_lateral_accel_mps2 = 0.0;
  double max_lateral_jerk_mps3 = 0.0;
  double speed_mps = 0.0;
  double angle_limit_deg = 0.0;
  double rate_limit_deg_s = 0.0;
  std::string angle_bound_by;  // actuator | iso_accel
  std::string rate_bound_by;   // actuator | iso_jerk_steady | direct_jerk
};

[[nodiscard]] std::filesystem::path limits_golden_path();

// Every row; throws std::runtime_error naming the file and line on a malformed table (wrong header, field count or
// number).
[[nodiscard]] std::vector<LimitsGoldenRow> read_limits_golden(const std::filesystem::path& path = limits_golden_path());

// |actual - expected| <= 1e-9 relative (the implementations evaluate the same bound in different orders).
[[nodiscard]] bool limits_agree(double actual, double expected);

}  // namespace latctl::test
