// Speed / yaw-rate sensor model.
#include "latctl/plant/motion_sensor.hpp"

namespace latctl::plant {

MotionSensor::MotionSensor(const MotionSensorParams& params, std::uint64_t seed)
    : params_(params), noise_(seed, NoiseStream::kMotionSensor) {}

MotionSample MotionSensor::sample(double t_s, const VehicleState& state) {
  MotionSample m;
  m.time_s = t_s;
  m.publish_time_s = t_s + params_.latency_s;
  m.speed_mps = noise_.gaussian(state.vx_mps, params_.speed_noise_std_mps);
  m.yaw_rate_rad_s = noise_.gaussian(state.r_rad_s + params_.yaw_rate_bias_rad_s, params_.yaw_rate_noise_std_rad_s);
  return m;
}

}  // namespace latctl::plant
