// The transmit side of a car port: the car's own command message ([tx] of the port file) built from one cycle's
// outputs, within the car's documented limits, with the car's counter and checksum.
//   - angle ports (e.g. Toyota's STEERING_LTA): the controller's angle command, then the car's limits per frame: a
//     growing |angle| moves at most rate_up(v), any other move at most rate_down(v) (linear in speed between the
//     breakpoints, constant outside), |angle| <= max; the wire value a whole number of the signal's quanta,
//     rounded toward the previous frame. The first requesting frame starts from the measured angle; a frame without
//     the request carries the measured angle.
//   - torque ports (e.g. Toyota's STEERING_LKA): the torque inner loop (core/torque_loop.hpp) turns the angle
//     command into a torque, with the measured angle, rate and EPS torque, within the car's torque limits.
// A frame goes out every period_ms of the message (a 50 Hz message every second 100 Hz cycle). The request bits
// follow Outputs::steer_request; the port's constants are written into every frame, its while-request values
// only while requesting (0 otherwise). A command that cannot be encoded (non-finite) goes out as a release.
// Real-time safe after configure(): noexcept, no heap.
#pragma once

#include <cstdint>

#include "latctl/app/port.hpp"
#include "latctl/core/inputs.hpp"
#include "latctl/core/outputs.hpp"
#include "latctl/core/torque_loop.hpp"
#include "latctl/hal/can_frame.hpp"

namespace latctl::app {

struct PortTxStats {
  std::uint64_t frames = 0;               // command frames built
  std::uint64_t requesting = 0;           // of them with the request bits set
  std::uint64_t limited = 0;              // the car's limits changed the command of a requesting frame
  std::uint64_t measured_limited = 0;     // torque: the limit to the measured EPS torque was the binding one
  std::uint64_t encode_failures = 0;      // a non-finite command: sent as a release
  std::uint64_t release_no_measured = 0;  // a request without a fresh measured angle (or EPS torque): released
};

enum class PortTxConfigStatus : std::uint8_t { kOk, kNotCarPort, kBadMessage, kBadPeriod, kBadLimits };
[[nodiscard]] const char* to_string(PortTxConfigStatus s) noexcept;

// The port's measured EPS torque this cycle, in command units (valid: fresh).
struct MeasuredTorque {
  bool valid = false;
  double value = 0.0;
};

// The car's angle rate limit per frame at a speed (deg): growing |angle| takes `up`, anything else `down`.
// A speed that is not finite and >= 0 takes the last breakpoint's (the tightest for a table that falls with speed).
[[nodiscard]] double port_angle_rate_deg(const PortTx& tx, double speed_mps, bool growing) noexcept;

class PortTxStage {
 public:
  // Not real-time. Checks the command message (E2E, signals), the limits and that period_ms is a whole number of
  // loop periods.
  [[nodiscard]] PortTxConfigStatus configure(const Port& port, std::int64_t loop_period_ns) noexcept;
  void reset() noexcept;

  // One cycle. Returns true and fills `frame` when a command frame is due this cycle.
  bool step(const core::Outputs& out, const core::Inputs& in, const MeasuredTorque& torque, std::int64_t t_ns,
            hal::CanFrame& frame) noexcept;
  // The last frame: request off (angle: at the measured angle; torque: 0), whether or not a frame is due.
  void release(const core::Inputs& in, std::int64_t t_ns, hal::CanFrame& frame) noexcept;

  [[nodiscard]] const PortTxStats& stats() const noexcept { return stats_; }
  [[nodiscard]] std::uint32_t cycles_per_frame() const noexcept { return every_; }
  [[nodiscard]] double quantum() const noexcept { return quantum_; }
  [[nodiscard]] const core::TorqueLoop& torque_loop() const noexcept { return loop_; }

 private:
  void encode(bool request, double command, hal::CanFrame& frame, std::int64_t t_ns) noexcept;
  [[nodiscard]] double angle_command(const core::Outputs& out, const core::Inputs& in, bool& request) noexcept;
  [[nodiscard]] double torque_command(const core::Outputs& out, const core::Inputs& in, const MeasuredTorque& torque,
                                      bool& request) noexcept;

  PortTx tx_{};
  PortTxKind kind_ = PortTxKind::kNone;
  bool configured_ = false;
  std::uint32_t every_ = 1;
  double frame_dt_s_ = 0.0;
  double quantum_ = 0.0;  // the command signal's factor
  core::TorqueLoop loop_;
  std::uint64_t cycle_ = 0;
  std::uint8_t counter_ = 0;
  bool last_request_ = false;
  double last_command_ = 0.0;
  PortTxStats stats_{};
};

}  // namespace latctl::app
