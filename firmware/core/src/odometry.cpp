// Exact-arc pose integration and the pose history.
#include "latctl/core/odometry.hpp"

#include <cmath>

#include "latctl/core/angle.hpp"

namespace latctl::core {
namespace {

// sin(h)/h without the 0/0 at h = 0 (the series is exact to rounding below 1e-4).
double sinc(double h) noexcept { return std::fabs(h) < 1e-4 ? 1.0 - h * h / 6.0 : std::sin(h) / h; }

}  // namespace

Pose2 relative_pose(const Pose2& anchor, const Pose2& current) noexcept {
  const double c = std::cos(anchor.yaw_rad);
  const double s = std::sin(anchor.yaw_rad);
  const double dx = current.x_m - anchor.x_m;
  const double dy = current.y_m - anchor.y_m;
  return {c * dx + s * dy, -s * dx + c * dy, wrap_angle(current.yaw_rad - anchor.yaw_rad)};
}

void Odometry::reset() noexcept {
  pose_ = Pose2{};
  clear_history();
}

void Odometry::clear_history() noexcept {
  head_ = 0;
  count_ = 0;
}

void Odometry::advance(double t_s, double dt_s, double speed_mps, double yaw_rate_rad_s,
                       double lateral_velocity_mps) noexcept {
  if (dt_s > 0.0) {
    // A constant body velocity (vx, vy) and yaw rate r over dt is a circular arc: chord |v| dt sinc(r dt / 2)
    // along the mean heading turned by the sideslip atan2(vy, vx). |v| as sqrt(vx^2 + vy^2), not std::hypot: glibc's
    // amd64 and aarch64 builds round hypot differently (docs/build.md), and a speed cannot overflow the squares.
    const double half = 0.5 * yaw_rate_rad_s * dt_s;
    const double chord =
        std::sqrt(speed_mps * speed_mps + lateral_velocity_mps * lateral_velocity_mps) * dt_s * sinc(half);
    const double heading = pose_.yaw_rad + half + std::atan2(lateral_velocity_mps, speed_mps);
    pose_.x_m += chord * std::cos(heading);
    pose_.y_m += chord * std::sin(heading);
    pose_.yaw_rad = wrap_angle(pose_.yaw_rad + 2.0 * half);
  }
  head_ = count_ == 0 ? 0 : (head_ + 1) % kHistory;
  history_[head_] = Sample{t_s, pose_};
  if (count_ < kHistory) ++count_;
}

bool Odometry::pose_at(double t_s, Pose2& out) const noexcept {
  if (count_ == 0) return false;
  const Sample& newest = history_[head_];
  if (t_s >= newest.t_s) {
    out = newest.pose;
    return true;
  }
  // Walk back to the first sample at or before t_s; interpolate towards its successor.
  std::size_t later = head_;
  for (std::size_t n = 1; n < count_; ++n) {
    const std::size_t i = (head_ + kHistory - n) % kHistory;
    const Sample& a = history_[i];
    if (a.t_s <= t_s) {
      const Sample& b = history_[later];
      const double span = b.t_s - a.t_s;
      const double w = span > 0.0 ? (t_s - a.t_s) / span : 1.0;
      out.x_m = a.pose.x_m + w * (b.pose.x_m - a.pose.x_m);
      out.y_m = a.pose.y_m + w * (b.pose.y_m - a.pose.y_m);
      out.yaw_rad = wrap_angle(a.pose.yaw_rad + w * wrap_angle(b.pose.yaw_rad - a.pose.yaw_rad));
      return true;
    }
    later = i;
  }
  return false;
}

}  // namespace latctl::core
