// Saturation and rate limiting of the steering-wheel command.
#include "latctl/core/command_limiter.hpp"

#include <algorithm>
#include <cmath>

namespace latctl::core {

double rate_limit(double prev, double target, double max_step) noexcept {
  return prev + std::clamp(target - prev, -max_step, max_step);
}

LimitedCommand limit_command(double target_rad, double prev_sent_rad, const SteeringLimits& lim,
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

}  // namespace latctl::core
