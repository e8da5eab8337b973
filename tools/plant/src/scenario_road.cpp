// The [road] table and the [[segment]] list of a scenario file.
#include <cmath>
#include <string>

#include "latctl/core/types.hpp"
#include "scenario_parse.hpp"

namespace latctl::plant::detail {
namespace {

using config::ConfigError;
using config::TomlSection;

double signed_curvature(const TomlSection& s, const char* radius_key) {
  const double radius = s.positive(radius_key);
  const std::string turn = s.choice("turn", {"left", "right"});
  return (turn == "left" ? 1.0 : -1.0) / radius;
}

// Continuity is checked here, with the segment's own keys in the message, before the Road sees it.
void parse_segments(const std::string& file, const toml::table& root, Scenario* sc) {
  const toml::node* node = root.get("segment");
  if (!node) throw ConfigError(file + ": segment: missing: a road of type \"segments\" needs [[segment]] tables");
  const toml::array* arr = node->as_array();
  if (!arr || arr->empty()) throw ConfigError(file + ": segment: expected one or more [[segment]] tables");
  double kappa = 0.0;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const std::string name = "segment[" + std::to_string(i) + "]";
    const toml::node* elem = arr->get(i);
    const toml::table* t = elem ? elem->as_table() : nullptr;
    if (!t) throw ConfigError(file + ": " + name + ": expected a table");
    const TomlSection s(file, name, t);
    const std::string type = s.choice("type", {"straight", "clothoid", "arc"});
    SegmentSpec seg;
    seg.length_m = s.positive("length_m");
    seg.start_curvature_per_m = kappa;
    if (type == "straight") {
      if (kappa != 0.0) {
        s.fail_value("type", "a straight cannot follow curvature " + std::to_string(kappa) +
                                 " 1/m: end the curve with a clothoid");
      }
      seg.kind = SegmentKind::kStraight;
    } else if (type == "arc") {
      seg.kind = SegmentKind::kArc;
      const double k = signed_curvature(s, "radius_m");
      if (std::abs(k - kappa) > 1e-12) {
        s.fail_value("radius_m", "curvature " + std::to_string(k) +
                                     " 1/m does not continue the previous end curvature " + std::to_string(kappa) +
                                     " 1/m: lead into the arc with a clothoid");
      }
      seg.start_curvature_per_m = k;
      kappa = k;
    } else {
      seg.kind = SegmentKind::kClothoid;
      if (s.has("end_radius_m") || s.has("turn")) {
        kappa = signed_curvature(s, "end_radius_m");
      } else {
        kappa = 0.0;  // ends straight
      }
      if (kappa == seg.start_curvature_per_m) {
        s.fail_value("length_m", "a clothoid must change the curvature (it starts and ends at " +
                                     std::to_string(kappa) + " 1/m): use an arc or a straight");
      }
    }
    seg.end_curvature_per_m = kappa;
    if (i == 0 && seg.start_curvature_per_m != 0.0) {
      s.fail_value("type", "the road must start straight (curvature 0): begin with a straight or a clothoid");
    }
    s.finish();
    sc->segments.push_back(seg);
  }
}

void parse_iso3888(const TomlSection& road, Scenario* sc) {
  Iso3888Params p;
  p.vehicle_width_m = road.positive("vehicle_width_m");
  if (p.vehicle_width_m > 3.0) road.fail_value("vehicle_width_m", "must be <= 3 m (a passenger car)");
  p.lateral_offset_m = road.positive_or("lateral_offset_m", p.lateral_offset_m);
  p.approach_m = road.positive_or("approach_m", p.approach_m);
  p.exit_m = road.positive_or("exit_m", p.exit_m);
  p.gate_margin_m = road.non_negative_or("gate_margin_m", p.gate_margin_m);
  p.transition_overlap_m = road.non_negative_or("transition_overlap_m", p.transition_overlap_m);
  p.ramp_fraction = road.positive_or("ramp_fraction", p.ramp_fraction);
  if (p.ramp_fraction > 1.0) road.fail_value("ramp_fraction", "must be in (0, 1]");
  p.first_change_left = road.choice_or("first_change", {"left", "right"}, "left") == "left";
  try {
    sc->iso3888 = iso3888_double_lane_change(p);
  } catch (const RoadError& e) {
    throw ConfigError(road.file() + ": road: " + e.what());
  }
  sc->segments = sc->iso3888->segments;
  sc->road_start = sc->iso3888->start;
}

}  // namespace

void parse_road(const std::string& file, const toml::table& root, Scenario* sc) {
  const TomlSection road = section(file, root, "road");
  if (!road.present()) throw ConfigError(file + ": road: missing required table [road]");
  const std::string type = road.choice("type", {"segments", "iso3888_1"});
  sc->lane_width_m = road.positive_or("lane_width_m", sc->lane_width_m);
  if (sc->lane_width_m < 2.0 || sc->lane_width_m > 6.0) road.fail_value("lane_width_m", "must be in [2, 6] m");
  if (type == "segments") {
    sc->road_start.heading_rad = road.number_or("start_heading_deg", 0.0) * core::kRadPerDeg;
    parse_segments(file, root, sc);
  } else {
    if (root.contains("segment")) {
      throw ConfigError(file + ": segment: not allowed with road type \"iso3888_1\" (the course defines the road)");
    }
    parse_iso3888(road, sc);
  }
  road.finish();
  try {
    (void)sc->road();
  } catch (const RoadError& e) {
    throw ConfigError(file + ": road: " + e.what());
  }
}

}  // namespace latctl::plant::detail
