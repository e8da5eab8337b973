// The last stage before the bus: saturation to the active angle limit, then a rate limiter against the command
// that was actually sent last cycle, so that the limits hold whatever the stages before produced.
//
// With a wire quantum q > 0 (the resolution of the TX signal, 0.1 deg for STEERING_COMMAND) the limits hold for the
// value the receiver decodes, not only in double precision: the command is a whole number of quanta, the angle limit
// is taken as floor(angle / q) quanta and the step per cycle as floor(rate dt / q) quanta (both rounded toward the
// allowed side). Where the rate allows less than one quantum per cycle (rate < q / dt: 10 deg/s at 0.1 deg and
// 100 Hz, e.g. the MKZ's 8.1 deg/s at 40 m/s), a one-quantum step is taken only once the command has been held long
// enough for the rate to cover it (rate * (held + dt) >= q): the rate then holds over every window that starts at a
// change of the wire value.
#pragma once

#include "latctl/core/steering_limits.hpp"

namespace latctl::core {

// prev moved towards target by at most max_step (>= 0) in either direction.
[[nodiscard]] double rate_limit(double prev, double target, double max_step) noexcept;

// x rounded to a whole number of quanta toward zero (|result| <= |x|); q <= 0 returns x.
[[nodiscard]] double quantize_toward_zero(double x, double q) noexcept;

struct LimitedCommand {
  double swa_rad = 0.0;
  bool angle_limited = false;  // saturation changed the target
  bool rate_limited = false;   // the step asked for exceeds the rate: the rate limiter cut it (else swa == saturated)
  bool conflict = false;       // prev is so far outside the angle limit that one rate step cannot bring it inside
};

// The wire's resolution and how long the last sent value has stood (0 when it changed last cycle).
struct WireQuantum {
  double step_rad = 0.0;  // q; 0: no quantisation (double precision limits)
  double held_s = 0.0;
};

// swa = clamp(target, +-angle), moved from prev by at most rate dt (exactly the saturated value when the step is
// within the rate). dt_s <= 0 holds prev. With wire.step_rad > 0, as described at the top of this file.
[[nodiscard]] LimitedCommand limit_command(double target_rad, double prev_sent_rad, const SteeringLimits& lim,
                                           double dt_s, const WireQuantum& wire = {}) noexcept;

}  // namespace latctl::core
