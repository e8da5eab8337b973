// A scenario: the road, the speed profile, where the car starts, the scripted events (lane-marking dropouts, driver
// torque, EPS faults, the LKA switch) and what the evaluation needs (steady-state window, targets, relaxed limits
// of stress cases). Loaded from tools/scenarios/NAME.toml and validated strictly (errors name file, key, value).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "latctl/plant/iso3888.hpp"
#include "latctl/plant/road.hpp"

namespace latctl::plant {

// Longitudinal speed as a piecewise-linear function of time; constant before the first and after the last point.
class SpeedProfile {
 public:
  SpeedProfile() = default;
  // times strictly increasing, speeds >= 0, same size >= 1 (checked by the loader).
  SpeedProfile(std::vector<double> times_s, std::vector<double> speeds_mps);
  [[nodiscard]] double at(double t_s) const noexcept;
  [[nodiscard]] double max_mps() const noexcept;
  [[nodiscard]] const std::vector<double>& times_s() const noexcept { return t_; }
  [[nodiscard]] const std::vector<double>& speeds_mps() const noexcept { return v_; }

 private:
  std::vector<double> t_{0.0};
  std::vector<double> v_{0.0};
};

enum class LaneSelection { kLeft, kRight, kBoth };

struct LaneDropout {
  LaneSelection lines = LaneSelection::kBoth;
  double start_s = 0.0;
  double end_s = 0.0;
  int quality = 0;  // what the camera reports meanwhile (0: line not seen)
};

struct DriverTorqueEvent {
  double start_s = 0.0;
  double end_s = 0.0;
  double torque_nm = 0.0;  // + turns the wheel left (CCW)
  double ramp_s = 0.05;    // linear rise and fall inside [start, end]
};

struct EpsFaultEvent {
  double start_s = 0.0;
  double end_s = 0.0;  // +inf: latched until the end of the run
};

struct LkaSwitchEvent {
  double at_s = 0.0;
  bool on = false;
};

struct ScenarioEvents {
  std::vector<LaneDropout> dropouts;
  std::vector<DriverTorqueEvent> driver_torque;
  std::vector<EpsFaultEvent> eps_faults;
  std::vector<LkaSwitchEvent> lka_switch;  // sorted by time
  bool lka_initially_on = true;

  // Quality override for one line at t (-1: none). The lowest of the overlapping dropouts wins.
  [[nodiscard]] int lane_quality_override(double t_s, LaneSide side) const noexcept;
  [[nodiscard]] double driver_torque_nm(double t_s) const noexcept;
  [[nodiscard]] bool eps_faulted(double t_s) const noexcept;
  [[nodiscard]] bool lka_on(double t_s) const noexcept;
};

struct InitialState {
  double s_m = 0.0;                // arc length of the start point on the road
  double lateral_offset_m = 0.0;   // + left of the centre line
  double heading_error_rad = 0.0;  // vehicle heading minus road heading (config key in degrees)
};

// Where "steady state" is measured: an arc-length window of the road.
struct SteadyStateWindow {
  double from_s_m = 0.0;
  double to_s_m = 0.0;
};

// Limits a stress case runs with instead of the [controller] defaults (the sim applies them).
struct RelaxedLimits {
  double max_lateral_accel_mps2 = 0.0;
  double max_lateral_jerk_mps3 = 0.0;
};

struct Scenario {
  std::string name;
  std::string description;
  std::string path;
  double duration_s = 0.0;
  std::uint64_t seed = 1;
  std::vector<SegmentSpec> segments;
  Pose2 road_start{};
  double lane_width_m = 3.6;
  std::optional<Iso3888Course> iso3888;  // the course, when the road is the double lane change
  SpeedProfile speed;
  InitialState initial;
  ScenarioEvents events;
  std::optional<SteadyStateWindow> steady_state;
  double settle_band_m = 0.05;
  bool stress = false;
  std::optional<RelaxedLimits> relaxed_limits;
  std::map<std::string, double> targets;  // metric name -> bound (see docs/plant.md for the names)

  [[nodiscard]] Road road() const { return Road(road_start, segments, lane_width_m); }
};

// Metric names a [targets] table may bound (the suite reports each as met or missed).
[[nodiscard]] const std::vector<std::string>& known_target_metrics();

// Parses and validates; throws config::ConfigError naming the file, the key and the bad value.
[[nodiscard]] Scenario load_scenario_file(const std::string& path);

// Directory of the shipped scenarios: $LATCTL_SCENARIO_DIR, else the source tree's tools/scenarios.
[[nodiscard]] std::string scenario_dir();
// True when the argument is a path (it holds a '/' or ends in .toml); else it is a shipped scenario's NAME, which a
// file or folder of that name in the working directory does not shadow.
[[nodiscard]] bool is_scenario_path(const std::string& name_or_path);
// NAME (a file NAME.toml in scenario_dir()) or a path to a .toml file. Throws ConfigError naming what was tried.
[[nodiscard]] std::string resolve_scenario(const std::string& name_or_path);
// Names of the shipped scenarios, sorted.
[[nodiscard]] std::vector<std::string> list_scenarios();

}  // namespace latctl::plant
