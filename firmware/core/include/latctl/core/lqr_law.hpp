// latctl's lateral law (docs/controller.md, "The LQR law"): the 4-state error at the preview point, the gain from
// the speed-indexed table solved offline, the curvature feedforward, the return path the LQR tracks, integral
// action on the tracking offset and the inner PI steering-wheel angle loop. No Riccati solve, no heap, no I/O.
#pragma once

#include "latctl/core/angle_loop.hpp"
#include "latctl/core/controller_params.hpp"
#include "latctl/core/gain_table.hpp"
#include "latctl/core/lane_error.hpp"
#include "latctl/core/lateral_law.hpp"
#include "latctl/core/return_path.hpp"
#include "latctl/core/types.hpp"
#include "latctl/core/vehicle.hpp"

namespace latctl::core {

class LqrLaw final : public LateralLaw {
 public:
  // Takes copies of everything (the table too, about 40 KB). The table must be valid() and solved for the loop's
  // period: identity().period_s equal to params.nominal_period_s (else period_mismatch). The vehicle and the
  // parameters are the controller's to validate. Not real-time.
  [[nodiscard]] ConfigureStatus configure(const VehicleParams& vehicle, const ControllerParams& params,
                                          const GainTable& table) noexcept;

  void reset() noexcept override;
  [[nodiscard]] LawReference compute(const LawInput& in) noexcept override;
  void after_limit(const LawFeedback& feedback, Diagnostics& diag) noexcept override;

  [[nodiscard]] const GainTable& table() const noexcept { return table_; }

 private:
  bool preview_error(const LawInput& in, LaneError& err) const noexcept;
  void follow_return_path(const LawInput& in) noexcept;
  void filter_reference(const LawInput& in) noexcept;
  void integrate(const LawFeedback& feedback) noexcept;

  VehicleParams vehicle_{};
  ControllerParams params_{};
  GainTable table_{};

  // State across cycles (reset() clears it).
  ReturnPath return_path_;
  AngleLoop angle_loop_;
  double integral_rad_ = 0.0;          // integral action, front-wheel angle (ControllerParams::integral_time_s)
  double swa_ref_filtered_rad_ = 0.0;  // the low-pass's state (ControllerParams::reference_filter_time_s)

  // This cycle's values, from compute() to after_limit().
  LaneError err_{};
  Gain k_ = Gain::Zero();
  bool target_valid_ = false;
  bool finite_ = true;
  double delta_fb_rad_ = 0.0;
  double delta_ff_rad_ = 0.0;
  double tracking_offset_m_ = 0.0;
  double swa_ref_rad_ = 0.0;
  double swa_meas_rad_ = 0.0;
};

}  // namespace latctl::core
