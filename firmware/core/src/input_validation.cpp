// Input plausibility checks.
#include "latctl/core/input_validation.hpp"

#include <cmath>

#include "latctl/core/outputs.hpp"
#include "latctl/core/types.hpp"

namespace latctl::core {
namespace {

bool fresh(Health h) noexcept { return h == Health::kFresh; }

bool within(double v, double bound) noexcept { return std::isfinite(v) && std::fabs(v) <= bound; }

}  // namespace

bool lane_line_usable(const LaneLineInput& l, double time_s, const ControllerParams& p) noexcept {
  if (!fresh(l.health) || !std::isfinite(time_s)) return false;
  if (!within(l.c0_m, p.lane_max_abs_c0_m) || !within(l.c1_rad, p.lane_max_abs_c1_rad) ||
      !within(l.c2_per_m, p.lane_max_abs_c2_per_m) || !within(l.c3_per_m2, p.lane_max_abs_c3_per_m2)) {
    return false;
  }
  if (l.quality > 3 || l.quality < p.lane_min_quality) return false;
  if (!std::isfinite(l.view_range_m) || l.view_range_m < p.lane_min_view_range_m) return false;
  if (!std::isfinite(l.arrival_time_s)) return false;
  const double age = time_s - l.arrival_time_s;
  return age >= -p.nominal_period_s && age <= p.lane_max_age_s;
}

CheckedInputs check_inputs(const Inputs& in, const VehicleParams& v, const ControllerParams& p) noexcept {
  CheckedInputs c;

  c.speed_ok = fresh(in.speed_health) && std::isfinite(in.speed_mps) && in.speed_mps >= 0.0 &&
               in.speed_mps <= p.max_plausible_speed_mps;
  if (c.speed_ok)
    c.speed_mps = in.speed_mps;
  else
    c.fault_bits |= fault_bit::speed_invalid;

  c.yaw_rate_ok = fresh(in.yaw_rate_health) && within(in.yaw_rate_rad_s, p.max_plausible_yaw_rate_rad_s);
  if (c.yaw_rate_ok)
    c.yaw_rate_rad_s = in.yaw_rate_rad_s;
  else
    c.fault_bits |= fault_bit::yaw_rate_invalid;

  // One CAN message carries all four EPS signals: one bad value makes the whole message unusable.
  const double swa = in.swa_meas_deg * kRadPerDeg;
  const double swa_rate = in.swa_rate_meas_deg_s * kRadPerDeg;
  const bool state_known =
      in.eps_state == EpsState::kNotReady || in.eps_state == EpsState::kReady || in.eps_state == EpsState::kFault;
  c.eps_ok = fresh(in.eps_health) && within(swa, v.max_swa_rad + p.swa_meas_margin_rad) &&
             within(swa_rate, p.max_plausible_swa_rate_rad_s) &&
             within(in.driver_torque_nm, p.max_plausible_driver_torque_nm) && state_known;
  if (c.eps_ok) {
    c.swa_meas_rad = swa;
    c.swa_rate_rad_s = swa_rate;
    c.driver_torque_nm = in.driver_torque_nm;
    c.eps_state = in.eps_state;
    if (in.eps_state == EpsState::kFault) c.fault_bits |= fault_bit::eps_fault;
  } else {
    c.fault_bits |= fault_bit::eps_invalid;
  }

  const bool request_fresh = fresh(in.request_health);
  c.request_on = request_fresh && in.lka_request;
  c.request_fresh = request_fresh;
  if (!request_fresh) c.fault_bits |= fault_bit::request_invalid;

  c.left.ok = lane_line_usable(in.left_lane, in.time_s, p) && !in.e2e.lane_left;
  c.right.ok = lane_line_usable(in.right_lane, in.time_s, p) && !in.e2e.lane_right;
  if (c.left.ok) {
    c.left.poly = {in.left_lane.c0_m, in.left_lane.c1_rad, in.left_lane.c2_per_m, in.left_lane.c3_per_m2};
    c.left.exposure_time_s = in.left_lane.arrival_time_s - p.camera_latency_s;
  }
  if (c.right.ok) {
    c.right.poly = {in.right_lane.c0_m, in.right_lane.c1_rad, in.right_lane.c2_per_m, in.right_lane.c3_per_m2};
    c.right.exposure_time_s = in.right_lane.arrival_time_s - p.camera_latency_s;
  }

  c.e2e_failure = in.e2e.any();
  if (c.e2e_failure) c.fault_bits |= fault_bit::e2e_failure;
  c.relay_malfunction = in.relay_malfunction;
  return c;
}

}  // namespace latctl::core
