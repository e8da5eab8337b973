// Electric power steering in torque mode: the steering wheel, column and rack as one rotational inertia referred to
// the steering wheel, driven by the EPS motor's assist torque (a normalised command after a transport delay and a
// first-order motor lag), the driver's hands (a spring-damper towards where they hold, plus scripted torque), the
// front tyres' self-aligning torque, viscous friction and the end stops:
//   J theta_dd = T_assist + T_driver + T_align - B theta_d,
//   T_driver = T_scripted - k_h (theta - theta_hands) - c_h theta_d,
//   T_align = -(pneumatic + mechanical trail) F_yf / steering_ratio.
// Units SI, ISO 8855 (left positive); equation, parameters and defaults in docs/plant.md.
#pragma once

#include <cstdint>
#include <deque>

#include "latctl/plant/eps.hpp"

namespace latctl::plant {

struct TorqueEpsParams {
  double inertia_kgm2 = 0.05;               // wheel + column + rack + motor, referred to the steering wheel
  double damping_nm_s_per_rad = 0.8;        // viscous friction of column, rack and motor, at the wheel
  double hands_stiffness_nm_per_rad = 2.0;  // 0 with hands_damping 0: hands off
  double hands_damping_nm_s_per_rad = 0.2;
  double pneumatic_trail_m = 0.025;
  double mechanical_trail_m = 0.015;
  double full_command_torque_nm = 8.0;  // assist at the wheel for |u| = 1
  double motor_bandwidth_hz = 15.0;     // first-order lag, time constant 1 / (2 pi f)
  double transport_delay_s = 0.02;
  double steering_ratio = 16.0;          // from [vehicle]
  double max_swa_rad = 0.0;              // end stops, from [vehicle]
  double angle_sensor_offset_rad = 0.0;  // measured - true steering-wheel angle
};

// The fastest rate of the wheel's linearised dynamics [1/s]: (B + c_h)/J + sqrt((k_h + k_align)/J), where
// k_align = (trails) C_f / ratio^2 is the aligning torque's stiffness at the wheel for a front axle of cornering
// stiffness C_f (the tyre's steepest slope). RK4 with this rate times the step <= kTorqueEpsMaxRateStep stays far
// inside its stability region (|lambda h| < 2.78) with a negligible step error.
[[nodiscard]] double torque_eps_fastest_rate_per_s(const TorqueEpsParams& p,
                                                   double front_cornering_stiffness_n_per_rad) noexcept;
inline constexpr double kTorqueEpsMaxRateStep = 0.5;

class TorqueEps {
 public:
  // The wheel starts at rest at initial_swa_rad, where the hands also hold. Throws std::invalid_argument for a
  // non-positive inertia, steering ratio, bandwidth, full torque or end stop, or a negative damping, stiffness,
  // trail or delay (the step size is the caller's: check torque_eps_fastest_rate_per_s against it).
  TorqueEps(const TorqueEpsParams& params, double initial_swa_rad);

  // Normalised torque command u (a fraction of full_command_torque_nm, + steers left) issued at t_s; the motor sees
  // it from t_s + transport_delay_s on. u is clamped to [-1, 1]; non-finite commands are ignored (a real EPS
  // rejects them on its CAN input).
  void command(double t_s, double u, bool request);

  // Where the driver's hands hold the wheel (the rest position of their spring).
  void hold_hands_at(double swa_rad) noexcept { hands_swa_ = swa_rad; }

  // Advances from t_s to t_s + dt_s. The driver's scripted torque, the EPS state and the front axle's lateral force
  // (wheel frame, + left, as SingleTrack::forces reports it) hold over the step.
  void step(double t_s, double dt_s, double driver_torque_nm, EpsState state, double front_lateral_force_n);

  [[nodiscard]] double swa_rad() const noexcept { return angle_; }
  // What the EPS's angle sensor reports: true angle + its offset (the firmware closes its loop on this).
  [[nodiscard]] double measured_swa_rad() const noexcept { return angle_ + params_.angle_sensor_offset_rad; }
  [[nodiscard]] double swa_rate_rad_s() const noexcept { return rate_; }
  // The motor's assist torque at the wheel as the EPS measures and reports it (delayed and lagged), and as a
  // fraction of full_command_torque_nm, the units of the command.
  [[nodiscard]] double motor_torque_nm() const noexcept { return motor_nm_; }
  [[nodiscard]] double motor_torque_fraction() const noexcept { return motor_nm_ / params_.full_command_torque_nm; }
  // True while the motor assists (delayed request set and EPS ready).
  [[nodiscard]] bool following() const noexcept { return following_; }
  [[nodiscard]] double hands_swa_rad() const noexcept { return hands_swa_; }
  // The self-aligning torque at the wheel for a front axle force (+ left): it turns the wheel towards zero slip.
  [[nodiscard]] double aligning_torque_nm(double front_lateral_force_n) const noexcept;
  [[nodiscard]] const TorqueEpsParams& params() const noexcept { return params_; }

 private:
  struct Pending {
    double apply_at_s;
    double u;
    bool request;
  };
  TorqueEpsParams params_;
  double tau_s_ = 0.0;  // motor time constant
  std::deque<Pending> pending_;
  double u_ = 0.0;
  bool request_ = false;
  bool following_ = false;
  double hands_swa_ = 0.0;
  double angle_ = 0.0;
  double rate_ = 0.0;
  double motor_nm_ = 0.0;
};

}  // namespace latctl::plant
