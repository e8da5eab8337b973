// Lane-line frame holding and dead reckoning.
#include "latctl/core/lane_track.hpp"

#include <cmath>

#include "latctl/core/dead_reckoning.hpp"

namespace latctl::core {

namespace {

LanePolynomial blend(const LanePolynomial& predicted, const LanePolynomial& measured, double gain) noexcept {
  return {predicted.c0 + gain * (measured.c0 - predicted.c0), predicted.c1 + gain * (measured.c1 - predicted.c1),
          predicted.c2 + gain * (measured.c2 - predicted.c2), predicted.c3 + gain * (measured.c3 - predicted.c3)};
}

}  // namespace

bool LaneTrack::update(const CheckedLane& in, const Odometry& odo, const LaneFilterParams& params,
                       LanePolynomial& out) noexcept {
  if (!in.ok) return false;
  if (!has_frame_ || in.exposure_time_s > exposure_time_s_) {
    Pose2 anchor;
    if (!odo.pose_at(in.exposure_time_s, anchor)) return false;  // older than the pose history: cannot be placed
    LanePolynomial next = in.poly;
    LanePolynomial predicted;
    // The held estimate, seen from where this frame was taken, is what the camera should have reported; the frame
    // corrects it. A frame far from the prediction is another line (or the first after a gap): it starts again.
    if (has_frame_ && params.gain < 1.0 &&
        move_polynomial(poly_, relative_pose(anchor_, anchor), params.max_heading_change_rad, predicted) &&
        std::fabs(in.poly.c0 - predicted.c0) <= params.reset_m) {
      next = blend(predicted, in.poly, params.gain);
    }
    poly_ = next;
    anchor_ = anchor;
    exposure_time_s_ = in.exposure_time_s;
    has_frame_ = true;
  }
  return move_polynomial(poly_, relative_pose(anchor_, odo.pose()), params.max_heading_change_rad, out);
}

}  // namespace latctl::core
