// Scenario files and [plant] parameters: every shipped scenario loads and states what docs/plant.md says it must; bad
// files and bad [plant] values are rejected with a message naming the file, the key and the value.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "latctl/config/vehicle_file.hpp"
#include "latctl/plant/plant_params.hpp"
#include "latctl/plant/scenario.hpp"
#include "support/test_paths.hpp"

namespace latctl::plant {
namespace {

namespace fs = std::filesystem;

fs::path scratch_dir() {
  const fs::path d = fs::temp_directory_path() / ("latctl_plant_scenario_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

fs::path write_file(const std::string& stem, const std::string& text) {
  const fs::path p = scratch_dir() / (stem + ".toml");
  std::ofstream(p) << text;
  return p;
}

Scenario load(const std::string& name) { return load_scenario_file(resolve_scenario(name)); }

TEST(Scenarios, TheShippedSetIsExactlyTheDocumentedList) {  // docs/plant.md, "The shipped scenarios"
  const std::set<std::string> expected{"offset_left_20mps",   "offset_right_20mps", "arc_r500_25mps",
                                       "clothoid_r250_25mps", "s_curve_30mps",      "speed_sweep_5_35mps",
                                       "lane_loss_left",      "lane_loss_both",     "driver_override",
                                       "eps_fault",           "dlc_iso3888_20mps"};
  const auto names = list_scenarios();
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()), expected);
  for (const auto& n : names) {
    SCOPED_TRACE(n);
    const Scenario sc = load(n);
    EXPECT_EQ(sc.name, n);
    EXPECT_GT(sc.duration_s, 5.0);
    EXPECT_FALSE(sc.description.empty());
    EXPECT_EQ(sc.road().lane_width_m(), 3.6);
    EXPECT_EQ(sc.targets.count("limit_violations"), 1u);
  }
}

TEST(Scenarios, OffsetsStartHalfAMetreEitherSideOnAStraight) {
  const Scenario l = load("offset_left_20mps");
  const Scenario r = load("offset_right_20mps");
  EXPECT_EQ(l.initial.lateral_offset_m, 0.5);
  EXPECT_EQ(r.initial.lateral_offset_m, -0.5);
  for (const Scenario* sc : {&l, &r}) {
    EXPECT_EQ(sc->speed.at(0.0), 20.0);
    ASSERT_EQ(sc->segments.size(), 1u);
    EXPECT_EQ(sc->segments[0].kind, SegmentKind::kStraight);
  }
}

TEST(Scenarios, CurvesHaveTheNamedRadiiAndLengths) {
  const Scenario arc = load("arc_r500_25mps");
  const Road a = arc.road();
  ASSERT_TRUE(arc.steady_state.has_value());
  EXPECT_NEAR(a.curvature_at(arc.steady_state->from_s_m), 1.0 / 500.0, 1e-15);
  EXPECT_NEAR(a.curvature_at(arc.steady_state->to_s_m - 1e-6), 1.0 / 500.0, 1e-15);
  EXPECT_NEAR(arc.steady_state->to_s_m - arc.steady_state->from_s_m, 200.0, 1e-12);
  EXPECT_EQ(arc.segments[1].kind, SegmentKind::kClothoid);
  EXPECT_EQ(arc.segments[1].length_m, 50.0);
  EXPECT_EQ(arc.speed.at(3.0), 25.0);

  const Scenario cl = load("clothoid_r250_25mps");
  EXPECT_EQ(cl.segments[1].kind, SegmentKind::kClothoid);
  EXPECT_EQ(cl.segments[1].length_m, 100.0);
  EXPECT_NEAR(cl.road().curvature_at(150.0), 0.5 / 250.0, 1e-15);
  EXPECT_NEAR(cl.road().curvature_at(300.0), 1.0 / 250.0, 1e-15);

  const Scenario s = load("s_curve_30mps");
  int left = 0;
  int right = 0;
  for (const SegmentSpec& seg : s.segments) {
    if (seg.kind != SegmentKind::kArc) continue;
    EXPECT_NEAR(std::abs(seg.start_curvature_per_m), 1.0 / 400.0, 1e-15);
    (seg.start_curvature_per_m > 0.0 ? left : right)++;
  }
  EXPECT_GE(left, 1);
  EXPECT_GE(right, 1);
  EXPECT_EQ(s.speed.at(10.0), 30.0);
}

TEST(Scenarios, SpeedSweepRampsFiveToThirtyFiveOnRadiiOfAtLeast300m) {
  const Scenario sc = load("speed_sweep_5_35mps");
  EXPECT_EQ(sc.speed.at(0.0), 5.0);
  EXPECT_EQ(sc.speed.at(sc.duration_s), 35.0);
  const Road r = sc.road();
  double kmax = 0.0;
  for (double s = 0.0; s <= r.length_m(); s += 0.5) kmax = std::max(kmax, std::abs(r.curvature_at(s)));
  EXPECT_LE(kmax, 1.0 / 300.0 + 1e-15);
  EXPECT_NEAR(kmax, 1.0 / 300.0, 1e-12);
}

TEST(Scenarios, FaultScenariosScriptTheirEvents) {
  const Scenario ll = load("lane_loss_left");
  EXPECT_EQ(ll.events.lane_quality_override(8.5, LaneSide::kLeft), 0);
  EXPECT_EQ(ll.events.lane_quality_override(8.5, LaneSide::kRight), -1);
  EXPECT_EQ(ll.events.lane_quality_override(9.6, LaneSide::kLeft), -1);
  const Scenario lb = load("lane_loss_both");
  EXPECT_EQ(lb.events.lane_quality_override(9.4, LaneSide::kRight), 0);
  EXPECT_EQ(lb.events.lane_quality_override(9.4, LaneSide::kLeft), 0);
  EXPECT_EQ(lb.events.dropouts.at(0).end_s - lb.events.dropouts.at(0).start_s, 1.5);
  const Scenario d = load("driver_override");
  EXPECT_EQ(d.events.driver_torque_nm(4.99), 0.0);
  EXPECT_EQ(d.events.driver_torque_nm(5.5), 3.0);
  EXPECT_EQ(d.events.driver_torque_nm(6.0), 0.0);
  const Scenario e = load("eps_fault");
  EXPECT_FALSE(e.events.eps_faulted(4.999));
  EXPECT_TRUE(e.events.eps_faulted(5.0));
  EXPECT_TRUE(e.events.eps_faulted(e.duration_s));
  EXPECT_TRUE(e.events.lka_on(0.0));
}

TEST(Scenarios, DoubleLaneChangeIsAStressCaseWithItsLimitsAsData) {
  const Scenario sc = load("dlc_iso3888_20mps");
  EXPECT_TRUE(sc.stress);
  ASSERT_TRUE(sc.relaxed_limits.has_value());
  ASSERT_TRUE(sc.iso3888.has_value());
  const double v = sc.speed.at(0.0);
  EXPECT_EQ(v, 20.0);
  // The relaxed limits cover what the path itself needs, and exceed the ISO 11270 defaults (else no stress case).
  const double path_ay = v * v * sc.iso3888->peak_curvature_per_m;
  EXPECT_GT(path_ay, 3.0);
  EXPECT_GT(sc.relaxed_limits->max_lateral_accel_mps2, path_ay);
  double path_jerk = 0.0;
  for (const SegmentSpec& s : sc.segments) {
    path_jerk = std::max(path_jerk, v * v * v * std::abs(s.end_curvature_per_m - s.start_curvature_per_m) / s.length_m);
  }
  EXPECT_GT(path_jerk, 5.0);
  EXPECT_GT(sc.relaxed_limits->max_lateral_jerk_mps3, path_jerk);
}

// Loads `text` written as NAME.toml and expects a ConfigError whose message contains every needle.
void expect_rejected(const std::string& name, const std::string& text, const std::vector<std::string>& needles) {
  const fs::path p = write_file(name, text);
  try {
    (void)load_scenario_file(p.string());
    FAIL() << "accepted:\n" << text;
  } catch (const config::ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;
    for (const auto& n : needles) EXPECT_NE(msg.find(n), std::string::npos) << "missing '" << n << "' in: " << msg;
  }
}

const std::string kHead = "[scenario]\nname = \"bad\"\nduration_s = 5.0\n";
const std::string kRoad = "[road]\ntype = \"segments\"\n[[segment]]\ntype = \"straight\"\nlength_m = 500.0\n";
const std::string kSpeed = "[speed]\nconstant_mps = 20.0\n";

TEST(ScenarioErrors, NameTheKeyAndValue) {
  // Sanity: the skeleton itself loads.
  EXPECT_NO_THROW((void)load_scenario_file(write_file("bad", kHead + kRoad + kSpeed).string()));
  expect_rejected("bad", kHead + "bogus = 1\n" + kRoad + kSpeed, {"scenario.bogus", "unknown key"});
  expect_rejected("bad", kHead + kRoad + kSpeed + "[weather]\nrain = true\n", {"weather", "unknown key"});
  expect_rejected("other", kHead + kRoad + kSpeed, {"scenario.name", "\"bad\"", "other"});
  expect_rejected("bad",
                  kHead + "[road]\ntype = \"segments\"\n[[segment]]\ntype = \"straight\"\nlength_m = -5\n" + kSpeed,
                  {"segment[0].length_m", "-5", "> 0"});
  expect_rejected(
      "bad", kHead + kRoad + "[[segment]]\ntype = \"arc\"\nlength_m = 50\nradius_m = 400\nturn = \"left\"\n" + kSpeed,
      {"segment[1].radius_m", "400", "clothoid"});
  expect_rejected(
      "bad",
      kHead + kRoad + "[[segment]]\ntype = \"clothoid\"\nlength_m = 50\nend_radius_m = 400\nturn = \"up\"\n" + kSpeed,
      {"segment[1].turn", "\"up\"", "left, right"});
  expect_rejected("bad", kHead + kRoad + "[[segment]]\ntype = \"spiral\"\nlength_m = 5\n" + kSpeed,
                  {"segment[1].type", "\"spiral\""});
  expect_rejected("bad",
                  kHead + "[road]\ntype = \"segments\"\n[[segment]]\ntype = \"straight\"\nlength_m = 100.0\n" + kSpeed,
                  {"road", "too short"});
  expect_rejected("bad", kHead + kRoad + "[speed]\ntimes_s = [0.0, 2.0, 1.0]\nspeeds_mps = [5.0, 6.0, 7.0]\n",
                  {"speed.times_s", "increasing"});
  expect_rejected("bad", kHead + kRoad + "[speed]\ntimes_s = [0.0, 2.0]\nspeeds_mps = [5.0]\n", {"speed.speeds_mps"});
  expect_rejected("bad", kHead + kRoad + "[speed]\nconstant_mps = -1.0\n", {"speed.constant_mps", "-1"});
  expect_rejected("bad", kHead + kRoad + kSpeed + "[initial]\nlateral_offset_m = 9.0\n",
                  {"initial.lateral_offset_m", "9"});
  expect_rejected("bad", kHead + kRoad + kSpeed + "[[event]]\ntype = \"meteor\"\nstart_s = 1.0\n",
                  {"event[0].type", "\"meteor\""});
  expect_rejected(
      "bad",
      kHead + kRoad + kSpeed +
          "[[event]]\ntype = \"lane_dropout\"\nlines = \"left\"\nstart_s = 1.0\nduration_s = 1.0\nquality = 5\n",
      {"event[0].quality", "5", "0..3"});
  expect_rejected("bad",
                  kHead + kRoad + kSpeed +
                      "[[event]]\ntype = \"driver_torque\"\nstart_s = 9.0\nduration_s = 1.0\ntorque_nm = 2.0\n",
                  {"event[0].start_s", "9"});
  expect_rejected("bad", kHead + kRoad + kSpeed + "[[event]]\ntype = \"eps_fault\"\nstart_s = 1.0\nlatch = true\n",
                  {"event[0].latch", "unknown key"});
  expect_rejected("bad",
                  kHead + kRoad + kSpeed + "[limits]\nmax_lateral_accel_mps2 = 6.0\nmax_lateral_jerk_mps3 = 20.0\n",
                  {"limits", "stress"});
  expect_rejected("bad", "[scenario]\nname = \"bad\"\nduration_s = 5.0\nstress = true\n" + kRoad + kSpeed,
                  {"limits", "relaxed"});
  expect_rejected("bad", kHead + kRoad + kSpeed + "[targets]\nfastest_lap_s = 1.0\n",
                  {"targets.fastest_lap_s", "unknown target"});
  expect_rejected("bad", kHead + kRoad + kSpeed + "[metrics]\nsteady_state_from_m = 300.0\nsteady_state_to_m = 200.0\n",
                  {"metrics.steady_state_to_m", "200"});
  expect_rejected("bad", kHead + "[road]\ntype = \"iso3888_1\"\nvehicle_width_m = 1.86\ngate_margin_m = 0.5\n" + kSpeed,
                  {"road", "gate_margin_m"});
  expect_rejected("bad", kHead + "[road\n", {":"});  // TOML syntax error: file:line:column
}

TEST(ScenarioErrors, UnknownNameListsTheKnownScenarios) {
  try {
    (void)resolve_scenario("no_such_scenario");
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("offset_left_20mps"), std::string::npos) << e.what();
  }
}

// --- [plant] ---------------------------------------------------------------------------------------------------

std::string vehicle_text() {
  std::ifstream in(test::vehicle_config("lincoln_mkz"));
  return std::string(std::istreambuf_iterator<char>(in), {});
}

PlantParams plant_from(const std::string& extra, const std::string& stem = "veh") {
  const fs::path p = write_file(stem, vehicle_text() + "\n" + extra);
  return plant_params(config::load_vehicle_file(p.string()));
}

TEST(PlantParams, DefaultsWhenTheSectionIsAbsent) {
  const PlantParams p = plant_params(config::load_vehicle_file(test::vehicle_config("lincoln_mkz").string()));
  EXPECT_EQ(p.integration_rate_hz, 1000.0);
  EXPECT_EQ(p.friction_coefficient, 1.0);
  EXPECT_EQ(p.steering.natural_frequency_hz, 10.0);
  EXPECT_EQ(p.steering.damping_ratio, 0.7);
  EXPECT_EQ(p.steering.transport_delay_s, 0.02);
  EXPECT_EQ(p.camera.rate_hz, 20.0);
  EXPECT_EQ(p.camera.latency_s, 0.06);
  EXPECT_EQ(p.camera.view_range_m, 60.0);
  EXPECT_EQ(p.motion.rate_hz, 100.0);
}

TEST(PlantParams, ReadsEveryKey) {
  const PlantParams p = plant_from(
      "[plant]\nintegration_rate_hz = 2000\nlow_speed_mps = 0.5\nlka_switch_rate_hz = 10\n"
      "[plant.tyre]\nfriction_coefficient = 0.6\nshape_factor_c = 1.4\ncurvature_factor_e = -0.5\n"
      "[plant.steering]\nnatural_frequency_hz = 6.0\ndamping_ratio = 0.9\ntransport_delay_s = 0.03\n"
      "driver_compliance_deg_per_nm = 2.0\nstatus_rate_hz = 50\nangle_sensor_offset_deg = -0.75\n"
      "[plant.camera]\nrate_hz = 30\nlatency_s = 0.08\nview_range_m = 80\nc0_noise_std_m = 0.03\n"
      "c1_noise_std_rad = 0.002\nc2_noise_std_per_m = 2e-5\nc3_noise_std_per_m2 = 3e-7\nsample_spacing_m = 0.5\n"
      "[plant.motion_sensor]\nrate_hz = 100\nlatency_s = 0.005\nspeed_noise_std_mps = 0.1\n"
      "yaw_rate_noise_std_rad_s = 0.01\nyaw_rate_bias_rad_s = -0.003\n"
      "[plant.environment]\ncrosswind_force_n = -600\ncrosswind_centre_of_pressure_m = 0.4\nbank_percent = 4\n");
  EXPECT_EQ(p.integration_rate_hz, 2000.0);
  EXPECT_EQ(p.low_speed_mps, 0.5);
  EXPECT_EQ(p.lka_switch_rate_hz, 10.0);
  EXPECT_EQ(p.friction_coefficient, 0.6);
  EXPECT_EQ(p.tyre.shape_factor_c, 1.4);
  EXPECT_EQ(p.tyre.curvature_factor_e, -0.5);
  EXPECT_EQ(p.steering.natural_frequency_hz, 6.0);
  EXPECT_EQ(p.steering.damping_ratio, 0.9);
  EXPECT_EQ(p.steering.transport_delay_s, 0.03);
  EXPECT_NEAR(p.steering.driver_compliance_rad_per_nm, 2.0 * 3.14159265358979323846 / 180.0, 1e-15);
  EXPECT_EQ(p.steering.status_rate_hz, 50.0);
  EXPECT_NEAR(p.steering.angle_sensor_offset_rad, -0.75 * 3.14159265358979323846 / 180.0, 1e-15);
  EXPECT_EQ(p.camera.rate_hz, 30.0);
  EXPECT_EQ(p.camera.c2_noise_std_per_m, 2e-5);
  EXPECT_EQ(p.camera.c3_noise_std_per_m2, 3e-7);
  EXPECT_EQ(p.side_load.crosswind_force_n, -600.0);
  EXPECT_EQ(p.side_load.crosswind_arm_m, 0.4);
  EXPECT_EQ(p.side_load.bank_slope, 0.04);
  EXPECT_EQ(p.camera.latency_s, 0.08);
  EXPECT_EQ(p.camera.view_range_m, 80.0);
  EXPECT_EQ(p.camera.c0_noise_std_m, 0.03);
  EXPECT_EQ(p.camera.c1_noise_std_rad, 0.002);
  EXPECT_EQ(p.camera.sample_spacing_m, 0.5);
  EXPECT_EQ(p.motion.latency_s, 0.005);
  EXPECT_EQ(p.motion.speed_noise_std_mps, 0.1);
  EXPECT_EQ(p.motion.yaw_rate_noise_std_rad_s, 0.01);
  EXPECT_EQ(p.motion.yaw_rate_bias_rad_s, -0.003);
}

void expect_plant_rejected(const std::string& extra, const std::vector<std::string>& needles) {
  try {
    (void)plant_from(extra);
    FAIL() << "accepted:\n" << extra;
  } catch (const config::ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("veh.toml"), std::string::npos) << msg;
    for (const auto& n : needles) EXPECT_NE(msg.find(n), std::string::npos) << "missing '" << n << "' in: " << msg;
  }
}

TEST(PlantParams, BadValuesNameTheKey) {
  expect_plant_rejected("[plant]\nintegration_rate_hz = 500\n", {"plant.integration_rate_hz", "500", "[1000, 100000]"});
  expect_plant_rejected("[plant]\nsolver = \"euler\"\n", {"plant.solver", "unknown key"});
  expect_plant_rejected("[plant.camera]\nrate_hz = 0.5\n", {"plant.camera.rate_hz", "0.5", "[1, 100]"});
  expect_plant_rejected("[plant.motion_sensor]\nrate_hz = 30\n", {"plant.motion_sensor.rate_hz", "30", "whole steps"});
  expect_plant_rejected("[plant.steering]\nangle_sensor_offset_deg = 12\n",
                        {"plant.steering.angle_sensor_offset_deg", "12", "[-10, 10]"});
  expect_plant_rejected("[plant.environment]\nbank_percent = 20\n", {"plant.environment.bank_percent", "20"});
  expect_plant_rejected("[plant.environment]\ngust = 1\n", {"plant.environment.gust", "unknown key"});
  expect_plant_rejected("[plant.camera]\nfov_deg = 50\n", {"plant.camera.fov_deg", "unknown key"});
  expect_plant_rejected("[plant.camera]\nc0_noise_std_m = -0.1\n", {"plant.camera.c0_noise_std_m", "-0.1"});
  expect_plant_rejected("[plant.tyre]\nfriction_coefficient = 0.0\n", {"plant.tyre.friction_coefficient", "0"});
  expect_plant_rejected("[plant.tyre]\nshape_factor_c = 2.5\n", {"plant.tyre.shape_factor_c", "2.5"});
  expect_plant_rejected("[plant.steering]\nnatural_frequency_hz = 200.0\n",
                        {"plant.steering.natural_frequency_hz", "200", "integration_rate_hz"});
  expect_plant_rejected("[plant.steering]\ndamping_ratio = \"high\"\n", {"plant.steering.damping_ratio", "number"});
  expect_plant_rejected("[plant.motion_sensor]\nyaw_rate_bias_rad_s = nan\n",
                        {"plant.motion_sensor.yaw_rate_bias_rad_s", "finite"});
  expect_plant_rejected("[plant]\ntyre = 3\n", {"plant.tyre", "table"});
}

TEST(PlantParams, SteeringIsInAngleModeByDefault) {
  const PlantParams p = plant_params(config::load_vehicle_file(test::vehicle_config("lincoln_mkz").string()));
  EXPECT_EQ(p.steering.mode, SteeringMode::kAngle);
}

TEST(PlantParams, ReadsTheTorqueEpsKeys) {
  const PlantParams p = plant_from(
      "[plant.steering]\nmode = \"torque\"\ntransport_delay_s = 0.03\nangle_sensor_offset_deg = 0.5\n"
      "[plant.steering.torque]\ninertia_kgm2 = 0.04\ndamping_nm_s_per_rad = 0.6\n"
      "hands_stiffness_nm_per_rad = 0\nhands_damping_nm_s_per_rad = 0\npneumatic_trail_m = 0.03\n"
      "mechanical_trail_m = 0.02\nfull_command_torque_nm = 3\nmotor_bandwidth_hz = 20\n");
  EXPECT_EQ(p.steering.mode, SteeringMode::kTorque);
  const TorqueEpsParams& t = p.steering.torque;
  EXPECT_EQ(t.inertia_kgm2, 0.04);
  EXPECT_EQ(t.damping_nm_s_per_rad, 0.6);
  EXPECT_EQ(t.hands_stiffness_nm_per_rad, 0.0);
  EXPECT_EQ(t.hands_damping_nm_s_per_rad, 0.0);
  EXPECT_EQ(t.pneumatic_trail_m, 0.03);
  EXPECT_EQ(t.mechanical_trail_m, 0.02);
  EXPECT_EQ(t.full_command_torque_nm, 3.0);
  EXPECT_EQ(t.motor_bandwidth_hz, 20.0);
  const auto vehicle = config::load_vehicle_file(test::vehicle_config("lincoln_mkz").string()).vehicle;
  const TorqueEpsParams e = torque_eps_params(p, vehicle);
  EXPECT_EQ(e.transport_delay_s, 0.03);
  EXPECT_NEAR(e.angle_sensor_offset_rad, 0.5 * 3.14159265358979323846 / 180.0, 1e-15);
  EXPECT_EQ(e.steering_ratio, vehicle.steering_ratio);
  EXPECT_EQ(e.max_swa_rad, vehicle.max_swa_rad);
}

TEST(PlantParams, BadTorqueEpsValuesNameTheKey) {
  expect_plant_rejected("[plant.steering]\nmode = \"current\"\n", {"plant.steering.mode", "current"});
  expect_plant_rejected("[plant.steering]\nmode = \"torque\"\n[plant.steering.torque]\ninertia_kgm2 = 0.001\n",
                        {"plant.steering.torque.inertia_kgm2", "0.001", "[0.005, 1]"});
  expect_plant_rejected("[plant.steering]\nmode = \"torque\"\n[plant.steering.torque]\nfriction_nm = 1\n",
                        {"plant.steering.torque.friction_nm", "unknown key"});
  expect_plant_rejected("[plant.steering]\nmode = \"torque\"\n[plant.steering.torque]\npneumatic_trail_m = \"x\"\n",
                        {"plant.steering.torque.pneumatic_trail_m", "number"});
  expect_plant_rejected("[plant.steering]\nmode = \"torque\"\n[plant.steering.torque]\nfull_command_torque_nm = 80\n",
                        {"plant.steering.torque.full_command_torque_nm", "80", "[0.1, 50]"});
  // Light and heavily damped: (20 + 0.2) / 0.005 = 4040 1/s, 4 per 1 ms step.
  expect_plant_rejected(
      "[plant.steering]\nmode = \"torque\"\n[plant.steering.torque]\ninertia_kgm2 = 0.005\n"
      "damping_nm_s_per_rad = 20\n",
      {"plant.steering.torque.inertia_kgm2", "0.005", "too small", "integration_rate_hz = 1000"});
  // Keys of the other mode have no effect there, so they are refused.
  expect_plant_rejected("[plant.steering.torque]\ninertia_kgm2 = 0.04\n",
                        {"plant.steering.torque", "mode = \"torque\" only"});
  expect_plant_rejected("[plant.steering]\nmode = \"torque\"\nnatural_frequency_hz = 8\n",
                        {"plant.steering.natural_frequency_hz", "8", "mode = \"angle\" only"});
}

}  // namespace
}  // namespace latctl::plant
