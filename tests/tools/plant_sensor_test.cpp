// Camera and motion sensor: an exact polynomial gives exact coefficients without noise, a straight lane line seen
// from a yawed, offset car gives the closed-form c0/c1, the fit on a circle recovers half the curvature, dropouts,
// latency, the noise statistics, and reproducibility from the seed.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "latctl/plant/camera.hpp"
#include "latctl/plant/motion_sensor.hpp"
#include "latctl/plant/noise.hpp"

namespace latctl::plant {
namespace {

CameraParams noiseless() {
  CameraParams p;
  p.c0_noise_std_m = 0.0;
  p.c1_noise_std_rad = 0.0;
  return p;
}

TEST(CameraFit, ExactCubicGivesExactCoefficients) {
  const double c0 = 1.7;
  const double c1 = -0.021;
  const double c2 = 4.0e-4;
  const double c3 = -2.5e-6;
  std::vector<double> x;
  std::vector<double> y;
  for (double xi = 0.3; xi <= 60.0; xi += 0.9) {
    x.push_back(xi);
    y.push_back(c0 + c1 * xi + c2 * xi * xi + c3 * xi * xi * xi);
  }
  std::array<double, 4> k{};
  ASSERT_TRUE(fit_cubic(x, y, 60.0, &k));
  EXPECT_NEAR(k[0], c0, 1e-12);
  EXPECT_NEAR(k[1], c1, 1e-13);
  EXPECT_NEAR(k[2], c2, 1e-14);
  EXPECT_NEAR(k[3], c3, 1e-16);
}

TEST(CameraFit, RejectsTooFewOrDegeneratePoints) {
  std::array<double, 4> k{};
  const std::vector<double> three{1.0, 2.0, 3.0};
  EXPECT_FALSE(fit_cubic(three, three, 3.0, &k));
  const std::vector<double> same_x(10, 5.0);
  const std::vector<double> ys(10, 1.0);
  EXPECT_FALSE(fit_cubic(same_x, ys, 5.0, &k));
}

TEST(Camera, StraightLaneLineFromAYawedOffsetCarIsAnExactLine) {
  // Road along a 30 deg world heading; the car 0.4 m left of centre, yawed 0.02 rad to the left of the road.
  const double th = 0.5235987755982988;
  const Road road(Pose2{0.0, 0.0, th}, {{SegmentKind::kStraight, 300.0, 0.0, 0.0}}, 3.6);
  const double s0 = 40.0;
  const double off = 0.4;
  const double psi_rel = 0.02;
  const Pose2 car{s0 * std::cos(th) - off * std::sin(th), s0 * std::sin(th) + off * std::cos(th), th + psi_rel};
  const Camera cam(noiseless(), 1);
  // In the car frame a line at lateral position yl (road frame) is y = (yl - off) / cos(psi) - tan(psi) x.
  const LaneLineMeasurement left = cam.measure(road, car, s0, LaneSide::kLeft);
  const LaneLineMeasurement right = cam.measure(road, car, s0, LaneSide::kRight);
  EXPECT_NEAR(left.c0_m, (1.8 - off) / std::cos(psi_rel), 1e-10);
  EXPECT_NEAR(right.c0_m, (-1.8 - off) / std::cos(psi_rel), 1e-10);
  EXPECT_NEAR(left.c1_rad, -std::tan(psi_rel), 1e-11);
  EXPECT_NEAR(right.c1_rad, -std::tan(psi_rel), 1e-11);
  EXPECT_NEAR(left.c2_per_m, 0.0, 1e-12);
  EXPECT_NEAR(left.c3_per_m2, 0.0, 1e-14);
  EXPECT_EQ(left.quality, 3);
  EXPECT_GT(left.view_range_m, 59.0);
  EXPECT_LE(left.view_range_m, 60.0);
}

TEST(Camera, FitOnACircleRecoversHalfTheLineCurvature) {
  const double r = 500.0;
  const Road road(Pose2{}, {{SegmentKind::kArc, 400.0, 1.0 / r, 1.0 / r}}, 3.6);
  const RoadPoint at = road.at(100.0);
  const Pose2 car{at.x_m, at.y_m, at.heading_rad};
  const Camera cam(noiseless(), 1);
  const LaneLineMeasurement left = cam.measure(road, car, 100.0, LaneSide::kLeft);
  const LaneLineMeasurement right = cam.measure(road, car, 100.0, LaneSide::kRight);
  // y = R - sqrt(R^2 - x^2) = x^2 / (2 R) + O(x^4 / R^3): over 60 m the cubic fit is within 1 % of 1 / (2 R).
  EXPECT_NEAR(left.c2_per_m, 0.5 / (r - 1.8), 0.01 * 0.5 / r);
  EXPECT_NEAR(right.c2_per_m, 0.5 / (r + 1.8), 0.01 * 0.5 / r);
  EXPECT_NEAR(left.c0_m, 1.8, 2e-3);
  EXPECT_NEAR(left.c1_rad, 0.0, 1e-4);
}

TEST(Camera, ViewRangeShrinksAtTheEndOfTheMarkings) {
  const Road road(Pose2{}, {{SegmentKind::kStraight, 100.0, 0.0, 0.0}});
  const Camera cam(noiseless(), 1);
  const LaneLineMeasurement m = cam.measure(road, Pose2{70.0, 0.0, 0.0}, 70.0, LaneSide::kLeft);
  EXPECT_EQ(m.quality, 3);
  EXPECT_NEAR(m.view_range_m, 30.0, 1.0 + 1e-9);
  const LaneLineMeasurement gone = cam.measure(road, Pose2{98.0, 0.0, 0.0}, 98.0, LaneSide::kLeft);
  EXPECT_EQ(gone.quality, 0);
  EXPECT_EQ(gone.view_range_m, 0.0);
}

TEST(Camera, FramesCarryTheirExposureTimeAndArriveOneLatencyLater) {
  const Road road(Pose2{}, {{SegmentKind::kStraight, 300.0, 0.0, 0.0}});
  Camera cam(CameraParams{}, 7);
  const CameraFrame f = cam.capture(1.25, road, Pose2{10.0, 0.0, 0.0}, 10.0, -1, -1);
  EXPECT_EQ(f.exposure_time_s, 1.25);
  EXPECT_NEAR(f.publish_time_s, 1.25 + 0.06, 1e-15);
}

TEST(Camera, DropoutsReportTheLineAbsentOrDegraded) {
  const Road road(Pose2{}, {{SegmentKind::kStraight, 300.0, 0.0, 0.0}});
  Camera cam(noiseless(), 1);
  const CameraFrame f = cam.capture(0.0, road, Pose2{10.0, 0.3, 0.0}, 10.0, 0, 1);
  EXPECT_EQ(f.left.quality, 0);
  EXPECT_EQ(f.left.c0_m, 0.0);
  EXPECT_EQ(f.left.view_range_m, 0.0);
  EXPECT_EQ(f.right.quality, 1);
  EXPECT_NEAR(f.right.c0_m, -2.1, 1e-10);
}

TEST(Camera, NoiseOnC0AndC1HasTheConfiguredSpreadAndTheRestIsExact) {
  const Road road(Pose2{}, {{SegmentKind::kStraight, 300.0, 0.0, 0.0}});
  CameraParams p;
  p.c0_noise_std_m = 0.05;
  p.c1_noise_std_rad = 0.003;
  Camera cam(p, 42);
  const int n = 4000;
  double sum0 = 0.0;
  double sq0 = 0.0;
  double sum1 = 0.0;
  double sq1 = 0.0;
  for (int i = 0; i < n; ++i) {
    const CameraFrame f = cam.capture(0.05 * i, road, Pose2{10.0, 0.0, 0.0}, 10.0, -1, -1);
    const double e0 = f.left.c0_m - 1.8;
    const double e1 = f.right.c1_rad;
    sum0 += e0;
    sq0 += e0 * e0;
    sum1 += e1;
    sq1 += e1 * e1;
    ASSERT_NEAR(f.left.c2_per_m, 0.0, 1e-12);
  }
  EXPECT_NEAR(sum0 / n, 0.0, 4.0 * 0.05 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sq0 / n), 0.05, 0.05 * 0.05);  // relative spread of a std estimate ~ 1/sqrt(2n) = 1.1 %
  EXPECT_NEAR(sum1 / n, 0.0, 4.0 * 0.003 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sq1 / n), 0.003, 0.003 * 0.05);
}

TEST(Camera, C2AndC3NoiseHasItsSpreadAndLeavesTheC0C1NoiseOfTheSameFrameAlone) {
  const Road road(Pose2{}, {{SegmentKind::kStraight, 300.0, 0.0, 0.0}});
  CameraParams plain;
  plain.c0_noise_std_m = 0.05;
  plain.c1_noise_std_rad = 0.003;
  CameraParams curved = plain;
  curved.c2_noise_std_per_m = 4e-5;
  curved.c3_noise_std_per_m2 = 2e-7;
  Camera a(plain, 7);
  Camera b(curved, 7);
  // The first frame draws c0, c1 first in both: the same numbers.
  const CameraFrame fa = a.capture(0.0, road, Pose2{10.0, 0.0, 0.0}, 10.0, -1, -1);
  const CameraFrame fb = b.capture(0.0, road, Pose2{10.0, 0.0, 0.0}, 10.0, -1, -1);
  EXPECT_EQ(fa.left.c0_m, fb.left.c0_m);
  EXPECT_EQ(fa.right.c1_rad, fb.right.c1_rad);
  EXPECT_NEAR(fa.left.c2_per_m, 0.0, 1e-12);
  EXPECT_GT(std::fabs(fb.left.c2_per_m), 1e-9);
  const int n = 4000;
  double sq2 = 0.0;
  double sq3 = 0.0;
  for (int i = 1; i <= n; ++i) {
    const CameraFrame f = b.capture(0.05 * i, road, Pose2{10.0, 0.0, 0.0}, 10.0, -1, -1);
    sq2 += f.left.c2_per_m * f.left.c2_per_m;
    sq3 += f.right.c3_per_m2 * f.right.c3_per_m2;
  }
  EXPECT_NEAR(std::sqrt(sq2 / n), 4e-5, 4e-5 * 0.05);
  EXPECT_NEAR(std::sqrt(sq3 / n), 2e-7, 2e-7 * 0.05);
}

TEST(Noise, Mt19937_64IsTheStandardsEngine) {
  // [rand.predef]: the 10000th output of a default-constructed mt19937_64 is 9981545732273789042.
  std::mt19937_64 e;
  e.discard(9999);
  EXPECT_EQ(e(), 9981545732273789042ULL);
}

TEST(Noise, SameSeedSameSequenceOtherSeedOrStreamDiffers) {
  Noise a(123, NoiseStream::kCamera);
  Noise b(123, NoiseStream::kCamera);
  Noise c(124, NoiseStream::kCamera);
  Noise d(123, NoiseStream::kMotionSensor);
  int differ_c = 0;
  int differ_d = 0;
  for (int i = 0; i < 1000; ++i) {
    const double x = a.gaussian();
    ASSERT_EQ(x, b.gaussian());
    differ_c += x != c.gaussian();
    differ_d += x != d.gaussian();
  }
  EXPECT_EQ(differ_c, 1000);
  EXPECT_EQ(differ_d, 1000);
}

TEST(Noise, UniformAndGaussianHaveTheRightMoments) {
  Noise n(9, NoiseStream::kCamera);
  const int count = 200000;
  double su = 0.0;
  double sg = 0.0;
  double sg2 = 0.0;
  double sg4 = 0.0;
  for (int i = 0; i < count; ++i) {
    const double u = n.uniform();
    ASSERT_GT(u, 0.0);
    ASSERT_LT(u, 1.0);
    su += u;
    const double g = n.gaussian();
    sg += g;
    sg2 += g * g;
    sg4 += g * g * g * g;
  }
  EXPECT_NEAR(su / count, 0.5, 4.0 * std::sqrt(1.0 / 12.0 / count));
  EXPECT_NEAR(sg / count, 0.0, 4.0 / std::sqrt(count));
  EXPECT_NEAR(sg2 / count, 1.0, 4.0 * std::sqrt(2.0 / count));
  EXPECT_NEAR(sg4 / count, 3.0, 4.0 * std::sqrt(96.0 / count));  // kurtosis of a normal: 3 (var of x^4 is 96)
}

TEST(MotionSensor, YawRateCarriesItsBiasAndNoise) {
  MotionSensorParams p;
  p.yaw_rate_bias_rad_s = 0.004;
  p.yaw_rate_noise_std_rad_s = 0.002;
  p.speed_noise_std_mps = 0.0;
  MotionSensor m(p, 5);
  VehicleState s;
  s.vx_mps = 17.0;
  s.r_rad_s = 0.1;
  const int n = 20000;
  double sum = 0.0;
  double sq = 0.0;
  for (int i = 0; i < n; ++i) {
    const MotionSample x = m.sample(0.01 * i, s);
    ASSERT_EQ(x.speed_mps, 17.0);
    ASSERT_EQ(x.publish_time_s, x.time_s);
    const double e = x.yaw_rate_rad_s - 0.1 - 0.004;
    sum += e;
    sq += e * e;
  }
  EXPECT_NEAR(sum / n, 0.0, 4.0 * 0.002 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sq / n), 0.002, 0.002 * 0.03);
}

}  // namespace
}  // namespace latctl::plant
