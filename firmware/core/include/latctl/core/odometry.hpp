// Dead-reckoned vehicle pose from speed and yaw rate, with a short time-stamped history so that a camera frame
// taken in the past can be placed at the pose the vehicle had when the frame was taken.
#pragma once

#include <array>
#include <cstddef>

namespace latctl::core {

// Planar pose in the odometry frame (an arbitrary fixed frame: the pose at the first step is the origin).
struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;  // wrapped to (-pi, pi]
};

// `current` expressed in the frame of `anchor` (x forward, y left of the anchor pose).
[[nodiscard]] Pose2 relative_pose(const Pose2& anchor, const Pose2& current) noexcept;

class Odometry {
 public:
  // 0.64 s at 100 Hz: covers the camera latency (50-100 ms) plus the lane age limit with margin. A frame older
  // than the history is refused rather than placed at a guessed pose.
  static constexpr std::size_t kHistory = 64;

  // Forget everything; the next advance() starts at the origin.
  void reset() noexcept;

  // Forget the time stamps but keep the pose (after the clock jumped backwards, old stamps mean nothing).
  void clear_history() noexcept;

  // Moves the pose over dt_s at constant body velocity (speed along x, lateral velocity along y) and yaw rate
  // along the exact circular arc, then records (t_s, pose). dt_s = 0 only records (used on the first cycle).
  void advance(double t_s, double dt_s, double speed_mps, double yaw_rate_rad_s,
               double lateral_velocity_mps = 0.0) noexcept;

  [[nodiscard]] const Pose2& pose() const noexcept { return pose_; }

  // Pose at time t_s, interpolated linearly between recorded steps; the newest pose for t_s after the newest
  // record. False when t_s is older than the history or nothing is recorded.
  [[nodiscard]] bool pose_at(double t_s, Pose2& out) const noexcept;

 private:
  struct Sample {
    double t_s = 0.0;
    Pose2 pose;
  };
  std::array<Sample, kHistory> history_{};
  std::size_t head_ = 0;   // index of the newest sample
  std::size_t count_ = 0;  // number of valid samples
  Pose2 pose_{};
};

}  // namespace latctl::core
