// Road geometry, the simulator's ground truth: a chain of segments whose curvature varies linearly with arc length
// (straight, clothoid, arc), evaluated exactly at any arc length, with projection of world points onto the centre
// line and the two lane lines at +/- lane_width/2.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <vector>

namespace latctl::plant {

// Position and heading in the world frame (ISO 8855: x east-ish, y left, heading CCW from x).
struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = 0.0;
};

struct RoadPoint {
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = 0.0;
  double curvature_per_m = 0.0;  // + turns left
};

enum class SegmentKind { kStraight, kClothoid, kArc };

// kappa(u) = start + (end - start) * u / length for u in [0, length].
struct SegmentSpec {
  SegmentKind kind = SegmentKind::kStraight;
  double length_m = 0.0;
  double start_curvature_per_m = 0.0;
  double end_curvature_per_m = 0.0;
};

// A road that cannot be built (bad length, curvature jump, kind/curvature mismatch). Message names the segment.
struct RoadError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// Foot point of a world point on the centre line.
struct Projection {
  double s_m = 0.0;          // arc length of the foot point (outside [0, length] on the straight extensions)
  double lateral_m = 0.0;    // signed distance from the centre line, + left
  double heading_rad = 0.0;  // road heading at s
  double curvature_per_m = 0.0;
};

enum class LaneSide { kLeft, kRight };

// Pose after running `length_m` from `start` along a path whose curvature starts at k0 and changes at dk per metre.
// Arcs and straights in closed form; clothoids by composite 8-point Gauss-Legendre quadrature of the Fresnel-type
// integrals, with panels short enough that the result is exact to rounding.
[[nodiscard]] Pose2 integrate_curve(const Pose2& start, double k0_per_m, double dk_per_m2, double length_m) noexcept;

class Road {
 public:
  // Curvature must be continuous (|jump| <= 1e-9 1/m) and every segment length finite and > 0.
  Road(Pose2 start, std::vector<SegmentSpec> segments, double lane_width_m = 3.6);

  [[nodiscard]] double length_m() const noexcept { return length_m_; }
  [[nodiscard]] double lane_width_m() const noexcept { return lane_width_m_; }
  [[nodiscard]] std::size_t segment_count() const noexcept { return segments_.size(); }
  [[nodiscard]] const SegmentSpec& segment(std::size_t i) const { return segments_.at(i); }
  [[nodiscard]] double segment_start_s(std::size_t i) const { return starts_.at(i).s_m; }

  // Beyond either end the road continues as a straight along the end tangent (curvature 0), so that queries a
  // little past the ends (camera view, projection) stay defined. Scenarios make their roads long enough.
  [[nodiscard]] RoadPoint at(double s_m) const noexcept;
  [[nodiscard]] double curvature_at(double s_m) const noexcept;
  // Point of the curve parallel to the centre line at offset_m (+ left); heading equals the road's.
  [[nodiscard]] RoadPoint offset_point(double s_m, double offset_m) const noexcept;
  [[nodiscard]] RoadPoint lane_line(double s_m, LaneSide side) const noexcept;

  // Projection that stays on the branch of the road near s_hint: it searches s in [s_hint - window, s_hint + window]
  // and moves the window while the minimum distance sits on its edge. Another branch of the road that is closer
  // (a hairpin's other leg) is never taken. Use it to track a moving point.
  [[nodiscard]] Projection project_near(double x_m, double y_m, double s_hint_m, double window_m = 10.0) const;
  // First fix without history: the globally nearest point of the road (scan of the whole road, then refinement).
  [[nodiscard]] Projection project_global(double x_m, double y_m) const;

 private:
  struct Start {
    double s_m;
    Pose2 pose;
  };
  [[nodiscard]] std::size_t segment_index(double s_m) const noexcept;
  [[nodiscard]] double distance2(double x_m, double y_m, double s_m) const noexcept;
  [[nodiscard]] Projection refine(double x_m, double y_m, double s_lo, double s_hi, double s0) const;

  std::vector<SegmentSpec> segments_;
  std::vector<Start> starts_;
  Pose2 end_pose_;
  double length_m_ = 0.0;
  double lane_width_m_ = 3.6;
};

// Builds the segment list one piece at a time, carrying the curvature along so the result is continuous by
// construction (a clothoid starts where the previous segment ended).
class RoadBuilder {
 public:
  RoadBuilder& straight(double length_m);
  RoadBuilder& clothoid_to(double length_m, double end_curvature_per_m);
  RoadBuilder& arc(double length_m);  // at the current curvature (after a clothoid_to)
  [[nodiscard]] double curvature_per_m() const noexcept { return curvature_1pm_; }
  [[nodiscard]] const std::vector<SegmentSpec>& segments() const noexcept { return segments_; }
  [[nodiscard]] Road build(Pose2 start, double lane_width_m = 3.6) const;

 private:
  std::vector<SegmentSpec> segments_;
  double curvature_1pm_ = 0.0;
};

}  // namespace latctl::plant
