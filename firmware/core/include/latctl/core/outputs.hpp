// What the controller writes each cycle: the steering command for STEERING_COMMAND, mode and fault bits for
// LATCTL_STATUS, and diagnostics for logs and the simulator.
#pragma once

#include <array>
#include <cstdint>

namespace latctl::core {

enum class Mode : std::uint8_t { kOff = 0, kStandby = 1, kActive = 2, kRampOut = 3, kFault = 4 };

[[nodiscard]] constexpr const char* to_string(Mode m) noexcept {
  switch (m) {
    case Mode::kOff: return "OFF";
    case Mode::kStandby: return "STANDBY";
    case Mode::kActive: return "ACTIVE";
    case Mode::kRampOut: return "RAMP_OUT";
    case Mode::kFault: return "FAULT";
  }
  return "?";
}

// Fault and status bits of one cycle (16 bits, carried as-is by LATCTL_STATUS). Each bit describes THIS cycle,
// except fault_latched which stays set while the mode is FAULT. docs/controller.md explains each.
// NOLINTBEGIN(readability-identifier-naming): the bit names are the fault names docs/controller.md and every report use
namespace fault_bit {
inline constexpr std::uint16_t speed_invalid = 1u << 0;         // speed not fresh, non-finite or out of range
inline constexpr std::uint16_t yaw_rate_invalid = 1u << 1;      // yaw rate not fresh, non-finite or out of range
inline constexpr std::uint16_t eps_invalid = 1u << 2;           // EPS message not fresh or a value absurd
inline constexpr std::uint16_t request_invalid = 1u << 3;       // LKA switch not fresh (treated as off)
inline constexpr std::uint16_t lane_left_invalid = 1u << 4;     // left line rejected or too old this cycle
inline constexpr std::uint16_t lane_right_invalid = 1u << 5;    // right line rejected or too old this cycle
inline constexpr std::uint16_t lane_degraded = 1u << 6;         // centre from one line + remembered width
inline constexpr std::uint16_t lane_lost = 1u << 7;             // no usable line: dead-reckoning hold or none
inline constexpr std::uint16_t time_invalid = 1u << 8;          // time non-finite, not increasing, or dt too large
inline constexpr std::uint16_t e2e_failure = 1u << 9;           // persistent counter/CRC failure reported by RX
inline constexpr std::uint16_t internal_non_finite = 1u << 10;  // a computed value was non-finite (not committed)
inline constexpr std::uint16_t eps_fault = 1u << 11;            // the EPS reports its fault state
inline constexpr std::uint16_t driver_override = 1u << 12;      // driver torque above threshold long enough
inline constexpr std::uint16_t limit_active = 1u << 13;         // saturation or rate limit changed the command
inline constexpr std::uint16_t limit_conflict = 1u << 14;       // angle and rate limit not both satisfiable
inline constexpr std::uint16_t fault_latched = 1u << 15;        // mode is FAULT (until the switch goes off and on)
}  // namespace fault_bit
// NOLINTEND(readability-identifier-naming)

struct Diagnostics {
  // 4-state error of docs/theory.md, section 6 (vehicle relative to the lane centre; left / counter-clockwise
  // positive).
  double e_d_m = 0.0;
  double e_d_dot_mps = 0.0;
  double e_phi_rad = 0.0;
  double e_phi_dot_rad_s = 0.0;
  double curvature_per_m = 0.0;       // of the centre line at the preview point
  double delta_fb_rad = 0.0;          // -K e, front-wheel angle
  double delta_ff_rad = 0.0;          // curvature feedforward, front-wheel angle
  double delta_int_rad = 0.0;         // integral action on the tracking offset, front-wheel angle
  std::array<double, 4> k{};          // gain used this cycle
  double swa_ref_deg = 0.0;           // (delta_fb + delta_ff + delta_int) * steering ratio, before the inner loop
  double swa_limit_deg = 0.0;         // active angle limit (ISO 11270 via the steady-state model, actuator-capped)
  double swa_rate_limit_deg_s = 0.0;  // active rate limit
  double speed_used_mps = 0.0;        // the validated speed the limits and gains were taken at
  double dt_s = 0.0;                  // time step used (0 on the first cycle and when time was invalid)
  double lane_width_m = 0.0;          // remembered lane width
  double lane_lost_time_s = 0.0;      // how long no line has been usable
  double return_path_offset_m = 0.0;  // reference offset the LQR tracks (0 once back on the centre)
  bool target_valid = false;          // an error could be computed this cycle
  // The Kalman estimator (estimator_kalman): its sensor-error and sideslip estimates, and the frame it took this
  // cycle through its update (not a frame that started the lane) with that frame's normalised innovation squared
  // (chi-square with 4 degrees of freedom when the filter is consistent).
  double est_gyro_bias_rad_s = 0.0;
  double est_swa_offset_rad = 0.0;
  double est_vy_mps = 0.0;
  bool est_frame = false;
  double est_nis = 0.0;
};

struct Outputs {
  double swa_cmd_deg = 0.0;  // steering-wheel angle command, left positive; always within the active limits
  bool steer_request = false;
  Mode mode = Mode::kOff;
  std::uint16_t fault_bits = 0;
  Diagnostics diag;
};

}  // namespace latctl::core
