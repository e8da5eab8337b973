// The baseline controllers share everything with the firmware but the law. Shown here by giving BaselineController
// a law that is the firmware's LQR law (error at the preview point, gain table, feedforward) and running it beside
// core::Controller configured to match (return path off, inner loop gains 0, so its law is exactly that) on the
// same scripted input streams with lane dropouts, stale signals, driver torque, EPS faults and switch toggles:
// every cycle's command, request bit, mode and fault bits must be identical. Any drift of the wiring (stage order,
// supervisor inputs, hold, ramp-out, limiter) fails it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>

#include "latctl/config/vehicle_file.hpp"
#include "latctl/core/controller.hpp"
#include "latctl/core/feedforward.hpp"
#include "latctl/core/lane_error.hpp"
#include "latctl/core/steady_state.hpp"
#include "latctl/lqr/lqr.hpp"
#include "latctl/sim/baseline_controller.hpp"
#include "support/test_paths.hpp"

namespace latctl::sim {
namespace {

// The firmware's law with its return path disabled (core::Controller::step, steps 4-5).
class FirmwareLqrLaw final : public ControlLaw {
 public:
  FirmwareLqrLaw(const core::VehicleParams& v, const core::ControllerParams& p, const core::GainTable& t)
      : v_(v), p_(p), t_(t) {}
  [[nodiscard]] const char* name() const noexcept override { return "firmware_lqr"; }
  [[nodiscard]] LawOutput compute(const LawInput& in) override {
    LawOutput out;
    const core::Gain k = t_.lookup(in.speed_mps);
    out.k = k;
    if (in.centre == nullptr) return out;
    const double v_ref = std::max(in.speed_mps, 1.0);
    const double kappa_followed = in.centre->curvature(in.speed_mps * p_.preview_time_s) + 0.0 / (v_ref * v_ref);
    const double vy = core::steady_state_lateral_velocity_mps(v_, kappa_followed, in.speed_mps);
    core::LaneError err;
    if (!core::compute_lane_error(*in.centre, in.speed_mps, vy, in.yaw_rate_rps, p_.preview_time_s, err)) return out;
    const double fb = -(k * err.e).value();
    const double ff = p_.feedforward_enabled ? core::feedforward_front_angle_rad(v_, k, in.speed_mps,
                                                                                 err.curvature_per_m + 0.0)
                                             : 0.0;
    out.valid = true;
    out.delta_rad = fb + ff;
    out.delta_ff_rad = ff;
    out.e_d_m = err.e(0);
    out.e_phi_rad = err.e(2);
    out.curvature_per_m = err.curvature_per_m;
    return out;
  }

 private:
  core::VehicleParams v_;
  core::ControllerParams p_;
  const core::GainTable& t_;
};

// A plausible but eventful input stream. The measured angle follows the firmware's last command with a lag, so
// that ACTIVE, RAMP_OUT and the limiter are all exercised.
class Script {
 public:
  explicit Script(std::uint32_t seed) : rng_(seed) {}

  core::Inputs next(int k, double last_cmd_deg) {
    core::Inputs in;
    in.time_s = 0.01 * k + (k > 1500 && k < 1510 ? 0.2 : 0.0);  // a clock jump forward and back
    const auto f = core::Health::fresh;
    in.speed_mps = std::max(0.0, 12.0 + 10.0 * std::sin(0.002 * k) + noise(0.05));
    in.speed_health = chance(0.002) ? core::Health::stale : f;
    in.yaw_rate_rps = 0.02 * std::sin(0.01 * k) + noise(0.002);
    in.yaw_rate_health = f;
    swa_ += 0.3 * (last_cmd_deg - swa_) + driver_deflection_deg(k);
    in.swa_meas_deg = swa_;
    in.swa_rate_meas_deg_s = noise(1.0);
    in.driver_torque_nm = (k % 1000 > 600 && k % 1000 < 700) ? 3.0 : noise(0.2);
    in.eps_state = (k > 2300 && k < 2400) ? core::EpsState::fault : core::EpsState::ready;
    in.eps_health = chance(0.001) ? core::Health::invalid : f;
    in.lka_request = !(k > 2450 && k < 2470);
    in.request_health = f;
    if (k % 5 == 0) {
      frame_time_ = in.time_s - 0.06;
      offset_ = 0.3 * std::sin(0.003 * k) + noise(0.02);
    }
    const bool left_lost = (k % 700) > 400 && (k % 700) < 560;
    const bool right_lost = (k % 900) > 450 && (k % 900) < 650;
    in.left_lane = lane(1.8 - offset_, !left_lost, f);
    in.right_lane = lane(-1.8 - offset_, !right_lost, f);
    return in;
  }

 private:
  double noise(double s) { return std::normal_distribution<double>(0.0, s)(rng_); }
  bool chance(double p) { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < p; }
  double driver_deflection_deg(int k) { return (k % 1000 > 600 && k % 1000 < 700) ? 0.05 : 0.0; }
  core::LaneLineInput lane(double c0, bool seen, core::Health h) {
    core::LaneLineInput l;
    l.c0_m = c0;
    l.c1_rad = 0.01 * std::sin(0.004 * frame_time_);
    l.c2_per_m = 0.0008;
    l.c3_per_m2 = 1e-6;
    l.quality = seen ? 3 : 0;
    l.view_range_m = seen ? 60.0 : 0.0;
    l.frame_time_s = frame_time_;
    l.health = h;
    return l;
  }

  std::mt19937 rng_;
  double swa_ = 0.0;
  double frame_time_ = -1.0;
  double offset_ = 0.0;
};

TEST(BaselineController, WiringIsTheFirmwaresStepForStep) {
  const config::VehicleFile file = config::load_vehicle_file(test::vehicle_config("lincoln_mkz").string());
  core::GainTable table;
  lqr::fill_table(lqr::generate_gain_grid(file.vehicle, file.lqr), table);
  core::ControllerParams p = file.controller;
  p.return_path_enabled = false;
  p.angle_loop_kp = 0.0;
  p.angle_loop_ki_per_s = 0.0;
  p.integral_time_s = 0.0;  // latctl's integral action is part of its law, not of the wiring both share

  std::size_t active_cycles = 0;
  std::size_t ramp_cycles = 0;
  std::size_t limited_cycles = 0;
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    core::Controller fw;
    ASSERT_EQ(fw.configure(file.vehicle, p, table), core::ConfigureStatus::ok);
    BaselineController bl;
    ASSERT_TRUE(bl.configure(file.vehicle, p, std::make_unique<FirmwareLqrLaw>(file.vehicle, p, table)));
    Script script(seed);
    core::Outputs a;
    core::Outputs b;
    for (int k = 0; k < 3000; ++k) {
      const core::Inputs in = script.next(k, a.swa_cmd_deg);
      fw.step(in, a);
      bl.step(in, b);
      ASSERT_EQ(a.mode, b.mode) << "seed " << seed << " cycle " << k;
      ASSERT_EQ(a.steer_request, b.steer_request) << "seed " << seed << " cycle " << k;
      ASSERT_EQ(a.fault_bits, b.fault_bits) << "seed " << seed << " cycle " << k;
      ASSERT_EQ(a.swa_cmd_deg, b.swa_cmd_deg) << "seed " << seed << " cycle " << k;
      ASSERT_EQ(a.diag.swa_limit_deg, b.diag.swa_limit_deg) << "seed " << seed << " cycle " << k;
      active_cycles += a.mode == core::Mode::active;
      ramp_cycles += a.mode == core::Mode::ramp_out;
      limited_cycles += (a.fault_bits & core::fault_bit::limit_active) != 0;
    }
  }
  // The streams must have exercised the interesting paths, or the comparison proves little.
  EXPECT_GT(active_cycles, 3000u);
  EXPECT_GT(ramp_cycles, 10u);
  EXPECT_GT(limited_cycles, 100u);
}

}  // namespace
}  // namespace latctl::sim
