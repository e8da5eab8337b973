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
#include <vector>

#include "latctl/config/vehicle_file.hpp"
#include "latctl/core/lane_polynomial.hpp"
#include "latctl/core/lateral_law.hpp"
#include "latctl/core/types.hpp"
#include "latctl/core/vehicle.hpp"

namespace latctl::sim {

// One cycle of a baseline law: the front-wheel angle and the law's own view of the error.
struct LawOutput {
  bool valid = false;      // a command could be computed (the supervisor's target_valid)
  double delta_rad = 0.0;  // front-wheel angle, + left
  // Diagnostics (LATCTL_STATUS and the trace): the law's own view of the error.
  double e_d_m = 0.0;      // + vehicle left of the centre
  double e_phi_rad = 0.0;  // vehicle heading minus centre heading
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

// Apollo's lat_controller (modules/control/controller/lat_controller.cc) with its default configuration
// (control_conf.pb.txt: matrix_q, the two gain schedulers, enable_gain_scheduler; lookahead_station and
// enable_look_ahead_back_control of the LQR controller's conf) as it runs on a car: errors at the point of the
// centre line nearest the vehicle, with the look-ahead: e1 = lateral error + L_a sin(e2), e2 = the heading error to
// the path point L_a further on, e1_dot = v sin(heading error), e2_dot = r - kappa v; every cycle Ad by Tustin and
// Bd = B T at the current speed, Q = diag(q0 s_lat(v), q1, q2 s_head(v), q3) and R = 1, the Riccati recursion from
// P0 = Q (tools/lqr's apollo_style_solve, at most 150 iterations, tolerance 0.01, K from the last P whether
// converged or not); feedforward of Rajamani eq. 3.12 as Apollo writes it, with per-axle stiffness in A and B but
// "/ 2 / cf" in the feedforward. T is the vehicle file's [lqr] period (Apollo's ts is 0.01 s too).
struct ApolloGainScheduler {
  // (speed m/s, ratio) knots; Apollo interpolates them with a cubic B-spline through the knots (Interpolation1D:
  // Eigen's SplineFitting, degree min(n - 1, 3), x scaled to [0, 1]) and holds the end values outside.
  std::array<double, 5> speed_mps{4.0, 8.0, 12.0, 20.0, 25.0};
  std::array<double, 5> ratio{1.0, 0.6, 0.2, 0.1, 0.05};
};

struct ApolloParams {
  config::LqrSettings lqr{};  // only period_s is used
  std::array<double, 4> matrix_q{0.05, 0.0, 1.0, 0.0};
  double matrix_r = 1.0;
  bool enable_gain_scheduler = true;
  ApolloGainScheduler lat_err_scheduler{};
  ApolloGainScheduler heading_err_scheduler{{4.0, 8.0, 12.0, 20.0, 25.0}, {1.0, 0.6, 0.4, 0.2, 0.1}};
  bool enable_look_ahead = true;
  double lookahead_station_m = 1.4224;
  int max_iterations = 150;
  double eps = 0.01;
  double minimum_speed_protection_mps = 0.1;  // Apollo's default
};

// Apollo's scheduler curve, tabulated at construction every 0.01 m/s between the first and last knot (the spline
// allocates; the cycle only reads the table, linearly interpolated: the table's step is 100x finer than the knots').
class ApolloSchedule {
 public:
  explicit ApolloSchedule(const ApolloGainScheduler& s);
  [[nodiscard]] double ratio(double speed_mps) const noexcept;

 private:
  double v0_ = 0.0;
  double v1_ = 0.0;
  std::vector<double> table_;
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
  ApolloLaw(const core::VehicleParams& vehicle, const ApolloParams& params)
      : BaselineLaw(vehicle),
        params_(params),
        lat_schedule_(params.lat_err_scheduler),
        heading_schedule_(params.heading_err_scheduler) {}
  [[nodiscard]] const char* name() const noexcept override { return "apollo"; }
  [[nodiscard]] LawOutput steer(const core::LawInput& in) noexcept override;
  [[nodiscard]] const ApolloStats& stats() const noexcept { return stats_; }
  // The Q the law solves with at this speed (the scheduler applied to matrix_q).
  [[nodiscard]] std::array<double, 4> q_at(double speed_mps) const noexcept;

 private:
  ApolloParams params_;
  ApolloSchedule lat_schedule_;
  ApolloSchedule heading_schedule_;
  ApolloStats stats_{};
};

// Stanley as published (Hoffmann, Tomlin, Montemerlo, Thrun 2007, the form with its damping terms), plus the
// curvature feedforward practical implementations add:
//   delta = psi + atan(k e / (k_soft + v)) + k_yaw (r_traj - r_meas) + delta_ff, then the steering-delay damping
//   u = delta + k_steer (delta_meas - u), i.e. u = (delta + k_steer delta_meas) / (1 + k_steer),
// with psi the centre line's heading relative to the vehicle and e its lateral offset from the front axle (left +),
// both at the centre-line point nearest the front axle; r_traj = v kappa there; delta_meas the measured front-wheel
// angle. The paper's damping term k_steer (delta_meas(i) - delta_meas(i+1)) needs the next angle, which a causal
// controller has only as the command it is computing. delta_ff = m v^2 kappa lr / (Cf L) of the configured car:
// the front tyre's steady slip angle, what the geometric terms lack for e = 0 in a steady turn (docs/sim.md).
struct StanleyParams {
  // The tuned values of the sweep in docs/sim.md (scripts/sim_sweep.py baselines) on the nominal plant.
  double gain_k = 1.0;          // 1/s
  double soft_speed_mps = 1.0;  // Hoffmann's k_soft (1 m/s in the paper; not swept)
  double yaw_damping_s = 0.05;  // k_d,yaw
  double steer_damping = 0.5;   // k_d,steer
  bool curvature_feedforward = true;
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
  double lookahead_min_m = 3.0;  // choice and sweep in docs/sim.md
  double lookahead_gain_s = 0.75;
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
