// The start-up check of a gain table against the vehicle model (gain_check.hpp has the checks and why).
#include "latctl/core/gain_check.hpp"

#include <cmath>
#include <cstddef>
#include <limits>

#include <Eigen/Eigenvalues>

namespace latctl::core {

namespace {

using Mat5 = Eigen::Matrix<double, 5, 5>;

double sign_of(double v) noexcept { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }

// One point of the grid (or an interval midpoint): checks 1 to 3 for K at speed v.
GainCheck check_point(const VehicleParams& vehicle, double period_s, double delta_max, double v, const Gain& k,
                      GainCheckResult& r) noexcept {
  r.speed_mps = v;
  for (int i = 0; i < 4; ++i) {
    const double g = k(i);
    r.gain_index = i;
    r.value = g;
    if (!std::isfinite(g)) return GainCheck::kNonFinite;
    r.limit = delta_max / kGainCheckErrorRef[static_cast<std::size_t>(i)];
    if (!(std::fabs(g) <= r.limit)) return GainCheck::kOutOfBounds;
  }
  r.gain_index = -1;
  r.value = v;
  r.limit = kGainCheckMinSpeed_mps;
  if (!(v >= kGainCheckMinSpeed_mps)) return GainCheck::kSpeedTooLow;
  Mat4 ad;
  Vec4 bd;
  if (!zoh_discretize(error_model(vehicle, v), period_s, ad, bd)) return GainCheck::kNonFinite;

  // det(I - (Ad - Bd K)) = k_ed * c with c = det(I - Ad + Bd e_1'): Ad keeps a constant offset (A's first column
  // is zero), so I - Ad has rank 3 with e_1 spanning its null space, and only k_ed enters the determinant.
  Gain unit = Gain::Zero();
  unit(0) = 1.0;
  const double c = (Mat4::Identity() - ad + bd * unit).determinant();
  const double required = sign_of(c);
  if (required == 0.0 || !std::isfinite(c)) return GainCheck::kNonFinite;
  for (const int i : {0, 2}) {
    if (sign_of(k(i)) != required) {
      r.gain_index = i;
      r.value = k(i);
      r.limit = required;
      return GainCheck::kWrongSign;
    }
  }

  const double radius = closed_loop_radius(ad, bd, k);
  ++r.points_checked;
  if (!(radius <= r.worst_radius)) {
    r.worst_radius = radius;
    r.worst_radius_speed_mps = v;
  }
  r.value = radius;
  r.limit = std::exp(-period_s / kGainCheckMaxTimeConstant_s);
  if (!(radius <= r.limit)) return GainCheck::kUnstable;
  return GainCheck::kOk;
}

}  // namespace

const char* to_string(GainCheck c) noexcept {
  switch (c) {
    case GainCheck::kOk: return "ok";
    case GainCheck::kNoTable: return "the table is empty or invalid";
    case GainCheck::kBadSetup: return "vehicle, period or speed range unusable";
    case GainCheck::kGridLow: return "the grid starts above the lowest engage speed (engage_speed_min_mps)";
    case GainCheck::kGridHigh: return "the grid ends below the highest engage speed (speed_max_mps)";
    case GainCheck::kSpeedTooLow: return "a grid speed below 0.1 m/s, where the error model is singular";
    case GainCheck::kNonFinite: return "a gain or the discretised model is not finite";
    case GainCheck::kOutOfBounds:
      return "a gain above its bound (1 cm, 1 cm/s, 1 mrad or 1 mrad/s alone would ask for the whole front-wheel "
             "range)";
    case GainCheck::kWrongSign:
      return "a gain with the wrong sign (an offset or heading would be steered further away)";
    case GainCheck::kUnstable:
      return "the closed loop is not stable with the margin (spectral radius above exp(-T / 30 s))";
  }
  return "?";
}

const char* gain_name(int index) noexcept {
  switch (index) {
    case 0: return "k_ed";
    case 1: return "k_ed_dot";
    case 2: return "k_ephi";
    case 3: return "k_ephi_dot";
    default: break;
  }
  return "-";
}

bool zoh_discretize(const ErrorModel& m, double period_s, Mat4& ad, Vec4& bd) noexcept {
  Mat5 aug = Mat5::Zero();
  aug.topLeftCorner<4, 4>() = m.a * period_s;
  aug.topRightCorner<4, 1>() = m.b1 * period_s;
  if (!aug.allFinite()) return false;
  // Scale to a norm of at most 1/4, where 18 Taylor terms leave an error below 1e-24, then square back.
  const double norm = aug.cwiseAbs().colwise().sum().maxCoeff();
  int squarings = 0;
  double scale = 1.0;
  while (norm * scale > 0.25 && squarings < 64) {
    scale *= 0.5;
    ++squarings;
  }
  const Mat5 x = aug * scale;
  Mat5 term = Mat5::Identity();
  Mat5 sum = Mat5::Identity();
  for (int k = 1; k <= 18; ++k) {
    term = (term * x) / static_cast<double>(k);
    sum += term;
  }
  for (int i = 0; i < squarings; ++i) sum = (sum * sum).eval();
  ad = sum.topLeftCorner<4, 4>();
  bd = sum.topRightCorner<4, 1>();
  return ad.allFinite() && bd.allFinite();
}

double closed_loop_radius(const Mat4& ad, const Vec4& bd, const Gain& k) noexcept {
  const Mat4 cl = ad - bd * k;
  if (!cl.allFinite()) return std::numeric_limits<double>::infinity();
  const Eigen::EigenSolver<Mat4> es(cl, false);
  if (es.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

GainCheckResult check_gain_table(const GainTable& table, const VehicleParams& vehicle, double period_s,
                                 double engage_speed_min_mps, double speed_max_mps) noexcept {
  GainCheckResult r;
  if (!table.valid()) {
    r.status = GainCheck::kNoTable;
    return r;
  }
  const double delta_max = vehicle.max_swa_rad / vehicle.steering_ratio;
  if (!(std::isfinite(period_s) && period_s > 0.0 && std::isfinite(delta_max) && delta_max > 0.0 &&
        std::isfinite(engage_speed_min_mps) && std::isfinite(speed_max_mps) && engage_speed_min_mps <= speed_max_mps)) {
    r.status = GainCheck::kBadSetup;
    return r;
  }
  if (!(table.min_speed_mps() <= engage_speed_min_mps)) {
    r.status = GainCheck::kGridLow;
    r.speed_mps = table.min_speed_mps();
    r.value = table.min_speed_mps();
    r.limit = engage_speed_min_mps;
    return r;
  }
  if (!(table.max_speed_mps() >= speed_max_mps)) {
    r.status = GainCheck::kGridHigh;
    r.speed_mps = table.max_speed_mps();
    r.value = table.max_speed_mps();
    r.limit = speed_max_mps;
    return r;
  }
  // The grid speeds first (a bad entry is reported at its own speed), then what the lookup gives between them.
  for (std::size_t i = 0; i < table.size(); ++i) {
    const GainRow& row = table.row(i);
    const Gain k(row[0], row[1], row[2], row[3]);
    if ((r.status = check_point(vehicle, period_s, delta_max, table.speed(i), k, r)) != GainCheck::kOk) return r;
  }
  for (std::size_t i = 0; i + 1 < table.size(); ++i) {
    const double mid = 0.5 * (table.speed(i) + table.speed(i + 1));
    if ((r.status = check_point(vehicle, period_s, delta_max, mid, table.lookup(mid), r)) != GainCheck::kOk) return r;
  }
  r.gain_index = -1;
  r.speed_mps = 0.0;
  r.value = r.worst_radius;
  r.limit = std::exp(-period_s / kGainCheckMaxTimeConstant_s);
  return r;
}

}  // namespace latctl::core
