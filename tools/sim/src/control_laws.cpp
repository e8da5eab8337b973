// Apollo-style LQR, Stanley and pure pursuit: the laws of the baseline controllers, behind core::LateralLaw.
#include "latctl/sim/control_laws.hpp"

#include <algorithm>
#include <cmath>

#include <unsupported/Eigen/Splines>

#include "latctl/core/angle.hpp"
#include "latctl/core/model.hpp"
#include "latctl/lqr/apollo_style.hpp"
#include "latctl/lqr/lqr.hpp"

namespace latctl::sim {

bool nearest_point_x(const core::LanePolynomial& p, double px, double py, double* x_out) noexcept {
  // Stationary point of D(x) = (x - px)^2 + (y(x) - py)^2: D'/2 = (x - px) + (y - py) y' = 0.
  double x = px;
  for (int i = 0; i < 20; ++i) {
    const double y = p.y(x) - py;
    const double dy = p.dy(x);
    const double f = (x - px) + y * dy;
    const double df = 1.0 + dy * dy + y * p.d2y(x);
    if (!(df > 1e-6) || !std::isfinite(f)) return false;
    const double step = f / df;
    x -= step;
    if (std::fabs(step) < 1e-9) {
      *x_out = x;
      return std::isfinite(x);
    }
  }
  return false;
}

double signed_offset(const core::LanePolynomial& p, double x, double px, double py) noexcept {
  const double theta = p.heading(x);
  // Normal of the curve (left of its direction): (-sin, cos).
  return -(px - x) * std::sin(theta) + (py - p.y(x)) * std::cos(theta);
}

core::LawReference BaselineLaw::compute(const core::LawInput& in) noexcept {
  last_ = steer(in);
  target_valid_ = in.centre != nullptr && last_.valid;
  delta_rad_ = target_valid_ ? last_.delta_rad : 0.0;
  finite_ = std::isfinite(delta_rad_) && last_.k.allFinite();
  return core::LawReference{target_valid_, finite_, delta_rad_ * vehicle_.steering_ratio};
}

void BaselineLaw::after_limit(const core::LawFeedback& /*feedback*/, core::Diagnostics& d) noexcept {
  if (target_valid_) {
    d.e_d_m = last_.e_d_m;
    d.e_phi_rad = last_.e_phi_rad;
    d.curvature_per_m = last_.curvature_per_m;
  }
  d.delta_fb_rad = finite_ ? delta_rad_ - last_.delta_ff_rad : 0.0;
  d.delta_ff_rad = finite_ ? last_.delta_ff_rad : 0.0;
  for (int i = 0; i < 4; ++i) d.k[static_cast<std::size_t>(i)] = last_.k(i);
  d.swa_ref_deg = finite_ ? delta_rad_ * vehicle_.steering_ratio * core::kDegPerRad : 0.0;
}

double apollo_feedforward_rad(const core::VehicleParams& p, double k3, double v, double kappa) noexcept {
  const double l = p.wheelbase_m();
  const double m = p.mass_kg;
  const double cf = p.cf_axle_n_per_rad;  // Apollo's cf_: per axle ("sum of the left and right tyre")
  const double cr = p.cr_axle_n_per_rad;
  const double kv = p.lr_m * m / 2.0 / cf / l - p.lf_m * m / 2.0 / cr / l;
  return l * kappa + kv * v * v * kappa - k3 * (p.lr_m * kappa - p.lf_m * m * v * v * kappa / 2.0 / cr / l);
}

ApolloSchedule::ApolloSchedule(const ApolloGainScheduler& s) : v0_(s.speed_mps.front()), v1_(s.speed_mps.back()) {
  using Spline = Eigen::Spline<double, 1>;
  const auto n = static_cast<Eigen::Index>(s.speed_mps.size());
  Eigen::RowVectorXd x(n);
  Eigen::RowVectorXd y(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    x(i) = (s.speed_mps[static_cast<std::size_t>(i)] - v0_) / (v1_ - v0_);
    y(i) = s.ratio[static_cast<std::size_t>(i)];
  }
  const Spline spline = Eigen::SplineFitting<Spline>::Interpolate(y, std::min<int>(static_cast<int>(n) - 1, 3), x);
  const auto steps = static_cast<std::size_t>(std::llround((v1_ - v0_) / 0.01));
  table_.resize(steps + 1);
  for (std::size_t i = 0; i <= steps; ++i) {
    table_[i] = spline(static_cast<double>(i) / static_cast<double>(steps))(0);
  }
}

double ApolloSchedule::ratio(double v) const noexcept {
  if (!(v > v0_)) return table_.front();
  if (!(v < v1_)) return table_.back();
  const double pos = (v - v0_) / (v1_ - v0_) * static_cast<double>(table_.size() - 1);
  const auto i = std::min(static_cast<std::size_t>(pos), table_.size() - 2);
  const double f = pos - static_cast<double>(i);
  return table_[i] + f * (table_[i + 1] - table_[i]);
}

std::array<double, 4> ApolloLaw::q_at(double v) const noexcept {
  std::array<double, 4> q = params_.matrix_q;
  if (params_.enable_gain_scheduler) {
    q[0] *= lat_schedule_.ratio(std::fabs(v));
    q[2] *= heading_schedule_.ratio(std::fabs(v));
  }
  return q;
}

namespace {

// x of the point of the polynomial an arc length ds beyond x0 (midpoint steps of 0.1 m at most).
double advance_along(const core::LanePolynomial& c, double x0, double ds) noexcept {
  const int n = std::max(1, static_cast<int>(std::ceil(ds / 0.1)));
  const double h = ds / n;
  double x = x0;
  for (int i = 0; i < n; ++i) {
    const double mid = x + 0.5 * h * std::cos(c.heading(x));
    x += h * std::cos(c.heading(mid));
  }
  return x;
}

}  // namespace

LawOutput ApolloLaw::steer(const core::LawInput& in) noexcept {
  LawOutput out;
  if (in.centre == nullptr) return out;
  const core::LanePolynomial& c = *in.centre;
  double x0 = 0.0;
  if (!nearest_point_x(c, 0.0, 0.0, &x0)) return out;
  const double v = in.speed_mps;
  const double kappa = c.curvature(x0);
  const double heading_error = core::wrap_angle(-c.heading(x0));
  const double lateral_error = signed_offset(c, x0, 0.0, 0.0);
  double e_d = lateral_error;
  double e_phi = heading_error;
  if (params_.enable_look_ahead) {
    // ComputeLateralErrors: the heading error against the path point reached lookahead_station / cos(e2) further
    // on (QueryNearestPointByRelativeTime at L_a / (v cos e2)), the lateral error extrapolated by L_a sin(e2).
    const double ds = params_.lookahead_station_m / std::max(std::cos(heading_error), 0.1);
    e_phi = core::wrap_angle(-c.heading(advance_along(c, x0, ds)));
    e_d = lateral_error + params_.lookahead_station_m * std::sin(heading_error);
  }
  core::Vec4 e;
  e(0) = e_d;
  e(1) = v * std::sin(heading_error);
  e(2) = e_phi;
  e(3) = in.yaw_rate_rad_s - kappa * v;

  const double v_model = std::max(v, params_.minimum_speed_protection_mps);
  lqr::DiscreteModel dm;
  try {
    dm = lqr::discretize(core::error_model(vehicle_, v_model), params_.lqr.period_s, config::Discretization::kTustin);
  } catch (const lqr::LqrError&) {  // a non-finite model: no command this cycle (counted), never an exception
    ++stats_.failed;
    return out;
  }
  const lqr::ApolloStyleResult sol = lqr::apollo_style_solve(
      dm, q_at(v), params_.matrix_r, lqr::ApolloStyleSettings{params_.max_iterations, params_.eps});
  ++stats_.solves;
  if (!sol.converged) ++stats_.unconverged;
  stats_.max_iterations_used = std::max(stats_.max_iterations_used, sol.iterations);

  const double fb = -(sol.k * e).value();
  const double ff = apollo_feedforward_rad(vehicle_, sol.k(2), v, kappa);
  out.delta_rad = fb + ff;
  out.valid = std::isfinite(out.delta_rad);
  out.e_d_m = lateral_error;
  out.e_phi_rad = heading_error;
  out.curvature_per_m = kappa;
  out.delta_ff_rad = ff;
  out.k = sol.k;
  return out;
}

LawOutput StanleyLaw::steer(const core::LawInput& in) noexcept {
  LawOutput out;
  if (in.centre == nullptr) return out;
  const core::LanePolynomial& c = *in.centre;
  const double lf = vehicle_.lf_m;
  double xf = 0.0;
  if (!nearest_point_x(c, lf, 0.0, &xf)) return out;
  // Heading of the centre line relative to the vehicle, and the centre line's offset from the front axle.
  const double psi = c.heading(xf);
  const double e_front = -signed_offset(c, xf, lf, 0.0);
  const double v = std::max(in.speed_mps, 0.0);
  const double kappa = c.curvature(xf);
  const double l = vehicle_.wheelbase_m();
  const double ff = params_.curvature_feedforward
                        ? vehicle_.mass_kg * v * v * kappa * vehicle_.lr_m / (vehicle_.cf_axle_n_per_rad * l)
                        : 0.0;
  const double delta = psi + std::atan(params_.gain_k * e_front / (params_.soft_speed_mps + v)) +
                       params_.yaw_damping_s * (v * kappa - in.yaw_rate_rad_s) + ff;
  const double delta_meas = in.swa_meas_rad / vehicle_.steering_ratio;
  out.delta_rad = (delta + params_.steer_damping * delta_meas) / (1.0 + params_.steer_damping);
  out.valid = std::isfinite(out.delta_rad);
  out.e_d_m = -e_front;
  out.e_phi_rad = -psi;
  out.curvature_per_m = kappa;
  out.delta_ff_rad = ff;
  return out;
}

LawOutput PurePursuitLaw::steer(const core::LawInput& in) noexcept {
  LawOutput out;
  if (in.centre == nullptr) return out;
  const core::LanePolynomial& c = *in.centre;
  const double lr = vehicle_.lr_m;
  const double ld = std::max(params_.lookahead_min_m, params_.lookahead_gain_s * std::max(in.speed_mps, 0.0));
  // g(x) = distance^2 from the rear axle (-lr, 0) to the curve point at x, minus ld^2; the first crossing ahead.
  auto g = [&](double x) {
    const double y = c.y(x);
    return (x + lr) * (x + lr) + y * y - ld * ld;
  };
  double lo = -lr;
  double hi = -lr + ld;
  if (!(g(lo) < 0.0) || !(g(hi) >= 0.0)) return out;  // the rear axle is more than ld from the line
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) < 0.0 ? lo : hi) = mid;
  }
  const double xg = 0.5 * (lo + hi);
  const double yg = c.y(xg);
  const double alpha = std::atan2(yg, xg + lr);
  out.delta_rad = std::atan(2.0 * vehicle_.wheelbase_m() * std::sin(alpha) / ld);
  out.valid = std::isfinite(out.delta_rad);
  double x0 = 0.0;
  if (nearest_point_x(c, 0.0, 0.0, &x0)) {
    out.e_d_m = signed_offset(c, x0, 0.0, 0.0);
    out.e_phi_rad = -c.heading(x0);
    out.curvature_per_m = c.curvature(x0);
  }
  return out;
}

}  // namespace latctl::sim
