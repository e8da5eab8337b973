// Closed loop: the real controller (real LQR gain table from the vehicle files) driving the linear error model of
// docs/theory.md, section 3. Proves the signs (converges from either side and either heading), the feedforward (zero
// steady-state offset on a curve, and not without it) and the dead reckoning (late 20 Hz camera frames).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <deque>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "latctl/config/vehicle_file.hpp"
#include "latctl/core/controller.hpp"
#include "latctl/core/feedforward.hpp"
#include "latctl/core/model.hpp"
#include "latctl/lqr/lqr.hpp"
#include "linear_plant.hpp"
#include "support/test_paths.hpp"

namespace latctl::core {
namespace {

using testing::LinearLanePlant;

constexpr double kT = 0.01;

// The real gain tables of the vehicle files. A constant R = 10 gives gains that the ISO 11270 jerk limit cannot
// follow above ~22 m/s (docs/decisions.md); [lqr] therefore schedules R(v). Where a
// checkout's [lqr] cannot yet express a schedule (no LqrSettings::r_scheduled), the tests solve the same real LQR
// with the file's Q, period and discretisation and R(v) = r * max(1, v / 10 m/s)^6.
template <typename S>
auto file_schedules_r(const S& s, int) -> decltype(s.r_scheduled()) {
  return s.r_scheduled();
}
template <typename S>
bool file_schedules_r(const S&, long) {
  return false;
}

double fallback_r(double r, double v) { return r * std::pow(std::max(1.0, v / 10.0), 6.0); }

struct Vehicle {
  config::VehicleFile file;
  GainTable table;
};

const Vehicle& vehicle(const std::string& name) {
  static std::map<std::string, Vehicle> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    Vehicle v;
    v.file = config::load_vehicle_file(test::vehicle_config(name).string());
    if (file_schedules_r(v.file.lqr, 0)) {
      lqr::fill_table(lqr::generate_gain_grid(v.file.vehicle, v.file.lqr), v.table);
    } else {
      std::vector<double> speeds;
      std::vector<GainRow> rows;
      for (double s : lqr::grid_speeds(v.file.lqr)) {
        config::LqrSettings settings = v.file.lqr;
        settings.r = fallback_r(v.file.lqr.r, s);
        const lqr::DareSolution sol = lqr::solve_at_speed(v.file.vehicle, settings, s);
        speeds.push_back(s);
        rows.push_back({sol.k(0), sol.k(1), sol.k(2), sol.k(3)});
      }
      EXPECT_EQ(v.table.assign(speeds, rows), GainTable::Status::kOk);
      v.table.set_identity({0, v.file.lqr.period_s});
    }
    it = cache.emplace(name, std::move(v)).first;
  }
  return it->second;
}

struct LoopResult {
  double max_abs_e1_tail = 0.0;  // over the last tail_s seconds
  double final_e1 = 0.0;
  double mean_cmd_first_s_deg = 0.0;  // mean command over the first second of steering
  double max_abs_de_d = 0.0;          // max |controller e_d - true e1|
  double max_abs_stale = 0.0;         // max |e1 when the camera frame was taken - e1 now| (what no dead reckoning sees)
  bool left_active = false;           // ever left ACTIVE after engaging
};

// Runs the loop for duration_s. Ideal EPS: the wheel reaches the command at the start of the next period.
// How the emulated camera's frames are stamped: as Inputs defines it (the time the frame arrives, with the latency
// configured), or with the exposure time while the latency is configured too (the latency counted twice).
enum class Stamp { kArrival, kExposure };

// camera_period_cycles / latency_cycles emulate a late, slow camera (1 / 0 = a fresh frame every cycle). The
// controller is told the camera's latency (camera_latency_s = latency_cycles periods).
LoopResult run_loop(LinearLanePlant& plant, const VehicleParams& v, const ControllerParams& params_in,
                    const GainTable& table, double duration_s, double tail_s, int camera_period_cycles = 1,
                    int latency_cycles = 0, Stamp stamp = Stamp::kArrival) {
  ControllerParams params = params_in;
  params.camera_latency_s = latency_cycles * kT;
  Controller ctl;
  EXPECT_EQ(ctl.configure(v, params, table), ConfigureStatus::kOk);
  LoopResult r;
  double swa_deg = 0.0;
  bool engaged = false;
  int steering_cycles = 0;
  double frame_e1 = plant.e(0);
  std::deque<std::pair<double, Vec4>> history;  // (time, state) for the late camera
  LaneLineInput left = plant.line(plant.e, 1.8, 0.0), right = plant.line(plant.e, -1.8, 0.0);
  const int n = static_cast<int>(std::lround(duration_s / kT));
  const int tail_from = n - static_cast<int>(std::lround(tail_s / kT));
  for (int k = 0; k < n; ++k) {
    const double t = k * kT;
    history.emplace_back(t, plant.e);
    if (history.size() > 64) history.pop_front();
    Inputs in = plant.inputs(t, swa_deg);
    if (k % camera_period_cycles == 0 && static_cast<int>(history.size()) > latency_cycles) {
      // The frame exposed latency_cycles ago arrives now.
      const auto& [tf, ef] = history[history.size() - 1 - static_cast<std::size_t>(latency_cycles)];
      const double stamped = stamp == Stamp::kArrival ? t : tf;
      left = plant.line(ef, 1.8, stamped);
      right = plant.line(ef, -1.8, stamped);
      frame_e1 = ef(0);
    }
    r.max_abs_stale = std::max(r.max_abs_stale, std::fabs(frame_e1 - plant.e(0)));
    if (camera_period_cycles > 1 || latency_cycles > 0) {
      in.left_lane = left;
      in.right_lane = right;
    }
    Outputs out;
    ctl.step(in, out);
    if (out.mode == Mode::kActive) engaged = true;
    if (engaged && out.mode != Mode::kActive) r.left_active = true;
    if (out.steer_request) {
      if (steering_cycles < 100) r.mean_cmd_first_s_deg += out.swa_cmd_deg / 100.0;
      ++steering_cycles;
      swa_deg = out.swa_cmd_deg;
    }
    if (out.diag.target_valid && engaged)
      r.max_abs_de_d = std::max(r.max_abs_de_d, std::fabs(out.diag.e_d_m - plant.e(0)));
    plant.step(swa_deg * kRadPerDeg / v.steering_ratio);
    if (k >= tail_from) r.max_abs_e1_tail = std::max(r.max_abs_e1_tail, std::fabs(plant.e(0)));
  }
  r.final_e1 = plant.e(0);
  return r;
}

struct SignCase {
  const char* vehicle;
  double speed_mps;
  double e1_m;
  double e2_rad;
};

class Signs : public ::testing::TestWithParam<SignCase> {};

TEST_P(Signs, ConvergesToTheCentreFromEitherSideAndHeading) {
  const SignCase c = GetParam();
  const Vehicle& veh = vehicle(c.vehicle);
  LinearLanePlant plant(veh.file.vehicle, c.speed_mps, 0.0, kT);
  plant.e << c.e1_m, 0.0, c.e2_rad, 0.0;
  const LoopResult r = run_loop(plant, veh.file.vehicle, ControllerParams{}, veh.table, 25.0, 5.0);
  EXPECT_FALSE(r.left_active);
  EXPECT_LT(r.max_abs_e1_tail, 0.01) << "final e1 " << r.final_e1;
  // From an offset at rest the first second steers towards the centre: left of it (e1 > 0) -> steer right. (From a
  // heading error the return path first brings the lateral speed down, and what that needs in the first second
  // depends on the vehicle's sideslip; convergence is the proof of the sign there.)
  if (c.e1_m != 0.0) {
    EXPECT_LT(r.mean_cmd_first_s_deg * c.e1_m, 0.0) << r.mean_cmd_first_s_deg;
  }
}

std::vector<SignCase> sign_cases() {
  std::vector<SignCase> v;
  for (const char* name : {"lincoln_mkz", "rajamani_sedan"}) {
    for (double speed : {10.0, 20.0, 30.0}) {
      v.push_back({name, speed, 0.5, 0.0});
      v.push_back({name, speed, -0.5, 0.0});
      v.push_back({name, speed, 0.0, 0.05});
      v.push_back({name, speed, 0.0, -0.05});
    }
  }
  return v;
}

std::string sign_name(const ::testing::TestParamInfo<SignCase>& info) {
  const SignCase& c = info.param;
  std::string s = std::string(c.vehicle) + "_" + std::to_string(static_cast<int>(c.speed_mps)) + "mps_";
  if (c.e1_m != 0.0)
    s += c.e1_m > 0 ? "left" : "right";
  else
    s += c.e2_rad > 0 ? "heading_left" : "heading_right";
  return s;
}

INSTANTIATE_TEST_SUITE_P(ClosedLoop, Signs, ::testing::ValuesIn(sign_cases()), sign_name);

// Equilibrium of the linear model under u = -K e (no feedforward) on curvature kappa: the offset the feedforward
// must remove, derived independently of the simulation.
double offset_without_feedforward(const VehicleParams& v, const GainTable& t, double speed, double kappa) {
  const ErrorModel m = error_model(v, speed);
  const Gain k = t.lookup(speed);
  const Mat4 acl = m.a - m.b1 * k;
  const Vec4 ess = acl.fullPivLu().solve(-(m.b2 * speed * kappa));
  return ess(0);
}

// The LQR's equilibrium offset on a straight under a front-wheel misalignment: e_ss = (A - B1 K)^-1 (-B1 bias).
double offset_under_misalignment(const VehicleParams& v, const GainTable& t, double speed, double bias_rad) {
  const ErrorModel m = error_model(v, speed);
  const Mat4 acl = m.a - m.b1 * t.lookup(speed);
  return acl.fullPivLu().solve(-(m.b1 * bias_rad))(0);
}

// The feedforward itself, in the loop docs/theory.md, section 5, describes: the linear model, u = -K e + delta_ff with
// the real LQR gain and the core's feedforward unit, the state measured exactly. Steady-state e1 is zero to machine
// precision with it, and the model's own equilibrium offset without it.
TEST(FeedforwardStage, LinearModelSettlesOnTheCentreOnlyWithFeedforward) {
  for (const char* name : {"lincoln_mkz", "rajamani_sedan"}) {
    const Vehicle& veh = vehicle(name);
    for (double speed : {10.0, 25.0, 35.0}) {
      for (double kappa : {1.0 / 500.0, -1.0 / 250.0}) {
        const Gain k = veh.table.lookup(speed);
        const double ff = feedforward_front_angle_rad(veh.file.vehicle, k, speed, kappa);
        LinearLanePlant with(veh.file.vehicle, speed, kappa, kT);
        LinearLanePlant without(veh.file.vehicle, speed, kappa, kT);
        for (int i = 0; i < 12000; ++i) {
          with.step(-(k * with.e).value() + ff);
          without.step(-(k * without.e).value());
        }
        EXPECT_LE(std::fabs(with.e(0)), 1e-9) << name << " " << speed << " " << kappa;
        const double expected = offset_without_feedforward(veh.file.vehicle, veh.table, speed, kappa);
        EXPECT_GT(std::fabs(expected), 1e-3);  // 7 mm at 10 m/s (stiff gains) up to decimetres at 35 m/s
        EXPECT_NEAR(without.e(0), expected, 1e-6 * std::fabs(expected)) << name << " " << speed << " " << kappa;
      }
    }
  }
}

struct CurveCase {
  const char* vehicle;
  double speed_mps;
  double curvature_per_m;
  double preview_s;
  // The whole controller measures the error with exact kinematics (docs/theory.md, section 6) where the linear model
  // has small-angle ones, and (with preview) reads the curvature of a cubic lane model 2.5 m ahead. Both leave a steady
  // offset of second order in the curvature: the heading-rate term -v kappa beta^2 / 2 (~8e-7 rad/s at R 500, 25 m/s,
  // through k4 / k1 ~ 2e-6 m) and the cubic's curvature error ~ kappa^3 Dx^2 at the preview point
  // (~1.5e-5 m at R 500). Both shrink as kappa^3: at R 1000 without preview the offset is below 1e-6 m on dead
  // reckoning. The Kalman estimator's lane rows are first order in the slope (ċ1 = 2 v c2 - r drops r c1^2, about
  // 3e-6 m here through the gains): 5e-6 m.
  double tolerance_m;
};

class Feedforward : public ::testing::TestWithParam<CurveCase> {};

TEST_P(Feedforward, WholeControllerSettlesOnTheCentreOfAConstantCurveAndNotWithout) {
  const CurveCase c = GetParam();
  const Vehicle& veh = vehicle(c.vehicle);
  ControllerParams p;
  p.preview_time_s = c.preview_s;
  // The return path re-anchors while a no-feedforward offset exceeds return_path_reanchor_m and would never let
  // that case settle; it plays no part in the steady state, so both runs go without it.
  p.return_path_enabled = false;
  // Integral action would remove the no-feedforward offset too (slowly): the comparison is of the LQR and the
  // feedforward alone. The integral has its own tests.
  p.integral_time_s = 0.0;

  LinearLanePlant with(veh.file.vehicle, c.speed_mps, c.curvature_per_m, kT);
  const LoopResult r = run_loop(with, veh.file.vehicle, p, veh.table, 60.0, 5.0);
  EXPECT_FALSE(r.left_active);
  EXPECT_LE(r.max_abs_e1_tail, c.tolerance_m) << "final e1 " << r.final_e1;

  p.feedforward_enabled = false;
  LinearLanePlant without(veh.file.vehicle, c.speed_mps, c.curvature_per_m, kT);
  const LoopResult w = run_loop(without, veh.file.vehicle, p, veh.table, 60.0, 5.0);
  const double expected = offset_without_feedforward(veh.file.vehicle, veh.table, c.speed_mps, c.curvature_per_m);
  EXPECT_GT(std::fabs(expected), 0.05);
  EXPECT_NEAR(w.final_e1, expected, 0.02 * std::fabs(expected)) << "the simulated offset is the model's equilibrium";
}

// Integral action: a steering misalignment of 0.2 deg (front wheel) on a straight road leaves the LQR alone
// with the equilibrium offset e_ss = (A - B1 K)^-1 (-B1 bias), taken from the linear model (0.23 m at 25 m/s);
// with the integral (default time constant and band) it is driven out. 25 m/s, both vehicles.
TEST(IntegralAction, RemovesTheOffsetASteeringMisalignmentLeaves) {
  for (const char* name : {"lincoln_mkz", "rajamani_sedan"}) {
    const Vehicle& veh = vehicle(name);
    const double speed = 25.0;
    const double bias = 0.2 * kRadPerDeg;
    const double expected = offset_under_misalignment(veh.file.vehicle, veh.table, speed, bias);
    ASSERT_GT(std::fabs(expected), 0.01) << name;  // the case must be one the LQR alone visibly loses

    ControllerParams p;
    p.estimator_kalman = false;  // the estimator takes the misalignment up on its own (test below)
    p.integral_time_s = 0.0;
    LinearLanePlant without(veh.file.vehicle, speed, 0.0, kT);
    without.steer_bias_rad = bias;
    const LoopResult w = run_loop(without, veh.file.vehicle, p, veh.table, 60.0, 5.0);
    EXPECT_NEAR(w.final_e1, expected, 0.02 * std::fabs(expected)) << name;

    p.integral_time_s = 4.0;
    LinearLanePlant with(veh.file.vehicle, speed, 0.0, kT);
    with.steer_bias_rad = bias;
    const LoopResult r = run_loop(with, veh.file.vehicle, p, veh.table, 60.0, 5.0);
    EXPECT_FALSE(r.left_active);
    EXPECT_LT(r.max_abs_e1_tail, 0.02 * std::fabs(expected)) << name << " final e1 " << r.final_e1;
  }
}

TEST(IntegralAction, IsClampedSoABiasBeyondItsLimitStaysPartlyUncorrected) {
  // 0.7 deg of misalignment against a 0.5 deg limit: the integral can take out 0.5 deg of it, never more, so the
  // offset left is the LQR's equilibrium for the other 0.2 deg. (0.7 deg stays inside the 0.78 deg front-wheel
  // angle limit of 25 m/s, so the controller can still hold the car.)
  const Vehicle& veh = vehicle("lincoln_mkz");
  const double speed = 25.0;
  const double bias_deg = 0.7;
  const double expected = offset_under_misalignment(veh.file.vehicle, veh.table, speed, (bias_deg - 0.5) * kRadPerDeg);
  ControllerParams p;
  p.estimator_kalman = false;  // the estimator's offset would take up the rest
  p.integral_band_m = 10.0;    // integrate whatever the offset, to reach the clamp
  LinearLanePlant plant(veh.file.vehicle, speed, 0.0, kT);
  plant.steer_bias_rad = bias_deg * kRadPerDeg;
  const LoopResult r = run_loop(plant, veh.file.vehicle, p, veh.table, 90.0, 5.0);
  EXPECT_FALSE(r.left_active);
  EXPECT_NEAR(r.final_e1, expected, 0.02 * std::fabs(expected));
}

// With the Kalman estimator the misalignment needs no integral action: the steering-angle offset in its state takes
// it up (as the angle the sensor reads that the wheel does not have) and the law aims past it. Without either the
// LQR alone would sit at the equilibrium offset (0.23 m at 25 m/s, the test above).
TEST(KalmanEstimator, RemovesTheOffsetASteeringMisalignmentLeavesWithoutIntegralAction) {
  for (const char* name : {"lincoln_mkz", "rajamani_sedan"}) {
    const Vehicle& veh = vehicle(name);
    const double speed = 25.0;
    const double bias = 0.2 * kRadPerDeg;
    const double lqr_alone = offset_under_misalignment(veh.file.vehicle, veh.table, speed, bias);
    ControllerParams p;
    p.estimator_kalman = true;
    p.integral_time_s = 0.0;
    LinearLanePlant plant(veh.file.vehicle, speed, 0.0, kT);
    plant.steer_bias_rad = bias;
    const LoopResult r = run_loop(plant, veh.file.vehicle, p, veh.table, 60.0, 5.0);
    EXPECT_FALSE(r.left_active);
    EXPECT_LT(std::fabs(r.final_e1), 0.05 * std::fabs(lqr_alone)) << name << " final e1 " << r.final_e1;
  }
}

INSTANTIATE_TEST_SUITE_P(ClosedLoop, Feedforward,
                         ::testing::Values(CurveCase{"lincoln_mkz", 25.0, 1.0 / 500.0, 0.1, 5e-5},
                                           CurveCase{"lincoln_mkz", 25.0, -1.0 / 1000.0, 0.0, 5e-6},
                                           CurveCase{"lincoln_mkz", 15.0, 1.0 / 250.0, 0.1, 5e-5},
                                           CurveCase{"rajamani_sedan", 25.0, 1.0 / 500.0, 0.1, 5e-5},
                                           CurveCase{"rajamani_sedan", 20.0, -1.0 / 300.0, 0.1, 5e-5},
                                           CurveCase{"rajamani_sedan", 25.0, 1.0 / 1000.0, 0.0, 5e-6}),
                         [](const ::testing::TestParamInfo<CurveCase>& info) {
                           const CurveCase& c = info.param;
                           return std::string(c.vehicle) + "_" + std::to_string(static_cast<int>(c.speed_mps)) +
                                  (c.curvature_per_m > 0 ? "mps_left_R" : "mps_right_R") +
                                  std::to_string(static_cast<int>(std::lround(1.0 / std::fabs(c.curvature_per_m)))) +
                                  (c.preview_s > 0 ? "_preview" : "_nopreview");
                         });

TEST(DeadReckoning, LateSlowCameraStillConvergesAndTheErrorTracksTheTruth) {
  // Camera at 20 Hz (every 5 cycles), frames 60 ms old. Between frames the error would otherwise step; with dead
  // reckoning the controller's e_d follows the true e1 cycle by cycle.
  const Vehicle& veh = vehicle("lincoln_mkz");
  LinearLanePlant late(veh.file.vehicle, 20.0, 0.0, kT);
  late.e << 0.5, 0.0, 0.0, 0.0;
  const LoopResult r = run_loop(late, veh.file.vehicle, ControllerParams{}, veh.table, 25.0, 5.0, 5, 6);
  EXPECT_FALSE(r.left_active);
  EXPECT_LT(r.max_abs_e1_tail, 0.01);
  // Without dead reckoning the controller would see the error of the frame (up to 110 ms old) instead of now.
  // The dead-reckoned error must be several times closer to the truth; what remains is the vehicle's sideslip
  // velocity, which odometry from speed and yaw rate cannot see.
  EXPECT_GT(r.max_abs_stale, 0.01);
  EXPECT_LT(r.max_abs_de_d, 0.25 * r.max_abs_stale) << r.max_abs_de_d << " vs " << r.max_abs_stale;
}

// Inputs' lane frame time is the time the frame arrived; the controller alone takes the configured camera latency
// off it. A producer that stamps the exposure time instead (what the field's old description said) has the
// latency counted twice: the line is placed where the car was 120 ms before, not 60.
TEST(DeadReckoning, ALaneFrameIsStampedWithItsArrivalAndTheLatencyIsTakenOffOnce) {
  const Vehicle& veh = vehicle("lincoln_mkz");
  LinearLanePlant a(veh.file.vehicle, 20.0, 0.0, kT);
  a.e << 0.5, 0.0, 0.0, 0.0;
  LinearLanePlant b = a;
  const LoopResult arrival = run_loop(a, veh.file.vehicle, ControllerParams{}, veh.table, 10.0, 2.0, 5, 6);
  const LoopResult twice =
      run_loop(b, veh.file.vehicle, ControllerParams{}, veh.table, 10.0, 2.0, 5, 6, Stamp::kExposure);
  std::cout << "max |e_d - e1|: arrival stamps " << arrival.max_abs_de_d << " m, exposure stamps " << twice.max_abs_de_d
            << " m\n";
  EXPECT_LT(arrival.max_abs_de_d, 0.25 * arrival.max_abs_stale);
  EXPECT_GT(twice.max_abs_de_d, 2.0 * arrival.max_abs_de_d);
}

}  // namespace
}  // namespace latctl::core
