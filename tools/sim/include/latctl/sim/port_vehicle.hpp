// The vehicle side of the bus for a car port (app/port.hpp): the plant's sensor messages as that car's own frames,
// and the car's command message read back as its EPS reads it. With it `latctl sim --port` runs the firmware on a
// car's matrix in closed loop: every [rx] message of the port at its period, each input written back through the
// port's formula (the inverse of what the firmware computes), the port's checksums and counters; the camera's
// Mobileye lane frames on the port's lane bus; and the command (angle, or torque as a fraction of the port's
// maximum) to the plant's EPS.
//
// The inverse of an input's formula y = scale * sum(w_i s_i) + offset: a mean (equal weights 1/n) sets every signal
// to the same value; a sum fills the signals in order, each rounded to its own resolution and clamped to its range,
// the last one taking what is left (STEER_ANGLE 1.5 deg + STEER_FRACTION 0.1 deg gives the angle to 0.1 deg).
// Enumerated inputs: the EPS state is the port's first `active` value while the EPS follows (its first `ready` value
// otherwise, its first `fault` value in a fault); the engage switch its first `on` value, or the smallest
// non-negative value not in `on`. A torque port's measured EPS torque is the plant's motor torque in command units.
// Host side: allocates and throws.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "latctl/app/port.hpp"
#include "latctl/hal/can_frame.hpp"
#include "latctl/plant/messages.hpp"
#include "latctl/sim/vehicle_frames.hpp"

namespace latctl::sim {

// What the EPS last accepted from the car's command message.
struct PortCommandRx {
  bool valid = false;
  std::int64_t time_ns = 0;
  bool request = false;
  double value = 0.0;     // angle (deg) or torque (command units), as decoded
  double fraction = 0.0;  // torque: value / the port's maximum
};

struct PortVehicleStats {
  std::uint64_t frames = 0;          // the port's frames sent (lane frames included)
  std::uint64_t commands = 0;        // command frames accepted
  std::uint64_t bad_commands = 0;    // wrong length or checksum: ignored (the EPS keeps the last good one)
  std::uint64_t counter_errors = 0;  // accepted, but the counter did not follow
  std::uint64_t ignored = 0;         // other frames from the controller
};

class PortVehicle {
 public:
  // Throws std::invalid_argument for a port that sends no car command message.
  explicit PortVehicle(const app::Port& port);

  // One plant message (published up to now): its values become the latest; a camera frame goes out at once as
  // the four lane frames on the lane bus.
  void take(const plant::SensorMessage& message, std::vector<hal::CanFrame>& out);
  // Every [rx] message whose period has come by now_ns, from the latest values, stamped at its due time.
  void publish_due(std::int64_t now_ns, std::vector<hal::CanFrame>& out);
  // A frame from the controller's side of the bus.
  void read(const hal::CanFrame& frame);

  [[nodiscard]] const PortCommandRx& command() const noexcept { return command_; }
  [[nodiscard]] const PortVehicleStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const VehicleTxStats& lane_stats() const noexcept { return lanes_.stats(); }
  // The speed and steering angle of the last frames sent, as the firmware decodes them (for the trace).
  [[nodiscard]] double sent_speed_mps() const noexcept { return sent_speed_mps_; }
  [[nodiscard]] double sent_swa_deg() const noexcept { return sent_swa_deg_; }

 private:
  struct Latest {
    std::optional<plant::MotionSample> motion;
    std::optional<plant::EpsSample> eps;
    std::optional<plant::LkaSwitchSample> lka;
  };
  [[nodiscard]] bool value_of(app::PortInput input, double& value) const;
  void encode_message(std::size_t index, std::int64_t t_ns, std::vector<hal::CanFrame>& out);

  app::Port port_;
  Latest latest_;
  VehicleFrameEncoder lanes_;              // latctl.dbc's Mobileye lane frames
  std::vector<std::int64_t> next_due_ns_;  // by port message
  std::vector<std::uint8_t> counters_;
  bool have_counter_ = false;
  std::uint8_t last_counter_ = 0;
  PortCommandRx command_{};
  PortVehicleStats stats_{};
  double sent_speed_mps_ = 0.0;
  double sent_swa_deg_ = 0.0;
};

}  // namespace latctl::sim
