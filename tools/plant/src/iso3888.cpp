// ISO 3888-1 course and its reference path.
#include "latctl/plant/iso3888.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace latctl::plant {
namespace {

// The pieces of one S-curve of arc length `length` and peak curvature `kappa` (sign = direction of the first bend):
// clothoid up, arc, clothoid through zero to -kappa, arc, clothoid back to zero.
std::vector<SegmentSpec> s_curve(double length, double kappa, double ramp_fraction) {
  const double half = 0.5 * length;
  const double c = 0.5 * ramp_fraction * half;
  const double a = half - 2.0 * c;
  std::vector<SegmentSpec> out;
  out.push_back({SegmentKind::kClothoid, c, 0.0, kappa});
  if (a > 1e-9) out.push_back({SegmentKind::kArc, a, kappa, kappa});
  out.push_back({SegmentKind::kClothoid, 2.0 * c, kappa, -kappa});
  if (a > 1e-9) out.push_back({SegmentKind::kArc, a, -kappa, -kappa});
  out.push_back({SegmentKind::kClothoid, c, -kappa, 0.0});
  return out;
}

Pose2 run(const std::vector<SegmentSpec>& pieces, Pose2 p) {
  for (const SegmentSpec& s : pieces) {
    p = integrate_curve(p, s.start_curvature_per_m, (s.end_curvature_per_m - s.start_curvature_per_m) / s.length_m,
                        s.length_m);
  }
  return p;
}

// y of the S-curve (started at the origin, heading 0) where it passes x; x increases along it.
double y_at_x(const std::vector<SegmentSpec>& pieces, double x) {
  const Road r(Pose2{}, pieces);
  double lo = 0.0;
  double hi = r.length_m();
  for (int i = 0; i < 200 && hi - lo > 1e-12; ++i) {
    const double mid = 0.5 * (lo + hi);
    (r.at(mid).x_m < x ? lo : hi) = mid;
  }
  return r.at(0.5 * (lo + hi)).y_m;
}

struct SolvedS {
  std::vector<SegmentSpec> pieces;
  double kappa = 0.0;
};

// The S-curve that moves dy sideways while advancing exactly dx (both > 0 here; the caller mirrors).
SolvedS solve_s(double dx, double dy, double ramp_fraction) {
  double length = std::sqrt(dx * dx + dy * dy);  // not std::hypot: it rounds differently on amd64 and aarch64
  double kappa = 0.0;
  for (int outer = 0; outer < 60; ++outer) {
    const double half = 0.5 * length;
    const double c = 0.5 * ramp_fraction * half;
    // Heading at the inflection is kappa (c + a); keep it below 1 rad, far beyond any lane change.
    double lo = 0.0;
    double hi = 1.0 / (half - c);
    for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
      kappa = 0.5 * (lo + hi);
      (run(s_curve(length, kappa, ramp_fraction), Pose2{}).y_m < dy ? lo : hi) = kappa;
    }
    kappa = 0.5 * (lo + hi);
    const double x_end = run(s_curve(length, kappa, ramp_fraction), Pose2{}).x_m;
    if (std::abs(x_end - dx) < 1e-10) break;
    length *= dx / x_end;
  }
  return {s_curve(length, kappa, ramp_fraction), kappa};
}

std::vector<SegmentSpec> mirrored(std::vector<SegmentSpec> v) {
  for (SegmentSpec& s : v) {
    s.start_curvature_per_m = -s.start_curvature_per_m;
    s.end_curvature_per_m = -s.end_curvature_per_m;
  }
  return v;
}

}  // namespace

Iso3888Course iso3888_double_lane_change(const Iso3888Params& p) {
  const double b = p.vehicle_width_m;
  const auto& len = kIso3888SectionLength_m;
  Iso3888Course course;
  // Widths of the standard; lane 3's right cone row sits lateral_offset_m left of lane 1's, and the exit lane's
  // right row is in line with lane 1's.
  const double w1 = 1.1 * b + 0.25;
  const double w3 = 1.2 * b + 0.25;
  const double w5 = 1.3 * b + 0.25;
  const double x3 = len[0] + len[1];
  const double x5 = x3 + len[2] + len[3];
  course.gates[0] = {0.0, len[0], 0.0, w1};
  course.gates[1] = {x3, x3 + len[2], -0.5 * w1 + p.lateral_offset_m + 0.5 * w3, w3};
  course.gates[2] = {x5, x5 + len[4], -0.5 * w1 + 0.5 * w5, w5};

  const double o = p.transition_overlap_m;
  if (!(o >= 0.0 && o <= len[0] && 2.0 * o < len[2])) {
    throw RoadError("ISO 3888-1: transition_overlap_m = " + std::to_string(o) + " must be in [0, " +
                    std::to_string(0.5 * len[2]) + ")");
  }
  if (!(p.ramp_fraction > 0.0 && p.ramp_fraction <= 1.0)) {
    throw RoadError("ISO 3888-1: ramp_fraction = " + std::to_string(p.ramp_fraction) + " must be in (0, 1]");
  }
  double room[3];
  for (std::size_t i = 0; i < 3; ++i) {
    room[i] = course.gates[i].tolerance_m(b) - p.gate_margin_m;
    if (!(room[i] >= 0.0)) {
      throw RoadError("ISO 3888-1: gate_margin_m = " + std::to_string(p.gate_margin_m) + " exceeds the tolerance " +
                      std::to_string(course.gates[i].tolerance_m(b)) + " m of lane " + std::to_string(2 * i + 1) +
                      " for vehicle_width_m = " + std::to_string(b));
    }
  }

  // Path levels: lane 1 at its left edge of the room, lane 3 at its right edge, the exit lane at its left edge
  // (the side each lane change comes from or goes to), pulled back by how far the S-curves stray inside the gates.
  const Iso3888Gate& g1 = course.gates[0];
  const Iso3888Gate& g3 = course.gates[1];
  const Iso3888Gate& g5 = course.gates[2];
  double dev1 = 0.0;
  double dev3 = 0.0;
  double dev5 = 0.0;
  SolvedS s1;
  SolvedS s2;
  double y1 = 0.0;
  double y3 = 0.0;
  double y5 = 0.0;
  for (int it = 0; it < 50; ++it) {
    y1 = g1.y_centre_m + room[0] - dev1;
    y3 = g3.y_centre_m - room[1] + dev3;
    y5 = g5.y_centre_m + room[2] - dev5;
    if (!(y3 > y1 && y3 > y5)) throw RoadError("ISO 3888-1: overlap leaves no lateral room for the lane change");
    s1 = solve_s(len[1] + 2.0 * o, y3 - y1, p.ramp_fraction);
    s2 = solve_s(len[3] + 2.0 * o, y3 - y5, p.ramp_fraction);
    const double n1 = o > 0.0 ? y_at_x(s1.pieces, o) : 0.0;
    const double n3a = o > 0.0 ? (y3 - y1) - y_at_x(s1.pieces, len[1] + o) : 0.0;
    const double n3b = o > 0.0 ? y_at_x(s2.pieces, o) : 0.0;
    const double n5 = o > 0.0 ? (y3 - y5) - y_at_x(s2.pieces, len[3] + o) : 0.0;
    const double next3 = std::max(n3a, n3b);
    const bool done = std::abs(n1 - dev1) < 1e-10 && std::abs(next3 - dev3) < 1e-10 && std::abs(n5 - dev5) < 1e-10;
    dev1 = n1;
    dev3 = next3;
    dev5 = n5;
    if (done) break;
  }
  course.path_level_m[0] = y1;
  course.path_level_m[1] = y3;
  course.path_level_m[2] = y5;
  course.peak_curvature_per_m = std::max(s1.kappa, s2.kappa);

  std::vector<SegmentSpec>& seg = course.segments;
  seg.push_back({SegmentKind::kStraight, p.approach_m + len[0] - o, 0.0, 0.0});
  seg.insert(seg.end(), s1.pieces.begin(), s1.pieces.end());
  seg.push_back({SegmentKind::kStraight, len[2] - 2.0 * o, 0.0, 0.0});
  const std::vector<SegmentSpec> back = mirrored(s2.pieces);
  seg.insert(seg.end(), back.begin(), back.end());
  seg.push_back({SegmentKind::kStraight, len[4] - o + p.exit_m, 0.0, 0.0});
  course.start = Pose2{-p.approach_m, y1, 0.0};

  if (!p.first_change_left) {
    seg = mirrored(seg);
    course.start.y_m = -course.start.y_m;
    for (Iso3888Gate& g : course.gates) g.y_centre_m = -g.y_centre_m;
    for (double& y : course.path_level_m) y = -y;
  }

  // Check the promise: every point of the path inside a gate keeps the body within the cones (less the margin).
  const Road road(course.start, seg);
  for (double s = 0.0; s <= road.length_m(); s += 0.05) {
    const RoadPoint rp = road.at(s);
    for (std::size_t i = 0; i < 3; ++i) {
      const Iso3888Gate& g = course.gates[i];
      if (rp.x_m >= g.x_begin_m && rp.x_m <= g.x_end_m && std::abs(rp.y_m - g.y_centre_m) > room[i] + 1e-6) {
        throw RoadError("ISO 3888-1: the path leaves lane " + std::to_string(2 * i + 1) +
                        " at x = " + std::to_string(rp.x_m) + " m; reduce transition_overlap_m");
      }
    }
  }
  return course;
}

}  // namespace latctl::plant
