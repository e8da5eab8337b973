// What the simulated vehicle publishes: timestamped sensor messages, in SI units and ISO 8855 (y left). The
// simulation loop turns each into CAN frames at its publish time; nothing here knows about CAN.
#pragma once

#include <variant>

#include "latctl/plant/eps.hpp"

namespace latctl::plant {

// One lane line in the vehicle frame at the centre of gravity: y = c0 + c1 x + c2 x^2 + c3 x^3.
struct LaneLineMeasurement {
  double c0_m = 0.0;
  double c1_rad = 0.0;    // slope (tan of the relative heading)
  double c2_per_m = 0.0;  // half the curvature at x = 0
  double c3_per_m2 = 0.0;
  int quality = 0;  // 0 = not seen, 3 = best (Mobileye convention)
  double view_range_m = 0.0;
};

// The camera exposes a frame at exposure_time_s and puts it on the bus latency later, at publish_time_s: the time
// it arrives, which is all the firmware learns (its lane frames carry no exposure time).
struct CameraFrame {
  double exposure_time_s = 0.0;
  double publish_time_s = 0.0;
  LaneLineMeasurement left;
  LaneLineMeasurement right;
};

struct MotionSample {
  double time_s = 0.0;
  double publish_time_s = 0.0;
  double speed_mps = 0.0;
  double yaw_rate_rad_s = 0.0;
};

struct EpsSample {
  double time_s = 0.0;
  double publish_time_s = 0.0;
  double swa_rad = 0.0;
  double swa_rate_rad_s = 0.0;
  double driver_torque_nm = 0.0;
  EpsState state = EpsState::kReady;
  // The torque EPS's measured motor torque at the wheel, and as a fraction of its full command (0 in angle mode:
  // the angle servo does not model its motor).
  double motor_torque_nm = 0.0;
  double motor_torque_fraction = 0.0;
};

// The driver's lane-keeping switch (scripted by the scenario).
struct LkaSwitchSample {
  double time_s = 0.0;
  double publish_time_s = 0.0;
  bool on = false;
};

using SensorMessage = std::variant<CameraFrame, MotionSample, EpsSample, LkaSwitchSample>;

[[nodiscard]] inline double publish_time_s(const SensorMessage& m) noexcept {
  return std::visit([](const auto& v) { return v.publish_time_s; }, m);
}

}  // namespace latctl::plant
