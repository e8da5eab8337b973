// [controller] keys -> core::ControllerParams (degrees converted here, once).
#include "latctl/config/controller_section.hpp"

#include <string>

#include "latctl/core/types.hpp"

namespace latctl::config {
namespace {

// Keys that must be > 0 / >= 0, read with the core default as fallback.
double pos(const TomlSection& s, const char* key, double fallback) { return s.positive_or(key, fallback); }
double non_neg(const TomlSection& s, const char* key, double fallback) { return s.non_negative_or(key, fallback); }

void require_greater(const TomlSection& s, const char* key, double value, const char* other, double other_value) {
  if (!(value > other_value)) {
    s.fail_value(key, std::string("must be greater than ") + other + " = " + std::to_string(other_value));
  }
}

}  // namespace

core::ControllerParams parse_controller_section(const TomlSection& s) {
  const core::ControllerParams d{};
  core::ControllerParams p = d;
  constexpr double r2d = core::kDegPerRad;
  constexpr double d2r = core::kRadPerDeg;

  p.nominal_period_s = pos(s, "nominal_period_s", d.nominal_period_s);
  p.max_dt_s = pos(s, "max_dt_s", d.max_dt_s);
  if (p.max_dt_s < p.nominal_period_s) {
    s.fail_value("max_dt_s", "must be >= nominal_period_s = " + std::to_string(p.nominal_period_s));
  }

  p.preview_time_s = non_neg(s, "preview_time_s", d.preview_time_s);
  p.feedforward_enabled = s.boolean_or("feedforward_enabled", d.feedforward_enabled);

  p.engage_speed_min_mps = pos(s, "engage_speed_min_mps", d.engage_speed_min_mps);
  p.speed_max_mps = pos(s, "speed_max_mps", d.speed_max_mps);
  require_greater(s, "speed_max_mps", p.speed_max_mps, "engage_speed_min_mps", p.engage_speed_min_mps);

  p.return_path_enabled = s.boolean_or("return_path_enabled", d.return_path_enabled);
  p.return_path_max_speed_mps = pos(s, "return_path_max_speed_mps", d.return_path_max_speed_mps);
  p.return_path_max_accel_mps2 = pos(s, "return_path_max_accel_mps2", d.return_path_max_accel_mps2);
  p.return_path_max_jerk_mps3 = pos(s, "return_path_max_jerk_mps3", d.return_path_max_jerk_mps3);
  p.return_path_reanchor_m = pos(s, "return_path_reanchor_m", d.return_path_reanchor_m);
  p.integral_time_s = non_neg(s, "integral_time_s", d.integral_time_s);
  p.integral_limit_rad = non_neg(s, "integral_limit_deg", d.integral_limit_rad * r2d) * d2r;
  p.integral_band_m = pos(s, "integral_band_m", d.integral_band_m);

  p.max_lateral_accel_mps2 = pos(s, "max_lateral_accel_mps2", d.max_lateral_accel_mps2);
  p.max_lateral_jerk_mps3 = pos(s, "max_lateral_jerk_mps3", d.max_lateral_jerk_mps3);

  p.angle_loop_kp = non_neg(s, "angle_loop_kp", d.angle_loop_kp);
  p.angle_loop_ki_per_s = non_neg(s, "angle_loop_ki_per_s", d.angle_loop_ki_per_s);
  p.angle_loop_integrator_limit_rad =
      non_neg(s, "angle_loop_integrator_limit_deg", d.angle_loop_integrator_limit_rad * r2d) * d2r;

  p.driver_override_torque_nm = pos(s, "driver_override_torque_nm", d.driver_override_torque_nm);
  p.driver_override_time_s = non_neg(s, "driver_override_time_s", d.driver_override_time_s);
  p.engage_max_driver_torque_nm = non_neg(s, "engage_max_driver_torque_nm", d.engage_max_driver_torque_nm);
  if (!(p.engage_max_driver_torque_nm < p.driver_override_torque_nm)) {
    s.fail_value("engage_max_driver_torque_nm",
                 "must be < driver_override_torque_nm = " + std::to_string(p.driver_override_torque_nm));
  }
  p.lane_hold_time_s = non_neg(s, "lane_hold_time_s", d.lane_hold_time_s);
  p.ramp_out_time_s = pos(s, "ramp_out_time_s", d.ramp_out_time_s);
  p.ramp_out_rate_rad_s = pos(s, "ramp_out_rate_deg_s", d.ramp_out_rate_rad_s * r2d) * d2r;
  p.ramp_out_agree_rad = pos(s, "ramp_out_agree_deg", d.ramp_out_agree_rad * r2d) * d2r;

  const std::int64_t quality = s.integer_or("lane_min_quality", d.lane_min_quality);
  if (quality < 0 || quality > 3) s.fail_value("lane_min_quality", "must be an integer 0..3");
  p.lane_min_quality = static_cast<std::uint8_t>(quality);
  p.lane_min_view_range_m = non_neg(s, "lane_min_view_range_m", d.lane_min_view_range_m);
  p.lane_max_age_s = pos(s, "lane_max_age_s", d.lane_max_age_s);
  p.lane_width_min_m = pos(s, "lane_width_min_m", d.lane_width_min_m);
  p.lane_width_max_m = pos(s, "lane_width_max_m", d.lane_width_max_m);
  require_greater(s, "lane_width_max_m", p.lane_width_max_m, "lane_width_min_m", p.lane_width_min_m);
  p.lane_width_default_m = pos(s, "lane_width_default_m", d.lane_width_default_m);
  if (p.lane_width_default_m < p.lane_width_min_m || p.lane_width_default_m > p.lane_width_max_m) {
    s.fail_value("lane_width_default_m", "must lie in [lane_width_min_m, lane_width_max_m] = [" +
                                             std::to_string(p.lane_width_min_m) + ", " +
                                             std::to_string(p.lane_width_max_m) + "]");
  }
  p.lane_max_abs_c0_m = pos(s, "lane_max_abs_c0_m", d.lane_max_abs_c0_m);
  p.lane_max_abs_c1_rad = pos(s, "lane_max_abs_c1_rad", d.lane_max_abs_c1_rad);
  p.lane_max_abs_c2_per_m = pos(s, "lane_max_abs_c2_per_m", d.lane_max_abs_c2_per_m);
  p.lane_max_abs_c3_per_m2 = pos(s, "lane_max_abs_c3_per_m2", d.lane_max_abs_c3_per_m2);
  p.dead_reckoning_max_heading_change_rad =
      pos(s, "dead_reckoning_max_heading_change_rad", d.dead_reckoning_max_heading_change_rad);
  if (!(p.dead_reckoning_max_heading_change_rad < 1.5)) {
    s.fail_value("dead_reckoning_max_heading_change_rad", "must be < 1.5 (a lane line must stay a function y(x))");
  }
  p.camera_latency_s = non_neg(s, "camera_latency_s", d.camera_latency_s);
  if (!(p.camera_latency_s + p.lane_max_age_s <= core::kMaxLaneLookBack_s)) {
    s.fail_value("camera_latency_s", "camera_latency_s + lane_max_age_s = " +
                                         std::to_string(p.camera_latency_s + p.lane_max_age_s) +
                                         " s: must be <= " + std::to_string(core::kMaxLaneLookBack_s) +
                                         " s (the pose history the controller keeps)");
  }
  p.lane_filter_gain = pos(s, "lane_filter_gain", d.lane_filter_gain);
  if (p.lane_filter_gain > 1.0) s.fail_value("lane_filter_gain", "must be in (0, 1] (1 = no filtering)");
  p.lane_filter_reset_m = pos(s, "lane_filter_reset_m", d.lane_filter_reset_m);

  p.max_plausible_speed_mps = pos(s, "max_plausible_speed_mps", d.max_plausible_speed_mps);
  if (p.max_plausible_speed_mps < p.speed_max_mps) {
    s.fail_value("max_plausible_speed_mps", "must be >= speed_max_mps = " + std::to_string(p.speed_max_mps));
  }
  p.max_plausible_yaw_rate_rps = pos(s, "max_plausible_yaw_rate_rps", d.max_plausible_yaw_rate_rps);
  p.max_plausible_swa_rate_rad_s =
      pos(s, "max_plausible_swa_rate_deg_s", d.max_plausible_swa_rate_rad_s * r2d) * d2r;
  p.max_plausible_driver_torque_nm = pos(s, "max_plausible_driver_torque_nm", d.max_plausible_driver_torque_nm);
  require_greater(s, "max_plausible_driver_torque_nm", p.max_plausible_driver_torque_nm, "driver_override_torque_nm",
                  p.driver_override_torque_nm);
  p.swa_meas_margin_rad = non_neg(s, "swa_meas_margin_deg", d.swa_meas_margin_rad * r2d) * d2r;

  s.finish();
  // Every rule of the core's own check is covered above; this only guards against the two drifting apart.
  if (const char* field = core::first_invalid_field(p)) {
    throw ConfigError(s.file() + ": [controller]: invalid combination (field " + field + ")");
  }
  return p;
}

}  // namespace latctl::config
