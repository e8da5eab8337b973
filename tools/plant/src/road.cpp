// Road segments: exact pose integration (closed form for arcs, Gauss-Legendre for clothoids), construction checks,
// pose queries and lane lines. Projection lives in road_projection.cpp.
#include "latctl/plant/road.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace latctl::plant {
namespace {

// 8-point Gauss-Legendre on [-1, 1] (positive half; the rule is symmetric).
constexpr std::array<double, 4> kGlNode{0.18343464249564978, 0.525532409916329, 0.7966664774136267, 0.9602898564975362};
constexpr std::array<double, 4> kGlWeight{0.36268378337836177, 0.31370664587788705, 0.22238103445337434,
                                          0.10122853629037669};
// Heading change allowed per quadrature panel. The integrand cos/sin(theta(t)) with theta quadratic is then
// approximated by the degree-15 rule to far below double rounding.
constexpr double kPanelPhase_rad = 0.25;
constexpr double kContinuityTol_per_m = 1e-9;

double sinc(double z) noexcept {
  if (std::abs(z) < 1e-4) return 1.0 - z * z / 6.0;
  return std::sin(z) / z;
}

std::string describe(std::size_t i) { return "road segment " + std::to_string(i); }

}  // namespace

Pose2 integrate_curve(const Pose2& start, double k0_per_m, double dk_per_m2, double length_m) noexcept {
  const double u = length_m;
  Pose2 out;
  out.heading_rad = start.heading_rad + k0_per_m * u + 0.5 * dk_per_m2 * u * u;
  if (dk_per_m2 == 0.0) {
    // Chord of an arc: length u*sinc(dtheta/2), direction at the mid heading. Exact, and no cancellation as k -> 0.
    const double dtheta = k0_per_m * u;
    const double chord = u * sinc(0.5 * dtheta);
    const double mid = start.heading_rad + 0.5 * dtheta;
    out.x_m = start.x_m + chord * std::cos(mid);
    out.y_m = start.y_m + chord * std::sin(mid);
    return out;
  }
  const double variation = std::abs(k0_per_m) * std::abs(u) + 0.5 * std::abs(dk_per_m2) * u * u;
  const auto panels = static_cast<int>(std::clamp(std::ceil(variation / kPanelPhase_rad), 1.0, 1e6));
  const double h = u / panels;
  double sx = 0.0;
  double sy = 0.0;
  for (int p = 0; p < panels; ++p) {
    const double mid = (p + 0.5) * h;
    for (std::size_t i = 0; i < kGlNode.size(); ++i) {
      for (const double sign : {-1.0, 1.0}) {
        const double t = mid + sign * kGlNode[i] * 0.5 * h;
        const double theta = start.heading_rad + k0_per_m * t + 0.5 * dk_per_m2 * t * t;
        sx += kGlWeight[i] * std::cos(theta);
        sy += kGlWeight[i] * std::sin(theta);
      }
    }
  }
  out.x_m = start.x_m + 0.5 * h * sx;
  out.y_m = start.y_m + 0.5 * h * sy;
  return out;
}

Road::Road(Pose2 start, std::vector<SegmentSpec> segments, double lane_width_m)
    : segments_(std::move(segments)), lane_width_m_(lane_width_m) {
  if (!(std::isfinite(lane_width_m_) && lane_width_m_ > 0.0)) {
    throw RoadError("lane width " + std::to_string(lane_width_m_) + " m must be finite and > 0");
  }
  if (segments_.empty()) throw RoadError("a road needs at least one segment");
  if (!(std::isfinite(start.x_m) && std::isfinite(start.y_m) && std::isfinite(start.heading_rad))) {
    throw RoadError("road start pose must be finite");
  }
  Pose2 pose = start;
  double s = 0.0;
  double previous_end = 0.0;
  for (std::size_t i = 0; i < segments_.size(); ++i) {
    const SegmentSpec& seg = segments_[i];
    if (!(std::isfinite(seg.length_m) && seg.length_m > 0.0)) {
      throw RoadError(describe(i) + ": length " + std::to_string(seg.length_m) + " m must be finite and > 0");
    }
    if (!(std::isfinite(seg.start_curvature_per_m) && std::isfinite(seg.end_curvature_per_m))) {
      throw RoadError(describe(i) + ": curvature must be finite");
    }
    if (seg.kind == SegmentKind::kStraight && (seg.start_curvature_per_m != 0.0 || seg.end_curvature_per_m != 0.0)) {
      throw RoadError(describe(i) + ": a straight has zero curvature");
    }
    if (seg.kind == SegmentKind::kArc && seg.start_curvature_per_m != seg.end_curvature_per_m) {
      throw RoadError(describe(i) + ": an arc has constant curvature");
    }
    if (i > 0 && std::abs(seg.start_curvature_per_m - previous_end) > kContinuityTol_per_m) {
      throw RoadError(describe(i) + ": starts at curvature " + std::to_string(seg.start_curvature_per_m) +
                      " 1/m but the previous segment ends at " + std::to_string(previous_end) +
                      " 1/m (curvature must be continuous: insert a clothoid)");
    }
    starts_.push_back({s, pose});
    const double dk = (seg.end_curvature_per_m - seg.start_curvature_per_m) / seg.length_m;
    pose = integrate_curve(pose, seg.start_curvature_per_m, dk, seg.length_m);
    s += seg.length_m;
    previous_end = seg.end_curvature_per_m;
  }
  end_pose_ = pose;
  length_m_ = s;
}

std::size_t Road::segment_index(double s_m) const noexcept {
  const auto it =
      std::upper_bound(starts_.begin(), starts_.end(), s_m, [](double s, const Start& st) { return s < st.s_m; });
  if (it == starts_.begin()) return 0;
  return static_cast<std::size_t>(std::distance(starts_.begin(), it)) - 1;
}

RoadPoint Road::at(double s_m) const noexcept {
  RoadPoint rp;
  if (s_m <= 0.0 || s_m >= length_m_) {
    const Pose2& base = s_m <= 0.0 ? starts_.front().pose : end_pose_;
    const double d = s_m <= 0.0 ? s_m : s_m - length_m_;
    rp.x_m = base.x_m + d * std::cos(base.heading_rad);
    rp.y_m = base.y_m + d * std::sin(base.heading_rad);
    rp.heading_rad = base.heading_rad;
    rp.curvature_per_m = (s_m == 0.0)         ? segments_.front().start_curvature_per_m
                         : (s_m == length_m_) ? segments_.back().end_curvature_per_m
                                              : 0.0;
    return rp;
  }
  const std::size_t i = segment_index(s_m);
  const SegmentSpec& seg = segments_[i];
  const double u = s_m - starts_[i].s_m;
  const double dk = (seg.end_curvature_per_m - seg.start_curvature_per_m) / seg.length_m;
  const Pose2 p = integrate_curve(starts_[i].pose, seg.start_curvature_per_m, dk, u);
  rp.x_m = p.x_m;
  rp.y_m = p.y_m;
  rp.heading_rad = p.heading_rad;
  rp.curvature_per_m = seg.start_curvature_per_m + dk * u;
  return rp;
}

double Road::curvature_at(double s_m) const noexcept {
  if (s_m < 0.0 || s_m > length_m_) return 0.0;
  const std::size_t i = segment_index(s_m);
  const SegmentSpec& seg = segments_[i];
  const double u = s_m - starts_[i].s_m;
  return seg.start_curvature_per_m + (seg.end_curvature_per_m - seg.start_curvature_per_m) * u / seg.length_m;
}

RoadPoint Road::offset_point(double s_m, double offset_m) const noexcept {
  RoadPoint rp = at(s_m);
  rp.x_m -= offset_m * std::sin(rp.heading_rad);
  rp.y_m += offset_m * std::cos(rp.heading_rad);
  // A parallel curve at offset d has curvature k / (1 - k d).
  const double denom = 1.0 - rp.curvature_per_m * offset_m;
  rp.curvature_per_m = denom != 0.0 ? rp.curvature_per_m / denom : 0.0;
  return rp;
}

RoadPoint Road::lane_line(double s_m, LaneSide side) const noexcept {
  const double half = 0.5 * lane_width_m_;
  return offset_point(s_m, side == LaneSide::kLeft ? half : -half);
}

RoadBuilder& RoadBuilder::straight(double length_m) {
  if (curvature_1pm_ != 0.0) {
    throw RoadError("a straight cannot follow curvature " + std::to_string(curvature_1pm_) +
                    " 1/m: end the curve with a clothoid first");
  }
  segments_.push_back({SegmentKind::kStraight, length_m, 0.0, 0.0});
  return *this;
}

RoadBuilder& RoadBuilder::clothoid_to(double length_m, double end_curvature_per_m) {
  segments_.push_back({SegmentKind::kClothoid, length_m, curvature_1pm_, end_curvature_per_m});
  curvature_1pm_ = end_curvature_per_m;
  return *this;
}

RoadBuilder& RoadBuilder::arc(double length_m) {
  if (curvature_1pm_ == 0.0) {
    segments_.push_back({SegmentKind::kStraight, length_m, 0.0, 0.0});
  } else {
    segments_.push_back({SegmentKind::kArc, length_m, curvature_1pm_, curvature_1pm_});
  }
  return *this;
}

Road RoadBuilder::build(Pose2 start, double lane_width_m) const { return Road(start, segments_, lane_width_m); }

}  // namespace latctl::plant
