// The controller's own check of its parameters (configure() refuses a set that fails it).
#include "latctl/core/controller_params.hpp"

#include <cmath>

namespace latctl::core {
namespace {

bool pos(double v) noexcept { return std::isfinite(v) && v > 0.0; }
bool non_neg(double v) noexcept { return std::isfinite(v) && v >= 0.0; }

}  // namespace

const char* first_invalid_field(const ControllerParams& p) noexcept {
  if (!pos(p.nominal_period_s)) return "nominal_period_s";
  if (!pos(p.max_dt_s) || p.max_dt_s < p.nominal_period_s) return "max_dt_s";
  if (!non_neg(p.preview_time_s)) return "preview_time_s";
  if (!pos(p.engage_speed_min_mps)) return "engage_speed_min_mps";
  if (!pos(p.speed_max_mps) || p.speed_max_mps <= p.engage_speed_min_mps) return "speed_max_mps";
  if (!pos(p.return_path_max_speed_mps)) return "return_path_max_speed_mps";
  if (!pos(p.return_path_max_accel_mps2)) return "return_path_max_accel_mps2";
  if (!pos(p.return_path_max_jerk_mps3)) return "return_path_max_jerk_mps3";
  if (!pos(p.return_path_reanchor_m)) return "return_path_reanchor_m";
  if (!non_neg(p.integral_time_s)) return "integral_time_s";
  if (!non_neg(p.integral_limit_rad)) return "integral_limit_rad";
  if (!pos(p.integral_band_m)) return "integral_band_m";
  if (!pos(p.max_lateral_accel_mps2)) return "max_lateral_accel_mps2";
  if (!pos(p.max_lateral_jerk_mps3)) return "max_lateral_jerk_mps3";
  if (!non_neg(p.angle_loop_kp)) return "angle_loop_kp";
  if (!non_neg(p.angle_loop_ki_per_s)) return "angle_loop_ki_per_s";
  if (!non_neg(p.angle_loop_integrator_limit_rad)) return "angle_loop_integrator_limit_rad";
  if (!pos(p.driver_override_torque_nm)) return "driver_override_torque_nm";
  if (!non_neg(p.driver_override_time_s)) return "driver_override_time_s";
  if (!non_neg(p.engage_max_driver_torque_nm) || p.engage_max_driver_torque_nm >= p.driver_override_torque_nm) {
    return "engage_max_driver_torque_nm";
  }
  if (!non_neg(p.lane_hold_time_s)) return "lane_hold_time_s";
  if (!pos(p.ramp_out_time_s)) return "ramp_out_time_s";
  if (!pos(p.ramp_out_rate_rad_s)) return "ramp_out_rate_rad_s";
  if (!pos(p.ramp_out_agree_rad)) return "ramp_out_agree_rad";
  if (p.lane_min_quality > 3) return "lane_min_quality";
  if (!non_neg(p.lane_min_view_range_m)) return "lane_min_view_range_m";
  if (!pos(p.lane_max_age_s)) return "lane_max_age_s";
  if (!pos(p.lane_width_min_m)) return "lane_width_min_m";
  if (!pos(p.lane_width_max_m) || p.lane_width_max_m <= p.lane_width_min_m) return "lane_width_max_m";
  if (!pos(p.lane_width_default_m) || p.lane_width_default_m < p.lane_width_min_m ||
      p.lane_width_default_m > p.lane_width_max_m) {
    return "lane_width_default_m";
  }
  if (!pos(p.lane_max_abs_c0_m)) return "lane_max_abs_c0_m";
  if (!pos(p.lane_max_abs_c1_rad)) return "lane_max_abs_c1_rad";
  if (!pos(p.lane_max_abs_c2_per_m)) return "lane_max_abs_c2_per_m";
  if (!pos(p.lane_max_abs_c3_per_m2)) return "lane_max_abs_c3_per_m2";
  if (!non_neg(p.camera_latency_s) || !(p.camera_latency_s + p.lane_max_age_s <= kMaxLaneLookBack_s)) {
    return "camera_latency_s";
  }
  if (!pos(p.lane_filter_gain) || p.lane_filter_gain > 1.0) return "lane_filter_gain";
  if (!pos(p.lane_filter_reset_m)) return "lane_filter_reset_m";
  if (!pos(p.dead_reckoning_max_heading_change_rad) || p.dead_reckoning_max_heading_change_rad >= 1.5) {
    return "dead_reckoning_max_heading_change_rad";
  }
  if (!pos(p.max_plausible_speed_mps) || p.max_plausible_speed_mps < p.speed_max_mps) {
    return "max_plausible_speed_mps";
  }
  if (!pos(p.max_plausible_yaw_rate_rps)) return "max_plausible_yaw_rate_rps";
  if (!pos(p.max_plausible_swa_rate_rad_s)) return "max_plausible_swa_rate_rad_s";
  if (!pos(p.max_plausible_driver_torque_nm) || p.max_plausible_driver_torque_nm <= p.driver_override_torque_nm) {
    return "max_plausible_driver_torque_nm";
  }
  if (!non_neg(p.swa_meas_margin_rad)) return "swa_meas_margin_rad";
  return nullptr;
}

}  // namespace latctl::core
