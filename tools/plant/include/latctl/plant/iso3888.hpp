// The ISO 3888-1 double lane change as a road: the course's gates (section lengths and widths of the standard) and a
// curvature-continuous reference path through them (clothoid-arc-clothoid S-curves solved to the gate levels).
// docs/plant.md gives the numbers, their sources and the design of the path.
#pragma once

#include <array>
#include <vector>

#include "latctl/plant/road.hpp"

namespace latctl::plant {

struct Iso3888Params {
  double vehicle_width_m = 1.86;
  // Between the right-hand cone rows of section 1 and section 3 (see docs/plant.md on the readings of the figure).
  double lateral_offset_m = 3.5;
  double approach_m = 100.0;  // straight before section 1
  double exit_m = 150.0;      // straight after the exit lane
  // Share of each gate's tolerance the path leaves unused, for the tracking error of whoever drives it.
  double gate_margin_m = 0.1;
  // How far each lane change reaches into the gates either side of its gap (lengthens the change; the path
  // levels are pulled back so that it still stays inside the gates).
  double transition_overlap_m = 8.0;
  // Share of each half S-curve spent in clothoids (1: no arc, pure clothoids).
  double ramp_fraction = 0.5;
  bool first_change_left = true;
};

// One lane of cones. x in course coordinates (0 = entry of section 1), y of the lane centre.
struct Iso3888Gate {
  double x_begin_m = 0.0;
  double x_end_m = 0.0;
  double y_centre_m = 0.0;
  double width_m = 0.0;
  // Largest offset of the vehicle's centre line from the lane centre with the whole body inside the cones.
  [[nodiscard]] double tolerance_m(double vehicle_width_m) const noexcept { return 0.5 * (width_m - vehicle_width_m); }
};

struct Iso3888Course {
  std::array<Iso3888Gate, 3> gates{};  // lanes of section 1, section 3, sections 5+6
  Pose2 start{};                       // road start (x = -approach_m)
  std::vector<SegmentSpec> segments;
  double path_level_m[3] = {0.0, 0.0, 0.0};  // y of the path's straight parts in the three lanes
  double peak_curvature_per_m = 0.0;
};

// Section lengths of ISO 3888-1 (m): lane 1, gap, lane 3, gap, exit lane (sections 5 and 6 together).
inline constexpr std::array<double, 5> kIso3888SectionLength_m{15.0, 30.0, 25.0, 25.0, 30.0};

// Throws RoadError when the parameters leave no room (margin larger than a gate's tolerance, overlap longer than
// a gate allows) or when the solved path would leave a gate.
[[nodiscard]] Iso3888Course iso3888_double_lane_change(const Iso3888Params& p);

}  // namespace latctl::plant
