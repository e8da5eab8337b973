// The ISO 3888-1 course: the gates have the standard's lengths and widths, and the reference path keeps a car of
// the stated width inside every gate with the stated margin, with continuous curvature.
#include <gtest/gtest.h>

#include <cmath>

#include "latctl/plant/iso3888.hpp"

namespace latctl::plant {
namespace {

TEST(Iso3888, GatesHaveTheStandardsDimensions) {
  Iso3888Params p;
  p.vehicle_width_m = 1.8;
  const Iso3888Course c = iso3888_double_lane_change(p);
  // Lane 1: 0..15 m, width 1.1 b + 0.25; lane 3: 45..70 m, 1.2 b + 0.25; exit lane: 95..125 m, 1.3 b + 0.25.
  EXPECT_DOUBLE_EQ(c.gates[0].x_begin_m, 0.0);
  EXPECT_DOUBLE_EQ(c.gates[0].x_end_m, 15.0);
  EXPECT_DOUBLE_EQ(c.gates[1].x_begin_m, 45.0);
  EXPECT_DOUBLE_EQ(c.gates[1].x_end_m, 70.0);
  EXPECT_DOUBLE_EQ(c.gates[2].x_begin_m, 95.0);
  EXPECT_DOUBLE_EQ(c.gates[2].x_end_m, 125.0);
  EXPECT_NEAR(c.gates[0].width_m, 1.1 * 1.8 + 0.25, 1e-12);
  EXPECT_NEAR(c.gates[1].width_m, 1.2 * 1.8 + 0.25, 1e-12);
  EXPECT_NEAR(c.gates[2].width_m, 1.3 * 1.8 + 0.25, 1e-12);
  // Right cone rows: lane 3's is 3.5 m left of lane 1's; the exit lane's is in line with lane 1's.
  const auto right_row = [](const Iso3888Gate& g) { return g.y_centre_m - 0.5 * g.width_m; };
  EXPECT_NEAR(right_row(c.gates[1]) - right_row(c.gates[0]), 3.5, 1e-12);
  EXPECT_NEAR(right_row(c.gates[2]) - right_row(c.gates[0]), 0.0, 1e-12);
}

void expect_inside_gates(const Iso3888Params& p) {
  const Iso3888Course c = iso3888_double_lane_change(p);
  const Road road(c.start, c.segments);
  const double half_car = 0.5 * p.vehicle_width_m;
  int inside = 0;
  for (double s = 0.0; s <= road.length_m(); s += 0.01) {
    const RoadPoint rp = road.at(s);
    for (const Iso3888Gate& g : c.gates) {
      if (rp.x_m < g.x_begin_m || rp.x_m > g.x_end_m) continue;
      ++inside;
      // The car's body (centred on the path, heading nearly along x) plus the margin stays between the cone rows.
      ASSERT_LE(rp.y_m + half_car + p.gate_margin_m, g.y_centre_m + 0.5 * g.width_m + 1e-9) << "x = " << rp.x_m;
      ASSERT_GE(rp.y_m - half_car - p.gate_margin_m, g.y_centre_m - 0.5 * g.width_m - 1e-9) << "x = " << rp.x_m;
    }
  }
  EXPECT_GT(inside, 6000);  // 70 m of gates at 1 cm
}

TEST(Iso3888, PathStaysInsideEveryGateWithItsMargin) {
  Iso3888Params p;
  expect_inside_gates(p);
  p.transition_overlap_m = 0.0;
  expect_inside_gates(p);
  p.transition_overlap_m = 11.0;
  p.ramp_fraction = 1.0;
  p.first_change_left = false;
  expect_inside_gates(p);
}

TEST(Iso3888, CurvatureIsContinuousAndPathEndsStraightInTheExitLane) {
  const Iso3888Course c = iso3888_double_lane_change(Iso3888Params{});
  const Road road(c.start, c.segments);
  double max_rate = 0.0;
  for (const SegmentSpec& s : c.segments) {
    max_rate = std::max(max_rate, std::abs(s.end_curvature_per_m - s.start_curvature_per_m) / s.length_m);
  }
  const double ds = 1e-3;
  for (double s = ds; s <= road.length_m(); s += ds) {
    ASSERT_LE(std::abs(road.curvature_at(s) - road.curvature_at(s - ds)), max_rate * ds * (1.0 + 1e-6) + 1e-15);
  }
  const RoadPoint end = road.at(road.length_m());
  EXPECT_NEAR(end.heading_rad, 0.0, 1e-12);
  EXPECT_NEAR(end.y_m, c.path_level_m[2], 1e-9);
  EXPECT_NEAR(road.at(0.0).y_m, c.path_level_m[0], 1e-12);
  // Through the middle of lane 3 the path runs straight at its level.
  for (double s = 0.0; s <= road.length_m(); s += 0.05) {
    const RoadPoint rp = road.at(s);
    if (std::abs(rp.x_m - 57.5) < 0.5) {
      EXPECT_NEAR(rp.y_m, c.path_level_m[1], 1e-9);
      EXPECT_NEAR(rp.heading_rad, 0.0, 1e-12);
    }
  }
}

TEST(Iso3888, LongerTransitionsNeedLessCurvature) {
  Iso3888Params p;
  p.transition_overlap_m = 0.0;
  const double k0 = iso3888_double_lane_change(p).peak_curvature_per_m;
  p.transition_overlap_m = 8.0;
  const double k8 = iso3888_double_lane_change(p).peak_curvature_per_m;
  EXPECT_LT(k8, 0.6 * k0);
  // Bang-bang lower bound for the 25 m return: 4 d / L^2 with the lateral move d it makes at least.
  EXPECT_GT(k0, 4.0 * 2.5 / (25.0 * 25.0));
}

TEST(Iso3888, RejectsParametersThatLeaveNoRoom) {
  Iso3888Params p;
  p.gate_margin_m = 0.3;  // lane 1's tolerance for 1.86 m is 0.218 m
  EXPECT_THROW((void)iso3888_double_lane_change(p), RoadError);
  p = Iso3888Params{};
  p.transition_overlap_m = 12.5;
  EXPECT_THROW((void)iso3888_double_lane_change(p), RoadError);
  p = Iso3888Params{};
  p.ramp_fraction = 0.0;
  EXPECT_THROW((void)iso3888_double_lane_change(p), RoadError);
}

}  // namespace
}  // namespace latctl::plant
