// Electric power steering in angle mode: a transport delay on the command, a second-order position servo on the
// steering-wheel angle with a motor speed limit and end stops, the EPS state, and what happens when the controller
// does not request steering (the wheel holds, deflected only by the driver's torque). Its angle sensor may read off
// by a constant offset: the EPS closes its loop on that sensor, so the wheel settles at command - offset, and what it
// reports is the true angle + offset.
#pragma once

#include <cstdint>
#include <deque>

namespace latctl::plant {

enum class EpsState : std::uint8_t { kReady, kFault };

struct EpsParams {
  double natural_frequency_hz = 10.0;
  double damping_ratio = 0.7;
  double transport_delay_s = 0.02;
  double max_swa_rad = 0.0;         // end stops, from [vehicle]
  double max_swa_rate_rad_s = 0.0;  // motor speed limit, from [vehicle]
  // Steering-wheel deflection per N*m of driver torque against the servo (or the holding hands).
  double driver_compliance_rad_per_nm = 0.0;
  double angle_sensor_offset_rad = 0.0;  // measured - true steering-wheel angle
};

class EpsActuator {
 public:
  EpsActuator(const EpsParams& params, double initial_swa_rad);

  // Command issued at t_s; the servo sees it from t_s + transport_delay_s on. Non-finite commands are ignored
  // (a real EPS rejects them on its CAN input).
  void command(double t_s, double swa_cmd_rad, bool request);

  // Advances the servo from t_s to t_s + dt_s. driver_torque_nm and state hold over the step.
  void step(double t_s, double dt_s, double driver_torque_nm, EpsState state);

  // The steering wheel's true angle (what steers the car).
  [[nodiscard]] double swa_rad() const noexcept { return angle_; }
  // What the EPS's angle sensor reports (true angle + its offset); the servo tracks the command in these terms.
  [[nodiscard]] double measured_swa_rad() const noexcept { return angle_ + params_.angle_sensor_offset_rad; }
  [[nodiscard]] double swa_rate_rad_s() const noexcept { return rate_; }
  // True while the servo tracks the controller's command (request set, EPS ready, command delivered).
  [[nodiscard]] bool following() const noexcept { return following_; }
  [[nodiscard]] double reference_rad() const noexcept { return reference_; }
  [[nodiscard]] const EpsParams& params() const noexcept { return params_; }

 private:
  struct Pending {
    double apply_at_s;
    double swa_rad;
    bool request;
  };
  EpsParams params_;
  double omega_n_ = 0.0;
  std::deque<Pending> pending_;
  double cmd_ = 0.0;
  bool request_ = false;
  bool following_ = false;
  double hold_ = 0.0;
  double reference_ = 0.0;
  double angle_ = 0.0;
  double rate_ = 0.0;  // servo velocity state (already within the speed limit)
};

}  // namespace latctl::plant
