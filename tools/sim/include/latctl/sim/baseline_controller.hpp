// A baseline controller: the firmware's controller pipeline with only the control law exchanged. Input checks,
// odometry and lane dead reckoning, the centre line and its hold on lane loss, the supervisor, the speed-dependent
// ISO 11270 saturation and the rate limiter against the previously sent command are the core's own units, wired
// as core::Controller::step wires them (docs/sim.md lists what is and is not shared), so that a difference in the
// suite is a difference of the law. What the law replaces: the LQR error at the preview point, the gain table,
// the feedforward, the return path and the inner angle loop; the law's front-wheel angle times the steering ratio
// goes straight to the limiter (Apollo has no inner loop; Stanley and pure pursuit are geometric).
#pragma once

#include <memory>

#include "latctl/core/centre_line.hpp"
#include "latctl/core/controller_params.hpp"
#include "latctl/core/inputs.hpp"
#include "latctl/core/lane_polynomial.hpp"
#include "latctl/core/lane_track.hpp"
#include "latctl/core/odometry.hpp"
#include "latctl/core/outputs.hpp"
#include "latctl/core/supervisor.hpp"
#include "latctl/core/vehicle.hpp"
#include "latctl/sim/control_laws.hpp"

namespace latctl::sim {

class BaselineController {
 public:
  // Validates like core::Controller::configure (vehicle usable, params valid); false leaves it unconfigured.
  [[nodiscard]] bool configure(const core::VehicleParams& vehicle, const core::ControllerParams& params,
                               std::unique_ptr<ControlLaw> law);
  void reset() noexcept;
  void step(const core::Inputs& in, core::Outputs& out);

  [[nodiscard]] const ControlLaw* law() const noexcept { return law_.get(); }

 private:
  struct HeldCentre {
    bool valid = false;
    core::LanePolynomial poly;
    core::Pose2 anchor;
  };
  double update_time(double time_s, bool& time_ok) noexcept;

  bool configured_ = false;
  core::VehicleParams vehicle_{};
  core::ControllerParams params_{};
  std::unique_ptr<ControlLaw> law_;

  bool have_time_ = false;
  double last_time_s_ = 0.0;
  core::Odometry odometry_;
  core::LaneTrack left_track_;
  core::LaneTrack right_track_;
  core::CentreLineEstimator centre_;
  HeldCentre held_centre_;
  double lane_lost_time_s_ = 0.0;
  double speed_mps_ = 0.0;
  double yaw_rate_rps_ = 0.0;
  double swa_meas_rad_ = 0.0;
  core::Supervisor supervisor_;
  double prev_cmd_rad_ = 0.0;
  double ramp_target_rad_ = 0.0;
};

}  // namespace latctl::sim
