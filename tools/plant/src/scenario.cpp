// Scenario files: top-level tables, speed profile, initial state, events, metrics, limits, targets; and where the
// shipped scenarios live.
#include "latctl/plant/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>

#include "latctl/config/toml_section.hpp"
#include "latctl/core/types.hpp"
#include "scenario_parse.hpp"

#ifndef LATCTL_SCENARIO_DIR
#error "LATCTL_SCENARIO_DIR must name the source tree's tools/scenarios"
#endif

namespace latctl::plant {
namespace detail {

config::TomlSection section(const std::string& file, const toml::table& root, const char* name) {
  const toml::node* node = root.get(name);
  if (node && !node->is_table()) throw config::ConfigError(file + ": " + name + ": expected a table [" + name + "]");
  return config::TomlSection(file, name, node ? node->as_table() : nullptr);
}

}  // namespace detail

namespace {

using config::ConfigError;
using config::TomlSection;
using detail::section;

// The size of an array-valued key (so the strict getter can check every element); 1 when absent or not an array,
// which makes the getter report the problem.
std::size_t array_size(const toml::table& root, const char* table, const char* key) {
  const toml::node* t = root.get(table);
  const toml::node* n = t && t->is_table() ? t->as_table()->get(key) : nullptr;
  return n && n->is_array() ? std::max<std::size_t>(n->as_array()->size(), 1) : 1;
}

void parse_speed(const std::string& file, const toml::table& root, Scenario* sc) {
  const TomlSection s = section(file, root, "speed");
  if (!s.present()) throw ConfigError(file + ": speed: missing required table [speed]");
  std::vector<double> t;
  std::vector<double> v;
  if (s.has("constant_mps")) {
    if (s.has("times_s") || s.has("speeds_mps")) {
      s.fail_value("constant_mps", "give either constant_mps or times_s/speeds_mps, not both");
    }
    t = {0.0};
    v = {s.number("constant_mps")};
  } else {
    t = s.number_array("times_s", array_size(root, "speed", "times_s"));
    v = s.number_array("speeds_mps", array_size(root, "speed", "speeds_mps"));
    if (t.size() != v.size()) {
      s.fail_value("speeds_mps", "needs one speed per time (" + std::to_string(t.size()) + " times)");
    }
  }
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < 0.0 || (i > 0 && !(t[i] > t[i - 1]))) s.fail_value("times_s", "must be >= 0 and strictly increasing");
    if (v[i] < 0.0 || v[i] > 70.0) {
      s.fail_value(s.has("constant_mps") ? "constant_mps" : "speeds_mps", "speeds must be in [0, 70] m/s");
    }
  }
  s.finish();
  sc->speed = SpeedProfile(std::move(t), std::move(v));
}

void parse_initial(const std::string& file, const toml::table& root, Scenario* sc, double road_length_m) {
  const TomlSection s = section(file, root, "initial");
  InitialState& in = sc->initial;
  in.s_m = s.non_negative_or("s_m", 0.0);
  if (in.s_m >= road_length_m)
    s.fail_value("s_m", "must lie on the road (length " + std::to_string(road_length_m) + " m)");
  in.lateral_offset_m = s.number_or("lateral_offset_m", 0.0);
  if (std::abs(in.lateral_offset_m) > sc->lane_width_m)
    s.fail_value("lateral_offset_m", "must be within one lane width");
  const double heading_deg = s.number_or("heading_error_deg", 0.0);
  if (std::abs(heading_deg) > 30.0) s.fail_value("heading_error_deg", "must be within +/- 30 deg");
  in.heading_error_rad = heading_deg * core::kRadPerDeg;
  s.finish();
}

// An event window [start, start + duration) that must start inside the run.
void window(const TomlSection& s, double run_s, bool duration_required, double* start, double* end) {
  if (!s.has("start_s")) s.fail_missing("start_s");
  *start = s.non_negative_or("start_s", 0.0);
  if (*start >= run_s)
    s.fail_value("start_s", "must be before the end of the run (duration_s = " + std::to_string(run_s) + ")");
  if (duration_required || s.has("duration_s")) {
    *end = *start + s.positive("duration_s");
  } else {
    *end = std::numeric_limits<double>::infinity();
  }
}

void parse_events(const std::string& file, const toml::table& root, Scenario* sc) {
  const toml::node* node = root.get("event");
  if (!node) return;
  const toml::array* arr = node->as_array();
  if (!arr) throw ConfigError(file + ": event: expected [[event]] tables");
  ScenarioEvents& ev = sc->events;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const std::string name = "event[" + std::to_string(i) + "]";
    const toml::node* elem = arr->get(i);
    const toml::table* t = elem ? elem->as_table() : nullptr;
    if (!t) throw ConfigError(file + ": " + name + ": expected a table");
    const TomlSection s(file, name, t);
    const std::string type = s.choice("type", {"lane_dropout", "driver_torque", "eps_fault", "lka_switch"});
    if (type == "lane_dropout") {
      LaneDropout d;
      const std::string lines = s.choice("lines", {"left", "right", "both"});
      d.lines = lines == "left"    ? LaneSelection::kLeft
                : lines == "right" ? LaneSelection::kRight
                                   : LaneSelection::kBoth;
      window(s, sc->duration_s, true, &d.start_s, &d.end_s);
      const std::int64_t q = s.integer_or("quality", 0);
      if (q < 0 || q > 3) s.fail_value("quality", "must be 0..3");
      d.quality = static_cast<int>(q);
      ev.dropouts.push_back(d);
    } else if (type == "driver_torque") {
      DriverTorqueEvent d;
      window(s, sc->duration_s, true, &d.start_s, &d.end_s);
      d.torque_nm = s.number("torque_nm");
      if (std::abs(d.torque_nm) > 20.0) s.fail_value("torque_nm", "must be within +/- 20 N*m");
      d.ramp_s = s.non_negative_or("ramp_s", d.ramp_s);
      if (2.0 * d.ramp_s > d.end_s - d.start_s) s.fail_value("ramp_s", "rise and fall must fit in duration_s");
      ev.driver_torque.push_back(d);
    } else if (type == "eps_fault") {
      EpsFaultEvent f;
      window(s, sc->duration_s, false, &f.start_s, &f.end_s);
      ev.eps_faults.push_back(f);
    } else {
      LkaSwitchEvent l;
      if (!s.has("at_s")) s.fail_missing("at_s");
      l.at_s = s.non_negative_or("at_s", 0.0);
      const std::string state = s.choice("state", {"on", "off"});
      l.on = state == "on";
      ev.lka_switch.push_back(l);
    }
    s.finish();
  }
  std::stable_sort(ev.lka_switch.begin(), ev.lka_switch.end(),
                   [](const LkaSwitchEvent& a, const LkaSwitchEvent& b) { return a.at_s < b.at_s; });
}

void parse_metrics(const std::string& file, const toml::table& root, Scenario* sc, double road_length_m) {
  const TomlSection s = section(file, root, "metrics");
  if (s.has("steady_state_from_m") || s.has("steady_state_to_m")) {
    SteadyStateWindow w;
    w.from_s_m = s.non_negative_or("steady_state_from_m", 0.0);
    w.to_s_m = s.positive("steady_state_to_m");
    if (!(w.to_s_m > w.from_s_m)) s.fail_value("steady_state_to_m", "must be greater than steady_state_from_m");
    if (w.to_s_m > road_length_m) {
      s.fail_value("steady_state_to_m", "beyond the end of the road (" + std::to_string(road_length_m) + " m)");
    }
    sc->steady_state = w;
  }
  sc->settle_band_m = s.positive_or("settle_band_m", sc->settle_band_m);
  s.finish();
}

void parse_limits(const std::string& file, const toml::table& root, Scenario* sc) {
  const TomlSection s = section(file, root, "limits");
  if (!s.present()) {
    if (sc->stress) throw ConfigError(file + ": limits: a stress scenario must state its relaxed limits in [limits]");
    return;
  }
  if (!sc->stress) {
    throw ConfigError(file + ": limits: only a stress scenario (scenario.stress = true) may relax the limits");
  }
  RelaxedLimits l;
  l.max_lateral_accel_mps2 = s.positive("max_lateral_accel_mps2");
  l.max_lateral_jerk_mps3 = s.positive("max_lateral_jerk_mps3");
  s.finish();
  sc->relaxed_limits = l;
}

void parse_targets(const std::string& file, const toml::table& root, Scenario* sc) {
  const TomlSection s = section(file, root, "targets");
  if (!s.present()) return;
  const auto& known = known_target_metrics();
  for (const auto& [key, value] : *root.get("targets")->as_table()) {
    const std::string k(key.str());
    if (std::find(known.begin(), known.end(), k) == known.end()) {
      std::string list;
      for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
      (void)value;
      s.fail_value(k, "unknown target metric (known: " + list + ")");
    }
    const double v = s.number(k);
    if (v < 0.0) s.fail_value(k, "a bound must be >= 0");
    sc->targets[k] = v;
  }
  s.finish();
}

// Distance covered by the speed profile in [0, t] (exact for the piecewise-linear profile, by trapezoids).
double distance_m(const SpeedProfile& sp, double t_end) {
  std::vector<double> knots{0.0, t_end};
  for (double t : sp.times_s()) {
    if (t > 0.0 && t < t_end) knots.push_back(t);
  }
  std::sort(knots.begin(), knots.end());
  double d = 0.0;
  for (std::size_t i = 1; i < knots.size(); ++i)
    d += 0.5 * (sp.at(knots[i - 1]) + sp.at(knots[i])) * (knots[i] - knots[i - 1]);
  return d;
}

}  // namespace

const std::vector<std::string>& known_target_metrics() {
  static const std::vector<std::string> names{
      "max_abs_lateral_error_m", "rms_lateral_error_m",   "steady_state_lateral_error_m",
      "settle_time_s",           "overshoot_m",           "max_abs_heading_error_rad",
      "max_lateral_accel_mps2",  "max_lateral_jerk_mps3", "max_swa_rate_deg_s",
      "limit_violations"};
  return names;
}

// Room the camera needs past the last position of the run (its default view range).
constexpr double kRoadBeyondRun_m = 60.0;

Scenario load_scenario_file(const std::string& path) {
  const toml::table root = config::parse_toml_file(path);
  config::check_top_level(path, root,
                          {"scenario", "road", "segment", "speed", "initial", "event", "metrics", "limits", "targets"});
  Scenario sc;
  sc.path = path;
  {
    const TomlSection s = section(path, root, "scenario");
    if (!s.present()) throw ConfigError(path + ": scenario: missing required table [scenario]");
    sc.name = s.string("name");
    const std::string stem = std::filesystem::path(path).stem().string();
    if (sc.name != stem) s.fail_value("name", "must equal the file name \"" + stem + "\"");
    sc.description = s.string_or("description", "");
    sc.duration_s = s.positive("duration_s");
    if (sc.duration_s > 3600.0) s.fail_value("duration_s", "must be <= 3600 s");
    const std::int64_t seed = s.integer_or("seed", 1);
    if (seed < 0) s.fail_value("seed", "must be >= 0");
    sc.seed = static_cast<std::uint64_t>(seed);
    sc.stress = s.boolean_or("stress", false);
    sc.events.lka_initially_on = s.boolean_or("lka_initially_on", true);
    s.finish();
  }
  detail::parse_road(path, root, &sc);
  const double road_length = sc.road().length_m();
  parse_speed(path, root, &sc);
  parse_initial(path, root, &sc, road_length);
  parse_events(path, root, &sc);
  parse_metrics(path, root, &sc, road_length);
  parse_limits(path, root, &sc);
  parse_targets(path, root, &sc);

  const double needed = sc.initial.s_m + distance_m(sc.speed, sc.duration_s) + kRoadBeyondRun_m;
  if (needed > road_length) {
    throw ConfigError(path + ": road: length " + std::to_string(road_length) +
                      " m is too short: the run covers up to s = " + std::to_string(needed - kRoadBeyondRun_m) +
                      " m and the camera needs " + std::to_string(kRoadBeyondRun_m) + " m beyond it");
  }
  return sc;
}

std::string scenario_dir() {
  if (const char* env = std::getenv("LATCTL_SCENARIO_DIR"); env && *env) return env;
  return LATCTL_SCENARIO_DIR;
}

bool is_scenario_path(const std::string& name_or_path) {
  return name_or_path.find('/') != std::string::npos || std::filesystem::path(name_or_path).extension() == ".toml";
}

std::string resolve_scenario(const std::string& name_or_path) {
  namespace fs = std::filesystem;
  if (is_scenario_path(name_or_path)) {
    if (!fs::is_regular_file(name_or_path)) throw ConfigError(name_or_path + ": cannot open scenario file");
    return name_or_path;
  }
  const fs::path p = fs::path(scenario_dir()) / (name_or_path + ".toml");
  if (!fs::is_regular_file(p)) {
    std::string known;
    for (const auto& n : list_scenarios()) known += (known.empty() ? "" : ", ") + n;
    throw ConfigError("scenario \"" + name_or_path + "\": no file " + p.string() + " (known: " + known + ")");
  }
  return p.string();
}

std::vector<std::string> list_scenarios() {
  namespace fs = std::filesystem;
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(scenario_dir(), ec)) {
    if (e.is_regular_file() && e.path().extension() == ".toml") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace latctl::plant
