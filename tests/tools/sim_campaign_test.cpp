// The robustness campaign: the draw (inside the documented ranges, covering them, a case depending only on the seed
// and its index), what a case changes (the plant's car and conditions, never the controller's configuration), the
// roads it builds (checked against hand calculation), the metrics on hand-made traces, the distribution against
// numpy's default percentile, determinism (the same seed gives a byte-identical campaign.json with one or two
// threads; another seed another one) and the CLI's answers to bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <unistd.h>

#include "latctl/core/outputs.hpp"
#include "latctl/plant/road.hpp"
#include "latctl/plant/single_track.hpp"
#include "latctl/sim/campaign.hpp"
#include "support/test_paths.hpp"

namespace latctl::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

const SimSetup& setup() {
  static const SimSetup s = load_sim_setup(test::vehicle_config("lincoln_mkz").string());
  return s;
}

void expect_same_case(const CampaignCase& a, const CampaignCase& b) {
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.road, b.road);
  EXPECT_EQ(a.speed_mps, b.speed_mps);
  EXPECT_EQ(a.radius_m, b.radius_m);
  EXPECT_EQ(a.mass_scale, b.mass_scale);
  EXPECT_EQ(a.cf_scale, b.cf_scale);
  EXPECT_EQ(a.cr_scale, b.cr_scale);
  EXPECT_EQ(a.friction, b.friction);
  EXPECT_EQ(a.camera_rate_hz, b.camera_rate_hz);
  EXPECT_EQ(a.yaw_rate_bias_rad_s, b.yaw_rate_bias_rad_s);
  EXPECT_EQ(a.crosswind_force_n, b.crosswind_force_n);
  EXPECT_EQ(a.bank_percent, b.bank_percent);
  EXPECT_EQ(a.straight_speed_mps, b.straight_speed_mps);
}

TEST(Campaign, ACaseDependsOnlyOnTheSeedAndItsIndex) {
  const std::vector<CampaignCase> ten = draw_campaign(10, 7);
  const std::vector<CampaignCase> fifty = draw_campaign(50, 7);
  ASSERT_EQ(ten.size(), 10u);
  ASSERT_EQ(fifty.size(), 50u);
  for (std::size_t i = 0; i < ten.size(); ++i) expect_same_case(ten[i], fifty[i]);
  const std::vector<CampaignCase> other = draw_campaign(10, 8);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < ten.size(); ++i) differ += ten[i].mass_scale != other[i].mass_scale ? 1 : 0;
  EXPECT_EQ(differ, 10u);
}

// Every drawn value inside its documented range, and the ranges covered: over 2000 draws each uniform's extremes
// come within 2 % of the range's ends (a miss has probability about 2 (0.98)^2000, 1e-17).
TEST(Campaign, DrawsStayInsideTheDocumentedRangesAndCoverThem) {
  const std::vector<CampaignCase> cases = draw_campaign(2000, 11);
  struct Span {
    const char* name;
    double lo;
    double hi;
    double (*get)(const CampaignCase&);
  };
  const Span spans[] = {
      {"mass", 0.8, 1.2, [](const CampaignCase& c) { return c.mass_scale; }},
      {"yaw inertia", 0.75, 1.25, [](const CampaignCase& c) { return c.yaw_inertia_scale; }},
      {"cf", 0.75, 1.25, [](const CampaignCase& c) { return c.cf_scale; }},
      {"cr", 0.75, 1.25, [](const CampaignCase& c) { return c.cr_scale; }},
      {"friction", 0.4, 1.0, [](const CampaignCase& c) { return c.friction; }},
      {"eps delay", 0.0, 0.06, [](const CampaignCase& c) { return c.eps_delay_s; }},
      {"eps bandwidth", 5.0, 12.0, [](const CampaignCase& c) { return c.eps_bandwidth_hz; }},
      {"camera rate", 10.0, 30.0, [](const CampaignCase& c) { return c.camera_rate_hz; }},
      {"camera latency", 0.04, 0.12, [](const CampaignCase& c) { return c.camera_latency_s; }},
      {"yaw-rate bias", -0.01, 0.01, [](const CampaignCase& c) { return c.yaw_rate_bias_rad_s; }},
      {"swa offset", -1.0, 1.0, [](const CampaignCase& c) { return c.swa_offset_deg; }},
      {"bank", -4.0, 4.0, [](const CampaignCase& c) { return c.bank_percent; }},
      {"straight speed", 15.0, 33.0, [](const CampaignCase& c) { return c.straight_speed_mps; }},
  };
  for (const Span& s : spans) {
    double lo = 1e300;
    double hi = -1e300;
    for (const CampaignCase& c : cases) {
      lo = std::min(lo, s.get(c));
      hi = std::max(hi, s.get(c));
    }
    const double tol = 0.02 * (s.hi - s.lo);
    EXPECT_GE(lo, s.lo) << s.name;
    EXPECT_LE(hi, s.hi) << s.name;
    EXPECT_LT(lo, s.lo + tol) << s.name;
    EXPECT_GT(hi, s.hi - tol) << s.name;
  }
  // Crosswind: 0.5 rho CyA w^2 with w up to 20 m/s, rho 1.2, CyA 3 m^2: |F| <= 720 N, both signs.
  double fmin = 0.0;
  double fmax = 0.0;
  std::size_t curves = 0;
  std::size_t straights = 0;
  std::size_t lane_changes = 0;
  for (const CampaignCase& c : cases) {
    fmin = std::min(fmin, c.crosswind_force_n);
    fmax = std::max(fmax, c.crosswind_force_n);
    if (c.road == "curve") {
      ++curves;
      // R 100 m at 15 m/s to R 800 m at 33 m/s: |R| = 100 8^u, v = 15 + 18 u for one u.
      const double u = std::log(std::fabs(c.radius_m) / 100.0) / std::log(8.0);
      EXPECT_GE(u, -1e-12);
      EXPECT_LE(u, 1.0 + 1e-12);
      EXPECT_NEAR(c.speed_mps, 15.0 + 18.0 * u, 1e-9);
    } else if (c.road == "straight") {
      ++straights;
    } else if (c.road == "lane_change") {
      ++lane_changes;
      EXPECT_GE(std::fabs(c.lane_change_accel_mps2), 1.0);
      EXPECT_LE(std::fabs(c.lane_change_accel_mps2), 2.5);
    } else {
      const auto& roads = campaign_suite_roads();
      EXPECT_NE(std::find(roads.begin(), roads.end(), c.road), roads.end()) << c.road;
    }
  }
  EXPECT_LE(fmax, 720.0 + 1e-9);
  EXPECT_GE(fmin, -720.0 - 1e-9);
  EXPECT_GT(fmax, 600.0);
  EXPECT_LT(fmin, -600.0);
  // Road shares 15 / 40 / 10 / 35 %: binomial standard deviations on 2000 draws are 0.8 / 1.1 / 0.7 / 1.1 points.
  EXPECT_NEAR(static_cast<double>(straights) / 2000.0, 0.15, 0.04);
  EXPECT_NEAR(static_cast<double>(curves) / 2000.0, 0.40, 0.05);
  EXPECT_NEAR(static_cast<double>(lane_changes) / 2000.0, 0.10, 0.04);
}

TEST(Campaign, ACaseChangesThePlantNeverTheControllersConfiguration) {
  CampaignCase c;
  c.mass_scale = 1.2;
  c.yaw_inertia_scale = 0.8;
  c.cf_scale = 0.75;
  c.cr_scale = 1.1;
  c.friction = 0.5;
  c.eps_delay_s = 0.05;
  c.eps_bandwidth_hz = 6.0;
  c.camera_rate_hz = 13.0;
  c.camera_latency_s = 0.11;
  c.yaw_rate_bias_rad_s = 0.007;
  c.swa_offset_deg = -0.8;
  c.crosswind_force_n = -500.0;
  c.crosswind_arm_m = 0.3;
  c.bank_percent = 3.0;
  const SimSetup& n = setup();
  const SimSetup s = case_setup(n, c, true);
  ASSERT_TRUE(s.plant_vehicle.has_value());
  EXPECT_DOUBLE_EQ(s.plant_vehicle->mass_kg, 1.2 * n.vehicle.mass_kg);
  EXPECT_DOUBLE_EQ(s.plant_vehicle->yaw_inertia_kgm2, 0.8 * n.vehicle.yaw_inertia_kgm2);
  EXPECT_DOUBLE_EQ(s.plant_vehicle->cf_axle_n_per_rad, 0.75 * n.vehicle.cf_axle_n_per_rad);
  EXPECT_DOUBLE_EQ(s.plant_vehicle->cr_axle_n_per_rad, 1.1 * n.vehicle.cr_axle_n_per_rad);
  // The controller keeps the vehicle file's car; only the measured camera latency is configured.
  EXPECT_EQ(s.vehicle.mass_kg, n.vehicle.mass_kg);
  EXPECT_EQ(s.vehicle.cf_axle_n_per_rad, n.vehicle.cf_axle_n_per_rad);
  EXPECT_EQ(s.controller.camera_latency_s, 0.11);
  EXPECT_EQ(s.plant.friction_coefficient, 0.5);
  EXPECT_EQ(s.plant.steering.transport_delay_s, 0.05);
  EXPECT_EQ(s.plant.steering.natural_frequency_hz, 6.0);
  EXPECT_EQ(s.plant.camera.rate_hz, 13.0);
  EXPECT_EQ(s.plant.camera.latency_s, 0.11);
  EXPECT_EQ(s.plant.motion.yaw_rate_bias_rad_s, 0.007);
  EXPECT_NEAR(s.plant.steering.angle_sensor_offset_rad, -0.8 * kPi / 180.0, 1e-15);
  EXPECT_EQ(s.plant.side_load.crosswind_force_n, -500.0);
  EXPECT_EQ(s.plant.side_load.bank_slope, 0.03);
  // The noise-only straight: the same car and sensors, no bias, offset, wind or bank.
  const SimSetup q = case_setup(n, c, false);
  EXPECT_EQ(q.plant_vehicle->mass_kg, s.plant_vehicle->mass_kg);
  EXPECT_EQ(q.plant.camera.c0_noise_std_m, s.plant.camera.c0_noise_std_m);
  EXPECT_EQ(q.plant.motion.yaw_rate_noise_std_rad_s, s.plant.motion.yaw_rate_noise_std_rad_s);
  EXPECT_EQ(q.plant.motion.yaw_rate_bias_rad_s, 0.0);
  EXPECT_EQ(q.plant.steering.angle_sensor_offset_rad, 0.0);
  EXPECT_EQ(q.plant.side_load.crosswind_force_n, 0.0);
  EXPECT_EQ(q.plant.side_load.bank_slope, 0.0);
}

TEST(Campaign, TheLaneChangeMovesTheRoadOneLaneAtTheDrawnAcceleration) {
  CampaignCase c;
  c.road = "lane_change";
  c.speed_mps = 15.0;
  c.lane_change_accel_mps2 = -2.5;
  const plant::Scenario sc = case_scenario(c, nullptr);
  const plant::Road road = sc.road();
  // Peak curvature a / v^2; four clothoids 0 -> k -> 0 -> -k -> 0 of length L move the centre line by 2 k L^2
  // (small heading: here k L = 0.14 rad, sin differs from its argument by 0.3 %).
  const double k = -2.5 / 225.0;
  double peak = 0.0;
  for (std::size_t i = 0; i < road.segment_count(); ++i) {
    peak = std::max(peak, std::fabs(road.curvature_at(road.segment_start_s(i))));
  }
  EXPECT_NEAR(peak, std::fabs(k), 1e-9 * std::fabs(k));
  EXPECT_NEAR(road.curvature_at(road.segment_start_s(2)), k, 1e-12);
  const plant::RoadPoint end = road.at(road.length_m());
  EXPECT_NEAR(end.y_m, -3.6, 3.6 * 0.01);
  EXPECT_NEAR(end.heading_rad, 0.0, 1e-9);
  // The manoeuvre starts 6 s in: after the transient the metrics leave out.
  EXPECT_EQ(road.curvature_at(sc.initial.s_m + 6.0 * 15.0 - 0.5), 0.0);

  CampaignCase r;
  r.road = "curve";
  r.radius_m = -250.0;
  r.speed_mps = 22.0;
  const plant::Scenario arc = case_scenario(r, nullptr);
  EXPECT_NEAR(arc.road().curvature_at(arc.initial.s_m + 100.0), -1.0 / 250.0, 1e-15);
  ASSERT_TRUE(arc.steady_state.has_value());
  // The last 10 s of the 25 s run.
  EXPECT_NEAR(arc.steady_state->to_s_m - arc.steady_state->from_s_m, 10.0 * 22.0, 1e-9);
  EXPECT_EQ(arc.duration_s, 25.0);
}

std::vector<TraceRow> ramp_rows(double rate_deg_s, double duration_s) {
  std::vector<TraceRow> rows;
  for (int i = 0; i <= static_cast<int>(std::lround(duration_s / 0.01)); ++i) {
    TraceRow r;
    r.t_s = 0.01 * i;
    r.swa_cmd_ctrl_deg = rate_deg_s * r.t_s;
    r.swa_cmd_deg = std::round(10.0 * r.swa_cmd_ctrl_deg) / 10.0;  // the wire column: the rate does not read it
    r.steer_request = true;
    r.speed_bus_mps = 20.0;
    rows.push_back(r);
  }
  return rows;
}

TEST(Campaign, CommandRateIsTheRmsOfTheControllersCommandDifferences) {
  EXPECT_NEAR(command_rate_rms_deg_s(ramp_rows(1.5, 10.0), 5.0), 1.5, 1e-9);
  // A 1 Hz sine of amplitude A: rate amplitude 2 pi A, rms 2 pi A / sqrt 2 (over whole periods; 100 samples each).
  std::vector<TraceRow> rows = ramp_rows(0.0, 15.0);
  for (TraceRow& r : rows) r.swa_cmd_ctrl_deg = 0.5 * std::sin(2.0 * kPi * r.t_s);
  EXPECT_NEAR(command_rate_rms_deg_s(rows, 5.0), 2.0 * kPi * 0.5 / std::sqrt(2.0), 0.01);
}

TEST(Campaign, TheAngleLimitedShareCountsTheCyclesAtTheLimit) {
  LimitModel limits;
  limits.vehicle = setup().vehicle;
  std::vector<TraceRow> rows = ramp_rows(0.0, 15.0);
  const double limit = limits.angle_deg(20.0);
  // From 5 s on: 7 s inside the band (0.1 deg short of the limit), 3 s well below it.
  for (TraceRow& r : rows) r.swa_cmd_ctrl_deg = r.t_s < 12.0 - 1e-9 ? -(limit - 0.1) : 0.5 * limit;
  RunResult road;
  road.trace = rows;
  RunResult straight;
  straight.trace = ramp_rows(0.0, 15.0);
  const CampaignMetrics m = campaign_metrics(road, straight, limits);
  EXPECT_NEAR(m.angle_limited_share, 700.0 / 1001.0, 1e-12);
  EXPECT_EQ(m.steering_share, 1.0);
  EXPECT_EQ(m.straight_swa_rate_rms_deg_s, 0.0);
  // No request from 10 s on (rows 10.00 .. 15.00): 500 of the 1001 rows steer, every one of them at the limit.
  for (TraceRow& r : road.trace) r.steer_request = r.t_s < 10.0 - 1e-9;
  const CampaignMetrics h = campaign_metrics(road, straight, limits);
  EXPECT_NEAR(h.steering_share, 500.0 / 1001.0, 1e-12);
  EXPECT_EQ(h.angle_limited_share, 1.0);
}

// The firmware's limit_active bit in steering cycles from 5 s on, except those at the angle limit (the angle
// limiter sets the same bit): the rate limiter's share, for the road run and the noise-only straight separately.
TEST(Campaign, TheRateLimitedShareCountsLimitActiveCyclesAwayFromTheAngleLimit) {
  LimitModel limits;
  limits.vehicle = setup().vehicle;
  const double limit = limits.angle_deg(20.0);
  const std::uint16_t active = core::fault_bit::limit_active;
  std::vector<TraceRow> rows = ramp_rows(0.0, 15.0);  // rows 500 .. 1500 are from 5 s on: 1001 of them
  for (std::size_t i = 0; i < rows.size(); ++i) {
    TraceRow& r = rows[i];
    if (i < 500) r.fault_bits = active;                       // before 5 s: not counted
    if (i >= 500 && i < 800) r.fault_bits = active;           // 300 rate-limited cycles
    if (i >= 800 && i < 900) r.fault_bits = active | 0x0001;  // 100 more, other bits beside it
    if (i >= 900 && i < 1000) r.fault_bits = 0x0001;          // other bits alone: not counted
    if (i >= 1000 && i < 1100) {                              // at the angle limit: the angle limiter's
      r.fault_bits = active;
      r.swa_cmd_ctrl_deg = -(limit - 0.1);
    }
    if (i >= 1100 && i < 1200) {  // the bit, but the request off: not a steering cycle at all
      r.fault_bits = active;
      r.steer_request = false;
    }
  }
  EXPECT_NEAR(rate_limited_share(rows, limits), 400.0 / 901.0, 1e-12);

  RunResult road;
  road.trace = rows;
  RunResult straight;
  straight.trace = ramp_rows(0.0, 15.0);
  for (std::size_t i = 1000; i < 1250; ++i) straight.trace[i].fault_bits = active;
  const CampaignMetrics m = campaign_metrics(road, straight, limits);
  EXPECT_NEAR(m.rate_limited_share, 400.0 / 901.0, 1e-12);
  EXPECT_NEAR(m.straight_rate_limited_share, 250.0 / 1001.0, 1e-12);
  EXPECT_EQ(rate_limited_share({}, limits), 0.0);
}

// The MKZ file is neutral steer (lf = lr, Cf = Cr): +20 % front and -20 % rear stiffness make it oversteer with
// Kv = (m / L) lr (1 / (1.2 C) - 1 / (0.8 C)) and a critical speed sqrt(L / -Kv) of 31.95 m/s.
TEST(Campaign, TheCasesCarOversteersWhenItsRearAxleIsTheSofter) {
  CampaignCase c;
  c.cf_scale = 1.2;
  c.cr_scale = 0.8;
  const double m = 2080.0;
  const double l = 2.0 * 1.4224;
  const double cs = 155494.663;
  const double kv = m / l * 1.4224 * (1.0 / (1.2 * cs) - 1.0 / (0.8 * cs));
  EXPECT_NEAR(case_understeer_gradient(setup().vehicle, c), kv, 1e-12);
  const std::optional<double> vc = case_critical_speed_mps(setup().vehicle, c);
  ASSERT_TRUE(vc.has_value());
  EXPECT_NEAR(*vc, std::sqrt(l / -kv), 1e-9);
  EXPECT_NEAR(*vc, 31.95, 0.01);
  c.cf_scale = 0.8;
  c.cr_scale = 1.2;
  EXPECT_GT(case_understeer_gradient(setup().vehicle, c), 0.0);
  EXPECT_FALSE(case_critical_speed_mps(setup().vehicle, c).has_value());
}

// A case beyond the 0.12 m peak bound is put down to the first cause that applies: the controller mostly not
// steering, then the angle limit shaping a tenth of its steering cycles, then the car's sign of Kv.
TEST(Campaign, ACaseBeyondThePeakBoundIsPutDownToTheFirstCauseThatApplies) {
  CampaignMetrics m;
  m.steering_share = 1.0;
  m.peak_error_m = 0.12;
  EXPECT_EQ(case_outcome(m, -1e-3), CaseOutcome::kHeld);  // the bound itself is held
  m.steering_share = 0.2;
  m.angle_limited_share = 1.0;
  EXPECT_EQ(case_outcome(m, -1e-3), CaseOutcome::kHeld);  // held whatever else happened
  m.peak_error_m = 0.1201;
  EXPECT_EQ(case_outcome(m, -1e-3), CaseOutcome::kNotSteering);
  m.steering_share = 0.5;  // steering half the time is steering
  EXPECT_EQ(case_outcome(m, -1e-3), CaseOutcome::kAtAngleLimit);
  m.angle_limited_share = 0.1;
  EXPECT_EQ(case_outcome(m, 1e-3), CaseOutcome::kAtAngleLimit);
  m.angle_limited_share = 0.099;
  EXPECT_EQ(case_outcome(m, -1e-3), CaseOutcome::kOversteer);
  EXPECT_EQ(case_outcome(m, 1e-3), CaseOutcome::kUndersteer);
  EXPECT_EQ(case_outcome(m, 0.0), CaseOutcome::kUndersteer);  // neutral steer is not unstable
  EXPECT_STREQ(to_string(CaseOutcome::kHeld), "held");
  EXPECT_STREQ(to_string(CaseOutcome::kNotSteering), "not_steering");
  EXPECT_STREQ(to_string(CaseOutcome::kAtAngleLimit), "at_angle_limit");
  EXPECT_STREQ(to_string(CaseOutcome::kOversteer), "oversteer");
  EXPECT_STREQ(to_string(CaseOutcome::kUndersteer), "understeer");
}

// The steady demand of a constant road, checked against the plant's own forward equations: at the demanded wheel
// angle (the command less the sensor's offset, over the ratio), the lateral velocity it reports and r = v kappa,
// the plant's vy' and r' vanish. And against the linear single-track's steady state where the tyres are linear.
TEST(Campaign, TheSteadyDemandIsWhereThePlantsEquationsComeToRest) {
  CampaignCase c;
  c.road = "curve";
  c.speed_mps = 22.0;
  c.radius_m = -240.0;
  c.mass_scale = 1.15;
  c.yaw_inertia_scale = 0.9;
  c.cf_scale = 0.8;
  c.cr_scale = 1.1;
  c.friction = 0.7;
  c.tyre_shape_c = 1.4;
  c.tyre_curvature_e = -0.3;
  c.swa_offset_deg = 0.7;
  c.crosswind_force_n = 450.0;
  c.crosswind_arm_m = 0.3;
  c.bank_percent = -3.0;
  const SteadyDemand d = steady_demand(setup(), c);
  ASSERT_TRUE(d.constant_road);
  ASSERT_FALSE(d.beyond_friction);
  const SimSetup s = case_setup(setup(), c, true);
  const core::VehicleParams car = *s.plant_vehicle;
  plant::SingleTrackOptions o;
  o.friction_coefficient = c.friction;
  o.shape = s.plant.tyre;
  o.side_load = s.plant.side_load;
  const plant::SingleTrack plant_car(car, o);
  plant::VehicleState x;
  x.vx_mps = c.speed_mps;
  x.vy_mps = d.vy_mps;
  x.r_rad_s = c.speed_mps / c.radius_m;
  const double delta = (d.swa_cmd_deg - c.swa_offset_deg) * kPi / 180.0 / car.steering_ratio;
  const plant::VehicleState dx = plant_car.derivative(x, delta, 0.0);
  EXPECT_NEAR(dx.vy_mps, 0.0, 1e-6);
  EXPECT_NEAR(dx.r_rad_s, 0.0, 1e-6);
  EXPECT_LT(d.swa_cmd_deg, 0.0);  // a right-hand curve
  EXPECT_NEAR(d.angle_limit_deg, limit_model_for(s, case_scenario(c, nullptr)).angle_deg(c.speed_mps), 1e-12);

  // R 2000 m at 20 m/s (0.2 m/s^2), no side load, no offset: linear tyres, delta = L kappa + Kv ay.
  CampaignCase lin;
  lin.road = "curve";
  lin.speed_mps = 20.0;
  lin.radius_m = 2000.0;
  lin.cf_scale = 1.2;
  lin.cr_scale = 0.9;
  const SteadyDemand e = steady_demand(setup(), lin);
  const core::VehicleParams& v = setup().vehicle;
  const double m = v.mass_kg;
  const double l = v.lf_m + v.lr_m;
  const double kv = m / l * (v.lr_m / (1.2 * v.cf_axle_n_per_rad) - v.lf_m / (0.9 * v.cr_axle_n_per_rad));
  const double linear_deg = (l / 2000.0 + kv * 400.0 / 2000.0) * v.steering_ratio * 180.0 / kPi;
  EXPECT_NEAR(e.swa_cmd_deg, linear_deg, 1e-3 * linear_deg);
  EXPECT_FALSE(e.beyond_limits());

  // 4.8 m/s^2 on mu 0.4: no slip angle gives the force (beyond friction, so beyond the limits).
  lin.speed_mps = 22.0;
  lin.radius_m = 100.0;
  lin.friction = 0.4;
  const SteadyDemand f = steady_demand(setup(), lin);
  EXPECT_TRUE(f.beyond_friction);
  EXPECT_TRUE(f.beyond_limits());
  // The same curve on a dry road: L kappa alone is 26.1 deg of steering wheel, and the ISO 3 m/s^2 limit at 22 m/s
  // is 16.2 deg (L a / v^2 through the ratio; the MKZ file is neutral steer).
  lin.friction = 1.0;
  lin.cf_scale = 1.0;
  lin.cr_scale = 1.0;
  const SteadyDemand g = steady_demand(setup(), lin);
  EXPECT_FALSE(g.beyond_friction);
  EXPECT_GT(g.swa_cmd_deg, l / 100.0 * v.steering_ratio * 180.0 / kPi);
  EXPECT_NEAR(g.angle_limit_deg, l * 3.0 / (22.0 * 22.0) * v.steering_ratio * 180.0 / kPi, 1e-9);
  EXPECT_NEAR(g.angle_limit_deg, 16.2, 0.05);
  EXPECT_TRUE(g.beyond_limits());
  // R 400 m at 22 m/s asks 6.5 deg: within.
  lin.radius_m = 400.0;
  EXPECT_FALSE(steady_demand(setup(), lin).beyond_limits());
  // Roads without one steady state.
  lin.road = "lane_change";
  EXPECT_FALSE(steady_demand(setup(), lin).constant_road);
  EXPECT_FALSE(steady_demand(setup(), lin).beyond_limits());
}

// numpy.percentile's default ("linear"): position q (n - 1) between the order statistics.
TEST(Campaign, DistributionIsNumpysLinearPercentile) {
  const Distribution d = distribution({10.0, 1.0, 9.0, 2.0, 8.0, 3.0, 7.0, 4.0, 6.0, 5.0});
  EXPECT_EQ(d.n, 10u);
  EXPECT_DOUBLE_EQ(d.median, 5.5);
  EXPECT_DOUBLE_EQ(d.p95, 9.55);  // position 8.55: 9 + 0.55 (10 - 9)
  EXPECT_EQ(d.max, 10.0);
  const Distribution one = distribution({3.0});
  EXPECT_EQ(one.median, 3.0);
  EXPECT_EQ(one.p95, 3.0);
  EXPECT_EQ(distribution({}).n, 0u);
}

std::string read_file(const std::filesystem::path& p) {
  std::ifstream f(p);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// The same seed: the same bytes, on one thread or two. Four cases with every controller (16 road and 16 straight
// runs); another seed changes them.
TEST(Campaign, SameSeedGivesAByteIdenticalCampaignJsonWithOneOrTwoThreads) {
  CampaignOptions o;
  o.cases = 4;
  o.seed = 5;
  o.jobs = 1;
  const CampaignResult one = run_campaign(setup(), o);
  o.jobs = 2;
  const CampaignResult two = run_campaign(setup(), o);
  const std::string a = campaign_json(one, setup());
  EXPECT_EQ(a, campaign_json(two, setup()));
  ASSERT_EQ(one.metrics.size(), 4u * all_controllers().size());
  EXPECT_EQ(a.find("wall"), std::string::npos);
  // Every run's outcome is its metrics' and its car's, in the JSON per case and counted per controller.
  for (std::size_t c = 0; c < one.cases.size(); ++c) {
    for (std::size_t k = 0; k < one.controllers.size(); ++k) {
      const CampaignMetrics& m = one.at(c, k);
      EXPECT_EQ(m.outcome, case_outcome(m, case_understeer_gradient(setup().vehicle, one.cases[c])));
    }
  }
  EXPECT_NE(a.find("\"cases_by_outcome\""), std::string::npos);
  EXPECT_NE(a.find("\"outcome\": \"" + std::string(to_string(one.at(0, 0).outcome)) + "\""), std::string::npos);
  EXPECT_NE(campaign_markdown(one).find("| peak error after 5 s within 0.12 m | cases |"), std::string::npos);
  o.seed = 6;
  o.cases = 1;
  CampaignOptions p = o;
  p.seed = 5;
  EXPECT_NE(campaign_json(run_campaign(setup(), o), setup()), campaign_json(run_campaign(setup(), p), setup()));
}

TEST(CampaignCli, WritesCampaignJsonAndTableAndRefusesBadInput) {
  const std::string latctl = (test::bin_dir() / "latctl").string();
  const auto dir = std::filesystem::temp_directory_path() / ("latctl_campaign_cli_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "campaign.png") << "a previous run's figure";  // must not survive a run without --plot
  const test::CommandResult ok =
      test::run_command(latctl + " sim --campaign 2 --seed 3 --controllers lqr,stanley --out " + dir.string());
  ASSERT_TRUE(ok.exit_code == 0 || ok.exit_code == 1) << ok.output;
  const std::string js = read_file(dir / "campaign.json");
  EXPECT_NE(js.find("\"cases\": 2"), std::string::npos) << js.substr(0, 400);
  EXPECT_NE(js.find("\"seed\": 3"), std::string::npos);
  EXPECT_NE(js.find("\"stanley\""), std::string::npos);
  EXPECT_EQ(js.find("\"apollo\""), std::string::npos);
  for (const auto& e : std::filesystem::directory_iterator(dir)) {  // no staged temporary (NAME.tmp.PID.N) left
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "campaign.png"));
  EXPECT_NE(read_file(dir / "campaign.md").find("| metric | statistic | lqr | stanley |"), std::string::npos);
  std::filesystem::remove_all(dir);

  const std::string out = " --out " + dir.string();
  const test::CommandResult zero = test::run_command(latctl + " sim --campaign 0" + out);
  EXPECT_EQ(zero.exit_code, 2);
  EXPECT_NE(zero.output.find("--campaign 0"), std::string::npos) << zero.output;
  const test::CommandResult idx = test::run_command(latctl + " sim --campaign 3 --case 3" + out);
  EXPECT_EQ(idx.exit_code, 2);
  EXPECT_NE(idx.output.find("--case 3"), std::string::npos) << idx.output;
  const test::CommandResult alone = test::run_command(latctl + " sim --case 1" + out);
  EXPECT_EQ(alone.exit_code, 2);
  EXPECT_NE(alone.output.find("--case"), std::string::npos) << alone.output;
  const test::CommandResult road = test::run_command(latctl + " sim --campaign 3 --scenario s_curve_30mps" + out);
  EXPECT_EQ(road.exit_code, 2);
  EXPECT_NE(road.output.find("--scenario"), std::string::npos) << road.output;
  const test::CommandResult ctrl = test::run_command(latctl + " sim --campaign 3 --controllers lqr,mpc" + out);
  EXPECT_EQ(ctrl.exit_code, 2);
  EXPECT_NE(ctrl.output.find("mpc"), std::string::npos) << ctrl.output;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace latctl::sim
