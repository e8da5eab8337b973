// Tuning, thresholds and times of the controller step ([controller] in the vehicle TOML file), in SI units.
// The defaults here are the documented defaults (docs/controller.md); the config loader starts from them.
#pragma once

#include <cstdint>

namespace latctl::core {

// How far back a lane frame's pose can be looked up (camera latency + lane age): the odometry history, less a
// cycle of margin.
inline constexpr double kMaxLaneLookBack_s = 0.6;

struct ControllerParams {
  // Timing: dt is taken from Inputs::time_s; a dt outside (0, max_dt_s] is a timing fault.
  double nominal_period_s = 0.01;
  double max_dt_s = 0.05;

  // Target and feedforward.
  // Preview distance Dx = v * preview_time_s (theory section 7). The note's 0.1 s; 0.2 s measured better on every
  // tracking scenario of the suite once camera latency is compensated (docs/controller.md, "Tuning").
  double preview_time_s = 0.2;
  bool feedforward_enabled = true;  // off only to show what the feedforward does (tests, comparisons)

  // Operating range (ACTIVE only inside [engage_speed_min_mps, speed_max_mps]).
  double engage_speed_min_mps = 4.0;
  double speed_max_mps = 40.0;

  // Return path (return_path.hpp): how fast the reference glides back to the centre after engage or a jump.
  bool return_path_enabled = true;
  double return_path_max_speed_mps = 0.5;
  double return_path_max_accel_mps2 = 1.0;
  double return_path_max_jerk_mps3 = 1.5;
  double return_path_reanchor_m = 1.0;  // |e_d - r| beyond this restarts the path where the vehicle is

  // Integral action on the tracking offset (controller.cpp): removes the steady-state offset that model mismatch
  // and a yaw-rate bias leave. Its state is a front-wheel angle that moves at k1(v) e / integral_time_s, so the
  // bias is removed with about that time constant at every speed. 0 turns it off.
  double integral_time_s = 4.0;
  double integral_limit_rad = 0.5 * 3.14159265358979323846 / 180.0;  // |front-wheel angle| the integral may add
  // Integrate only while |e_d - r| is inside this: not through a transient the return path has not absorbed. Wide
  // enough that the offset a bias leaves (0.23 m for 0.2 deg of wheel misalignment at 25 m/s) is inside it.
  double integral_band_m = 0.5;

  // ISO 11270 limits, mapped to steering-wheel angle and rate through the steady-state model.
  double max_lateral_accel_mps2 = 3.0;
  double max_lateral_jerk_mps3 = 5.0;

  // Inner steering-wheel angle loop: cmd = ref + kp (ref - meas) + ki * integral(ref - meas).
  double angle_loop_kp = 0.1;
  double angle_loop_ki_per_s = 1.0;
  double angle_loop_integrator_limit_rad = 10.0 * 3.14159265358979323846 / 180.0;

  // Supervisor.
  double driver_override_torque_nm = 2.0;
  double driver_override_time_s = 0.2;
  // Engaging needs the driver's torque at or below this (hysteresis below the override threshold): taking the
  // wheel while the driver is still letting go of it would fight the last of the driver's input.
  double engage_max_driver_torque_nm = 0.5;
  double lane_hold_time_s = 1.0;       // dead-reckoning hold after the lane is lost, then RAMP_OUT
  double ramp_out_time_s = 1.0;        // the request bit drops at the latest after this
  double ramp_out_rate_rad_s = 90.0 * 3.14159265358979323846 / 180.0;
  double ramp_out_agree_rad = 1.0 * 3.14159265358979323846 / 180.0;  // cmd and measured "agree" within this

  // Lane lines.
  std::uint8_t lane_min_quality = 2;
  double lane_min_view_range_m = 10.0;
  double lane_max_age_s = 0.3;  // a camera frame older than this is not current
  double lane_width_default_m = 3.6;
  double lane_width_min_m = 2.0;
  double lane_width_max_m = 6.0;
  double lane_max_abs_c0_m = 10.0;
  double lane_max_abs_c1_rad = 1.0;
  double lane_max_abs_c2_per_m = 0.1;
  double lane_max_abs_c3_per_m2 = 0.01;
  double dead_reckoning_max_heading_change_rad = 0.5;
  // Time from the camera's exposure to the lane frame's arrival: the line is placed at the pose the vehicle had
  // then. The default is a Mobileye-class camera's (and the plant's) 60 ms; measure yours (0: frames are current
  // on arrival).
  double camera_latency_s = 0.06;
  // Lane-line filter (lane_track.hpp): each new frame moves the held estimate by this fraction of the difference
  // to the measurement, both at the frame's pose. 1 = take each frame as it is. The lines are fixed on the road,
  // so the vehicle's own motion is carried by dead reckoning, not by the filter; the filter only averages
  // the camera's frame-to-frame noise.
  double lane_filter_gain = 0.3;
  double lane_filter_reset_m = 0.5;  // |c0 measured - c0 predicted| beyond this: a different line, start again

  // Plausibility of the other inputs (beyond these a value is absurd and rejected).
  double max_plausible_speed_mps = 100.0;
  double max_plausible_yaw_rate_rps = 2.0;
  double max_plausible_swa_rate_rad_s = 2000.0 * 3.14159265358979323846 / 180.0;
  double max_plausible_driver_torque_nm = 50.0;
  double swa_meas_margin_rad = 20.0 * 3.14159265358979323846 / 180.0;  // beyond the vehicle's max angle
};

// nullptr when every field is usable, else the name of the first field that is not (finite, positive where it
// must be, ordered ranges). The config loader reports per key; this is the controller's own last line of defence.
[[nodiscard]] const char* first_invalid_field(const ControllerParams& p) noexcept;

}  // namespace latctl::core
