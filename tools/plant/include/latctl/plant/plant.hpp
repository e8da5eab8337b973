// The simulated vehicle world for one scenario: single-track dynamics, EPS actuator, camera, motion sensor and the
// scripted events, advanced on a fixed integration grid (1 kHz by default) while a controller talks to it at its
// own rate. Sensor messages come out timestamped, in publish order; the truth (errors against the real road)
// is available at any time. Used by `latctl sim` and, in real time, by `latctl plant`.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "latctl/core/vehicle.hpp"
#include "latctl/plant/camera.hpp"
#include "latctl/plant/eps.hpp"
#include "latctl/plant/messages.hpp"
#include "latctl/plant/motion_sensor.hpp"
#include "latctl/plant/plant_params.hpp"
#include "latctl/plant/road.hpp"
#include "latctl/plant/scenario.hpp"
#include "latctl/plant/single_track.hpp"
#include "latctl/plant/torque_eps.hpp"

namespace latctl::plant {

// Ground truth at the current time. Errors are those of the centre of gravity against the true centre line.
struct Truth {
  double time_s = 0.0;
  VehicleState state{};
  double s_m = 0.0;
  double lateral_error_m = 0.0;    // + left of the centre line
  double heading_error_rad = 0.0;  // psi - road heading, wrapped to (-pi, pi]
  double road_curvature_per_m = 0.0;
  double lateral_accel_mps2 = 0.0;
  double lateral_jerk_mps3 = 0.0;  // difference quotient of a_y over the last integration step
  double swa_rad = 0.0;
  double swa_rate_rad_s = 0.0;
  double front_wheel_angle_rad = 0.0;
  double front_slip_rad = 0.0;
  double rear_slip_rad = 0.0;
  double driver_torque_nm = 0.0;
  double eps_motor_torque_nm = 0.0;        // torque mode: the measured assist torque at the wheel (else 0)
  double eps_motor_torque_fraction = 0.0;  // the same as a fraction of the full command
  EpsState eps_state = EpsState::kReady;
  bool eps_following = false;
  bool lka_switch_on = false;
};

// Wraps to (-pi, pi].
[[nodiscard]] double wrap_angle(double a_rad) noexcept;

class Plant {
 public:
  // The car starts at the scenario's initial state, in the linear steady state of the road curvature there (on a
  // straight: vy = r = 0, wheel centred). Throws RoadError if the scenario's road cannot be built.
  Plant(const core::VehicleParams& vehicle, const PlantParams& params, const Scenario& scenario, std::uint64_t seed);

  [[nodiscard]] double time_s() const noexcept { return static_cast<double>(step_) * dt_; }
  [[nodiscard]] double step_s() const noexcept { return dt_; }
  [[nodiscard]] bool finished() const noexcept { return time_s() >= scenario_.duration_s - 0.5 * dt_; }

  [[nodiscard]] SteeringMode steering_mode() const noexcept { return params_.steering.mode; }

  // Steering-wheel angle command issued now (at time_s()); the EPS sees it after its transport delay. Angle mode
  // only: throws std::logic_error on a torque-mode plant.
  void command_steering(double swa_cmd_rad, bool request);

  // Normalised torque command u in [-1, 1] (a fraction of the full command torque, + left) issued now; the motor
  // sees it after the transport delay. Torque mode only: throws std::logic_error on an angle-mode plant.
  void command_steering_torque(double u, bool request);

  // Integrates up to t_s (rounded to the integration grid; earlier times are a no-op), sampling every sensor on its
  // schedule. Throws std::runtime_error if the state ever becomes non-finite.
  void advance_to(double t_s);

  // Messages published up to time_s() not yet taken, in publish-time order (ties: sampling order).
  [[nodiscard]] std::vector<SensorMessage> take_messages();

  [[nodiscard]] Truth truth() const;
  [[nodiscard]] const Road& road() const noexcept { return road_; }
  [[nodiscard]] const Scenario& scenario() const noexcept { return scenario_; }
  [[nodiscard]] const SingleTrack& dynamics() const noexcept { return dynamics_; }
  // The angle-mode actuator (idle in torque mode).
  [[nodiscard]] const EpsActuator& eps() const noexcept { return eps_; }
  // The torque-mode actuator; throws std::logic_error on an angle-mode plant.
  [[nodiscard]] const TorqueEps& torque_eps() const;
  [[nodiscard]] const PlantParams& params() const noexcept { return params_; }

 private:
  void integrate_step();
  void track();  // updates the road foot point of the centre of gravity
  void sample_sensors();
  void publish_due();
  [[nodiscard]] EpsState eps_state_at(double t_s) const noexcept;

  core::VehicleParams vehicle_;
  PlantParams params_;
  Scenario scenario_;
  Road road_;
  SingleTrack dynamics_;
  EpsActuator eps_;
  std::optional<TorqueEps> torque_eps_;  // set in torque mode, which then steers with it instead of eps_
  Camera camera_;
  MotionSensor motion_;
  double dt_;
  std::int64_t step_ = 0;
  double camera_step_per_frame_;    // integration steps per camera frame (need not be whole)
  std::int64_t camera_frames_ = 0;  // frames exposed so far
  std::int64_t motion_every_;
  std::int64_t eps_every_;
  std::int64_t lka_every_;
  VehicleState state_{};
  double s_track_m_ = 0.0;
  double ay_mps2_ = 0.0;
  double jerk_mps3_ = 0.0;
  std::vector<SensorMessage> pending_;  // sampled, waiting for their publish time (sorted)
  std::vector<SensorMessage> ready_;
};

}  // namespace latctl::plant
