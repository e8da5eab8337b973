// Plant: the integration loop, the sensor schedule and the publish queue.
#include "latctl/plant/plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "latctl/core/types.hpp"

namespace latctl::plant {
namespace {

constexpr std::int64_t kTrackEverySteps = 10;

std::int64_t steps_per(double rate_hz, double integration_rate_hz) {
  return std::max<std::int64_t>(1, std::llround(integration_rate_hz / rate_hz));
}

SingleTrackOptions track_options(const PlantParams& p) {
  SingleTrackOptions o;
  o.friction_coefficient = p.friction_coefficient;
  o.shape = p.tyre;
  o.low_speed_mps = p.low_speed_mps;
  o.side_load = p.side_load;
  return o;
}

bool finite(const VehicleState& s) {
  return std::isfinite(s.x_m) && std::isfinite(s.y_m) && std::isfinite(s.psi_rad) && std::isfinite(s.vx_mps) &&
         std::isfinite(s.vy_mps) && std::isfinite(s.r_rad_s);
}

// Linear steady state on curvature k at speed v (docs/theory.md, section 5): delta = k (L + Kv v^2),
// vy = r (lr - lf m v^2 / (Cr L)), r = v k.
struct SteadyState {
  double swa_rad;
  double vy_mps;
  double r_rad_s;
};
SteadyState linear_steady_state(const core::VehicleParams& p, double v, double k) {
  const double l = p.wheelbase_m();
  const double r = v * k;
  return {k * (l + p.understeer_gradient() * v * v) * p.steering_ratio,
          r * (p.lr_m - p.lf_m * p.mass_kg * v * v / (p.cr_axle_n_per_rad * l)), r};
}

}  // namespace

double wrap_angle(double a_rad) noexcept {
  double a = std::remainder(a_rad, 2.0 * core::kPi);  // in [-pi, pi]
  if (a <= -core::kPi) a += 2.0 * core::kPi;
  return a;
}

Plant::Plant(const core::VehicleParams& vehicle, const PlantParams& params, const Scenario& scenario,
             std::uint64_t seed)
    : vehicle_(vehicle),
      params_(params),
      scenario_(scenario),
      road_(scenario.road()),
      dynamics_(vehicle, track_options(params)),
      eps_(eps_params(params, vehicle), 0.0),
      camera_(params.camera, seed),
      motion_(params.motion, seed),
      dt_(params.step_s()),
      camera_step_per_frame_(params.integration_rate_hz / params.camera.rate_hz),
      motion_every_(steps_per(params.motion.rate_hz, params.integration_rate_hz)),
      eps_every_(steps_per(params.steering.status_rate_hz, params.integration_rate_hz)),
      lka_every_(steps_per(params.lka_switch_rate_hz, params.integration_rate_hz)) {
  const InitialState& in = scenario_.initial;
  const RoadPoint p = road_.offset_point(in.s_m, in.lateral_offset_m);
  const double k = road_.curvature_at(in.s_m);
  state_.x_m = p.x_m;
  state_.y_m = p.y_m;
  state_.psi_rad = p.heading_rad + in.heading_error_rad;
  state_.vx_mps = scenario_.speed.at(0.0);
  const SteadyState ss = linear_steady_state(vehicle_, state_.vx_mps, k);
  const double swa0 = std::clamp(ss.swa_rad, -vehicle_.max_swa_rad, vehicle_.max_swa_rad);
  eps_ = EpsActuator(eps_params(params_, vehicle_), swa0);
  if (params_.steering.mode == SteeringMode::kTorque) {
    const TorqueEpsParams tp = torque_eps_params(params_, vehicle_);
    const double rate_step = torque_eps_fastest_rate_per_s(tp, vehicle_.cf_axle_n_per_rad) * dt_;
    if (!(rate_step <= kTorqueEpsMaxRateStep)) {
      throw std::invalid_argument("torque EPS too stiff or too lightly built for the integration step: rate * step = " +
                                  std::to_string(rate_step) + " > 0.5 (raise the inertia or the integration rate)");
    }
    torque_eps_.emplace(tp, swa0);  // the hands hold the wheel where the car starts: its steady-state angle
  }
  if (state_.vx_mps < params_.low_speed_mps) {
    state_ = dynamics_.kinematic_lateral(state_, swa0 / vehicle_.steering_ratio);
  } else {
    state_.vy_mps = ss.vy_mps;
    state_.r_rad_s = ss.r_rad_s;
  }
  s_track_m_ = in.s_m;
  ay_mps2_ = dynamics_.forces(state_, swa0 / vehicle_.steering_ratio).lateral_accel_mps2;
  sample_sensors();
  publish_due();
}

EpsState Plant::eps_state_at(double t_s) const noexcept {
  return scenario_.events.eps_faulted(t_s) ? EpsState::kFault : EpsState::kReady;
}

void Plant::command_steering(double swa_cmd_rad, bool request) {
  if (torque_eps_) throw std::logic_error("command_steering: this plant's EPS takes a torque command (mode torque)");
  eps_.command(time_s(), swa_cmd_rad, request);
}

void Plant::command_steering_torque(double u, bool request) {
  if (!torque_eps_)
    throw std::logic_error("command_steering_torque: this plant's EPS takes an angle command (mode angle)");
  torque_eps_->command(time_s(), u, request);
}

const TorqueEps& Plant::torque_eps() const {
  if (!torque_eps_) throw std::logic_error("torque_eps: this plant's EPS is in angle mode");
  return *torque_eps_;
}

void Plant::integrate_step() {
  const double t0 = time_s();
  const double t1 = static_cast<double>(step_ + 1) * dt_;
  const double torque = scenario_.events.driver_torque_nm(t0);
  double delta0 = 0.0;
  double delta1 = 0.0;
  if (torque_eps_) {
    delta0 = torque_eps_->swa_rad() / vehicle_.steering_ratio;
    // The tyres' lateral force at the start of the step, held over it. Below the low-speed threshold the tyres roll
    // without slip (the kinematic mode), so there is no aligning torque; the scrub torque at standstill is not
    // modelled.
    const double fyf = state_.vx_mps < params_.low_speed_mps ? 0.0 : dynamics_.forces(state_, delta0).front_force_n;
    torque_eps_->step(t0, dt_, torque, eps_state_at(t0), fyf);
    delta1 = torque_eps_->swa_rad() / vehicle_.steering_ratio;
  } else {
    delta0 = eps_.swa_rad() / vehicle_.steering_ratio;
    eps_.step(t0, dt_, torque, eps_state_at(t0));
    delta1 = eps_.swa_rad() / vehicle_.steering_ratio;
  }
  const VehicleState next = dynamics_.step(state_, dt_, delta0, delta1, scenario_.speed.at(t1));
  if (!finite(next)) {
    throw std::runtime_error("plant state became non-finite at t = " + std::to_string(t1) + " s in scenario " +
                             scenario_.name);
  }
  state_ = next;
  const double ay = dynamics_.forces(state_, delta1).lateral_accel_mps2;
  jerk_mps3_ = (ay - ay_mps2_) / dt_;
  ay_mps2_ = ay;
  ++step_;
  // The foot point moves < 0.5 m in 10 ms at any sane speed, so tracking every 10 steps keeps the hint inside the
  // projection's fast path and on the right branch, at a tenth of the cost of doing it every step.
  if (step_ % kTrackEverySteps == 0) track();
}

void Plant::track() { s_track_m_ = road_.project_near(state_.x_m, state_.y_m, s_track_m_, 5.0).s_m; }

void Plant::sample_sensors() {
  const double t = time_s();
  auto queue = [&](SensorMessage m) {
    const double pt = publish_time_s(m);
    const auto it = std::upper_bound(pending_.begin(), pending_.end(), pt,
                                     [](double x, const SensorMessage& e) { return x < publish_time_s(e); });
    pending_.insert(it, std::move(m));
  };
  if (step_ % motion_every_ == 0) queue(motion_.sample(t, state_));
  if (step_ % eps_every_ == 0) {
    EpsSample e;
    e.time_s = t;
    e.publish_time_s = t;
    if (torque_eps_) {
      e.swa_rad = torque_eps_->measured_swa_rad();
      e.swa_rate_rad_s = torque_eps_->swa_rate_rad_s();
      e.motor_torque_nm = torque_eps_->motor_torque_nm();
      e.motor_torque_fraction = torque_eps_->motor_torque_fraction();
    } else {
      e.swa_rad = eps_.measured_swa_rad();
      e.swa_rate_rad_s = eps_.swa_rate_rad_s();
    }
    e.driver_torque_nm = scenario_.events.driver_torque_nm(t);
    e.state = eps_state_at(t);
    queue(e);
  }
  if (step_ % lka_every_ == 0) queue(LkaSwitchSample{t, t, scenario_.events.lka_on(t)});
  // Frame k is exposed at the integration step nearest k / rate: any rate, not only divisors of the grid's.
  if (step_ == std::llround(static_cast<double>(camera_frames_) * camera_step_per_frame_)) {
    ++camera_frames_;
    track();
    const Pose2 pose{state_.x_m, state_.y_m, state_.psi_rad};
    queue(camera_.capture(t, road_, pose, s_track_m_, scenario_.events.lane_quality_override(t, LaneSide::kLeft),
                          scenario_.events.lane_quality_override(t, LaneSide::kRight)));
  }
}

void Plant::publish_due() {
  const double now = time_s() + 1e-9;
  auto it = pending_.begin();
  while (it != pending_.end() && publish_time_s(*it) <= now) ++it;
  ready_.insert(ready_.end(), std::make_move_iterator(pending_.begin()), std::make_move_iterator(it));
  pending_.erase(pending_.begin(), it);
}

void Plant::advance_to(double t_s) {
  const std::int64_t target = std::llround(t_s / dt_);
  while (step_ < target) {
    integrate_step();
    sample_sensors();
    publish_due();
  }
}

std::vector<SensorMessage> Plant::take_messages() {
  std::vector<SensorMessage> out;
  out.swap(ready_);
  return out;
}

Truth Plant::truth() const {
  Truth t;
  t.time_s = time_s();
  t.state = state_;
  const Projection p = road_.project_near(state_.x_m, state_.y_m, s_track_m_, 5.0);
  t.s_m = p.s_m;
  t.lateral_error_m = p.lateral_m;
  t.heading_error_rad = wrap_angle(state_.psi_rad - p.heading_rad);
  t.road_curvature_per_m = p.curvature_per_m;
  t.lateral_accel_mps2 = ay_mps2_;
  t.lateral_jerk_mps3 = jerk_mps3_;
  if (torque_eps_) {
    t.swa_rad = torque_eps_->swa_rad();
    t.swa_rate_rad_s = torque_eps_->swa_rate_rad_s();
    t.eps_motor_torque_nm = torque_eps_->motor_torque_nm();
    t.eps_motor_torque_fraction = torque_eps_->motor_torque_fraction();
  } else {
    t.swa_rad = eps_.swa_rad();
    t.swa_rate_rad_s = eps_.swa_rate_rad_s();
  }
  t.front_wheel_angle_rad = t.swa_rad / vehicle_.steering_ratio;
  const AxleForces f = dynamics_.forces(state_, t.front_wheel_angle_rad);
  t.front_slip_rad = f.front_slip_rad;
  t.rear_slip_rad = f.rear_slip_rad;
  t.driver_torque_nm = scenario_.events.driver_torque_nm(t.time_s);
  t.eps_state = eps_state_at(t.time_s);
  t.eps_following = torque_eps_ ? torque_eps_->following() : eps_.following();
  t.lka_switch_on = scenario_.events.lka_on(t.time_s);
  return t;
}

}  // namespace latctl::plant
