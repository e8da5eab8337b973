// The firmware's steering limits (core::steering_limits) and the property test's closed form, each against the
// golden table (tests/data/steering_limits_golden.csv, scripts/gen_limits_golden.py): every shipped vehicle, the
// declared and the stress scenarios' limit sets, speeds from standstill past the controller's range and either
// side of each speed where the binding term changes (actuator, ISO acceleration, steady jerk, direct jerk).
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "closed_form_limits.hpp"
#include "latctl/config/vehicle_file.hpp"
#include "latctl/core/steering_limits.hpp"
#include "latctl/core/types.hpp"
#include "support/limits_golden.hpp"
#include "support/test_paths.hpp"

namespace latctl::core {
namespace {

class LimitsGolden : public ::testing::Test {
 protected:
  const VehicleParams& vehicle(const std::string& file) {
    auto it = vehicles_.find(file);
    if (it == vehicles_.end()) {
      it = vehicles_.emplace(file, config::load_vehicle_file((test::source_dir() / file).string()).vehicle).first;
    }
    return it->second;
  }
  static ControllerParams limits(const test::LimitsGoldenRow& r) {
    ControllerParams c;
    c.max_lateral_accel_mps2 = r.max_lateral_accel_mps2;
    c.max_lateral_jerk_mps3 = r.max_lateral_jerk_mps3;
    return c;
  }
  static std::string where(const test::LimitsGoldenRow& r) {
    return r.vehicle + " a_max " + std::to_string(r.max_lateral_accel_mps2) + " j_max " +
           std::to_string(r.max_lateral_jerk_mps3) + " at " + std::to_string(r.speed_mps) + " m/s (" +
           r.angle_bound_by + ", " + r.rate_bound_by + ")";
  }

  std::vector<test::LimitsGoldenRow> rows_ = test::read_limits_golden();
  std::map<std::string, VehicleParams> vehicles_;
};

TEST_F(LimitsGolden, CoversBothShippedVehiclesEveryBindingTermAndTheSpeedRangeEnds) {
  std::map<std::string, std::map<std::string, int>> by;
  bool beyond_range = false;
  for (const auto& r : rows_) {
    ++by[r.vehicle][r.angle_bound_by];
    ++by[r.vehicle][r.rate_bound_by];
    beyond_range = beyond_range || r.speed_mps > ControllerParams{}.speed_max_mps;
  }
  for (const char* v : {"lincoln_mkz", "rajamani_sedan"}) {
    for (const char* term : {"actuator", "iso_accel", "iso_jerk_steady", "direct_jerk"}) {
      EXPECT_GT(by[v][term], 0) << v << " has no row bound by " << term;
    }
  }
  EXPECT_TRUE(beyond_range);
}

TEST_F(LimitsGolden, FirmwareSteeringLimitsAgree) {
  for (const auto& r : rows_) {
    const SteeringLimits lim = steering_limits(vehicle(r.vehicle_file), limits(r), r.speed_mps);
    EXPECT_TRUE(test::limits_agree(lim.angle_rad * kDegPerRad, r.angle_limit_deg))
        << where(r) << ": angle " << lim.angle_rad * kDegPerRad << " deg, golden " << r.angle_limit_deg;
    EXPECT_TRUE(test::limits_agree(lim.rate_rad_s * kDegPerRad, r.rate_limit_deg_s))
        << where(r) << ": rate " << lim.rate_rad_s * kDegPerRad << " deg/s, golden " << r.rate_limit_deg_s;
  }
}

TEST_F(LimitsGolden, PropertyTestClosedFormAgrees) {
  for (const auto& r : rows_) {
    const testing::ClosedFormLimits lim = testing::closed_form_limits(vehicle(r.vehicle_file), limits(r), r.speed_mps);
    EXPECT_TRUE(test::limits_agree(lim.angle_deg, r.angle_limit_deg))
        << where(r) << ": angle " << lim.angle_deg << " deg, golden " << r.angle_limit_deg;
    EXPECT_TRUE(test::limits_agree(lim.rate_deg_s, r.rate_limit_deg_s))
        << where(r) << ": rate " << lim.rate_deg_s << " deg/s, golden " << r.rate_limit_deg_s;
  }
}

}  // namespace
}  // namespace latctl::core
