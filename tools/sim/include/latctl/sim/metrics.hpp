// The numbers a closed-loop run is judged by (definitions in docs/sim.md), computed from its trace alone, and the
// limit check that audits the command stream against the speed-dependent ISO 11270 limits independently of the
// firmware's limiter (its own formula, the speed the vehicle put on the bus, the command the EPS decoded).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "latctl/core/outputs.hpp"
#include "latctl/core/vehicle.hpp"
#include "latctl/params/controller.hpp"
#include "latctl/sim/trace.hpp"

namespace latctl::sim {

// The limits the controller is required to respect, as a function of speed: the steering-wheel angle and rate
// that produce max_lateral_accel / max_lateral_jerk through the steady-state single-track model, and the front
// axle's direct-jerk bound, capped by the actuator. Written out here again on purpose: the audit must not share code
// with the thing it audits; the golden table (docs/controller.md) keeps the two equal.
struct LimitModel {
  core::VehicleParams vehicle{};
  // The declared defaults ([controller], latctl/params/controller.def); a run sets the ones its controller uses.
  double max_lateral_accel_mps2 = params::default_of<double>(params::kController, "max_lateral_accel_mps2");
  double max_lateral_jerk_mps3 = params::default_of<double>(params::kController, "max_lateral_jerk_mps3");

  [[nodiscard]] double angle_deg(double speed_mps) const noexcept;
  [[nodiscard]] double rate_deg_s(double speed_mps) const noexcept;
};

// STEERING_COMMAND carries 0.1 deg: a command the limiter kept exactly on its bound can read up to half a step
// beyond it, and a difference of two rounded commands up to one step more than the unrounded difference.
inline constexpr double kCommandResolution_deg = 0.1;

// What the evaluation needs to know about the scenario.
struct MetricsSpec {
  double period_s = 0.01;
  double settle_band_m = 0.05;
  double initial_offset_m = 0.0;  // the scenario's start offset (overshoot is defined when it leaves the band)
  bool has_steady_window = false;
  double steady_from_s_m = 0.0;  // arc-length window on the road
  double steady_to_s_m = 0.0;
};

struct ModeChange {
  double t_s = 0.0;
  core::Mode mode = core::Mode::kOff;
};

struct Summary {
  std::size_t samples = 0;
  double duration_s = 0.0;
  double max_abs_lateral_error_m = 0.0;
  double rms_lateral_error_m = 0.0;
  std::optional<double> steady_state_lateral_error_m;       // max |e| over the steady-state window
  std::optional<double> steady_state_mean_lateral_error_m;  // mean e over the same window (signed bias)
  std::optional<double> settle_time_s;                      // empty: still outside the band at the end
  std::optional<double> overshoot_m;                        // empty: the run does not start outside the band
  double final_abs_lateral_error_m = 0.0;
  double max_abs_heading_error_rad = 0.0;
  double max_lateral_accel_mps2 = 0.0;
  double max_lateral_jerk_mps3 = 0.0;
  double max_swa_rate_deg_s = 0.0;
  std::uint64_t limit_violations = 0;  // angle_violations + rate_violations
  std::uint64_t angle_violations = 0;
  std::uint64_t rate_violations = 0;
  std::uint64_t command_jumps = 0;           // engage not from the measured angle, or a rate violation while steering
  double max_command_step_deg = 0.0;         // largest |cmd_k - cmd_k-1| while the request bit was set in both
  double active_fraction = 0.0;              // share of cycles in ACTIVE
  std::vector<ModeChange> mode_transitions;  // the first row's mode, then every change
};

[[nodiscard]] Summary summarize(const std::vector<TraceRow>& rows, const MetricsSpec& spec, const LimitModel& limits);

// The sequence of modes visited (consecutive duplicates removed), e.g. OFF, STANDBY, ACTIVE.
[[nodiscard]] std::vector<core::Mode> mode_sequence(const Summary& s);

}  // namespace latctl::sim
