// Shared test fixtures for the controller tests: the two vehicles of firmware/config/vehicles as plain structs,
// a constant gain table, and a well-formed Inputs builder (straight lane, everything fresh).
#pragma once

#include <array>

#include "latctl/core/gain_table.hpp"
#include "latctl/core/inputs.hpp"
#include "latctl/core/types.hpp"
#include "latctl/core/vehicle.hpp"

namespace latctl::core::testing {

inline VehicleParams mkz() {
  VehicleParams p;
  p.mass_kg = 2080.0;
  p.yaw_inertia_kgm2 = 4208.0;
  p.lf_m = 1.4224;
  p.lr_m = 1.4224;
  p.cf_axle_n_per_rad = 155494.663;
  p.cr_axle_n_per_rad = 155494.663;
  p.steering_ratio = 16.0;
  p.max_swa_rad = 470.0 * kRadPerDeg;
  p.max_swa_rate_rad_s = 490.0 * kRadPerDeg;
  return p;
}

// Gains that do not depend on speed (enough for everything but closed-loop quality), solved (so to speak) for
// the default loop period, as the controller requires of every table.
inline GainTable constant_table(const GainRow& k = {0.1, 0.02, 0.5, 0.03}, double period_s = 0.01) {
  GainTable t;
  const std::array<double, 2> speeds{1.0, 40.0};
  const std::array<GainRow, 2> rows{k, k};
  (void)t.assign(speeds, rows);
  t.set_identity({0, period_s});
  return t;
}

inline LaneLineInput line(double c0, double arrival_time) {
  LaneLineInput l;
  l.c0_m = c0;
  l.quality = 3;
  l.view_range_m = 60.0;
  l.arrival_time_s = arrival_time;
  l.health = Health::kFresh;
  return l;
}

// Vehicle `offset_m` left of the centre of a straight 3.6 m lane, frame taken now.
inline Inputs straight_inputs(double t, double speed_mps, double offset_m, double swa_deg) {
  Inputs in;
  in.time_s = t;
  in.speed_mps = speed_mps;
  in.speed_health = Health::kFresh;
  in.yaw_rate_rad_s = 0.0;
  in.yaw_rate_health = Health::kFresh;
  in.left_lane = line(1.8 - offset_m, t);
  in.right_lane = line(-1.8 - offset_m, t);
  in.swa_meas_deg = swa_deg;
  in.eps_state = EpsState::kReady;
  in.eps_health = Health::kFresh;
  in.lka_request = true;
  in.request_health = Health::kFresh;
  return in;
}

}  // namespace latctl::core::testing
