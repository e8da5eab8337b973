// Odometry: exact-arc integration, the pose history and relative poses.
#include <gtest/gtest.h>

#include <cmath>

#include "latctl/core/odometry.hpp"

namespace latctl::core {
namespace {

constexpr double kPiD = 3.14159265358979323846;

TEST(Odometry, StraightDrivingAdvancesAlongX) {
  Odometry odo;
  odo.advance(0.0, 0.0, 20.0, 0.0);
  for (int i = 1; i <= 100; ++i) odo.advance(0.01 * i, 0.01, 20.0, 0.0);
  EXPECT_NEAR(odo.pose().x_m, 20.0, 1e-12);
  EXPECT_NEAR(odo.pose().y_m, 0.0, 1e-15);
  EXPECT_NEAR(odo.pose().yaw_rad, 0.0, 1e-15);
}

TEST(Odometry, ConstantYawRateFollowsTheExactCircle) {
  // v = 10 m/s, r = 0.1 rad/s for 10 s: radius 100 m, turned 1 rad.
  Odometry odo;
  odo.advance(0.0, 0.0, 10.0, 0.1);
  for (int i = 1; i <= 1000; ++i) odo.advance(0.01 * i, 0.01, 10.0, 0.1);
  EXPECT_NEAR(odo.pose().x_m, 100.0 * std::sin(1.0), 1e-9);
  EXPECT_NEAR(odo.pose().y_m, 100.0 * (1.0 - std::cos(1.0)), 1e-9);
  EXPECT_NEAR(odo.pose().yaw_rad, 1.0, 1e-12);
}

TEST(Odometry, LateralVelocityMovesThePoseSideways) {
  // Sliding sideways only: 1 m/s to the left for 1 s.
  Odometry slide;
  slide.advance(0.0, 0.0, 0.0, 0.0, 1.0);
  for (int i = 1; i <= 100; ++i) slide.advance(0.01 * i, 0.01, 0.0, 0.0, 1.0);
  EXPECT_NEAR(slide.pose().x_m, 0.0, 1e-12);
  EXPECT_NEAR(slide.pose().y_m, 1.0, 1e-12);

  // Body velocity (20, -0.5) m/s and r = 0.1 rad/s for 2 s against the kinematics x' = vx cos psi - vy sin psi,
  // y' = vx sin psi + vy cos psi integrated in 2e5 small steps (midpoint rule).
  Odometry odo;
  odo.advance(0.0, 0.0, 20.0, 0.1, -0.5);
  for (int i = 1; i <= 200; ++i) odo.advance(0.01 * i, 0.01, 20.0, 0.1, -0.5);
  double x = 0.0, y = 0.0;
  const int n = 200000;
  const double h = 2.0 / n;
  for (int i = 0; i < n; ++i) {
    const double psi = 0.1 * (i + 0.5) * h;
    x += h * (20.0 * std::cos(psi) + 0.5 * std::sin(psi));
    y += h * (20.0 * std::sin(psi) - 0.5 * std::cos(psi));
  }
  EXPECT_NEAR(odo.pose().x_m, x, 1e-7);
  EXPECT_NEAR(odo.pose().y_m, y, 1e-7);
  EXPECT_NEAR(odo.pose().yaw_rad, 0.2, 1e-12);
}

TEST(Odometry, YawIsWrapped) {
  Odometry odo;
  odo.advance(0.0, 0.0, 5.0, 1.0);
  for (int i = 1; i <= 400; ++i) odo.advance(0.01 * i, 0.01, 5.0, 1.0);  // 4 rad
  EXPECT_NEAR(odo.pose().yaw_rad, 4.0 - 2.0 * kPiD, 1e-12);
}

TEST(Odometry, PoseAtInterpolatesTheHistory) {
  Odometry odo;
  odo.advance(1.0, 0.0, 10.0, 0.0);
  odo.advance(1.01, 0.01, 10.0, 0.0);
  odo.advance(1.02, 0.01, 10.0, 0.0);
  Pose2 p;
  ASSERT_TRUE(odo.pose_at(1.01, p));
  EXPECT_NEAR(p.x_m, 0.1, 1e-15);
  ASSERT_TRUE(odo.pose_at(1.015, p));
  EXPECT_NEAR(p.x_m, 0.15, 1e-12);
  ASSERT_TRUE(odo.pose_at(1.0, p));
  EXPECT_NEAR(p.x_m, 0.0, 1e-15);
  ASSERT_TRUE(odo.pose_at(5.0, p));  // after the newest: the newest pose
  EXPECT_NEAR(p.x_m, 0.2, 1e-12);
  EXPECT_FALSE(odo.pose_at(0.99, p));  // before the oldest
}

TEST(Odometry, HistoryForgetsOldestBeyondCapacity) {
  Odometry odo;
  odo.advance(0.0, 0.0, 10.0, 0.0);
  for (std::size_t i = 1; i < Odometry::kHistory + 10; ++i) odo.advance(0.01 * static_cast<double>(i), 0.01, 10.0, 0.0);
  Pose2 p;
  EXPECT_FALSE(odo.pose_at(0.05, p));
  EXPECT_TRUE(odo.pose_at(0.01 * 20, p));
  EXPECT_NEAR(p.x_m, 2.0, 1e-12);
}

TEST(Odometry, ClearHistoryKeepsThePose) {
  Odometry odo;
  odo.advance(0.0, 0.0, 10.0, 0.0);
  odo.advance(0.01, 0.01, 10.0, 0.0);
  odo.clear_history();
  Pose2 p;
  EXPECT_FALSE(odo.pose_at(0.01, p));
  EXPECT_NEAR(odo.pose().x_m, 0.1, 1e-15);
  odo.advance(0.0, 0.0, 10.0, 0.0);
  ASSERT_TRUE(odo.pose_at(0.0, p));
  EXPECT_NEAR(p.x_m, 0.1, 1e-15);
}

TEST(RelativePose, ExpressesTheCurrentPoseInTheAnchorFrame) {
  // Anchor facing +y (north). A point 3 m further north is 3 m ahead; one 1 m west is 1 m to the left.
  const Pose2 anchor{1.0, 2.0, kPiD / 2.0};
  const Pose2 ahead = relative_pose(anchor, Pose2{1.0, 5.0, kPiD / 2.0});
  EXPECT_NEAR(ahead.x_m, 3.0, 1e-15);
  EXPECT_NEAR(ahead.y_m, 0.0, 1e-15);
  EXPECT_NEAR(ahead.yaw_rad, 0.0, 1e-15);
  const Pose2 left = relative_pose(anchor, Pose2{0.0, 2.0, kPiD});
  EXPECT_NEAR(left.x_m, 0.0, 1e-15);
  EXPECT_NEAR(left.y_m, 1.0, 1e-15);
  EXPECT_NEAR(left.yaw_rad, kPiD / 2.0, 1e-15);
  // Yaw difference across the +-pi seam is wrapped.
  const Pose2 seam = relative_pose(Pose2{0.0, 0.0, 3.1}, Pose2{0.0, 0.0, -3.1});
  EXPECT_NEAR(seam.yaw_rad, 2.0 * kPiD - 6.2, 1e-12);
}

}  // namespace
}  // namespace latctl::core
