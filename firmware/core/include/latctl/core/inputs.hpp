// What the controller reads each cycle: the CAN layer (or the simulator) fills one Inputs per 100 Hz step.
// SI units and the ISO 8855 vehicle frame (x forward, y left, yaw counter-clockwise positive) everywhere, except the
// steering-wheel signals, which keep the CAN interface's degrees (named _deg).
#pragma once

#include <cstdint>

namespace latctl::core {

// Freshness of one signal as judged by the RX checks (period, counter, CRC, range). Anything but `fresh` means
// the value must not be used; values outside the enum are treated like `invalid`.
enum class Health : std::uint8_t { kFresh = 0, kStale = 1, kInvalid = 2 };

// State reported by the EPS. `not_ready` = temporarily unable to follow angle commands; `fault` = the actuator
// declares itself faulty.
enum class EpsState : std::uint8_t { kNotReady = 0, kReady = 1, kFault = 2 };

// One camera lane line in the vehicle frame at the moment the frame was taken: y = c0 + c1 x + c2 x^2 + c3 x^3.
// Its time is the time the frame ARRIVED (was received), not when it was taken: a Mobileye-layout frame carries no
// exposure time, so the arrival is all a producer knows. The controller alone takes ControllerParams::
// camera_latency_s off it to place the line at the pose it was taken from; a producer must not do it too.
struct LaneLineInput {
  double c0_m = 0.0;         // lateral offset at x = 0 (left positive)
  double c1_rad = 0.0;       // heading as slope dy/dx at x = 0 (small-angle radians)
  double c2_per_m = 0.0;     // half the second derivative (curvature/2 for a small slope)
  double c3_per_m2 = 0.0;    // a sixth of the third derivative
  std::uint8_t quality = 0;  // 0..3 (Mobileye convention: 2 and 3 are usable)
  double view_range_m = 0.0;
  double arrival_time_s = 0.0;  // when the frame arrived, on the same clock as Inputs::time_s (not its exposure)
  Health health = Health::kInvalid;
};

// A persistent end-to-end (counter/CRC) failure per message group, as decided by the RX layer. Any of them set
// drives the controller to FAULT.
struct E2eFailures {
  bool vehicle_dynamics = false;  // speed, yaw rate
  bool eps_status = false;        // measured angle, rate, driver torque, EPS state
  bool lka_request = false;
  bool lane_left = false;
  bool lane_right = false;

  [[nodiscard]] constexpr bool any() const noexcept {
    return vehicle_dynamics || eps_status || lka_request || lane_left || lane_right;
  }
};

struct Inputs {
  double time_s = 0.0;  // monotonic cycle time; dt is taken from it

  double speed_mps = 0.0;  // longitudinal speed, >= 0
  Health speed_health = Health::kInvalid;
  double yaw_rate_rad_s = 0.0;  // counter-clockwise positive
  Health yaw_rate_health = Health::kInvalid;

  LaneLineInput left_lane;
  LaneLineInput right_lane;

  double swa_meas_deg = 0.0;         // measured steering-wheel angle, left positive
  double swa_rate_meas_deg_s = 0.0;  // its rate
  double driver_torque_nm = 0.0;     // driver's torque on the wheel, left positive
  EpsState eps_state = EpsState::kNotReady;
  Health eps_health = Health::kInvalid;  // covers angle, rate, torque and state (one CAN message)

  bool lka_request = false;  // the driver's lane-keeping switch
  Health request_health = Health::kInvalid;

  E2eFailures e2e;
  // Another node transmits on our own command id (the RX layer saw it on the bus): panda's relay malfunction.
  // A FAULT condition for as long as it is set (the RX layer latches it until restart).
  bool relay_malfunction = false;
};

}  // namespace latctl::core
