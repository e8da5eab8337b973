// Road geometry against closed forms: straight and circle positions, clothoid end heading L/(2R) and end point from
// tabulated Fresnel integrals (values from scipy.special.fresnel), projection, lane lines, the ISO 3888-1 course.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "latctl/plant/iso3888.hpp"
#include "latctl/plant/road.hpp"

namespace latctl::plant {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Road, StraightFollowsItsHeading) {
  const Road road(Pose2{3.0, -2.0, 0.5}, {{SegmentKind::kStraight, 100.0, 0.0, 0.0}});
  for (double s : {0.0, 17.25, 100.0}) {
    const RoadPoint p = road.at(s);
    EXPECT_NEAR(p.x_m, 3.0 + s * std::cos(0.5), 1e-12);
    EXPECT_NEAR(p.y_m, -2.0 + s * std::sin(0.5), 1e-12);
    EXPECT_DOUBLE_EQ(p.heading_rad, 0.5);
    EXPECT_EQ(p.curvature_per_m, 0.0);
  }
}

TEST(Road, ArcIsACircle) {
  // Left arc of radius 100 m from the origin heading +x: centre (0, 100).
  const double r = 100.0;
  const Road road(Pose2{}, {{SegmentKind::kArc, 250.0, 1.0 / r, 1.0 / r}});
  for (double s : {0.0, 10.0, 99.0, 157.0, 250.0}) {
    const RoadPoint p = road.at(s);
    EXPECT_NEAR(p.x_m, r * std::sin(s / r), 1e-11);
    EXPECT_NEAR(p.y_m, r * (1.0 - std::cos(s / r)), 1e-11);
    EXPECT_NEAR(p.heading_rad, s / r, 1e-14);
    EXPECT_DOUBLE_EQ(p.curvature_per_m, 1.0 / r);
  }
}

TEST(Road, ClothoidEndHeadingIsLengthOverTwoR) {
  for (const double r : {50.0, 250.0, 500.0}) {
    for (const double l : {20.0, 100.0, 300.0}) {
      const Road road(Pose2{}, {{SegmentKind::kClothoid, l, 0.0, 1.0 / r}});
      EXPECT_NEAR(road.at(l).heading_rad, l / (2.0 * r), 1e-14) << "R=" << r << " L=" << l;
      EXPECT_NEAR(road.at(0.5 * l).heading_rad, 0.25 * l * 0.5 / r, 1e-14);  // theta = s^2 / (2 R L)
    }
  }
}

// A clothoid from zero curvature with A^2 = R L ends at (A sqrt(pi)) (C(u), S(u)), u = L / (A sqrt(pi)), where C and
// S are the normalised Fresnel integrals int_0^u cos/sin(pi t^2 / 2) dt. Reference values: scipy.special.fresnel.
struct FresnelCase {
  double u;
  double c;
  double s;
};

TEST(Road, ClothoidEndPointMatchesFresnelIntegrals) {
  const FresnelCase cases[] = {
      {0.5, 0.4923442258714464, 0.06473243285999929}, {1.0, 0.779893400376823, 0.4382591473903547},
      {1.5, 0.44526117603982157, 0.697504960082093},  {2.0, 0.48825340607534073, 0.34341567836369824},
      {3.0, 0.6057207892976857, 0.49631299896737496},
  };
  const double r = 80.0;
  for (const auto& fc : cases) {
    // u^2 = L / (pi R)  ->  L = pi R u^2, and A sqrt(pi) = L / u.
    const double l = kPi * r * fc.u * fc.u;
    const Road road(Pose2{}, {{SegmentKind::kClothoid, l, 0.0, 1.0 / r}});
    const RoadPoint end = road.at(l);
    const double scale = l / fc.u;
    EXPECT_NEAR(end.x_m, scale * fc.c, 1e-10 * scale) << "u=" << fc.u;
    EXPECT_NEAR(end.y_m, scale * fc.s, 1e-10 * scale) << "u=" << fc.u;
  }
}

TEST(Road, ClothoidPointsAgreeWhicheverSegmentTheyAreReachedFrom) {
  // The same spiral split into two segments must give the same points as one segment.
  const double l = 120.0;
  const double k_end = 1.0 / 150.0;
  const Road one(Pose2{}, {{SegmentKind::kClothoid, l, 0.0, k_end}});
  const Road two(Pose2{}, {{SegmentKind::kClothoid, 45.0, 0.0, k_end * 45.0 / l},
                           {SegmentKind::kClothoid, l - 45.0, k_end * 45.0 / l, k_end}});
  for (double s = 0.0; s <= l; s += 7.5) {
    EXPECT_NEAR(one.at(s).x_m, two.at(s).x_m, 1e-11);
    EXPECT_NEAR(one.at(s).y_m, two.at(s).y_m, 1e-11);
    EXPECT_NEAR(one.at(s).curvature_per_m, two.at(s).curvature_per_m, 1e-15);
  }
}

TEST(Road, RejectsCurvatureJumpsAndBadSegments) {
  try {
    (void)Road(Pose2{}, {{SegmentKind::kStraight, 10.0, 0.0, 0.0}, {SegmentKind::kArc, 10.0, 0.01, 0.01}});
    FAIL() << "an arc straight after a straight must be rejected";
  } catch (const RoadError& e) {
    EXPECT_NE(std::string(e.what()).find("road segment 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("continuous"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)Road(Pose2{}, {{SegmentKind::kStraight, -1.0, 0.0, 0.0}}), RoadError);
  EXPECT_THROW((void)Road(Pose2{}, {{SegmentKind::kStraight, std::nan(""), 0.0, 0.0}}), RoadError);
  EXPECT_THROW((void)Road(Pose2{}, {{SegmentKind::kArc, 10.0, 0.01, 0.02}}), RoadError);
  EXPECT_THROW((void)Road(Pose2{}, {}), RoadError);
  RoadBuilder b;
  b.clothoid_to(10.0, 0.01);
  EXPECT_THROW(b.straight(5.0), RoadError);
}

TEST(Road, ExtendsStraightBeyondBothEnds) {
  const Road road(Pose2{}, {{SegmentKind::kClothoid, 100.0, 0.0, 0.01}});
  const RoadPoint end = road.at(100.0);
  const RoadPoint past = road.at(130.0);
  EXPECT_NEAR(past.x_m, end.x_m + 30.0 * std::cos(end.heading_rad), 1e-12);
  EXPECT_NEAR(past.y_m, end.y_m + 30.0 * std::sin(end.heading_rad), 1e-12);
  EXPECT_EQ(past.curvature_per_m, 0.0);
  const RoadPoint before = road.at(-5.0);
  EXPECT_NEAR(before.x_m, -5.0, 1e-12);
  EXPECT_NEAR(before.y_m, 0.0, 1e-12);
}

TEST(Road, LaneLinesAreHalfALaneWidthEitherSide) {
  const double r = 200.0;
  const Road road(Pose2{}, {{SegmentKind::kArc, 300.0, 1.0 / r, 1.0 / r}}, 3.5);
  for (double s : {0.0, 50.0, 222.0}) {
    const RoadPoint left = road.lane_line(s, LaneSide::kLeft);
    const RoadPoint right = road.lane_line(s, LaneSide::kRight);
    // Centre of the circle is (0, r): the left line is the inner circle.
    EXPECT_NEAR(std::hypot(left.x_m, left.y_m - r), r - 1.75, 1e-10);
    EXPECT_NEAR(std::hypot(right.x_m, right.y_m - r), r + 1.75, 1e-10);
    EXPECT_NEAR(left.curvature_per_m, 1.0 / (r - 1.75), 1e-14);
    EXPECT_NEAR(right.curvature_per_m, 1.0 / (r + 1.75), 1e-14);
  }
}

TEST(RoadProjection, FindsArcLengthAndSignedOffsetOnACircle) {
  const double r = 100.0;
  const Road road(Pose2{}, {{SegmentKind::kArc, 400.0, 1.0 / r, 1.0 / r}});
  for (const double phi : {0.1, 0.9, 2.0, 3.5}) {
    for (const double rho : {98.0, 100.0, 103.7}) {
      // Point at polar angle phi, distance rho from the centre (0, r).
      const double x = rho * std::sin(phi);
      const double y = r - rho * std::cos(phi);
      const Projection p = road.project_near(x, y, r * phi + 3.0);
      EXPECT_NEAR(p.s_m, r * phi, 1e-9) << phi << " " << rho;
      EXPECT_NEAR(p.lateral_m, r - rho, 1e-9);  // inside of a left turn is to the left (+)
      EXPECT_NEAR(p.heading_rad, phi, 1e-11);
      const Projection g = road.project_global(x, y);
      EXPECT_NEAR(g.s_m, r * phi, 1e-9);
    }
  }
}

TEST(RoadProjection, RecoversPointsBuiltAlongTheNormalOfAClothoid) {
  const Road road(Pose2{1.0, 2.0, 0.3}, {{SegmentKind::kStraight, 20.0, 0.0, 0.0},
                                         {SegmentKind::kClothoid, 80.0, 0.0, -1.0 / 60.0},
                                         {SegmentKind::kArc, 40.0, -1.0 / 60.0, -1.0 / 60.0}});
  for (double s = 5.0; s < 140.0; s += 11.0) {
    for (const double d : {-2.5, -0.3, 0.0, 1.8}) {
      const RoadPoint q = road.offset_point(s, d);
      const Projection p = road.project_near(q.x_m, q.y_m, s - 4.0);
      EXPECT_NEAR(p.s_m, s, 1e-8) << s << " " << d;
      EXPECT_NEAR(p.lateral_m, d, 1e-8);
    }
  }
}

// A hairpin: out along +x, a 4 m U-turn to the left, back along -x about 8 m to the left of the way out.
Road hairpin() {
  RoadBuilder b;
  b.straight(100.0).clothoid_to(2.0, 0.25).arc(4.0 * kPi - 2.0).clothoid_to(2.0, 0.0).straight(100.0);
  return b.build(Pose2{});
}

TEST(RoadProjection, TrackingStaysOnItsBranchWhenTheOtherLegIsCloser) {
  const Road road = hairpin();
  const double other_leg_y = road.at(road.length_m() - 50.0).y_m;
  ASSERT_GT(other_leg_y, 7.0);
  // A point sliding from the outbound leg towards the return leg, tracked with its previous foot point as hint.
  double s_hint = 50.0;
  for (double d = 0.0; d <= 6.0 + 1e-9; d += 0.1) {
    const Projection p = road.project_near(50.0, d, s_hint);
    ASSERT_NEAR(p.s_m, 50.0, 1e-9) << "jumped branch at d = " << d;
    ASSERT_NEAR(p.lateral_m, d, 1e-9);
    s_hint = p.s_m;
  }
  // The same point without history is nearer the return leg: the global fix takes that one, which is exactly what
  // a tracker must not do.
  const Projection g = road.project_global(50.0, 6.0);
  EXPECT_GT(g.s_m, 150.0);
  EXPECT_NEAR(g.lateral_m, other_leg_y - 6.0, 1e-6);  // left of the return leg is -y
}

TEST(RoadProjection, WindowFollowsAPointFarFromTheHint) {
  const Road road = hairpin();
  const Projection p = road.project_near(80.0, 0.5, 10.0, 5.0);
  EXPECT_NEAR(p.s_m, 80.0, 1e-9);
  EXPECT_NEAR(p.lateral_m, 0.5, 1e-9);
}

TEST(RoadProjection, NonFiniteInputGivesNonFiniteResultWithoutHanging) {
  const Road road = hairpin();
  EXPECT_TRUE(std::isnan(road.project_near(std::nan(""), 0.0, 10.0).s_m));
  EXPECT_TRUE(std::isnan(road.project_global(0.0, INFINITY).s_m));
}

}  // namespace
}  // namespace latctl::plant
