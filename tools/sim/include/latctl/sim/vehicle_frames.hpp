// The vehicle side of the controller's CAN bus: the sensor messages of the simulated car (plant::SensorMessage,
// SI units, ISO 8855) turned into the frames a real car would send (VEHICLE_DYNAMICS, EPS_STATUS, LKA_REQUEST and
// the four Mobileye lane frames), and the controller's frames (STEERING_COMMAND, LATCTL_STATUS) read back the way
// the EPS and the vehicle would read them (length, CRC, counter). Everything goes through the generated latctl.dbc
// wrappers, so the simulator exercises the same wire format as the firmware. Used by `latctl sim` (in-memory bus)
// and by the HIL plant (SocketCAN): nothing here knows which bus carries the frames or what clock runs.
#pragma once

#include <cstdint>
#include <vector>

#include "latctl/core/outputs.hpp"
#include "latctl/hal/can_frame.hpp"
#include "latctl/plant/messages.hpp"

namespace latctl::sim {

struct VehicleTxStats {
  std::uint64_t frames = 0;
  // Frames in which a value had to be clamped to its DBC range (e.g. a lane cubic beyond the Mobileye C3 range).
  // The frame still goes out, carrying the clamped value, as a real sensor would send it.
  std::uint64_t saturated_frames = 0;
  // Messages that could not be encoded at all (a non-finite value): not sent, counted.
  std::uint64_t encode_failures = 0;
};

// Mobileye fields the camera model does not produce; fixed, documented values (docs/sim.md).
struct LaneFrameDefaults {
  double marking_width_m = 0.15;
};

// The values of the last frames sent, as a receiver decodes them (after the DBC's quantisation): what the
// controller can have seen, which is what the limit audit must judge it by.
struct SentValues {
  bool have_speed = false;
  double speed_mps = 0.0;
  bool have_swa = false;
  double swa_deg = 0.0;
};

class VehicleFrameEncoder {
 public:
  explicit VehicleFrameEncoder(LaneFrameDefaults lane = {}) : lane_(lane) {}

  // Appends the frames that carry one message, stamped at its publish time. A camera frame becomes four frames
  // (left A, left B, right A, right B): the Mobileye layout has no camera time stamp, so the receiver can only
  // know when the frame arrived.
  void encode(const plant::SensorMessage& message, std::vector<hal::CanFrame>& out);

  [[nodiscard]] const VehicleTxStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const SentValues& sent() const noexcept { return sent_; }

 private:
  void encode_motion(const plant::MotionSample& m, std::vector<hal::CanFrame>& out);
  void encode_eps(const plant::EpsSample& m, std::vector<hal::CanFrame>& out);
  void encode_lka(const plant::LkaSwitchSample& m, std::vector<hal::CanFrame>& out);
  void encode_camera(const plant::CameraFrame& m, std::vector<hal::CanFrame>& out);

  LaneFrameDefaults lane_;
  std::uint8_t dynamics_counter_ = 0;
  std::uint8_t eps_counter_ = 0;
  std::uint8_t lka_counter_ = 0;
  VehicleTxStats stats_{};
  SentValues sent_{};
};

// What the EPS last accepted from STEERING_COMMAND.
struct SteeringCommandRx {
  bool valid = false;  // at least one command accepted
  std::int64_t time_ns = 0;
  double swa_cmd_deg = 0.0;
  bool request = false;
};

// What the vehicle last read from LATCTL_STATUS.
struct ControllerStatusRx {
  bool valid = false;
  std::int64_t time_ns = 0;
  core::Mode mode = core::Mode::kOff;
  std::uint16_t fault_bits = 0;
  double lateral_error_m = 0.0;
  double heading_error_rad = 0.0;
};

struct EcuRxStats {
  std::uint64_t commands = 0;  // STEERING_COMMAND frames accepted
  std::uint64_t statuses = 0;  // LATCTL_STATUS frames accepted
  std::uint64_t ignored = 0;   // other ids (the vehicle's own frames echoed, foreign traffic)
  std::uint64_t bad_length = 0;
  std::uint64_t bad_checksum = 0;
  std::uint64_t counter_errors = 0;  // repeated or jumping STEERING_COMMAND counter (frame still accepted)
  std::uint64_t bad_values = 0;      // decodes to NaN/inf or outside the DBC range: rejected
};

// Reads the controller's frames as the EPS / vehicle gateway would. A command with a bad length, CRC or value is
// rejected (the EPS keeps the last good one, as a real EPS holds through a single bad frame); a counter that does
// not follow is counted but the frame is used (a lost frame must not make the EPS drop a valid command).
class EcuFrameDecoder {
 public:
  enum class Kind : std::uint8_t { kCommand, kStatus, kIgnored, kRejected };

  Kind decode(const hal::CanFrame& frame);

  [[nodiscard]] const SteeringCommandRx& command() const noexcept { return command_; }
  [[nodiscard]] const ControllerStatusRx& status() const noexcept { return status_; }
  [[nodiscard]] const EcuRxStats& stats() const noexcept { return stats_; }

 private:
  SteeringCommandRx command_{};
  ControllerStatusRx status_{};
  bool have_counter_ = false;
  std::uint8_t last_counter_ = 0;
  EcuRxStats stats_{};
};

}  // namespace latctl::sim
