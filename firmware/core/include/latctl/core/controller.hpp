// The controller step: one pure, deterministic, allocation-free function per 100 Hz cycle that turns Inputs into
// a limited steering-wheel command (pipeline in docs/controller.md). It owns the stages every lateral law shares
// (time, validation, odometry, lane tracks, centre line and hold, supervisor, limits and limiter) and calls the law
// through core::LateralLaw (lateral_law.hpp): latctl's LQR law by default, or any other law handed to configure().
// No I/O, no clock reads (time is an input).
#pragma once

#include <cstdint>

#include "latctl/core/centre_line.hpp"
#include "latctl/core/controller_params.hpp"
#include "latctl/core/gain_table.hpp"
#include "latctl/core/input_validation.hpp"
#include "latctl/core/inputs.hpp"
#include "latctl/core/lane_estimator.hpp"
#include "latctl/core/lane_track.hpp"
#include "latctl/core/lateral_law.hpp"
#include "latctl/core/lqr_law.hpp"
#include "latctl/core/odometry.hpp"
#include "latctl/core/outputs.hpp"
#include "latctl/core/steering_limits.hpp"
#include "latctl/core/supervisor.hpp"
#include "latctl/core/vehicle.hpp"

namespace latctl::core {

class Controller {
 public:
  Controller() = default;
  // Not copyable: the law in use may be the controller's own member.
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  // latctl's LQR law with this gain table. Validates and takes a COPY of everything, the table included (about
  // 40 KB), so the controller never depends on the lifetime of the caller's objects; swapping a table means calling
  // configure() again. The table must carry the period it was solved for, equal to params.nominal_period_s. On any
  // error the controller stays (or becomes) unconfigured: step() then reports FAULT with the request bit off and a
  // command of 0. Not real-time: call before the loop starts.
  [[nodiscard]] ConfigureStatus configure(const VehicleParams& vehicle, const ControllerParams& params,
                                          const GainTable& table) noexcept;

  // Another law (configured by its owner) in place of the LQR, through the same stages. The controller does not
  // own it: it must outlive the controller or the next configure(). Same validation of vehicle and parameters.
  [[nodiscard]] ConfigureStatus configure(const VehicleParams& vehicle, const ControllerParams& params,
                                          LateralLaw& law) noexcept;

  // Back to the state right after configure() (mode OFF, no lane memory, no time), the law's state included.
  void reset() noexcept;

  // The resolution of the steering command on the wire (rad; the TX signal's DBC factor), so that the angle and
  // rate limits hold for the decoded values (command_limiter.hpp). 0 (the default after configure()): double
  // precision limits. False, and nothing changed, unless finite and in [0, 1 deg].
  [[nodiscard]] bool set_command_quantum(double quantum_rad) noexcept;
  [[nodiscard]] double command_quantum_rad() const noexcept { return command_quantum_rad_; }

  // One cycle. Real-time safe: noexcept, no heap, no I/O, bounded time.
  void step(const Inputs& in, Outputs& out) noexcept;

  [[nodiscard]] bool configured() const noexcept { return configured_; }
  [[nodiscard]] const VehicleParams& vehicle() const noexcept { return vehicle_; }
  [[nodiscard]] const ControllerParams& params() const noexcept { return params_; }
  // The law in use (latctl's LQR law unless another was configured).
  [[nodiscard]] const LateralLaw& law() const noexcept { return *law_; }
  // The Kalman estimator (in use when params().estimator_kalman).
  [[nodiscard]] const LaneEstimator& estimator() const noexcept { return estimator_; }

 private:
  struct HeldCentre {
    bool valid = false;
    LanePolynomial poly;
    Pose2 anchor;
  };

  // What one cycle's stages hand each other (a local of step(), never kept).
  struct Cycle {
    std::uint16_t bits = 0;
    bool time_ok = false;
    double dt_s = 0.0;
    bool left_ok = false;
    bool right_ok = false;
    LanePolynomial left_now;
    LanePolynomial right_now;
    bool lane_available = false;
    bool hold_expired = false;
    bool have_centre = false;
    LanePolynomial centre;
    bool target_valid = false;
    bool internal_ok = true;
    SteeringLimits limits;
    bool was_ramping = false;
    Mode mode = Mode::kOff;
    double cmd_rad = 0.0;
    bool request = false;
    bool frame_taken = false;  // the estimator took a camera frame this cycle
  };

  void adopt(const VehicleParams& vehicle, const ControllerParams& params, LateralLaw& law) noexcept;

  // The stages of step(), in their order.
  double update_time(double time_s, bool& time_ok) noexcept;
  [[nodiscard]] CheckedInputs validate(const Inputs& in, Cycle& c) noexcept;
  void dead_reckon(const Inputs& in, const Cycle& c) noexcept;
  void track_lanes(const CheckedInputs& checked, Cycle& c) noexcept;
  void find_centre(Cycle& c) noexcept;
  // In place of the three above when the Kalman estimator is configured (estimator_kalman).
  void estimate(const Inputs& in, const CheckedInputs& checked, Cycle& c) noexcept;
  [[nodiscard]] bool take_frame(const LanePolynomial* left, const LanePolynomial* right,
                                double exposure_time_s) noexcept;
  [[nodiscard]] LawReference run_law(const Cycle& c) noexcept;
  void supervise(const CheckedInputs& in, const LawReference& ref, Cycle& c) noexcept;
  [[nodiscard]] LawFeedback steer(const LawReference& ref, Cycle& c) noexcept;
  void report(const Cycle& c, Outputs& out) const noexcept;

  bool configured_ = false;
  VehicleParams vehicle_{};
  ControllerParams params_{};
  LqrLaw lqr_;                        // latctl's law (holds the gain table)
  LateralLaw* law_ = &lqr_;           // the law in use: lqr_ or the one given to configure()
  double command_quantum_rad_ = 0.0;  // the wire's resolution (set_command_quantum)

  // State (all of it; reset() clears it).
  bool have_time_ = false;
  double last_time_s_ = 0.0;
  Odometry odometry_;
  LaneTrack left_track_;
  LaneTrack right_track_;
  CentreLineEstimator centre_;
  HeldCentre held_centre_;
  LaneEstimator estimator_;
  double left_exposure_s_ = 0.0;  // the newest frame of each line the estimator took
  double right_exposure_s_ = 0.0;
  bool have_left_exposure_ = false;
  bool have_right_exposure_ = false;
  bool frame_pair_inconsistent_ = false;  // the last frame with both lines had no plausible lane width
  double lane_lost_time_s_ = 0.0;
  double speed_mps_ = 0.0;  // last valid values
  double yaw_rate_rps_ = 0.0;
  double swa_meas_rad_ = 0.0;
  Supervisor supervisor_;
  double prev_cmd_rad_ = 0.0;     // the command sent last cycle
  double cmd_held_s_ = 0.0;       // how long prev_cmd_rad_ has stood unchanged (the quantised rate limit's window)
  double ramp_target_rad_ = 0.0;  // where RAMP_OUT takes the command: the wheel's angle when it began
};

}  // namespace latctl::core
