// [controller]: documented defaults when absent, unit conversion, and every bad-value class as a ConfigError that
// names the file, the key and the value (the rules come from latctl/params/controller.def; the expected values
// here are written out by hand).
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "latctl/config/controller_section.hpp"
#include "latctl/config/vehicle_file.hpp"
#include "support/test_paths.hpp"

namespace latctl::config {
namespace {

namespace fs = std::filesystem;
constexpr double kPiD = 3.14159265358979323846;
constexpr double kDeg = kPiD / 180.0;

std::string shipped_vehicle_text() {
  std::ifstream in(test::vehicle_config("lincoln_mkz"));
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

class ControllerSection : public ::testing::Test {
 protected:
  // Writes the shipped MKZ file plus `controller` (the body of a [controller] section, or raw text) and loads it.
  VehicleFile load(const std::string& controller, bool as_section = true, const std::string& top = "") {
    std::ofstream out(path_);
    out << top << shipped_vehicle_text() << "\n" << (as_section ? "[controller]\n" : "") << controller << "\n";
    out.close();
    return load_vehicle_file(path_.string());
  }
  // Expects a ConfigError naming this file, the key and the value text.
  void expect_error(const std::string& line, const std::string& key, const std::string& value_text) {
    try {
      (void)load(line);
      ADD_FAILURE() << "accepted: " << line;
    } catch (const ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path_.string()), std::string::npos) << msg;
      EXPECT_NE(msg.find("controller." + key), std::string::npos) << msg;
      EXPECT_NE(msg.find(value_text), std::string::npos) << msg;
    }
  }
  void TearDown() override { fs::remove(path_); }

  fs::path path_ = fs::temp_directory_path() / ("latctl_controller_section_" + std::to_string(::getpid()) + ".toml");
};

TEST_F(ControllerSection, AbsentSectionGivesTheDocumentedDefaults) {
  // The defaults of docs/controller.md, written out by hand.
  const core::ControllerParams p = load("", false).controller;
  EXPECT_EQ(p.nominal_period_s, 0.01);
  EXPECT_EQ(p.max_dt_s, 0.05);
  EXPECT_EQ(p.preview_time_s, 0.2);
  EXPECT_TRUE(p.feedforward_enabled);
  EXPECT_EQ(p.engage_speed_min_mps, 4.0);
  EXPECT_EQ(p.speed_max_mps, 40.0);
  EXPECT_TRUE(p.return_path_enabled);
  EXPECT_EQ(p.return_path_max_speed_mps, 0.5);
  EXPECT_EQ(p.return_path_max_accel_mps2, 1.0);
  EXPECT_EQ(p.return_path_max_jerk_mps3, 1.5);
  EXPECT_EQ(p.return_path_reanchor_m, 1.0);
  EXPECT_EQ(p.integral_time_s, 4.0);
  EXPECT_NEAR(p.integral_limit_rad, 0.5 * kDeg, 1e-15);
  EXPECT_EQ(p.integral_band_m, 0.5);
  EXPECT_EQ(p.max_lateral_accel_mps2, 3.0);
  EXPECT_EQ(p.max_lateral_jerk_mps3, 5.0);
  EXPECT_EQ(p.angle_loop_kp, 0.1);
  EXPECT_EQ(p.angle_loop_ki_per_s, 1.0);
  EXPECT_NEAR(p.angle_loop_integrator_limit_rad, 10.0 * kDeg, 1e-15);
  EXPECT_EQ(p.driver_override_torque_nm, 2.0);
  EXPECT_EQ(p.driver_override_time_s, 0.2);
  EXPECT_EQ(p.engage_max_driver_torque_nm, 0.5);
  EXPECT_EQ(p.lane_hold_time_s, 1.0);
  EXPECT_EQ(p.ramp_out_time_s, 1.0);
  EXPECT_NEAR(p.ramp_out_rate_rad_s, 90.0 * kDeg, 1e-15);
  EXPECT_NEAR(p.ramp_out_agree_rad, 1.0 * kDeg, 1e-15);
  EXPECT_EQ(p.lane_min_quality, 2);
  EXPECT_EQ(p.lane_min_view_range_m, 10.0);
  EXPECT_EQ(p.lane_max_age_s, 0.3);
  EXPECT_EQ(p.lane_width_default_m, 3.6);
  EXPECT_EQ(p.lane_width_min_m, 2.0);
  EXPECT_EQ(p.lane_width_max_m, 6.0);
  EXPECT_EQ(p.lane_max_abs_c0_m, 10.0);
  EXPECT_EQ(p.lane_max_abs_c1_rad, 1.0);
  EXPECT_EQ(p.lane_max_abs_c2_per_m, 0.1);
  EXPECT_EQ(p.lane_max_abs_c3_per_m2, 0.01);
  EXPECT_EQ(p.dead_reckoning_max_heading_change_rad, 0.5);
  EXPECT_EQ(p.camera_latency_s, 0.06);
  EXPECT_EQ(p.lane_filter_gain, 0.3);
  EXPECT_EQ(p.lane_filter_reset_m, 0.5);
  EXPECT_EQ(p.max_plausible_speed_mps, 100.0);
  EXPECT_EQ(p.max_plausible_yaw_rate_rad_s, 2.0);
  EXPECT_NEAR(p.max_plausible_swa_rate_rad_s, 2000.0 * kDeg, 1e-12);
  EXPECT_EQ(p.max_plausible_driver_torque_nm, 50.0);
  EXPECT_NEAR(p.swa_meas_margin_rad, 20.0 * kDeg, 1e-15);
  // An empty section is the same as none.
  EXPECT_EQ(load("").controller.engage_speed_min_mps, 4.0);
}

TEST_F(ControllerSection, ReadsEveryKeyAndConvertsDegrees) {
  const core::ControllerParams p = load(R"(
nominal_period_s = 0.02
max_dt_s = 0.1
preview_time_s = 0.0
feedforward_enabled = false
engage_speed_min_mps = 8
speed_max_mps = 35.0
return_path_enabled = false
return_path_max_speed_mps = 0.4
return_path_max_accel_mps2 = 0.8
return_path_max_jerk_mps3 = 1.2
return_path_reanchor_m = 0.5
integral_time_s = 6.0
integral_limit_deg = 0.25
integral_band_m = 0.2
max_lateral_accel_mps2 = 2.5
max_lateral_jerk_mps3 = 4.0
angle_loop_kp = 0.0
angle_loop_ki_per_s = 0.5
angle_loop_integrator_limit_deg = 5.0
driver_override_torque_nm = 3.0
driver_override_time_s = 0.5
engage_max_driver_torque_nm = 0.8
lane_hold_time_s = 0.0
ramp_out_time_s = 2.0
ramp_out_rate_deg_s = 45.0
ramp_out_agree_deg = 0.5
lane_min_quality = 3
lane_min_view_range_m = 20.0
lane_max_age_s = 0.2
lane_width_default_m = 3.5
lane_width_min_m = 2.5
lane_width_max_m = 5.0
lane_max_abs_c0_m = 8.0
lane_max_abs_c1_rad = 0.5
lane_max_abs_c2_per_m = 0.05
lane_max_abs_c3_per_m2 = 0.001
dead_reckoning_max_heading_change_rad = 0.3
camera_latency_s = 0.08
lane_filter_gain = 0.5
lane_filter_reset_m = 0.4
max_plausible_speed_mps = 70.0
max_plausible_yaw_rate_rad_s = 1.5
max_plausible_swa_rate_deg_s = 1000.0
max_plausible_driver_torque_nm = 30.0
swa_meas_margin_deg = 0.0
)")
                                       .controller;
  EXPECT_EQ(p.nominal_period_s, 0.02);
  EXPECT_EQ(p.max_dt_s, 0.1);
  EXPECT_EQ(p.preview_time_s, 0.0);
  EXPECT_FALSE(p.feedforward_enabled);
  EXPECT_EQ(p.engage_speed_min_mps, 8.0);
  EXPECT_EQ(p.speed_max_mps, 35.0);
  EXPECT_FALSE(p.return_path_enabled);
  EXPECT_EQ(p.return_path_max_speed_mps, 0.4);
  EXPECT_EQ(p.return_path_max_accel_mps2, 0.8);
  EXPECT_EQ(p.return_path_max_jerk_mps3, 1.2);
  EXPECT_EQ(p.return_path_reanchor_m, 0.5);
  EXPECT_EQ(p.integral_time_s, 6.0);
  EXPECT_NEAR(p.integral_limit_rad, 0.25 * kDeg, 1e-15);
  EXPECT_EQ(p.integral_band_m, 0.2);
  EXPECT_EQ(p.max_lateral_accel_mps2, 2.5);
  EXPECT_EQ(p.max_lateral_jerk_mps3, 4.0);
  EXPECT_EQ(p.angle_loop_kp, 0.0);
  EXPECT_EQ(p.angle_loop_ki_per_s, 0.5);
  EXPECT_NEAR(p.angle_loop_integrator_limit_rad, 5.0 * kDeg, 1e-15);
  EXPECT_EQ(p.driver_override_torque_nm, 3.0);
  EXPECT_EQ(p.driver_override_time_s, 0.5);
  EXPECT_EQ(p.engage_max_driver_torque_nm, 0.8);
  EXPECT_EQ(p.lane_hold_time_s, 0.0);
  EXPECT_EQ(p.ramp_out_time_s, 2.0);
  EXPECT_NEAR(p.ramp_out_rate_rad_s, 45.0 * kDeg, 1e-15);
  EXPECT_NEAR(p.ramp_out_agree_rad, 0.5 * kDeg, 1e-15);
  EXPECT_EQ(p.lane_min_quality, 3);
  EXPECT_EQ(p.lane_min_view_range_m, 20.0);
  EXPECT_EQ(p.lane_max_age_s, 0.2);
  EXPECT_EQ(p.lane_width_default_m, 3.5);
  EXPECT_EQ(p.lane_width_min_m, 2.5);
  EXPECT_EQ(p.lane_width_max_m, 5.0);
  EXPECT_EQ(p.lane_max_abs_c0_m, 8.0);
  EXPECT_EQ(p.lane_max_abs_c1_rad, 0.5);
  EXPECT_EQ(p.lane_max_abs_c2_per_m, 0.05);
  EXPECT_EQ(p.lane_max_abs_c3_per_m2, 0.001);
  EXPECT_EQ(p.dead_reckoning_max_heading_change_rad, 0.3);
  EXPECT_EQ(p.camera_latency_s, 0.08);
  EXPECT_EQ(p.lane_filter_gain, 0.5);
  EXPECT_EQ(p.lane_filter_reset_m, 0.4);
  EXPECT_EQ(p.max_plausible_speed_mps, 70.0);
  EXPECT_EQ(p.max_plausible_yaw_rate_rad_s, 1.5);
  EXPECT_NEAR(p.max_plausible_swa_rate_rad_s, 1000.0 * kDeg, 1e-12);
  EXPECT_EQ(p.max_plausible_driver_torque_nm, 30.0);
  EXPECT_EQ(p.swa_meas_margin_rad, 0.0);
}

// Keys that must be > 0, and keys that may be 0 but not negative.
const std::vector<std::string> kPositive{"nominal_period_s",
                                         "max_dt_s",
                                         "engage_speed_min_mps",
                                         "speed_max_mps",
                                         "return_path_max_speed_mps",
                                         "return_path_max_accel_mps2",
                                         "return_path_max_jerk_mps3",
                                         "return_path_reanchor_m",
                                         "max_lateral_accel_mps2",
                                         "max_lateral_jerk_mps3",
                                         "driver_override_torque_nm",
                                         "ramp_out_time_s",
                                         "ramp_out_rate_deg_s",
                                         "ramp_out_agree_deg",
                                         "lane_max_age_s",
                                         "lane_width_default_m",
                                         "lane_width_min_m",
                                         "lane_width_max_m",
                                         "lane_max_abs_c0_m",
                                         "lane_max_abs_c1_rad",
                                         "lane_max_abs_c2_per_m",
                                         "lane_max_abs_c3_per_m2",
                                         "dead_reckoning_max_heading_change_rad",
                                         "max_plausible_speed_mps",
                                         "max_plausible_yaw_rate_rad_s",
                                         "max_plausible_swa_rate_deg_s",
                                         "max_plausible_driver_torque_nm",
                                         "integral_band_m",
                                         "lane_filter_gain",
                                         "lane_filter_reset_m"};
const std::vector<std::string> kNonNegative{
    "preview_time_s",         "angle_loop_kp",      "angle_loop_ki_per_s",   "angle_loop_integrator_limit_deg",
    "driver_override_time_s", "lane_hold_time_s",   "lane_min_view_range_m", "swa_meas_margin_deg",
    "integral_time_s",        "integral_limit_deg", "camera_latency_s",      "engage_max_driver_torque_nm"};

TEST_F(ControllerSection, TheRenamedYawRateKeyNamesItsNewName) {
  expect_error("max_plausible_yaw_rate_rps = 2.0", "max_plausible_yaw_rate_rps", "max_plausible_yaw_rate_rad_s");
}

TEST_F(ControllerSection, NonFiniteWrongTypeAndNegativeValuesAreRejected) {
  for (const auto& keys : {kPositive, kNonNegative}) {
    for (const std::string& key : keys) {
      expect_error(key + " = nan", key, "nan");
      expect_error(key + " = inf", key, "inf");
      expect_error(key + " = -1.5", key, "-1.5");
      expect_error(key + " = \"fast\"", key, "\"fast\"");
      expect_error(key + " = [1.0]", key, "[");
    }
  }
}

TEST_F(ControllerSection, ZeroIsRejectedWhereAPositiveValueIsRequired) {
  for (const std::string& key : kPositive) expect_error(key + " = 0.0", key, "0");
  for (const std::string& key : kNonNegative) EXPECT_NO_THROW((void)load(key + " = 0.0")) << key;
}

TEST_F(ControllerSection, OrderedRangesAreChecked) {
  expect_error("engage_speed_min_mps = 40.0", "speed_max_mps", "40");
  expect_error("speed_max_mps = 3.0", "speed_max_mps", "3");
  expect_error("max_dt_s = 0.005", "max_dt_s", "0.005");
  expect_error("lane_width_min_m = 6.5", "lane_width_max_m", "6");
  expect_error("lane_width_default_m = 7.0", "lane_width_default_m", "7");
  expect_error("lane_width_default_m = 1.5", "lane_width_default_m", "1.5");
  expect_error("dead_reckoning_max_heading_change_rad = 1.6", "dead_reckoning_max_heading_change_rad", "1.6");
  expect_error("max_plausible_speed_mps = 30.0", "max_plausible_speed_mps", "30");
  expect_error("max_plausible_driver_torque_nm = 1.5", "max_plausible_driver_torque_nm", "1.5");
  expect_error("engage_max_driver_torque_nm = 2.0", "engage_max_driver_torque_nm", "2");  // not below override
  expect_error("lane_filter_gain = 1.5", "lane_filter_gain", "1.5");
  // The pose history covers 0.6 s: latency + lane age (default 0.3 s) beyond it could never be placed.
  expect_error("camera_latency_s = 0.35", "camera_latency_s", "0.35");
  EXPECT_NO_THROW((void)load("camera_latency_s = 0.3"));
}

TEST_F(ControllerSection, QualityIsAnIntegerZeroToThree) {
  expect_error("lane_min_quality = 4", "lane_min_quality", "4");
  expect_error("lane_min_quality = -1", "lane_min_quality", "-1");
  expect_error("lane_min_quality = 2.0", "lane_min_quality", "2");
  EXPECT_EQ(load("lane_min_quality = 0").controller.lane_min_quality, 0);
}

TEST_F(ControllerSection, BooleansMustBeBooleans) {
  expect_error("feedforward_enabled = 1", "feedforward_enabled", "1");
  expect_error("return_path_enabled = \"yes\"", "return_path_enabled", "\"yes\"");
}

TEST_F(ControllerSection, UnknownKeyIsRejected) {
  expect_error("preview_time = 0.1", "preview_time", "0.1");  // unit missing from the name
  expect_error("max_lateral_accel = 3.0", "max_lateral_accel", "3");
}

TEST_F(ControllerSection, SectionMustBeATable) {
  try {
    (void)load("", false, "controller = 3\n");  // a top-level key, not a [controller] table
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path_.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("expected a table [controller]"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace latctl::config
