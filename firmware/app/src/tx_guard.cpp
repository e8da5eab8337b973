// The TX guard (tx_guard.hpp has the rules and why).
#include "latctl/app/tx_guard.hpp"

#include <cmath>
#include <span>

#include "latctl/dbc/codec.hpp"
#include "latctl/dbc/e2e.hpp"
#include "latctl/dbc/latctl_messages.hpp"

namespace latctl::app {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kLowSpeed_mps = 0.1;
// The guard judges what the limiter computed with its own arithmetic (another order of operations, dt from the
// frame stamps instead of the cycle time): it allows this relative slack, far below one wire quantum.
constexpr double kAngleSlack = 1e-9;
constexpr double kRateSlack = 1e-6;

bool positive_finite(double v) noexcept { return std::isfinite(v) && v > 0.0; }

std::span<const std::uint8_t> payload_of(const hal::CanFrame& f, std::uint8_t len) noexcept {
  return {f.data.data(), len};
}

}  // namespace

TxGuardLimits guard_limits(const core::VehicleParams& v, const core::ControllerParams& p) noexcept {
  TxGuardLimits l;
  l.mass_kg = v.mass_kg;
  l.lf_m = v.lf_m;
  l.lr_m = v.lr_m;
  l.cf_axle_n_per_rad = v.cf_axle_n_per_rad;
  l.cr_axle_n_per_rad = v.cr_axle_n_per_rad;
  l.steering_ratio = v.steering_ratio;
  l.max_swa_deg = v.max_swa_rad * 180.0 / kPi;
  l.max_swa_rate_deg_s = v.max_swa_rate_rad_s * 180.0 / kPi;
  l.max_lateral_accel_mps2 = p.max_lateral_accel_mps2;
  l.max_lateral_jerk_mps3 = p.max_lateral_jerk_mps3;
  return l;
}

TxGuardMessage latctl_steering_command() noexcept {
  using M = dbc::latctl_if::SteeringCommand;
  return {&M::kDesc, M::kSteerRequest, M::kSteerAngleCmd};
}

WireLimits wire_limits(const TxGuardLimits& l, double speed_mps) noexcept {
  WireLimits w{l.max_swa_deg, l.max_swa_rate_deg_s};
  if (!std::isfinite(speed_mps) || speed_mps < kLowSpeed_mps) return w;
  const double v2 = speed_mps * speed_mps;
  const double wheelbase = l.lf_m + l.lr_m;
  // Steady state of the single-track model: front-wheel angle per curvature L + m v^2 (lr / Cf - lf / Cr) / L.
  const double wheel_per_curvature =
      wheelbase + l.mass_kg * v2 * (l.lr_m / l.cf_axle_n_per_rad - l.lf_m / l.cr_axle_n_per_rad) / wheelbase;
  const double swa_deg_per_curvature =
      l.steering_ratio * (wheel_per_curvature > 0.0 ? wheel_per_curvature : 0.0) * 180.0 / kPi;
  const double angle = swa_deg_per_curvature * (l.max_lateral_accel_mps2 / v2);
  const double rate_steady = swa_deg_per_curvature * (l.max_lateral_jerk_mps3 / v2);
  // a_y follows the front wheel at once by Cf / m per radian: a steering-wheel rate of j_max m / Cf * ratio.
  const double rate_direct = l.steering_ratio * l.max_lateral_jerk_mps3 * l.mass_kg / l.cf_axle_n_per_rad * 180.0 / kPi;
  if (angle < w.angle_deg) w.angle_deg = angle;
  if (rate_steady < w.rate_deg_s) w.rate_deg_s = rate_steady;
  if (rate_direct < w.rate_deg_s) w.rate_deg_s = rate_direct;
  return w;
}

const char* to_string(TxGuardReason r) noexcept {
  switch (r) {
    case TxGuardReason::kNone: return "none";
    case TxGuardReason::kAngle: return "angle";
    case TxGuardReason::kRate: return "rate";
    case TxGuardReason::kRequestMode: return "request_mode";
    case TxGuardReason::kRequestFault: return "request_fault";
    case TxGuardReason::kCounter: return "counter";
    case TxGuardReason::kChecksum: return "checksum";
    case TxGuardReason::kTorque: return "torque";
    case TxGuardReason::kMeasured: return "measured";
  }
  return "?";
}

TxGuardConfigStatus TxGuard::configure(const TxGuardMessage& message, const TxGuardLimits& limits) noexcept {
  configured_ = false;
  const dbc::MessageDesc* d = message.desc;
  if (d == nullptr || d->e2e.profile == dbc::E2EProfile::kNone || !dbc::e2e_is_valid(d->e2e, d->length) ||
      message.request_signal >= d->signals.size() || message.angle_signal >= d->signals.size() ||
      !positive_finite(d->signals[message.angle_signal].factor)) {
    return TxGuardConfigStatus::kBadMessage;
  }
  const TxGuardLimits& l = limits;
  if (!(positive_finite(l.mass_kg) && positive_finite(l.lf_m) && positive_finite(l.lr_m) &&
        positive_finite(l.cf_axle_n_per_rad) && positive_finite(l.cr_axle_n_per_rad) &&
        positive_finite(l.steering_ratio) && positive_finite(l.max_swa_deg) && positive_finite(l.max_swa_rate_deg_s) &&
        positive_finite(l.max_lateral_accel_mps2) && positive_finite(l.max_lateral_jerk_mps3))) {
    return TxGuardConfigStatus::kBadLimits;
  }
  msg_ = message;
  limits_ = limits;
  quantum_deg_ = d->signals[message.angle_signal].factor;
  configured_ = true;
  reset();
  return TxGuardConfigStatus::kOk;
}

void TxGuard::reset() noexcept {
  have_last_ = false;
  last_request_ = false;
  last_angle_deg_ = 0.0;
  last_counter_ = 0;
  last_t_ns_ = 0;
  angle_since_ns_ = 0;
  speed_mps_ = -1.0;
  stats_ = {};
}

TxGuardReason TxGuard::judge(const hal::CanFrame& f, const core::Outputs& out, const core::Inputs& in, double angle_deg,
                             bool request) const noexcept {
  const dbc::MessageDesc& d = *msg_.desc;
  const dbc::E2ECheck e2e = dbc::verify_e2e(d.e2e, d.id, payload_of(f, d.length));
  if (f.id != d.id || f.len != d.length || !e2e.usable || !e2e.checksum_ok) return TxGuardReason::kChecksum;
  if (have_last_ && !dbc::counter_follows(last_counter_, e2e.counter)) return TxGuardReason::kCounter;
  if (!request) return TxGuardReason::kNone;
  if (out.mode == core::Mode::kFault || (out.fault_bits & core::fault_bit::fault_latched) != 0) {
    return TxGuardReason::kRequestFault;
  }
  if (out.mode != core::Mode::kActive && out.mode != core::Mode::kRampOut) return TxGuardReason::kRequestMode;

  const WireLimits lim = wire_limits(limits_, speed_mps_);
  if (!(std::fabs(angle_deg) <= lim.angle_deg * (1.0 + kAngleSlack))) return TxGuardReason::kAngle;

  const double q = quantum_deg_;
  const double dt = have_last_ ? static_cast<double>(f.timestamp_ns - last_t_ns_) * 1e-9 : 0.0;
  const double step = lim.rate_deg_s * (dt > 0.0 ? dt : 0.0) * (1.0 + kRateSlack);
  if (have_last_ && last_request_) {
    const double move = std::fabs(angle_deg - last_angle_deg_);
    if (move <= step) return TxGuardReason::kNone;
    // Less than one quantum per cycle: one quantum once the angle has stood long enough.
    const double stood_s = static_cast<double>(f.timestamp_ns - angle_since_ns_) * 1e-9;
    const bool one_quantum = move <= q * (1.0 + kAngleSlack);
    if (one_quantum && lim.rate_deg_s * stood_s * (1.0 + kRateSlack) >= q) return TxGuardReason::kNone;
    return TxGuardReason::kRate;
  }
  // The first requesting frame: from the measured angle, which the limiter rounds to the wire's grid.
  if (in.eps_health != core::Health::kFresh || !std::isfinite(in.swa_meas_deg)) return TxGuardReason::kRate;
  const double allowed = (step > q ? step : q) + q;
  if (!(std::fabs(angle_deg - in.swa_meas_deg) <= allowed * (1.0 + kAngleSlack))) return TxGuardReason::kRate;
  return TxGuardReason::kNone;
}

void TxGuard::replace(hal::CanFrame& f) const noexcept {
  const dbc::MessageDesc& d = *msg_.desc;
  const std::int64_t t = f.timestamp_ns;
  f = hal::CanFrame{};
  f.timestamp_ns = t;
  f.id = d.id;
  f.len = d.length;
  const std::span<std::uint8_t> payload(f.data.data(), d.length);
  const dbc::SignalDesc& a = d.signals[msg_.angle_signal];
  dbc::insert_bits(d.signals[msg_.request_signal].layout, 0, payload);
  const double raw = std::nearbyint((last_angle_deg_ - a.offset) / a.factor);
  dbc::insert_bits(a.layout, static_cast<std::uint64_t>(static_cast<std::int64_t>(raw)), payload);
  const std::uint8_t counter = have_last_ ? dbc::next_counter(last_counter_) : 0;
  (void)dbc::fill_e2e(d.e2e, d.id, counter, payload);
}

TxGuardReason TxGuard::check(hal::CanFrame& f, const core::Outputs& out, const core::Inputs& in) noexcept {
  if (!configured_) return TxGuardReason::kNone;
  if (in.speed_health == core::Health::kFresh && std::isfinite(in.speed_mps) && in.speed_mps >= 0.0) {
    speed_mps_ = in.speed_mps;
  }
  const dbc::MessageDesc& d = *msg_.desc;
  const std::span<const std::uint8_t> payload = payload_of(f, d.length);
  const dbc::SignalDesc& a = d.signals[msg_.angle_signal];
  const double angle = dbc::raw_to_number(a.layout, dbc::extract_bits(a.layout, payload)) * a.factor + a.offset;
  const bool request = dbc::extract_bits(d.signals[msg_.request_signal].layout, payload) != 0;

  const TxGuardReason reason = judge(f, out, in, angle, request);
  ++stats_.frames;
  stats_.replaced_last = reason != TxGuardReason::kNone;
  double sent_angle = angle;
  bool sent_request = request;
  if (stats_.replaced_last) {
    replace(f);
    ++stats_.interventions;
    ++stats_.by_reason[static_cast<std::size_t>(reason)];
    stats_.last_reason = reason;
    sent_angle = have_last_ ? last_angle_deg_ : 0.0;
    sent_request = false;
  }
  const dbc::E2ECheck sent = dbc::verify_e2e(d.e2e, d.id, payload_of(f, d.length));
  if (!have_last_ || sent_angle != last_angle_deg_) angle_since_ns_ = f.timestamp_ns;
  have_last_ = true;
  last_request_ = sent_request;
  last_angle_deg_ = sent_angle;
  last_counter_ = sent.counter;
  last_t_ns_ = f.timestamp_ns;
  return reason;
}

}  // namespace latctl::app
