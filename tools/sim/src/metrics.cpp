// Run metrics and the independent limit audit (docs/sim.md defines every number).
#include "latctl/sim/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace latctl::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kSlack = 1e-9;

// Steering-wheel angle per unit path curvature at speed v: ratio (L + Kv v^2), Kv the understeer gradient
// lr m / (Cf L) - lf m / (Cr L) with per-axle stiffness.
double swa_per_curvature_rad(const core::VehicleParams& p, double v) {
  const double l = p.lf_m + p.lr_m;
  const double kv = p.lr_m * p.mass_kg / (p.cf_axle_n_per_rad * l) - p.lf_m * p.mass_kg / (p.cr_axle_n_per_rad * l);
  return std::max(0.0, p.steering_ratio * (l + kv * v * v));
}

}  // namespace

double LimitModel::angle_deg(double v) const noexcept {
  const double actuator = vehicle.max_swa_rad * 180.0 / kPi;
  if (!(v >= 0.1)) return actuator;
  return std::min(actuator, swa_per_curvature_rad(vehicle, v) * max_lateral_accel_mps2 / (v * v) * 180.0 / kPi);
}

double LimitModel::rate_deg_s(double v) const noexcept {
  const double actuator = vehicle.max_swa_rate_rad_s * 180.0 / kPi;
  if (!(v >= 0.1)) return actuator;
  const double steady = swa_per_curvature_rad(vehicle, v) * max_lateral_jerk_mps3 / (v * v);
  // The front axle's force answers the wheel at once: d(a_y)/d(delta) = Cf / m before any yaw or sideslip builds.
  const double direct = vehicle.steering_ratio * vehicle.mass_kg * max_lateral_jerk_mps3 / vehicle.cf_axle_n_per_rad;
  return std::min({actuator, steady * 180.0 / kPi, direct * 180.0 / kPi});
}

Summary summarize(const std::vector<TraceRow>& rows, const MetricsSpec& spec, const LimitModel& limits) {
  Summary s;
  s.samples = rows.size();
  if (rows.empty()) return s;
  s.duration_s = rows.back().t_s - rows.front().t_s;

  double sum_sq = 0.0;
  double ss_max = 0.0;
  double ss_sum = 0.0;
  std::size_t ss_n = 0;
  std::size_t active = 0;
  std::ptrdiff_t last_out = -1;
  const double sign0 = spec.initial_offset_m >= 0.0 ? 1.0 : -1.0;
  double beyond_zero = 0.0;

  for (std::size_t k = 0; k < rows.size(); ++k) {
    const TraceRow& r = rows[k];
    const double e = r.e_lat_true_m;
    s.max_abs_lateral_error_m = std::max(s.max_abs_lateral_error_m, std::fabs(e));
    sum_sq += e * e;
    if (std::fabs(e) > spec.settle_band_m) last_out = static_cast<std::ptrdiff_t>(k);
    beyond_zero = std::max(beyond_zero, -sign0 * e);
    if (spec.has_steady_window && r.s_m >= spec.steady_from_s_m && r.s_m <= spec.steady_to_s_m) {
      ss_max = std::max(ss_max, std::fabs(e));
      ss_sum += e;
      ++ss_n;
    }
    s.max_abs_heading_error_rad = std::max(s.max_abs_heading_error_rad, std::fabs(r.e_heading_true_rad));
    s.max_lateral_accel_mps2 = std::max(s.max_lateral_accel_mps2, std::fabs(r.a_y_mps2));
    s.max_lateral_jerk_mps3 = std::max(s.max_lateral_jerk_mps3, std::fabs(r.jerk_y_mps3));
    s.max_swa_rate_deg_s = std::max(s.max_swa_rate_deg_s, std::fabs(r.swa_rate_deg_s));
    if (r.mode == core::Mode::kActive) ++active;
    if (k == 0 || r.mode != rows[k - 1].mode) s.mode_transitions.push_back({r.t_s, r.mode});

    // The audit: every frame within the angle bound; while the EPS follows in consecutive cycles, every change
    // within the rate bound; on engage, the first command within one rate step of the measured angle.
    if (std::fabs(r.swa_cmd_deg) > limits.angle_deg(r.speed_bus_mps) + 0.5 * kCommandResolution_deg + kSlack) {
      ++s.angle_violations;
    }
    if (k > 0 && r.steer_request) {
      const TraceRow& p = rows[k - 1];
      const double step_bound = limits.rate_deg_s(r.speed_bus_mps) * (r.t_s - p.t_s);
      if (p.steer_request) {
        const double step = std::fabs(r.swa_cmd_deg - p.swa_cmd_deg);
        s.max_command_step_deg = std::max(s.max_command_step_deg, step);
        if (step > step_bound + kCommandResolution_deg + kSlack) {
          ++s.rate_violations;
          ++s.command_jumps;
        }
      } else if (std::fabs(r.swa_cmd_deg - r.swa_meas_bus_deg) > step_bound + kCommandResolution_deg + kSlack) {
        ++s.command_jumps;
      }
    }
  }
  s.limit_violations = s.angle_violations + s.rate_violations;
  s.rms_lateral_error_m = std::sqrt(sum_sq / static_cast<double>(rows.size()));
  s.final_abs_lateral_error_m = std::fabs(rows.back().e_lat_true_m);
  s.active_fraction = static_cast<double>(active) / static_cast<double>(rows.size());
  if (ss_n > 0) {
    s.steady_state_lateral_error_m = ss_max;
    s.steady_state_mean_lateral_error_m = ss_sum / static_cast<double>(ss_n);
  }
  if (last_out < 0) {
    s.settle_time_s = rows.front().t_s;
  } else if (static_cast<std::size_t>(last_out) + 1 < rows.size()) {
    s.settle_time_s = rows[static_cast<std::size_t>(last_out) + 1].t_s;
  }
  if (std::fabs(spec.initial_offset_m) > spec.settle_band_m) s.overshoot_m = beyond_zero;
  return s;
}

std::vector<core::Mode> mode_sequence(const Summary& s) {
  std::vector<core::Mode> seq;
  for (const ModeChange& m : s.mode_transitions) {
    if (seq.empty() || seq.back() != m.mode) seq.push_back(m.mode);
  }
  return seq;
}

}  // namespace latctl::sim
