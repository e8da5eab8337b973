// The last stage before the bus: saturation to the active angle limit, then a rate limiter against the command
// that was actually sent last cycle, so that the limits hold whatever the stages before produced.
#pragma once

#include "latctl/core/steering_limits.hpp"

namespace latctl::core {

// prev moved towards target by at most max_step (>= 0) in either direction.
[[nodiscard]] double rate_limit(double prev, double target, double max_step) noexcept;

struct LimitedCommand {
  double swa_rad = 0.0;
  bool angle_limited = false;  // saturation changed the target
  bool rate_limited = false;   // |saturated - prev| > rate dt: the rate limiter cut the step (else swa == saturated)
  bool conflict = false;       // prev is so far outside the angle limit that one rate step cannot bring it inside
};

// swa = clamp(target, +-angle), moved from prev by at most rate dt (exactly the saturated value when the step is
// within the rate). dt_s <= 0 holds prev.
[[nodiscard]] LimitedCommand limit_command(double target_rad, double prev_sent_rad, const SteeringLimits& lim,
                                           double dt_s) noexcept;

}  // namespace latctl::core
