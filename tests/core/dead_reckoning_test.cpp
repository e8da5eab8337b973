// Moving lane polynomials into a later vehicle pose (dead reckoning between camera frames), and the lane track
// that anchors a frame at the pose it was taken in.
#include <gtest/gtest.h>

#include <cmath>

#include "latctl/core/dead_reckoning.hpp"
#include "latctl/core/lane_track.hpp"

namespace latctl::core {
namespace {

TEST(MovePolynomial, NoMotionGivesTheSamePolynomial) {
  const LanePolynomial p{0.5, 0.02, 1e-3, 2e-5};
  LanePolynomial q;
  ASSERT_TRUE(move_polynomial(p, Pose2{}, 0.5, q));
  EXPECT_NEAR(q.c0, p.c0, 1e-15);
  EXPECT_NEAR(q.c1, p.c1, 1e-15);
  EXPECT_NEAR(q.c2, p.c2, 1e-15);
  EXPECT_NEAR(q.c3, p.c3, 1e-17);
}

TEST(MovePolynomial, PureTranslationIsTheExactlyShiftedCubic) {
  // y(x + 5) - 0.3 expanded by hand: c0 = 0.5 + 0.1 + 0.025 + 0.0025 - 0.3, c1 = 0.02 + 0.01 + 0.0015,
  // c2 = 1e-3 + 3 * 2e-5 * 5, c3 unchanged.
  const LanePolynomial p{0.5, 0.02, 1e-3, 2e-5};
  LanePolynomial q;
  ASSERT_TRUE(move_polynomial(p, Pose2{5.0, 0.3, 0.0}, 0.5, q));
  EXPECT_NEAR(q.c0, 0.3275, 1e-14);
  EXPECT_NEAR(q.c1, 0.0315, 1e-14);
  EXPECT_NEAR(q.c2, 0.0013, 1e-14);
  EXPECT_NEAR(q.c3, 2e-5, 1e-16);
}

TEST(MovePolynomial, RotationOfAStraightLineMatchesGeometry) {
  // Line through (0, c0) at angle theta; vehicle turned left by dpsi in place. In the new frame the line's angle is
  // theta - dpsi, and its crossing of the new y axis is at c0 cos(theta) / cos(theta - dpsi).
  const double c0 = 1.0, theta = std::atan(0.1), dpsi = 0.05;
  LanePolynomial q;
  ASSERT_TRUE(move_polynomial(LanePolynomial{c0, 0.1, 0.0, 0.0}, Pose2{0.0, 0.0, dpsi}, 0.5, q));
  EXPECT_NEAR(q.c1, std::tan(theta - dpsi), 1e-14);
  EXPECT_NEAR(q.c0, c0 * std::cos(theta) / std::cos(theta - dpsi), 1e-14);
  EXPECT_NEAR(q.c2, 0.0, 1e-16);
  EXPECT_NEAR(q.c3, 0.0, 1e-16);
}

TEST(MovePolynomial, MovingAlongAParabolaKeepsItTangentWithTheLocalCurvature) {
  // y = a x^2; the vehicle drives to the curve point x = s and turns to its tangent. There the curve passes through
  // the origin with slope 0; its curvature is 2a / (1 + 4a^2 s^2)^(3/2) and d(kappa)/ds = -24 a^3 s / (1+4a^2s^2)^3,
  // so c2 = kappa / 2 and c3 = (d kappa / ds) / 6.
  const double a = 1e-3, s = 20.0;
  const double g = 1.0 + 4.0 * a * a * s * s;
  LanePolynomial q;
  ASSERT_TRUE(move_polynomial(LanePolynomial{0.0, 0.0, a, 0.0}, Pose2{s, a * s * s, std::atan(2.0 * a * s)}, 0.5, q));
  EXPECT_NEAR(q.c0, 0.0, 1e-13);
  EXPECT_NEAR(q.c1, 0.0, 1e-14);
  EXPECT_NEAR(q.c2, 0.5 * 2.0 * a / std::pow(g, 1.5), 1e-15);
  EXPECT_NEAR(q.c3, -24.0 * a * a * a * s / (g * g * g) / 6.0, 1e-16);
}

// Exact y of the moved curve at x' (new frame), by bisection on the original curve: an independent reference.
double moved_curve_y(const LanePolynomial& p, const Pose2& rel, double x_new) {
  const double c = std::cos(rel.yaw_rad), sn = std::sin(rel.yaw_rad);
  auto xn = [&](double s) { return c * (s - rel.x_m) + sn * (p.y(s) - rel.y_m); };
  double lo = -100.0, hi = 100.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (xn(mid) < x_new ? lo : hi) = mid;
  }
  const double s = 0.5 * (lo + hi);
  return -sn * (s - rel.x_m) + c * (p.y(s) - rel.y_m);
}

TEST(MovePolynomial, TracksTheExactlyMovedCurveOverTheRangeTheControllerUses) {
  // A realistic dead-reckoning step: 100 ms at 30 m/s while turning (3 m, 30 mrad). The rotated cubic is not a
  // cubic; its x^4 coefficient is about eps * 5 c2 c3 = 0.03 * 5 * 5e-4 * 1e-5 = 7.5e-10, so the Taylor cubic
  // departs from it by ~ 7.5e-10 x^4: 7.5e-9 m at 2 m, 7.5e-6 m at 10 m.
  const LanePolynomial p{0.8, -0.03, 5e-4, -1e-5};
  const Pose2 rel{3.0, 0.05, 0.03};
  LanePolynomial q;
  ASSERT_TRUE(move_polynomial(p, rel, 0.5, q));
  EXPECT_NEAR(q.y(0.0), moved_curve_y(p, rel, 0.0), 1e-12);
  EXPECT_NEAR(q.y(2.0), moved_curve_y(p, rel, 2.0), 2e-8);
  EXPECT_NEAR(q.y(5.0), moved_curve_y(p, rel, 5.0), 1e-6);
  EXPECT_NEAR(q.y(10.0), moved_curve_y(p, rel, 10.0), 2e-5);
}

TEST(MovePolynomial, ForwardAndBackAgainIsTheOriginalUpToTheTaylorRemainder) {
  // Out 3 m with a 20 mrad turn and back: each move drops the ~ eps 5 c2 c3 x^4 = 5e-10 x^4 term, so after 3 m the
  // round trip is off by ~ 5e-10 * 3^4 = 4e-8 in c0, 4 * 5e-10 * 27 = 5e-8 in c1, 6 * 5e-10 * 9 = 3e-8 in c2 (half
  // that in c2 as stored), 4 * 5e-10 * 3 = 6e-9 in c3.
  const LanePolynomial p{0.8, -0.03, 5e-4, -1e-5};
  const Pose2 there{3.0, 0.05, 0.02};
  LanePolynomial q, back;
  ASSERT_TRUE(move_polynomial(p, there, 0.5, q));
  const Pose2 inverse = relative_pose(there, Pose2{});  // the old pose seen from the new one
  ASSERT_TRUE(move_polynomial(q, inverse, 0.5, back));
  EXPECT_NEAR(back.c0, p.c0, 1e-7);
  EXPECT_NEAR(back.c1, p.c1, 1e-7);
  EXPECT_NEAR(back.c2, p.c2, 5e-8);
  EXPECT_NEAR(back.c3, p.c3, 1e-8);
  // Without rotation the round trip is exact.
  ASSERT_TRUE(move_polynomial(p, Pose2{3.0, 0.05, 0.0}, 0.5, q));
  ASSERT_TRUE(move_polynomial(q, Pose2{-3.0, -0.05, 0.0}, 0.5, back));
  EXPECT_NEAR(back.c0, p.c0, 1e-14);
  EXPECT_NEAR(back.c1, p.c1, 1e-14);
  EXPECT_NEAR(back.c2, p.c2, 1e-15);
  EXPECT_NEAR(back.c3, p.c3, 1e-17);
}

TEST(MovePolynomial, RefusesLargeTurnsSteepCurvesAndNonFiniteInput) {
  LanePolynomial q{9, 9, 9, 9};
  EXPECT_FALSE(move_polynomial(LanePolynomial{}, Pose2{0.0, 0.0, 0.6}, 0.5, q));
  EXPECT_FALSE(move_polynomial(LanePolynomial{0.0, 50.0, 0.0, 0.0}, Pose2{0.0, 0.0, -0.4}, 0.5, q));  // 1.55+0.4 rad
  EXPECT_FALSE(move_polynomial(LanePolynomial{NAN, 0.0, 0.0, 0.0}, Pose2{}, 0.5, q));
  EXPECT_FALSE(move_polynomial(LanePolynomial{}, Pose2{INFINITY, 0.0, 0.0}, 0.5, q));
  EXPECT_FALSE(move_polynomial(LanePolynomial{}, Pose2{0.0, 0.0, NAN}, 0.5, q));
  EXPECT_EQ(q.c0, 9.0);  // untouched on failure
}

CheckedLane checked(double c0, double c1, double t) {
  CheckedLane l;
  l.ok = true;
  l.poly = LanePolynomial{c0, c1, 0.0, 0.0};
  l.exposure_time_s = t;
  return l;
}

constexpr LaneFilterParams kNoFilter{1.0, 0.5, 0.5};

TEST(LaneTrack, LateFrameIsPlacedAtThePoseItWasTakenIn) {
  // 20 m/s straight. The frame taken at t = 0.0 arrives at t = 0.1 saying: line 1 m left, slope 0.05. By then the car
  // has moved 2 m, so the line is 1 + 0.05 * 2 = 1.1 m left.
  Odometry odo;
  odo.advance(0.0, 0.0, 20.0, 0.0);
  for (int i = 1; i <= 10; ++i) odo.advance(0.01 * i, 0.01, 20.0, 0.0);
  LaneTrack track;
  LanePolynomial now;
  ASSERT_TRUE(track.update(checked(1.0, 0.05, 0.0), odo, kNoFilter, now));
  EXPECT_NEAR(now.c0, 1.1, 1e-12);
  EXPECT_NEAR(now.c1, 0.05, 1e-12);
  // Same frame again one cycle later: still held, moved 0.2 m further.
  odo.advance(0.11, 0.01, 20.0, 0.0);
  ASSERT_TRUE(track.update(checked(1.0, 0.05, 0.0), odo, kNoFilter, now));
  EXPECT_NEAR(now.c0, 1.11, 1e-12);
}

TEST(LaneTrack, OlderFrameDoesNotReplaceANewerOne) {
  Odometry odo;
  odo.advance(0.0, 0.0, 10.0, 0.0);
  for (int i = 1; i <= 10; ++i) odo.advance(0.01 * i, 0.01, 10.0, 0.0);
  LaneTrack track;
  LanePolynomial now;
  ASSERT_TRUE(track.update(checked(1.0, 0.0, 0.08), odo, kNoFilter, now));
  ASSERT_TRUE(track.update(checked(2.0, 0.0, 0.05), odo, kNoFilter, now));
  EXPECT_NEAR(now.c0, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(track.exposure_time_s(), 0.08);
}

TEST(LaneTrack, RejectedInputOrUnplaceableFrameIsNotUsable) {
  Odometry odo;
  odo.advance(1.0, 0.0, 10.0, 0.0);
  LaneTrack track;
  LanePolynomial now;
  CheckedLane bad = checked(1.0, 0.0, 1.0);
  bad.ok = false;
  EXPECT_FALSE(track.update(bad, odo, kNoFilter, now));
  EXPECT_FALSE(track.update(checked(1.0, 0.0, 0.5), odo, kNoFilter, now));  // before the pose history
  EXPECT_FALSE(track.has_frame());
}

TEST(LaneTrack, FilterLeavesAFixedLineAloneWhileTheCarMoves) {
  // The line y = 1 + 0.05 x of the road, seen at 20 m/s straight ahead: a frame taken at x reports
  // c0 = 1 + 0.05 x, c1 = 0.05. Dead reckoning predicts each new frame exactly, so even a heavy filter (gain 0.2)
  // follows the motion without lag.
  const LaneFilterParams filter{0.2, 0.5, 0.5};
  Odometry odo;
  odo.advance(0.0, 0.0, 20.0, 0.0);
  LaneTrack track;
  LanePolynomial now;
  for (int i = 1; i <= 30; ++i) {
    const double t = 0.01 * i;
    odo.advance(t, 0.01, 20.0, 0.0);
    if (i % 5 == 0) {
      const double x = 20.0 * t;
      ASSERT_TRUE(track.update(checked(1.0 + 0.05 * x, 0.05, t), odo, filter, now));
      EXPECT_NEAR(now.c0, 1.0 + 0.05 * x, 1e-9) << "t = " << t;
      EXPECT_NEAR(now.c1, 0.05, 1e-12);
    }
  }
}

TEST(LaneTrack, FilterAveragesFrameNoiseAndRestartsOnAJump) {
  // Standing still: every frame is taken at the same pose, so the filter is the plain recursion
  // c <- c + g (z - c). Frames 1.0, 1.2 with g = 0.25: 1.0, then 1.0 + 0.25 * 0.2 = 1.05.
  const LaneFilterParams filter{0.25, 0.5, 0.5};
  Odometry odo;
  odo.advance(0.0, 0.0, 0.0, 0.0);
  for (int i = 1; i <= 20; ++i) odo.advance(0.01 * i, 0.01, 0.0, 0.0);
  LaneTrack track;
  LanePolynomial now;
  ASSERT_TRUE(track.update(checked(1.0, 0.0, 0.05), odo, filter, now));
  EXPECT_NEAR(now.c0, 1.0, 1e-12);
  ASSERT_TRUE(track.update(checked(1.2, 0.0, 0.10), odo, filter, now));
  EXPECT_NEAR(now.c0, 1.05, 1e-12);
  // 0.6 m away from the estimate (more than reset_m = 0.5): another line; the frame is taken as it is.
  ASSERT_TRUE(track.update(checked(1.65, 0.0, 0.15), odo, filter, now));
  EXPECT_NEAR(now.c0, 1.65, 1e-12);
}

}  // namespace
}  // namespace latctl::core
