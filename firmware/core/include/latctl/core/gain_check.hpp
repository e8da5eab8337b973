// The start-up check of a gain table against the firmware's own vehicle model: a table whose checksum and identity
// are right can still hold gains that are zero, scaled, negated, or for other speeds. Before the loop starts, every
// front end runs this on the table it will use (app/gain_selection.hpp) and refuses a table that fails, naming the
// speed and the check. Not for the 100 Hz path (a few milliseconds for a 400-entry table), but heap-free and
// exception-free like the rest of the core: fixed-size Eigen only.
//
// For each grid speed of the table, then for the midpoint of each grid interval (what GainTable::lookup gives
// there, the Hermite interpolation included), with K = the table's gain and the error model of this vehicle
// (model.hpp) sampled with a zero-order hold at the loop period (the firmware holds each command for one period):
//   1. K is finite, and each gain is within its bound: no error of 1 cm, 1 cm/s, 1 mrad or 1 mrad/s alone may ask
//      for the whole front-wheel range (max_swa / steering_ratio): |k_i| * e_ref_i <= delta_max.
//   2. k_ed and k_ephi have the sign the model requires. det(I - (Ad - Bd K)), which is positive for every stable
//      closed loop, is linear in k_ed with a slope the model fixes: k_ed must have that slope's sign. The input
//      moves the offset and the heading the same way (steering left moves the car left and turns it left), so
//      k_ephi must have the same sign as k_ed.
//   3. The closed loop Ad - Bd K is stable with a margin: spectral radius <= exp(-T / 30 s), i.e. its slowest mode
//      decays with a time constant of at most kGainCheckMaxTimeConstant_s. Gains of zero (radius exactly 1), a
//      wrong sign or too much gain (radius above 1) fail here even when they pass the bounds.
// Before those, the grid must cover the speeds the controller engages at: its first speed at or below the lowest
// engage speed and its last at or above the highest (outside the grid the lookup holds the end gain, which was
// solved for another speed).
#pragma once

#include <cstdint>

#include "latctl/core/gain_table.hpp"
#include "latctl/core/model.hpp"
#include "latctl/core/types.hpp"
#include "latctl/core/vehicle.hpp"

namespace latctl::core {

// The margin of check 3: the slowest closed-loop mode must decay at least this fast. The lincoln_mkz table's slowest
// mode is 3.9 s (radius 0.99742 at 1 m/s) and at most 0.99 s from 5 m/s up (SciPy over its 391 grid speeds), so
// 30 s refuses only what is not a controller.
inline constexpr double kGainCheckMaxTimeConstant_s = 30.0;
// The error of each state that alone may not ask for the whole front-wheel range (check 1), in SI units.
inline constexpr double kGainCheckErrorRef[4] = {0.01, 0.01, 0.001, 0.001};  // m, m/s, rad, rad/s
// Below this speed the error model is not evaluated (it is singular at standstill): a grid speed below it fails.
inline constexpr double kGainCheckMinSpeed_mps = 0.1;

enum class GainCheck : std::uint8_t {
  kOk,
  kNoTable,      // the table is empty or invalid
  kBadSetup,     // vehicle, period or speed range unusable (non-finite, <= 0, reversed)
  kGridLow,      // the grid starts above the lowest engage speed
  kGridHigh,     // the grid ends below the highest engage speed
  kSpeedTooLow,  // a grid speed below kGainCheckMinSpeed_mps
  kNonFinite,    // a gain, or the discretised model, is not finite
  kOutOfBounds,  // |k_i| above its bound
  kWrongSign,    // k_ed or k_ephi against the model's sign
  kUnstable,     // spectral radius above the margin
};

[[nodiscard]] const char* to_string(GainCheck c) noexcept;

struct GainCheckResult {
  GainCheck status = GainCheck::kOk;
  double speed_mps = 0.0;     // where it failed (a grid speed or an interval midpoint)
  int gain_index = -1;        // 0..3 for non_finite / out_of_bounds / wrong_sign: k_ed, k_ed_dot, k_ephi, k_ephi_dot
  double value = 0.0;         // the offending gain, spectral radius or speed
  double limit = 0.0;         // the bound it broke
  double worst_radius = 0.0;  // the largest spectral radius seen (over every point checked)
  double worst_radius_speed_mps = 0.0;
  std::uint32_t points_checked = 0;
  [[nodiscard]] bool ok() const noexcept { return status == GainCheck::kOk; }
};

// The gain names in table order ("k_ed", ...).
[[nodiscard]] const char* gain_name(int index) noexcept;

// Runs the checks above in order and stops at the first failure. engage_speed_min_mps / speed_max_mps: the
// controller's operating range ([controller]); period_s: the loop period.
[[nodiscard]] GainCheckResult check_gain_table(const GainTable& table, const VehicleParams& vehicle, double period_s,
                                               double engage_speed_min_mps, double speed_max_mps) noexcept;

// The error model at vx sampled with a zero-order hold over period_s: exp([[A, B], [0, 0]] T) by scaling and
// squaring of a Taylor series (fixed-size, no heap). False when the result is not finite.
[[nodiscard]] bool zoh_discretize(const ErrorModel& m, double period_s, Mat4& ad, Vec4& bd) noexcept;

// Spectral radius of Ad - Bd K.
[[nodiscard]] double closed_loop_radius(const Mat4& ad, const Vec4& bd, const Gain& k) noexcept;

}  // namespace latctl::core
