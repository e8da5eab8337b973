// Centre line from the lane lines and the remembered lane width.
#include <gtest/gtest.h>

#include "latctl/core/centre_line.hpp"

namespace latctl::core {
namespace {

TEST(CentreLine, BothLinesGiveTheMeanAndRememberTheWidth) {
  CentreLineEstimator est(3.6, 2.0, 6.0);
  const LanePolynomial left{1.5, 0.02, 1e-3, 1e-5};
  const LanePolynomial right{-1.7, 0.04, 3e-3, 3e-5};
  const CentreLine c = est.update(&left, &right);
  EXPECT_EQ(c.source, CentreSource::kBoth);
  EXPECT_DOUBLE_EQ(c.poly.c0, -0.1);
  EXPECT_DOUBLE_EQ(c.poly.c1, 0.03);
  EXPECT_DOUBLE_EQ(c.poly.c2, 2e-3);
  EXPECT_DOUBLE_EQ(c.poly.c3, 2e-5);
  EXPECT_DOUBLE_EQ(est.lane_width_m(), 3.2);
}

TEST(CentreLine, OneLineIsShiftedByHalfTheDefaultWidthBeforeAnyMeasurement) {
  CentreLineEstimator est(3.6, 2.0, 6.0);
  const LanePolynomial left{1.5, 0.02, 1e-3, 1e-5};
  const CentreLine l = est.update(&left, nullptr);
  EXPECT_EQ(l.source, CentreSource::kLeftOnly);
  EXPECT_DOUBLE_EQ(l.poly.c0, 1.5 - 1.8);
  EXPECT_DOUBLE_EQ(l.poly.c1, 0.02);
  EXPECT_DOUBLE_EQ(l.poly.c2, 1e-3);
  EXPECT_DOUBLE_EQ(l.poly.c3, 1e-5);

  const LanePolynomial right{-2.0, 0.0, 0.0, 0.0};
  const CentreLine r = est.update(nullptr, &right);
  EXPECT_EQ(r.source, CentreSource::kRightOnly);
  EXPECT_DOUBLE_EQ(r.poly.c0, -2.0 + 1.8);
}

TEST(CentreLine, OneLineUsesTheLastMeasuredWidthSoTheCentreDoesNotJump) {
  CentreLineEstimator est(3.6, 2.0, 6.0);
  const LanePolynomial left{1.5, 0.0, 0.0, 0.0};
  const LanePolynomial right{-1.7, 0.0, 0.0, 0.0};
  const double both_c0 = est.update(&left, &right).poly.c0;  // -0.1, width 3.2
  EXPECT_NEAR(est.update(&left, nullptr).poly.c0, both_c0, 1e-15);
  EXPECT_NEAR(est.update(nullptr, &right).poly.c0, both_c0, 1e-15);
}

TEST(CentreLine, NoLineIsLaneLost) {
  CentreLineEstimator est(3.6, 2.0, 6.0);
  const CentreLine c = est.update(nullptr, nullptr);
  EXPECT_EQ(c.source, CentreSource::kNone);
  EXPECT_FALSE(c.inconsistent);
}

TEST(CentreLine, CrossedOrTooWideLinesAreRejectedAndTheWidthKept) {
  CentreLineEstimator est(3.6, 2.0, 6.0);
  const LanePolynomial left{-1.0, 0.0, 0.0, 0.0};
  const LanePolynomial right{1.0, 0.0, 0.0, 0.0};
  CentreLine c = est.update(&left, &right);
  EXPECT_EQ(c.source, CentreSource::kNone);
  EXPECT_TRUE(c.inconsistent);
  const LanePolynomial far_left{4.0, 0.0, 0.0, 0.0};
  const LanePolynomial far_right{-2.5, 0.0, 0.0, 0.0};  // 6.5 m
  c = est.update(&far_left, &far_right);
  EXPECT_EQ(c.source, CentreSource::kNone);
  EXPECT_DOUBLE_EQ(est.lane_width_m(), 3.6);
}

TEST(CentreLine, ResetRestoresTheDefaultWidth) {
  CentreLineEstimator est(3.6, 2.0, 6.0);
  const LanePolynomial left{1.5, 0.0, 0.0, 0.0};
  const LanePolynomial right{-1.5, 0.0, 0.0, 0.0};
  (void)est.update(&left, &right);
  EXPECT_DOUBLE_EQ(est.lane_width_m(), 3.0);
  est.reset();
  EXPECT_DOUBLE_EQ(est.lane_width_m(), 3.6);
}

}  // namespace
}  // namespace latctl::core
