// [vehicle] and [lqr]: units in every key, SI after loading (degrees converted once, by the declared factor).
#include "latctl/config/vehicle_file.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "latctl/config/controller_section.hpp"
#include "latctl/config/param_reader.hpp"

#include "latctl/core/gain_table.hpp"
#include "latctl/core/types.hpp"

namespace latctl::config {

namespace {

// The shortest of %.15g / %.17g that reads back as v (1e-06, not 9.9999999999999995e-07).
std::string exact(double v) {
  char buf[32];
  (void)std::snprintf(buf, sizeof buf, "%.15g", v);
  if (std::strtod(buf, nullptr) != v) (void)std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// A computed value, to 6 digits.
std::string approx(double v) {
  char buf[32];
  (void)std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

enum class Low : bool { kOpen, kClosed };

// A number in (lo, hi] or [lo, hi].
double in_range(const TomlSection& s, const char* key, double lo, double hi, Low low = Low::kClosed) {
  const double v = s.number(key);
  if (low == Low::kOpen ? !(v > lo) : !(v >= lo)) {
    s.fail_value(key, std::string(low == Low::kOpen ? "must be > " : "must be >= ") + exact(lo));
  }
  if (!(v <= hi)) s.fail_value(key, "must be <= " + exact(hi));
  return v;
}

}  // namespace

const char* to_string(Discretization d) noexcept { return d == Discretization::kZoh ? "zoh" : "tustin"; }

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
  // The name is printed in start-up reports and written into generated headers: no control characters.
  for (const char c : name) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7F) {
      char code[8];
      (void)std::snprintf(code, sizeof code, "0x%02X", u);
      s.fail_value("name", std::string("must not contain control characters (found ") + code + ")");
    }
  }
  if (name_out) *name_out = name;
  // The numbers by their declarations (latctl/params/vehicle.def): required, finite, > 0, degrees converted once.
  read_params<core::VehicleParams>(s, params::kVehicle, core::kVehicleParamAccess, p);
  return p;
}

LqrSettings parse_lqr_section(const TomlSection& s) {
  LqrSettings l;
  l.period_s = in_range(s, "period_s", kLqrMinPeriod_s, kLqrMaxPeriod_s);
  l.q = s.positive_array<4>("q");
  for (std::size_t i = 0; i < l.q.size(); ++i) {
    if (l.q[i] < kLqrMinWeight || l.q[i] > kLqrMaxWeight) {
      s.fail_value("q", "every element must be in [" + exact(kLqrMinWeight) + ", " + exact(kLqrMaxWeight) +
                            "] (element " + std::to_string(i) + ")");
    }
  }
  l.r = in_range(s, "r", kLqrMinWeight, kLqrMaxWeight);
  l.speed_min_mps = s.positive("speed_min_mps");
  l.speed_max_mps = in_range(s, "speed_max_mps", 0.0, kLqrMaxSpeed_mps, Low::kOpen);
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
    l.r_speed_exponent = in_range(s, "r_speed_exponent", 0.0, kLqrMaxSpeedExponent);
    // Required while scheduled; otherwise validated when given (and unused while the exponent is 0).
    if (l.r_scheduled() || s.has("r_reference_speed_mps")) {
      l.r_reference_speed_mps = s.positive("r_reference_speed_mps");
    }
    // R(v) grows with v: its value at the top of the grid must stay a weight the solver can use.
    const double r_top = l.r_at(l.speed_max_mps);
    if (!(r_top <= kLqrMaxWeight)) {
      s.fail_value("r_speed_exponent",
                   "makes R(speed_max_mps) = " + approx(r_top) + ", more than " + exact(kLqrMaxWeight));
    }
  } else if (s.has("r_reference_speed_mps")) {
    s.fail_value("r_reference_speed_mps", "has no effect without r_speed_exponent");
  }
  const std::string d = s.choice("discretization", {"zoh", "tustin"});
  l.discretization = d == "zoh" ? Discretization::kZoh : Discretization::kTustin;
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
