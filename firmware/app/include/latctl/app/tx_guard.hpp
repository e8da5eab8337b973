// The TX guard: the last check every STEERING_COMMAND passes before the bus, independent of the controller (panda's
// role, on the same processor). It has its own steering-limit computation (written from the single-track model's
// steady state and direct jerk term, not from core::steering_limits; tested against the golden table) and judges
// the frame as the receiver will see it, on the decoded wire values:
//   - request bit only in ACTIVE or RAMP_OUT, and never with a latched fault (mode FAULT or fault_latched set);
//   - |angle| <= the angle limit at the speed on the bus;
//   - |angle - previous angle sent| <= rate limit * dt, where dt is the time between the two frames; when that is
//     less than one wire quantum, a one-quantum step is allowed once the angle has stood long enough for the rate
//     to cover it (the limiter's rule, command_limiter.hpp). The first requesting frame after a released one is
//     judged against the measured wheel angle (the limiter starts there), with one quantum for its rounding;
//   - counter = previous + 1 (mod 16) and a checksum that matches.
// A frame that breaks any rule is replaced by a safe one (request off, the angle of the last frame sent, the
// expected counter, a right checksum) and counted by reason. The limits come from data (TxGuardLimits: today the
// vehicle file and [controller], later a port's documented limits) and the message layout from its descriptor (the
// quantum is the angle signal's DBC factor), so a port changes data, not code.
// Real-time safe: noexcept, no heap.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "latctl/core/controller_params.hpp"
#include "latctl/core/inputs.hpp"
#include "latctl/core/outputs.hpp"
#include "latctl/core/vehicle.hpp"
#include "latctl/dbc/signal_desc.hpp"
#include "latctl/hal/can_frame.hpp"

namespace latctl::app {

// What the guard's limits are computed from, in the units of the data they come from.
struct TxGuardLimits {
  double mass_kg = 0.0;
  double lf_m = 0.0;
  double lr_m = 0.0;
  double cf_axle_n_per_rad = 0.0;
  double cr_axle_n_per_rad = 0.0;
  double steering_ratio = 0.0;
  double max_swa_deg = 0.0;  // the actuator's caps
  double max_swa_rate_deg_s = 0.0;
  double max_lateral_accel_mps2 = 0.0;  // ISO 11270 bounds
  double max_lateral_jerk_mps3 = 0.0;
};

[[nodiscard]] TxGuardLimits guard_limits(const core::VehicleParams& vehicle,
                                         const core::ControllerParams& params) noexcept;

// The command message as the guard reads and writes it: its descriptor and which signals are which.
struct TxGuardMessage {
  const dbc::MessageDesc* desc = nullptr;
  std::size_t request_signal = 0;
  std::size_t angle_signal = 0;  // degrees; its factor is the wire quantum
};

// STEERING_COMMAND of dbc/latctl.dbc.
[[nodiscard]] TxGuardMessage latctl_steering_command() noexcept;

struct WireLimits {
  double angle_deg = 0.0;
  double rate_deg_s = 0.0;
};

// The guard's own limits at a speed: actuator caps below 0.1 m/s and for a negative or non-finite speed; otherwise
// the smaller of the caps, the steady-state bounds a_max / v^2 and j_max / v^2 times the steering-wheel angle per
// curvature, ratio * (L + m v^2 (lr / Cf - lf / Cr) / L) (taken >= 0), and for the rate also the direct term
// ratio * m * j_max / Cf (the front axle's force follows the wheel before any yaw builds up).
[[nodiscard]] WireLimits wire_limits(const TxGuardLimits& l, double speed_mps) noexcept;

enum class TxGuardReason : std::uint8_t {
  kNone = 0,
  kAngle = 1,
  kRate = 2,
  kRequestMode = 3,   // request bit outside ACTIVE / RAMP_OUT
  kRequestFault = 4,  // request bit with a latched fault
  kCounter = 5,
  kChecksum = 6,
  kTorque = 7,    // a car port's torque: beyond its maximum, or torque without the request
  kMeasured = 8,  // a car port's torque: too far from the torque the EPS reports
};
inline constexpr std::size_t kTxGuardReasons = 9;

// Stable names ("angle", "rate", "request_mode", "request_fault", "counter", "checksum", "torque", "measured";
// "none"), used as keys in
// the stats and the replay summary.
[[nodiscard]] const char* to_string(TxGuardReason r) noexcept;

struct TxGuardStats {
  std::uint64_t frames = 0;                                // frames judged
  std::uint64_t interventions = 0;                         // frames replaced
  std::array<std::uint64_t, kTxGuardReasons> by_reason{};  // indexed by TxGuardReason (the first rule broken)
  TxGuardReason last_reason = TxGuardReason::kNone;
  bool replaced_last = false;  // the last frame judged was replaced
};

enum class TxGuardConfigStatus : std::uint8_t { kOk, kBadMessage, kBadLimits };

class TxGuard {
 public:
  // Not real-time. Refuses a message without E2E, with signals out of range or a non-positive quantum, and limits
  // that are not finite and positive.
  [[nodiscard]] TxGuardConfigStatus configure(const TxGuardMessage& message, const TxGuardLimits& limits) noexcept;
  void reset() noexcept;  // a new run: no previous frame, statistics zero

  // Judges `frame` (the encoder's STEERING_COMMAND for this cycle, stamped with the cycle time) against the mode and
  // fault bits it was made with and the inputs of the same cycle; replaces it in place when it breaks a rule.
  // Returns the first rule broken (none: the frame goes out as it is).
  TxGuardReason check(hal::CanFrame& frame, const core::Outputs& out, const core::Inputs& in) noexcept;

  [[nodiscard]] const TxGuardStats& stats() const noexcept { return stats_; }
  [[nodiscard]] double quantum_deg() const noexcept { return quantum_deg_; }
  [[nodiscard]] const TxGuardLimits& limits() const noexcept { return limits_; }

 private:
  [[nodiscard]] TxGuardReason judge(const hal::CanFrame& frame, const core::Outputs& out, const core::Inputs& in,
                                    double angle_deg, bool request) const noexcept;
  void replace(hal::CanFrame& frame) const noexcept;

  TxGuardMessage msg_{};
  TxGuardLimits limits_{};
  double quantum_deg_ = 0.0;
  bool configured_ = false;

  // The last frame that went out.
  bool have_last_ = false;
  bool last_request_ = false;
  double last_angle_deg_ = 0.0;
  std::uint8_t last_counter_ = 0;
  std::int64_t last_t_ns_ = 0;
  std::int64_t angle_since_ns_ = 0;  // when the angle sent last changed
  double speed_mps_ = -1.0;          // the last fresh speed seen (-1: none yet: actuator caps)
  TxGuardStats stats_{};
};

}  // namespace latctl::app
