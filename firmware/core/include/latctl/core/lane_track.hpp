// One lane line over time: an estimate anchored at the pose the vehicle had when the last camera frame was taken,
// dead-reckoned into the current pose every cycle. Each new frame moves the estimate (first carried to the new
// frame's pose) by a fraction `gain` of the difference; gain 1 takes every frame as it is.
#pragma once

#include "latctl/core/input_validation.hpp"
#include "latctl/core/lane_polynomial.hpp"
#include "latctl/core/odometry.hpp"

namespace latctl::core {

struct LaneFilterParams {
  double gain = 1.0;                    // (0, 1]
  double reset_m = 0.5;                 // |c0 innovation| beyond this replaces the estimate
  double max_heading_change_rad = 0.5;  // dead-reckoning limit (move_polynomial)
};

class LaneTrack {
 public:
  void reset() noexcept { has_frame_ = false; }

  // A checked line taken later than the held frame replaces it (or is filtered into it). True, with the line in the
  // current vehicle frame in `out`, when the line is usable this cycle: the input passed its checks, a frame is held,
  // and dead reckoning succeeded.
  [[nodiscard]] bool update(const CheckedLane& in, const Odometry& odo, const LaneFilterParams& params,
                            LanePolynomial& out) noexcept;

  [[nodiscard]] bool has_frame() const noexcept { return has_frame_; }
  [[nodiscard]] double exposure_time_s() const noexcept { return exposure_time_s_; }

 private:
  bool has_frame_ = false;
  LanePolynomial poly_;
  Pose2 anchor_;
  double exposure_time_s_ = 0.0;
};

}  // namespace latctl::core
