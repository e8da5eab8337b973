// Saturation and rate limiting of the steering-wheel command.
#include "latctl/core/command_limiter.hpp"

#include <algorithm>
#include <cmath>

namespace latctl::core {

namespace {

// Relative slack for the quotients limit / q, which are whole numbers more often than not (470 deg / 0.1 deg) and
// come out one ulp below them: far below one quantum, so the result is still on the allowed side.
constexpr double kQuotientSlack = 1e-9;

double whole_quanta_within(double limit, double q) noexcept { return std::floor(limit / q * (1.0 + kQuotientSlack)); }

LimitedCommand limit_unquantized(double target_rad, double prev_sent_rad, const SteeringLimits& lim,
                                 double dt_s) noexcept {
  LimitedCommand out;
  const double saturated = std::clamp(target_rad, -lim.angle_rad, lim.angle_rad);
  out.angle_limited = saturated != target_rad;
  const double step = lim.rate_rad_s * std::max(dt_s, 0.0);
  // Limited when the step asked for exceeds the rate, decided on the step itself: comparing prev + (saturated -
  // prev) with saturated flags most commands, since that sum is one ulp off saturated more often than not. A
  // command within the rate goes out exactly as asked.
  const double move = saturated - prev_sent_rad;
  out.rate_limited = std::fabs(move) > step;
  out.swa_rad = out.rate_limited ? prev_sent_rad + (move > 0.0 ? step : -step) : saturated;
  out.conflict = out.swa_rad > lim.angle_rad || out.swa_rad < -lim.angle_rad;
  return out;
}

}  // namespace

double rate_limit(double prev, double target, double max_step) noexcept {
  return prev + std::clamp(target - prev, -max_step, max_step);
}

double quantize_toward_zero(double x, double q) noexcept {
  if (!(q > 0.0)) return x;
  return std::trunc(x / q * (1.0 + kQuotientSlack)) * q;
}

LimitedCommand limit_command(double target_rad, double prev_sent_rad, const SteeringLimits& lim, double dt_s,
                             const WireQuantum& wire) noexcept {
  const double q = wire.step_rad;
  if (!(q > 0.0)) return limit_unquantized(target_rad, prev_sent_rad, lim, dt_s);
  // Everything in whole quanta (exact in double: |angle| / q is at most a few 10^4).
  LimitedCommand out;
  const double dt = std::max(dt_s, 0.0);
  const double angle_q = whole_quanta_within(lim.angle_rad, q);
  double step_q = whole_quanta_within(lim.rate_rad_s * dt, q);
  if (step_q < 1.0 && dt > 0.0 && lim.rate_rad_s * (wire.held_s + dt) >= q) step_q = 1.0;
  const double prev_q = std::nearbyint(prev_sent_rad / q);
  const double target_q = std::nearbyint(target_rad / q);
  const double saturated_q = std::clamp(target_q, -angle_q, angle_q);
  out.angle_limited = std::fabs(target_rad) > angle_q * q;
  const double move_q = saturated_q - prev_q;
  out.rate_limited = std::fabs(move_q) > step_q;
  const double result_q = out.rate_limited ? prev_q + (move_q > 0.0 ? step_q : -step_q) : saturated_q;
  out.swa_rad = result_q * q;
  out.conflict = result_q > angle_q || result_q < -angle_q;
  return out;  // a NaN target stays NaN through nearbyint and clamp (the controller faults on it)
}

}  // namespace latctl::core
