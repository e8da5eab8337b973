// The lane and lateral-motion Kalman filter: model, discretisation, gyro and camera corrections, the replay from a
// frame's exposure. Nothing here allocates, throws or reads a clock.
#include "latctl/core/lane_estimator.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <unsupported/Eigen/MatrixFunctions>

namespace latctl::core {
namespace {

using AugMat = Eigen::Matrix<double, kEstStates + 1, kEstStates + 1>;
using Mat8x4 = Eigen::Matrix<double, kEstStates, 4>;
using Mat4d = Eigen::Matrix<double, 4, 4>;

// The discretisation is computed for the speed rounded to this grid (at most 0.01 m/s off) ...
constexpr double kSpeedQuantum_mps = 0.02;
// ... and for the step rounded to this (steps of 1 ms and more). So it is a function of the rounded pair alone, not
// of the speeds before: the loop's wake-up jitter (tens of microseconds), the rounding of cycle times in floating
// point and where a replay starts all leave it unchanged, and a run replayed on the exact 10 ms grid computes what
// the live loop did. A 10 ms step is off by at most 0.5 % of its own change.
constexpr double kStepQuantum_s = 1e-4;
constexpr double kQuantisedFrom_s = 1e-3;
// The step the filter uses, for its discretisation and for the noise a step adds alike.
double rounded_step(double dt) noexcept {
  return dt >= kQuantisedFrom_s ? std::round(dt / kStepQuantum_s) * kStepQuantum_s : dt;
}

void symmetrise(EstMat& p) noexcept { p = (0.5 * (p + p.transpose())).eval(); }

}  // namespace

EstimatorModel estimator_model(const VehicleParams& v, const EstimatorNoise& n, double vx_mps) noexcept {
  using namespace est;
  EstimatorModel m;
  const double vx = vx_mps;
  // The centre line seen from a body moving at (vx, vy) and turning at r, to first order in the line's slope:
  // the point at x = 0 slides back along the line and sideways, the slope turns with the body.
  m.a(kC0, kC1) = vx;
  m.a(kC0, kVy) = -1.0;
  m.a(kC1, kC2) = 2.0 * vx;
  m.a(kC1, kYawRate) = -1.0;
  m.a(kC2, kC3) = 3.0 * vx;
  if (vx >= kMinModelSpeed_mps) {
    // The linear single-track model (docs/theory.md, section 3) with the front-wheel angle
    // (swa_meas - offset) / ratio.
    const double cf = v.cf_axle_n_per_rad;
    const double cr = v.cr_axle_n_per_rad;
    const double mass = v.mass_kg;
    const double iz = v.yaw_inertia_kgm2;
    const double lf = v.lf_m;
    const double lr = v.lr_m;
    m.a(kVy, kVy) = -(cf + cr) / (mass * vx);
    m.a(kVy, kYawRate) = -vx - (cf * lf - cr * lr) / (mass * vx);
    m.a(kYawRate, kVy) = -(cf * lf - cr * lr) / (iz * vx);
    m.a(kYawRate, kYawRate) = -(cf * lf * lf + cr * lr * lr) / (iz * vx);
    const double bv = cf / (mass * v.steering_ratio);
    const double br = cf * lf / (iz * v.steering_ratio);
    m.b(kVy) = bv;
    m.b(kYawRate) = br;
    m.a(kVy, kSwaOffset) = -bv;
    m.a(kYawRate, kSwaOffset) = -br;
  } else {
    m.a(kVy, kVy) = -1.0 / kSlowDecay_s;
  }
  const auto sq = [](double s) { return s * s; };
  m.q(kC0, kC0) = sq(n.lane_offset_noise_m);
  m.q(kC1, kC1) = sq(n.lane_heading_noise_rad);
  m.q(kC2, kC2) = sq(n.curvature_noise_per_m);
  m.q(kC3, kC3) = sq(n.curvature_rate_noise_per_m2);
  m.q(kVy, kVy) = sq(n.lateral_accel_noise_mps2);
  m.q(kYawRate, kYawRate) = sq(n.yaw_accel_noise_rad_s2);
  m.q(kGyroBias, kGyroBias) = sq(n.gyro_bias_drift_rad_s);
  m.q(kSwaOffset, kSwaOffset) = sq(n.swa_offset_drift_rad);
  return m;
}

Discrete discretise(const EstimatorModel& m, double dt_s) noexcept {
  AugMat aug = AugMat::Zero();
  aug.topLeftCorner<kEstStates, kEstStates>() = m.a * dt_s;
  aug.topRightCorner<kEstStates, 1>() = m.b * dt_s;
  const AugMat e = aug.exp();  // Eigen's scaling-and-squaring Pade approximant, fixed size
  Discrete d;
  d.phi = e.topLeftCorner<kEstStates, kEstStates>();
  d.gamma = e.topRightCorner<kEstStates, 1>();
  return d;
}

EstMat step_noise(const EstMat& q, const Discrete& d, const EstimatorNoise& n, double dt_s) noexcept {
  return q * dt_s + d.gamma * (n.swa_noise_rad * n.swa_noise_rad) * d.gamma.transpose();
}

void LaneEstimator::configure(const VehicleParams& v, const EstimatorParams& p) noexcept {
  vehicle_ = v;
  params_ = p;
  q_ = estimator_model(v, p.noise, kMinModelSpeed_mps).q;
  reset();
}

void LaneEstimator::reset() noexcept {
  have_time_ = false;
  start_over();
  for (CachedStep& c : step_cache_) c = CachedStep{};
  step_cache_next_ = 0;
  last_nis_ = 0.0;
  frames_ = 0;
  resets_ = 0;
  outliers_ = 0;
  non_finite_ = 0;
  last_reset_ = false;
  last_corrected_ = false;
}

void LaneEstimator::start_over() noexcept {
  lane_valid_ = false;
  x_ = EstVec::Zero();
  p_ = EstMat::Zero();
  const EstimatorNoise& n = params_.noise;
  // The motion states start known to be near zero; the sensor errors at their specified spread. The lane states
  // are set by the first frame.
  p_(est::kVy, est::kVy) = 0.3 * 0.3;
  p_(est::kYawRate, est::kYawRate) = 0.1 * 0.1;
  p_(est::kGyroBias, est::kGyroBias) = n.gyro_bias_rad_s * n.gyro_bias_rad_s;
  p_(est::kSwaOffset, est::kSwaOffset) = n.swa_offset_rad * n.swa_offset_rad;
  head_ = 0;
  count_ = 0;
}

const Discrete& LaneEstimator::discrete_for(double vx, double dt) noexcept {
  const double step = rounded_step(dt);
  const bool slow = !(vx >= kMinModelSpeed_mps);
  const double cell = std::round(vx / kSpeedQuantum_mps);  // a double: no conversion of a huge or NaN speed
  for (const CachedStep& c : step_cache_) {
    if (c.dt == step && c.slow == slow && c.cell == cell) return c.d;
  }
  // The grid speed, kept on the side of kMinModelSpeed_mps the speed is on (the model changes there).
  double grid_vx = cell * kSpeedQuantum_mps;
  if (slow) grid_vx = std::min(grid_vx, std::nextafter(kMinModelSpeed_mps, 0.0));
  if (!slow) grid_vx = std::max(grid_vx, kMinModelSpeed_mps);
  if (!std::isfinite(grid_vx)) grid_vx = vx;
  CachedStep& c = step_cache_[step_cache_next_];
  step_cache_next_ = (step_cache_next_ + 1) % kStepCache;
  c.d = discretise(estimator_model(vehicle_, params_.noise, grid_vx), step);
  c.cell = cell;
  c.dt = step;
  c.slow = slow;
  return c.d;
}

// The gyro reads r + bias: a scalar update.
void LaneEstimator::gyro_update(EstVec& x, EstMat& p, double z) const noexcept {
  const double r = params_.noise.gyro_noise_rad_s * params_.noise.gyro_noise_rad_s;
  const Eigen::Matrix<double, kEstStates, 1> ph = p.col(est::kYawRate) + p.col(est::kGyroBias);
  const double s = ph(est::kYawRate) + ph(est::kGyroBias) + r;
  if (!(s > 0.0)) return;
  const EstVec k = ph / s;
  x += k * (z - x(est::kYawRate) - x(est::kGyroBias));
  // P - K H P with H P = ph': a rank-one downdate (the caller symmetrises).
  p -= k * ph.transpose();
}

void LaneEstimator::step(const Record& r, EstVec& x, EstMat& p) const noexcept {
  if (r.dt > 0.0) {
    x = (r.d.phi * x + r.d.gamma * r.u).eval();
    p = (r.d.phi * p * r.d.phi.transpose() + step_noise(q_, r.d, params_.noise, r.dt)).eval();
  }
  if (r.gyro_ok) gyro_update(x, p, r.gyro);
  symmetrise(p);
}

void LaneEstimator::predict(double time_s, double dt_s, double vx_mps, double swa_meas_rad, bool gyro_ok,
                            double gyro_rad_s) noexcept {
  if (!std::isfinite(time_s)) return;
  Record r;
  r.t_s = time_s;
  r.vx = std::isfinite(vx_mps) ? std::max(vx_mps, 0.0) : 0.0;
  r.dt = have_time_ && std::isfinite(dt_s) && dt_s > 0.0 ? rounded_step(dt_s) : 0.0;
  r.u = std::isfinite(swa_meas_rad) ? swa_meas_rad : 0.0;
  r.gyro_ok = gyro_ok && std::isfinite(gyro_rad_s);
  r.gyro = r.gyro_ok ? gyro_rad_s : 0.0;
  if (r.dt > 0.0) r.d = discrete_for(r.vx, r.dt);
  if (!have_time_) {
    have_time_ = true;
    if (r.gyro_ok) x_(est::kYawRate) = r.gyro;
  }
  step(r, x_, p_);
  if (!x_.allFinite() || !p_.allFinite()) {
    // Only absurd inputs or parameters get here: nothing of it is kept, the next frame starts the lane again.
    ++non_finite_;
    start_over();
    return;
  }
  r.x = x_;
  r.p = p_;
  head_ = (head_ + 1) % kHistory;
  history_[head_] = r;
  count_ = std::min(count_ + 1, kHistory);
}

bool LaneEstimator::correct(const CentreMeasurement& m) noexcept {
  if (!m.centre.finite() || !std::isfinite(m.exposure_time_s) || count_ == 0) return false;
  if (m.exposure_time_s > history_[head_].t_s + 1e-9) return false;
  // The newest recorded cycle at or before the exposure.
  std::size_t back = 0;
  while (back < count_ && at(back).t_s > m.exposure_time_s + 1e-9) ++back;
  if (back >= count_) return false;

  Record& rec = at(back);
  EstVec x = rec.x;
  EstMat p = rec.p;
  const LaneMeas z(m.centre.c0, m.centre.c1, m.centre.c2, m.centre.c3);
  const EstimatorNoise& n = params_.noise;
  Mat4d r = Mat4d::Zero();
  for (int i = 0; i < 4; ++i) {
    const double s = n.camera[static_cast<std::size_t>(i)];
    r(i, i) = m.both_lines ? 0.5 * s * s : s * s;
  }
  if (!m.both_lines) r(0, 0) += 0.25 * n.lane_width_m * n.lane_width_m;

  last_reset_ = false;
  last_corrected_ = false;
  const bool restart = !lane_valid_ || !(std::fabs(z(0) - x(0)) <= params_.reset_m);
  if (restart) {
    // Another line, or the first: the lane states are the frame, uncorrelated with the motion states.
    x.head<4>() = z;
    p.topRightCorner<4, kEstStates - 4>().setZero();
    p.bottomLeftCorner<kEstStates - 4, 4>().setZero();
    p.topLeftCorner<4, 4>() = r;
    last_nis_ = 0.0;
    last_reset_ = lane_valid_;
    if (lane_valid_) ++resets_;
  } else {
    const LaneMeas innov = z - x.head<4>();
    const Mat4d s = p.topLeftCorner<4, 4>() + r;
    const Eigen::LDLT<Mat4d> ldlt(s);
    if (ldlt.info() != Eigen::Success) return false;
    const double nis = innov.dot(ldlt.solve(innov));
    if (!std::isfinite(nis)) return false;
    const Mat8x4 k = ldlt.solve(p.topRows<4>()).transpose();  // P H' S^-1 (S and P symmetric)
    x += k * innov;
    p -= (k * p.topRows<4>()).eval();  // P - K H P, H = [I 0]
    symmetrise(p);
    last_nis_ = nis;
    last_corrected_ = true;
    if (nis > params_.nis_gate) ++outliers_;
  }
  if (!x.allFinite() || !p.allFinite()) return false;
  rec.x = x;
  rec.p = p;
  // Forward again over the kept cycles.
  for (std::size_t b = back; b-- > 0;) {
    Record& next = at(b);
    step(next, x, p);
    next.x = x;
    next.p = p;
  }
  x_ = x;
  p_ = p;
  lane_valid_ = true;
  ++frames_;
  return true;
}

}  // namespace latctl::core
