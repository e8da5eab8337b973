// Inner steering-wheel angle loop (docs/theory.md, section 8): PI on (reference - measured) on top of the
// reference, with clamping anti-windup that looks at what the limiters downstream actually let through.
#pragma once

namespace latctl::core {

class AngleLoop {
 public:
  void configure(double kp, double ki_per_s, double integrator_limit_rad) noexcept;

  // Called on engage, so that an old integral never kicks the first command.
  void reset() noexcept { integral_rad_ = 0.0; }

  // u = ref + kp (ref - meas) + integral; the unlimited command of this cycle.
  [[nodiscard]] double command(double ref_rad, double meas_rad) const noexcept;

  // After the limiters produced `sent_rad` from `u_rad`: integrate ki (ref - meas) dt, unless the limiters held the
  // command back in the direction the integral would grow (anti-windup), and keep |integral| <= the limit.
  void update(double ref_rad, double meas_rad, double u_rad, double sent_rad, double dt_s) noexcept;

  [[nodiscard]] double integral_rad() const noexcept { return integral_rad_; }

 private:
  double kp_ = 0.0;
  double ki_per_s_ = 0.0;
  double limit_rad_ = 0.0;
  double integral_rad_ = 0.0;
};

}  // namespace latctl::core
