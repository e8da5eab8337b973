// The controller step: one pure, deterministic, allocation-free function per 100 Hz cycle that turns Inputs into
// a limited steering-wheel command (pipeline in docs/controller.md). No I/O, no clock reads (time is an input).
#pragma once

#include <cstdint>

#include "latctl/core/angle_loop.hpp"
#include "latctl/core/centre_line.hpp"
#include "latctl/core/controller_params.hpp"
#include "latctl/core/gain_table.hpp"
#include "latctl/core/inputs.hpp"
#include "latctl/core/lane_track.hpp"
#include "latctl/core/odometry.hpp"
#include "latctl/core/outputs.hpp"
#include "latctl/core/return_path.hpp"
#include "latctl/core/supervisor.hpp"
#include "latctl/core/vehicle.hpp"

namespace latctl::core {

enum class ConfigureStatus : std::uint8_t {
  ok,
  bad_vehicle,
  bad_params,
  bad_gain_table,
  period_mismatch,  // the gain table was solved for another sample period than nominal_period_s
  oversteer_limit,
};

[[nodiscard]] const char* to_string(ConfigureStatus s) noexcept;

class Controller {
 public:
  // Validates and takes a COPY of everything, the gain table included (about 40 KB), so the controller never
  // depends on the lifetime of the caller's objects; swapping a table means calling configure() again. On any error
  // the controller stays (or becomes) unconfigured: step() then reports FAULT with the request bit off and a
  // command of 0. The table must carry the period it was solved for, equal to params.nominal_period_s. Not
  // real-time: call before the loop starts.
  [[nodiscard]] ConfigureStatus configure(const VehicleParams& vehicle, const ControllerParams& params,
                                          const GainTable& table) noexcept;

  // Back to the state right after configure() (mode OFF, no lane memory, no time).
  void reset() noexcept;

  // One cycle. Real-time safe: noexcept, no heap, no I/O, bounded time.
  void step(const Inputs& in, Outputs& out) noexcept;

  [[nodiscard]] bool configured() const noexcept { return configured_; }
  [[nodiscard]] const VehicleParams& vehicle() const noexcept { return vehicle_; }
  [[nodiscard]] const ControllerParams& params() const noexcept { return params_; }

 private:
  struct HeldCentre {
    bool valid = false;
    LanePolynomial poly;
    Pose2 anchor;
  };

  double update_time(double time_s, bool& time_ok) noexcept;

  bool configured_ = false;
  VehicleParams vehicle_{};
  ControllerParams params_{};
  GainTable table_{};

  // State (all of it; reset() clears it).
  bool have_time_ = false;
  double last_time_s_ = 0.0;
  Odometry odometry_;
  LaneTrack left_track_;
  LaneTrack right_track_;
  CentreLineEstimator centre_;
  HeldCentre held_centre_;
  double lane_lost_time_s_ = 0.0;
  double speed_mps_ = 0.0;       // last valid values
  double yaw_rate_rps_ = 0.0;
  double swa_meas_rad_ = 0.0;
  ReturnPath return_path_;
  AngleLoop angle_loop_;
  Supervisor supervisor_;
  double prev_cmd_rad_ = 0.0;    // the command sent last cycle
  double integral_rad_ = 0.0;
  double ramp_target_rad_ = 0.0; // where RAMP_OUT takes the command: the wheel's angle when it began    // integral action, front-wheel angle (see ControllerParams::integral_time_s)
};

}  // namespace latctl::core
