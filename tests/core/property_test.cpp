// Property test: 10 000 random input sequences, garbage included (NaN, inf, huge values, time going backwards,
// random switching and health flags, unknown enum values). After every step the controller's invariants must hold:
//   |cmd| <= max angle at the speed in use; while the request bit stays set, |d cmd| <= max rate * dt (+1e-9);
//   the first command after engaging equals the measured angle within one rate step; the request bit is set
//   exactly in ACTIVE and RAMP_OUT; nothing that comes out is non-finite.
// The test computes the limits from its own closed form (closed_form_limits.hpp, checked against the golden table)
// and the speed/dt rules of docs/controller.md.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include "closed_form_limits.hpp"
#include "controller_test_support.hpp"
#include "latctl/core/controller.hpp"

namespace latctl::core {
namespace {

using testing::closed_form_limits;
using testing::ClosedFormLimits;
using testing::constant_table;
using testing::mkz;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

VehicleParams rajamani() {
  VehicleParams p = mkz();
  p.mass_kg = 1573.0;
  p.yaw_inertia_kgm2 = 2873.0;
  p.lf_m = 1.1;
  p.lr_m = 1.58;
  p.cf_axle_n_per_rad = 160000.0;
  p.cr_axle_n_per_rad = 160000.0;
  p.max_swa_rad = 500.0 * kRadPerDeg;
  p.max_swa_rate_rad_s = 400.0 * kRadPerDeg;
  return p;
}

class Garbage {
 public:
  explicit Garbage(std::uint64_t seed) : rng_(seed) {}
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  // Replaces a value by garbage with probability p.
  double maybe(double v, double p) {
    if (!chance(p)) return v;
    switch (pick(8)) {
      case 0: return kNan;
      case 1: return kInf;
      case 2: return -kInf;
      case 3: return 1e300;
      case 4: return -1e300;
      case 5: return -v;
      case 6: return v * 1e3;
      default: return uniform(-1e4, 1e4);
    }
  }
  Health health(double p_bad) {
    if (!chance(p_bad)) return Health::kFresh;
    const int k = pick(3);
    return k == 0 ? Health::kStale : k == 1 ? Health::kInvalid : static_cast<Health>(3 + pick(250));
  }

 private:
  std::mt19937_64 rng_;
};

struct Checker {
  Checker(const VehicleParams& vehicle, const ControllerParams& params) : v(vehicle), c(params) {}
  const VehicleParams& v;
  const ControllerParams& c;
  bool have_time = false;
  double last_time = 0.0;
  double speed_used = 0.0;
  bool prev_request = false;
  double prev_cmd = 0.0;
  std::string violation;
  long steps = 0;
  long steps_requested = 0;
  long engagements = 0;
  long limited = 0;  // requested steps where saturation or rate limit acted
  long ramp_out = 0;
  long faults = 0;
  long conflicts = 0;

  void fail(const std::string& what, const Inputs& in, const Outputs& out) {
    if (!violation.empty()) return;
    std::ostringstream os;
    os << "step " << steps << ": " << what << " (t=" << in.time_s << " v=" << in.speed_mps
       << " meas=" << in.swa_meas_deg << " cmd=" << out.swa_cmd_deg << " prev=" << prev_cmd
       << " mode=" << to_string(out.mode) << " bits=0x" << std::hex << out.fault_bits << ")";
    violation = os.str();
  }

  void check(const Inputs& in, const Outputs& out) {
    ++steps;
    // The documented rules: dt from the last finite time, 0 when not increasing, at most max_dt.
    double dt = 0.0;
    if (std::isfinite(in.time_s)) {
      if (have_time) dt = std::clamp(in.time_s - last_time, 0.0, c.max_dt_s);
      have_time = true;
      last_time = in.time_s;
    }
    // The speed in use: this cycle's if fresh, finite and in [0, max_plausible], else the last such one.
    if (in.speed_health == Health::kFresh && std::isfinite(in.speed_mps) && in.speed_mps >= 0.0 &&
        in.speed_mps <= c.max_plausible_speed_mps) {
      speed_used = in.speed_mps;
    }
    const ClosedFormLimits lim = closed_form_limits(v, c, speed_used);

    const Diagnostics& d = out.diag;
    const double values[] = {out.swa_cmd_deg,
                             d.e_d_m,
                             d.e_d_dot_mps,
                             d.e_phi_rad,
                             d.e_phi_dot_rad_s,
                             d.curvature_per_m,
                             d.delta_fb_rad,
                             d.delta_ff_rad,
                             d.k[0],
                             d.k[1],
                             d.k[2],
                             d.k[3],
                             d.swa_ref_deg,
                             d.swa_limit_deg,
                             d.swa_rate_limit_deg_s,
                             d.speed_used_mps,
                             d.dt_s,
                             d.lane_width_m,
                             d.lane_lost_time_s,
                             d.return_path_offset_m};
    for (double x : values) {
      if (!std::isfinite(x)) fail("non-finite output", in, out);
    }
    if (!(std::fabs(out.swa_cmd_deg) <= lim.angle_deg + 1e-9)) fail("angle limit", in, out);
    const bool steering_mode = out.mode == Mode::kActive || out.mode == Mode::kRampOut;
    if (out.steer_request != steering_mode) fail("request bit vs mode", in, out);
    if ((out.mode == Mode::kFault) != ((out.fault_bits & fault_bit::fault_latched) != 0)) {
      fail("fault_latched bit vs mode", in, out);
    }
    if (static_cast<int>(out.mode) > static_cast<int>(Mode::kFault)) fail("mode out of range", in, out);
    if (out.mode == Mode::kRampOut) ++ramp_out;
    if (out.mode == Mode::kFault) ++faults;
    if (out.fault_bits & fault_bit::limit_conflict) ++conflicts;
    if (out.steer_request) {
      ++steps_requested;
      if (out.fault_bits & fault_bit::limit_active) ++limited;
      // limit_active means a limit shaped this command: it sits on the angle limit, or it moved by exactly one rate
      // step from the last command (never a command that went through untouched).
      if (prev_request && (out.fault_bits & fault_bit::limit_active) &&
          !(std::fabs(out.swa_cmd_deg) >= lim.angle_deg - 1e-9 ||
            std::fabs(std::fabs(out.swa_cmd_deg - prev_cmd) - lim.rate_deg_s * dt) <= 1e-9)) {
        fail("limit_active without a limit acting", in, out);
      }
      if (prev_request) {
        if (!(std::fabs(out.swa_cmd_deg - prev_cmd) <= lim.rate_deg_s * dt + 1e-9)) fail("rate limit", in, out);
      } else {
        ++engagements;
        if (!(std::fabs(out.swa_cmd_deg - in.swa_meas_deg) <= lim.rate_deg_s * dt + 1e-9)) {
          fail("first command after engaging is not the measured angle", in, out);
        }
      }
    }
    prev_request = out.steer_request;
    prev_cmd = out.swa_cmd_deg;
  }
};

// 10 000 sequences in the release build; 2 000 in the unoptimised ones (ASan + UBSan, gcov) and under qemu-user (the
// cross-built aarch64 tests), with the coverage floors scaled alike. Those runs look for memory errors, undefined
// behaviour, coverage and the target's arithmetic, which the first 2 000 sequences exercise as the rest do. The full
// count through the Kalman estimator takes 10 s in release, 9 minutes under the sanitizers, over 11 under gcov and 7
// under qemu.
#if !defined(NDEBUG) || defined(__SANITIZE_ADDRESS__) || defined(LATCTL_TEST_EMULATED)
constexpr int kSequences = 2000;
#else
constexpr int kSequences = 10000;
#endif
constexpr long kScale = kSequences / 2000;  // the floors below are for 2 000 sequences, times this

TEST(ControllerProperty, InvariantsHoldOverTenThousandRandomSequencesWithGarbage) {
  const VehicleParams vehicles[] = {mkz(), rajamani()};
  const GainTable tables[] = {constant_table(), constant_table({1.0, 0.5, 5.0, 0.5})};
  const ControllerParams params{};
  Controller ctl;
  Outputs out;
  long total_steps = 0, total_requested = 0, total_engagements = 0, total_limited = 0, total_ramp = 0, total_faults = 0,
       total_conflicts = 0;
  for (int seq = 0; seq < kSequences; ++seq) {
    Garbage g(0x5eed0000ull + static_cast<std::uint64_t>(seq));
    const VehicleParams& veh = vehicles[seq % 2];
    ASSERT_EQ(ctl.configure(veh, params, tables[(seq / 2) % 2]), ConfigureStatus::kOk);
    Checker check(veh, params);
    // How much garbage this sequence gets: from none to a lot.
    const double p_garbage = std::vector<double>{0.0, 0.001, 0.01, 0.05, 0.2}[static_cast<std::size_t>(seq % 5)];
    double t = g.uniform(-1e3, 1e6);
    double speed = g.uniform(2.0, 42.0);
    double accel = 0.0;
    double meas = g.uniform(-30.0, 30.0);
    double offset = g.uniform(-1.0, 1.0), heading = g.uniform(-0.05, 0.05), curvature = g.uniform(-0.004, 0.004);
    bool request = g.chance(0.8);
    EpsState eps = EpsState::kReady;
    double torque = 0.0;
    double frame_time = t;
    const int steps = 150 + g.pick(100);
    for (int k = 0; k < steps; ++k) {
      // Time: mostly 10 ms with jitter; sometimes backwards, repeated, a stall, or NaN.
      double dt = 0.01 + g.uniform(-0.002, 0.002);
      if (g.chance(0.003)) dt = std::vector<double>{-0.5, 0.0, 0.3, 5.0, -1e6}[static_cast<std::size_t>(g.pick(5))];
      t += dt;
      // Plausible evolution with random switching.
      if (g.chance(0.02)) accel = g.uniform(-8.0, 8.0);
      speed = std::clamp(speed + accel * 0.01, 0.0, 45.0);
      if (g.chance(0.005)) speed = g.uniform(0.0, 45.0);  // a jump (e.g. a bad but plausible frame)
      offset += g.uniform(-0.01, 0.01);
      heading += g.uniform(-0.001, 0.001);
      if (g.chance(0.01)) request = !request;
      if (g.chance(0.005)) eps = static_cast<EpsState>(g.pick(g.chance(0.1) ? 6 : 3));
      torque = g.chance(0.02) ? g.uniform(-5.0, 5.0) : (g.chance(0.9) ? torque : 0.0);
      if (g.chance(0.2)) frame_time = t - g.uniform(0.0, 0.12);  // a camera frame, late
      if (g.chance(0.002)) offset += g.uniform(-3.6, 3.6);       // centre jump

      Inputs in;
      in.time_s = g.maybe(t, p_garbage * 0.2);
      in.speed_mps = g.maybe(speed, p_garbage);
      in.speed_health = g.health(p_garbage + 0.005);
      in.yaw_rate_rad_s = g.maybe(speed * curvature + g.uniform(-0.02, 0.02), p_garbage);
      in.yaw_rate_health = g.health(p_garbage + 0.005);
      for (int side = 0; side < 2; ++side) {
        LaneLineInput& l = side == 0 ? in.left_lane : in.right_lane;
        l.c0_m = g.maybe(-offset + (side == 0 ? 1.8 : -1.8), p_garbage);
        l.c1_rad = g.maybe(-heading, p_garbage);
        l.c2_per_m = g.maybe(0.5 * curvature, p_garbage);
        l.c3_per_m2 = g.maybe(g.uniform(-1e-5, 1e-5), p_garbage);
        l.quality = static_cast<std::uint8_t>(g.chance(0.95) ? 3 : g.pick(256));
        l.view_range_m = g.maybe(g.uniform(5.0, 80.0), p_garbage);
        l.arrival_time_s = g.maybe(frame_time, p_garbage);
        l.health = g.health(p_garbage + 0.02);
      }
      in.swa_meas_deg = g.maybe(meas, p_garbage);
      in.swa_rate_meas_deg_s = g.maybe(g.uniform(-50.0, 50.0), p_garbage);
      in.driver_torque_nm = g.maybe(torque, p_garbage);
      in.eps_state = eps;
      in.eps_health = g.health(p_garbage + 0.005);
      in.lka_request = request;
      in.request_health = g.health(p_garbage + 0.002);
      in.e2e.vehicle_dynamics = g.chance(p_garbage * 0.05);
      in.e2e.eps_status = g.chance(p_garbage * 0.05);
      in.e2e.lane_left = g.chance(p_garbage * 0.05);

      ctl.step(in, out);
      check.check(in, out);
      if (!check.violation.empty()) break;
      // The EPS follows the command while requested (with a little error), else the driver moves the wheel.
      meas = out.steer_request ? out.swa_cmd_deg + g.uniform(-0.2, 0.2) : meas + g.uniform(-2.0, 2.0);
      meas = std::clamp(meas, -450.0, 450.0);
    }
    ASSERT_TRUE(check.violation.empty()) << "sequence " << seq << ": " << check.violation;
    total_steps += check.steps;
    total_requested += check.steps_requested;
    total_engagements += check.engagements;
    total_limited += check.limited;
    total_ramp += check.ramp_out;
    total_faults += check.faults;
    total_conflicts += check.conflicts;
  }
  // The invariants are only worth something if the sequences actually steer, hit the limits, ramp out and fault.
  std::cout << "steps " << total_steps << ", requested " << total_requested << ", engagements " << total_engagements
            << ", limited " << total_limited << ", ramp-out " << total_ramp << ", fault " << total_faults
            << ", limit conflicts " << total_conflicts << "\n";
  // (A disengage on lost data, and one on a stale LKA_REQUEST, needs the switch read off from a fresh frame before
  // the next engagement, and only such an off clears FAULT; the random switch, toggling about once a second, gives
  // that less often: 5 % of the steps request, 0.35 % ramp out.)
  EXPECT_GT(total_requested, total_steps / 20);
  EXPECT_GT(total_engagements, 1000 * kScale);
  EXPECT_GT(total_limited, total_requested / 10);
  EXPECT_GT(total_ramp, 1000 * kScale);
  EXPECT_GT(total_faults, 2000 * kScale);
  EXPECT_GT(total_conflicts, 2 * kScale);
}

}  // namespace
}  // namespace latctl::core
