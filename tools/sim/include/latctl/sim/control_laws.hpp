// The control laws of the baseline controllers: Apollo-style LQR, Stanley and pure pursuit. Each is a
// core::LateralLaw and runs through the very same pipeline as latctl's own LQR law (core::Controller inside
// app::FwCycle: RX checks, validation, lane tracking and dead reckoning, centre line and hold, supervisor, ISO
// limits, limiter, TX), so that a difference in the suite is a difference of the law. Each law turns the lane
// centre (vehicle frame, current pose) and the vehicle signals into a front-wheel angle; times the steering ratio
// it is the command the limiter gets (Apollo has no inner angle loop; Stanley and pure pursuit are geometric).
// docs/sim.md gives the formulas, signs and parameter choices. Host-side (the Apollo law uses tools/lqr), but
// real-time shaped like the firmware's: no heap and no exceptions out of a cycle.
#pragma once

#include <array>
#include <cstdint>

#include "latctl/config/vehicle_file.hpp"
#include "latctl/core/lane_polynomial.hpp"
#include "latctl/core/lateral_law.hpp"
#include "latctl/core/types.hpp"
#include "latctl/core/vehicle.hpp"

namespace latctl::sim {

// One cycle of a baseline law: the front-wheel angle and the law's own view of the error.
struct LawOutput {
  bool valid = false;          // a command could be computed (the supervisor's target_valid)
  double delta_rad = 0.0;      // front-wheel angle, + left
  // Diagnostics (LATCTL_STATUS and the trace): the law's own view of the error.
  double e_d_m = 0.0;          // + vehicle left of the centre
  double e_phi_rad = 0.0;      // vehicle heading minus centre heading
  double curvature_per_m = 0.0;
  double delta_ff_rad = 0.0;
  core::Gain k = core::Gain::Zero();
};

// What the three baselines share as core::LateralLaws: the front-wheel angle times the steering ratio is the
// command, without an inner loop, and nothing is integrated (after_limit() only reports).
class BaselineLaw : public core::LateralLaw {
 public:
  explicit BaselineLaw(const core::VehicleParams& vehicle) : vehicle_(vehicle) {}
  [[nodiscard]] virtual const char* name() const noexcept = 0;
  // The law itself: the front-wheel angle for this cycle's lane centre (in.centre may be null).
  [[nodiscard]] virtual LawOutput steer(const core::LawInput& in) noexcept = 0;

  void reset() noexcept override {}
  [[nodiscard]] core::LawReference compute(const core::LawInput& in) noexcept final;
  void after_limit(const core::LawFeedback& feedback, core::Diagnostics& diag) noexcept final;

 protected:
  core::VehicleParams vehicle_;

 private:
  LawOutput last_{};
  bool target_valid_ = false;
  bool finite_ = true;
  double delta_rad_ = 0.0;
};

// Apollo's lat_controller (modules/control/controller/lat_controller.cc) as it runs on a car: error at the point
// of the centre line nearest the vehicle (no preview), e1_dot = v sin(e2), e2_dot = r - kappa v; every cycle Ad by
// Tustin and Bd = B T at the current speed, the Riccati recursion from P0 = Q (tools/lqr's apollo_style_solve, at
// most 150 iterations, tolerance 0.01, K from the last P whether converged or not); feedforward of Rajamani
// eq. 3.12 as Apollo writes it, with per-axle stiffness in A and B but "/ 2 / cf" in the feedforward.
// Q, R(v) and T are the vehicle file's [lqr], so that apollo and lqr weigh the same things at every speed (Apollo's
// own gain scheduler scales Q with speed; here the same R(v) schedule the gain table uses).
struct ApolloParams {
  config::LqrSettings lqr{};
  int max_iterations = 150;
  double eps = 0.01;
  double minimum_speed_protection_mps = 0.1;  // Apollo's default
};

struct ApolloStats {
  std::uint64_t solves = 0;
  std::uint64_t unconverged = 0;  // the iteration cap was hit
  std::uint64_t failed = 0;       // the model could not be discretised (no command that cycle)
  int max_iterations_used = 0;
};

// The feedforward exactly as Apollo's ComputeFeedForward writes it (cf, cr per axle, then divided by 2 again).
[[nodiscard]] double apollo_feedforward_rad(const core::VehicleParams& p, double k3, double speed_mps,
                                            double curvature_per_m) noexcept;

class ApolloLaw final : public BaselineLaw {
 public:
  ApolloLaw(const core::VehicleParams& vehicle, const ApolloParams& params) : BaselineLaw(vehicle), params_(params) {}
  [[nodiscard]] const char* name() const noexcept override { return "apollo"; }
  [[nodiscard]] LawOutput steer(const core::LawInput& in) noexcept override;
  [[nodiscard]] const ApolloStats& stats() const noexcept { return stats_; }

 private:
  ApolloParams params_;
  ApolloStats stats_{};
};

// Stanley (Hoffmann et al. 2007, the form without the damping terms): delta = psi + atan2(k e, v) with psi the
// centre line's heading relative to the vehicle and e the centre line's lateral offset from the front axle (left +),
// both at the centre-line point nearest the front axle: it steers towards the line.
struct StanleyParams {
  double gain_k = 0.2;  // 1/s; choice and sweep in docs/sim.md
};

class StanleyLaw final : public BaselineLaw {
 public:
  StanleyLaw(const core::VehicleParams& vehicle, const StanleyParams& params) : BaselineLaw(vehicle), params_(params) {}
  [[nodiscard]] const char* name() const noexcept override { return "stanley"; }
  [[nodiscard]] LawOutput steer(const core::LawInput& in) noexcept override;

 private:
  StanleyParams params_;
};

// Pure pursuit from the rear axle: the look-ahead point is where the centre line crosses the circle of radius
// L_d = max(L_min, k v) around the rear axle; alpha its bearing from the vehicle's heading;
// delta = atan(2 L sin(alpha) / L_d).
struct PurePursuitParams {
  double lookahead_min_m = 5.0;
  double lookahead_gain_s = 0.75;  // choice and sweep in docs/sim.md
};

class PurePursuitLaw final : public BaselineLaw {
 public:
  PurePursuitLaw(const core::VehicleParams& vehicle, const PurePursuitParams& params)
      : BaselineLaw(vehicle), params_(params) {}
  [[nodiscard]] const char* name() const noexcept override { return "pure_pursuit"; }
  [[nodiscard]] LawOutput steer(const core::LawInput& in) noexcept override;

 private:
  PurePursuitParams params_;
};

// Foot point on the polynomial nearest (px, py), by Newton's method on the squared distance from x0 = px.
// Returns x of the foot point; false when it did not converge.
[[nodiscard]] bool nearest_point_x(const core::LanePolynomial& p, double px, double py, double* x_out) noexcept;

// Signed distance of (px, py) from the polynomial at its foot point x (+ when the point is left of the curve).
[[nodiscard]] double signed_offset(const core::LanePolynomial& p, double x, double px, double py) noexcept;

}  // namespace latctl::sim
