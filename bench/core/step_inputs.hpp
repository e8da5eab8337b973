// A cheap, deterministic stream of realistic controller inputs for the benchmarks: 20 m/s on a gentle S-curve,
// camera lines at 20 Hz arriving 60 ms late (so dead reckoning works every cycle), an ideal EPS.
#pragma once

#include <cmath>
#include <cstdint>

#include "latctl/core/inputs.hpp"

namespace latctl::bench {

class StepInputs {
 public:
  // lanes_present = false: both lines invalid 80 of every 100 cycles, so the controller mostly runs on the
  // dead-reckoned centre (the 1 s hold never expires) and stays ACTIVE.
  // speed_noise_mps > 0: the speed carries uniform noise of that rms (a fixed xorshift sequence), as a wheel-speed
  // signal does; the estimator's discretisation then moves among several of its 0.02 m/s speed cells.
  explicit StepInputs(bool lanes_present = true, double speed_noise_mps = 0.0)
      : lanes_(lanes_present), speed_noise_mps_(speed_noise_mps) {}

  const core::Inputs& next(double swa_meas_deg) {
    const double t = 0.01 * static_cast<double>(k_);
    const double kappa = 0.002 * std::sin(0.05 * t);
    in_.time_s = t;
    in_.speed_mps = 20.0 + speed_noise_mps_ * noise();
    in_.speed_health = core::Health::kFresh;
    in_.yaw_rate_rad_s = 20.0 * kappa;
    in_.yaw_rate_health = core::Health::kFresh;
    if (k_ % 5 == 0) {  // a new camera frame arrives (taken camera_latency_s = 60 ms ago)
      for (int side = 0; side < 2; ++side) {
        core::LaneLineInput& l = side == 0 ? in_.left_lane : in_.right_lane;
        l.c0_m = (side == 0 ? 1.8 : -1.8) + 0.1 * std::sin(0.3 * t);
        l.c1_rad = 0.01 * std::cos(0.3 * t);
        l.c2_per_m = 0.5 * kappa;
        l.c3_per_m2 = 1e-6;
        l.quality = 3;
        l.view_range_m = 60.0;
        l.arrival_time_s = t;
        l.health = (lanes_ || k_ % 100 < 20) ? core::Health::kFresh : core::Health::kInvalid;
      }
    }
    in_.swa_meas_deg = swa_meas_deg;
    in_.eps_state = core::EpsState::kReady;
    in_.eps_health = core::Health::kFresh;
    in_.lka_request = true;
    in_.request_health = core::Health::kFresh;
    ++k_;
    return in_;
  }

 private:
  // Uniform on [-sqrt 3, sqrt 3): unit rms.
  double noise() {
    rng_ ^= rng_ << 13;
    rng_ ^= rng_ >> 7;
    rng_ ^= rng_ << 17;
    return std::sqrt(3.0) * (2.0 * static_cast<double>(rng_ >> 11) * 0x1.0p-53 - 1.0);
  }

  bool lanes_;
  double speed_noise_mps_;
  std::uint64_t rng_ = 0x9E3779B97F4A7C15ULL;
  long k_ = 0;
  core::Inputs in_{};
};

}  // namespace latctl::bench
