// [vehicle] and [lqr]: units in every key, SI after loading (degrees converted once, by the declared factor).
#include "latctl/config/vehicle_file.hpp"

#include <cmath>
#include <cstdio>

#include "latctl/config/controller_section.hpp"
#include "latctl/config/param_reader.hpp"

#include "latctl/core/gain_table.hpp"
#include "latctl/core/types.hpp"

namespace latctl::config {

const char* to_string(Discretization d) noexcept { return d == Discretization::zoh ? "zoh" : "tustin"; }

double lqr_grid_entry_count(const LqrSettings& s) noexcept {
  // A step that divides the range up to rounding (39 / 0.1 = 389.99999999999994) must not lose the last point.
  constexpr double kStepSlack = 1e-9;
  const double whole = std::floor((s.speed_max_mps - s.speed_min_mps) / s.speed_step_mps + kStepSlack);
  const double last = s.speed_min_mps + whole * s.speed_step_mps;
  return whole + 1.0 + (std::fabs(last - s.speed_max_mps) <= kStepSlack * s.speed_step_mps ? 0.0 : 1.0);
}

core::VehicleParams parse_vehicle_section(const TomlSection& s, std::string* name_out) {
  core::VehicleParams p;
  const std::string name = s.string("name");
  if (name.empty()) s.fail_value("name", "must not be empty");
  if (name_out) *name_out = name;
  // The numbers by their declarations (latctl/params/vehicle.def): required, finite, > 0, degrees converted once.
  read_params<core::VehicleParams>(s, params::kVehicle, core::kVehicleParamAccess, p);
  return p;
}

LqrSettings parse_lqr_section(const TomlSection& s) {
  LqrSettings l;
  l.period_s = s.positive("period_s");
  l.q = s.positive_array<4>("q");
  l.r = s.positive("r");
  l.speed_min_mps = s.positive("speed_min_mps");
  l.speed_max_mps = s.positive("speed_max_mps");
  if (!(l.speed_min_mps < l.speed_max_mps)) {
    s.fail_value("speed_max_mps", "must be greater than speed_min_mps = " + std::to_string(l.speed_min_mps));
  }
  l.speed_step_mps = s.positive("speed_step_mps");
  if (l.speed_step_mps > l.speed_max_mps - l.speed_min_mps) {
    s.fail_value("speed_step_mps", "must not exceed speed_max_mps - speed_min_mps");
  }
  const double entries = lqr_grid_entry_count(l);
  if (entries > static_cast<double>(core::kGainTableCapacity)) {
    char buf[48];
    (void)std::snprintf(buf, sizeof buf, "%.17g", entries);
    s.fail_value("speed_step_mps", std::string("gives ") + buf + " grid entries, more than the table capacity " +
                                       std::to_string(core::kGainTableCapacity));
  }
  if (s.has("r_speed_exponent")) {
    l.r_speed_exponent = s.non_negative_or("r_speed_exponent", 0.0);
    // Required while scheduled; otherwise validated when given (and unused while the exponent is 0).
    if (l.r_scheduled() || s.has("r_reference_speed_mps")) {
      l.r_reference_speed_mps = s.positive("r_reference_speed_mps");
    }
    // An exponent that overflows R at the top of the grid would reach the solver as inf.
    if (!std::isfinite(l.r_at(l.speed_max_mps))) {
      s.fail_value("r_speed_exponent", "makes R(speed_max_mps) overflow");
    }
  } else if (s.has("r_reference_speed_mps")) {
    s.fail_value("r_reference_speed_mps", "has no effect without r_speed_exponent");
  }
  const std::string d = s.choice("discretization", {"zoh", "tustin"});
  l.discretization = d == "zoh" ? Discretization::zoh : Discretization::tustin;
  s.finish();
  return l;
}

VehicleFile load_vehicle_file(const std::string& path) {
  VehicleFile f;
  f.path = path;
  f.root = parse_toml_file(path);
  check_top_level(path, f.root, {"vehicle", "lqr", "controller", "plant"});
  auto section = [&](const char* name) {
    const toml::node* node = f.root.get(name);
    if (node && !node->is_table()) throw ConfigError(path + ": " + name + ": expected a table [" + name + "]");
    return TomlSection(path, name, node ? node->as_table() : nullptr);
  };
  f.vehicle = parse_vehicle_section(section("vehicle"), &f.name);
  f.lqr = parse_lqr_section(section("lqr"));
  f.controller = parse_controller_section(section("controller"));
  return f;
}

}  // namespace latctl::config
