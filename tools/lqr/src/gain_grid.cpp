// The speed grid of [lqr] and its exact gains, one full-precision DARE solve per grid speed.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "latctl/config/gain_identity.hpp"
#include "latctl/lqr/lqr.hpp"

namespace latctl::lqr {

namespace {

std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// A step that divides the range up to rounding (39 / 0.25 = 156 exactly, 39 / 0.1 = 389.99999999999994)
// must not lose the last point to floating point.
constexpr double kStepSlack = 1e-9;

}  // namespace

std::vector<double> grid_speeds(const config::LqrSettings& s) {
  if (!(std::isfinite(s.speed_min_mps) && std::isfinite(s.speed_max_mps) && std::isfinite(s.speed_step_mps) &&
        s.speed_min_mps > 0.0 && s.speed_min_mps < s.speed_max_mps && s.speed_step_mps > 0.0)) {
    throw LqrError("speed grid: need 0 < speed_min_mps < speed_max_mps and speed_step_mps > 0");
  }
  const double intervals = (s.speed_max_mps - s.speed_min_mps) / s.speed_step_mps;
  const double whole = std::floor(intervals + kStepSlack);
  const double entries = config::lqr_grid_entry_count(s);  // the count the [lqr] parser checks
  if (entries > static_cast<double>(core::kGainTableCapacity)) {
    throw LqrError("speed grid: " + fmt(entries) + " entries exceed the table capacity " +
                   std::to_string(core::kGainTableCapacity));
  }
  const auto n = static_cast<std::size_t>(whole);
  std::vector<double> v;
  v.reserve(n + 2);
  // min + i*step, not repeated addition, so the grid speeds are exact multiples (no drift over 1000 steps).
  for (std::size_t i = 0; i <= n; ++i) v.push_back(s.speed_min_mps + static_cast<double>(i) * s.speed_step_mps);
  // The range always ends at speed_max_mps: snap a rounding-level overshoot, append max if the step does not
  // divide the range (the last interval is then shorter).
  if (std::fabs(v.back() - s.speed_max_mps) <= kStepSlack * s.speed_step_mps) {
    v.back() = s.speed_max_mps;
  } else {
    v.push_back(s.speed_max_mps);
  }
  return v;
}

DareSolution solve_at_speed(const core::VehicleParams& v, const config::LqrSettings& s, double speed_mps) {
  try {
    if (!(std::isfinite(speed_mps) && speed_mps > 0.0)) throw LqrError("speed must be finite and > 0");
    const core::ErrorModel m = core::error_model(v, speed_mps);
    const double r = s.r_at(speed_mps);
    if (!(std::isfinite(r) && r > 0.0)) throw LqrError("R(v) = " + fmt(r) + " must be finite and > 0");
    return solve_dare(discretize(m, s.period_s, s.discretization), s.q, r);
  } catch (const LqrError& e) {
    // The keys most likely responsible, by the step that failed: the model (vehicle parameters), R(v) (the R
    // schedule), or the solve itself, whose conditioning is set by how far apart the weights are.
    const std::string what = e.what();
    std::string hint;
    if (what.rfind("R(v)", 0) == 0) {
      hint = "lqr.r, lqr.r_speed_exponent and lqr.r_reference_speed_mps set R(v)";
    } else if (what.rfind("discretize", 0) == 0 || what.find("Ad or Bd") != std::string::npos ||
               what.rfind("speed", 0) == 0) {
      hint = "the [vehicle] parameters give no finite model at this speed";
    } else {
      double q_max = 0.0;
      double q_min = s.q[0];
      for (double q : s.q) {
        q_max = std::fmax(q_max, q);
        q_min = std::fmin(q_min, q);
      }
      char ratios[96];
      (void)std::snprintf(ratios, sizeof ratios, "max(q)/R(v) = %.3g, max(q)/min(q) = %.3g", q_max / s.r_at(speed_mps),
                          q_max / q_min);
      hint = std::string("most likely lqr.q and lqr.r: ") + ratios +
             " (weights that far apart leave the Riccati equation ill-conditioned)";
    }
    throw LqrError("LQR at speed " + fmt(speed_mps) + " m/s (" + config::to_string(s.discretization) + "): " + what +
                   "; " + hint);
  }
}

GainGrid generate_gain_grid(const core::VehicleParams& v, const config::LqrSettings& s) {
  const auto t0 = std::chrono::steady_clock::now();
  GainGrid g;
  g.speeds_mps = grid_speeds(s);
  g.gains.reserve(g.speeds_mps.size());
  for (double speed : g.speeds_mps) {
    const DareSolution sol = solve_at_speed(v, s, speed);
    g.gains.push_back({sol.k(0), sol.k(1), sol.k(2), sol.k(3)});
    if (sol.iterations > g.worst_iterations) g.worst_iterations = sol.iterations;
  }
  g.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  g.identity = core::GainTableIdentity{config::gain_input_hash(v, s), s.period_s};
  return g;
}

void fill_table(const GainGrid& grid, core::GainTable& table) {
  const auto status = table.assign(grid.speeds_mps, grid.gains);
  if (status != core::GainTable::Status::kOk) {
    throw LqrError(std::string("gain table rejected the grid: ") + core::to_string(status));
  }
  table.set_identity(grid.identity);
}

}  // namespace latctl::lqr
