// The car port's TX guard (port_tx_guard.hpp has the rules). Its arithmetic is its own: it does not call the stage
// or the torque loop whose frames it judges.
#include "latctl/app/port_tx_guard.hpp"

#include <cmath>
#include <span>

#include "latctl/dbc/codec.hpp"
#include "latctl/dbc/e2e.hpp"

namespace latctl::app {

namespace {

// The guard's own slack on decoded values: far below one wire quantum.
constexpr double kSlack = 1e-9;

double decode(const dbc::SignalDesc& s, std::span<const std::uint8_t> payload) noexcept {
  return dbc::raw_to_number(s.layout, dbc::extract_bits(s.layout, payload)) * s.factor + s.offset;
}

// The car's per-frame angle rate at speed v, read from the table as a piecewise-linear function.
double rate_at(const PortTx& tx, double v, bool up) noexcept {
  const auto& y = up ? tx.rate_up_deg : tx.rate_down_deg;
  const auto& x = tx.rate_speeds_mps;
  const std::size_t n = tx.rate_points;
  if (!(v >= 0.0) || !std::isfinite(v)) return y[n - 1];
  std::size_t k = 0;
  while (k + 1 < n && v > x[k + 1]) ++k;
  if (k + 1 == n || v <= x[0]) return v <= x[0] ? y[0] : y[n - 1];
  const double f = (v - x[k]) / (x[k + 1] - x[k]);
  return (1.0 - f) * y[k] + f * y[k + 1];
}

}  // namespace

bool PortTxGuard::configure(const Port& port) noexcept {
  configured_ = false;
  if (!port.car_command()) return false;
  tx_ = port.tx_message;
  tx_.message.desc.signals = std::span<const dbc::SignalDesc>(tx_.message.signals.data(), tx_.message.signal_count);
  kind_ = port.tx;
  const dbc::MessageDesc& d = tx_.message.desc;
  if (d.e2e.profile == dbc::E2EProfile::kNone || !dbc::e2e_is_valid(d.e2e, d.length) ||
      tx_.command >= d.signals.size() || tx_.request_count == 0) {
    return false;
  }
  if (kind_ == PortTxKind::kAngle && (tx_.rate_points == 0 || !(tx_.max_angle_deg > 0.0))) return false;
  if (kind_ == PortTxKind::kTorque && !(tx_.torque.max > 0.0)) return false;
  configured_ = true;
  reset();
  return true;
}

void PortTxGuard::reset() noexcept {
  have_last_ = false;
  last_request_ = false;
  last_command_ = 0.0;
  last_counter_ = 0;
  have_rt_ = false;
  rt_torque_ = 0.0;
  rt_start_ns_ = 0;
  stats_ = {};
}

TxGuardReason PortTxGuard::judge_angle(const core::Inputs& in, double angle) const noexcept {
  if (std::fabs(angle) > tx_.max_angle_deg * (1.0 + kSlack)) return TxGuardReason::kAngle;
  const double v = in.speed_health == core::Health::kFresh ? in.speed_mps : -1.0;
  const double q = tx_.message.desc.signals[tx_.command].factor;
  if (have_last_ && last_request_) {
    const bool up = std::fabs(angle) > std::fabs(last_command_) && angle * last_command_ >= 0.0;
    const double allowed = rate_at(tx_, v, up);
    return std::fabs(angle - last_command_) <= allowed * (1.0 + kSlack) ? TxGuardReason::kNone : TxGuardReason::kRate;
  }
  // The first requesting frame starts at the measured angle (rounded to the wire's grid).
  if (in.eps_health != core::Health::kFresh || !std::isfinite(in.swa_meas_deg)) return TxGuardReason::kRate;
  const double allowed = rate_at(tx_, v, true) + q;
  return std::fabs(angle - in.swa_meas_deg) <= allowed * (1.0 + kSlack) ? TxGuardReason::kNone : TxGuardReason::kRate;
}

TxGuardReason PortTxGuard::judge_torque(const MeasuredTorque& torque, double t) const noexcept {
  const core::TorqueLoopParams& p = tx_.torque;
  if (std::fabs(t) > p.max) return TxGuardReason::kTorque;
  // The real-time window: against the torque it started from, the frame that closes it included (panda checks, then
  // starts the next window once the interval has passed).
  if (tx_.rt_max_delta > 0.0 && have_rt_ &&
      (t > std::fmax(rt_torque_, 0.0) + tx_.rt_max_delta || t < std::fmin(rt_torque_, 0.0) - tx_.rt_max_delta)) {
    return TxGuardReason::kRate;
  }
  const double last = have_last_ ? last_command_ : 0.0;
  // Rate, case by case on the sign of the previous command (as a panda-style checker writes it).
  const double up = p.rate_up_per_frame;
  const double down = p.rate_down_per_frame;
  double highest = 0.0;
  double lowest = 0.0;
  if (last >= 0.0) {
    highest = last + up;
    lowest = std::fmax(last - down, -up);
  } else {
    highest = std::fmin(last + down, up);
    lowest = last - up;
  }
  if (last == 0.0) highest = up;
  if (t > highest || t < lowest) return TxGuardReason::kRate;
  // Within err of the reported torque, or no farther out than a step down at the down rate from the last command.
  if (p.max_error_to_measured > 0.0) {
    if (!torque.valid || !std::isfinite(torque.value))
      return t == 0.0 ? TxGuardReason::kNone : TxGuardReason::kMeasured;
    const double err = p.max_error_to_measured;
    const double m = torque.value;
    const bool inside = t <= std::fmax(m + err, err) + kSlack && t >= std::fmin(m - err, -err) - kSlack;
    const bool coming_down = (t > 0.0 && t <= last - down + kSlack) || (t < 0.0 && t >= last + down - kSlack);
    if (!inside && !coming_down) return TxGuardReason::kMeasured;
  }
  return TxGuardReason::kNone;
}

TxGuardReason PortTxGuard::judge(const hal::CanFrame& f, const core::Outputs& out, const core::Inputs& in,
                                 const MeasuredTorque& torque, double command, int request) const noexcept {
  const dbc::MessageDesc& d = tx_.message.desc;
  const std::span<const std::uint8_t> payload(f.data.data(), d.length);
  const dbc::E2ECheck e2e = dbc::verify_e2e(d.e2e, d.id, payload);
  if (f.id != d.id || f.extended != d.extended || f.len != d.length || !e2e.usable || !e2e.checksum_ok)
    return TxGuardReason::kChecksum;
  if (have_last_ && dbc::has_counter(d.e2e) && e2e.counter != (last_counter_ + 1U) % dbc::counter_modulus(d.e2e)) {
    return TxGuardReason::kCounter;
  }
  if (request < 0) return TxGuardReason::kRequestMode;  // the request bits disagree
  if (request == 0) {
    // Released: a torque port carries no torque; an angle port's angle is not followed.
    return kind_ == PortTxKind::kTorque && command != 0.0 ? TxGuardReason::kTorque : TxGuardReason::kNone;
  }
  if (out.mode == core::Mode::kFault || (out.fault_bits & core::fault_bit::fault_latched) != 0)
    return TxGuardReason::kRequestFault;
  if (out.mode != core::Mode::kActive && out.mode != core::Mode::kRampOut) return TxGuardReason::kRequestMode;
  return kind_ == PortTxKind::kAngle ? judge_angle(in, command) : judge_torque(torque, command);
}

void PortTxGuard::replace(hal::CanFrame& f) const noexcept {
  const dbc::MessageDesc& d = tx_.message.desc;
  const std::span<std::uint8_t> payload(f.data.data(), d.length);
  f.id = d.id;
  f.extended = d.extended;
  f.len = d.length;
  for (std::size_t i = 0; i < tx_.request_count; ++i) dbc::insert_bits(d.signals[tx_.request[i]].layout, 0, payload);
  for (std::size_t i = 0; i < tx_.while_request_count; ++i)
    (void)dbc::encode_signal(d.signals[tx_.while_request[i].signal], 0.0, payload);
  const double command = kind_ == PortTxKind::kAngle && have_last_ ? last_command_ : 0.0;
  (void)dbc::encode_signal(d.signals[tx_.command], command, payload);
  const auto counter = static_cast<std::uint8_t>(have_last_ ? (last_counter_ + 1U) % dbc::counter_modulus(d.e2e) : 0U);
  (void)dbc::fill_e2e(d.e2e, d.id, counter, payload);
}

TxGuardReason PortTxGuard::check(hal::CanFrame& f, const core::Outputs& out, const core::Inputs& in,
                                 const MeasuredTorque& torque) noexcept {
  if (!configured_) return TxGuardReason::kNone;
  const dbc::MessageDesc& d = tx_.message.desc;
  const std::size_t len = f.len < d.length ? f.len : d.length;
  std::array<std::uint8_t, dbc::kMaxPayloadBytes> bytes{};
  for (std::size_t i = 0; i < len; ++i) bytes[i] = f.data[i];
  const std::span<const std::uint8_t> payload(bytes.data(), d.length);
  const double command = decode(d.signals[tx_.command], payload);
  int request = 0;
  for (std::size_t i = 0; i < tx_.request_count; ++i) {
    const int bit = dbc::extract_bits(d.signals[tx_.request[i]].layout, payload) != 0 ? 1 : 0;
    request = i == 0 ? bit : (request == bit ? request : -1);
  }
  const TxGuardReason reason = judge(f, out, in, torque, command, request);
  ++stats_.frames;
  stats_.replaced_last = reason != TxGuardReason::kNone;
  double sent = command;
  bool sent_request = request == 1;
  if (stats_.replaced_last) {
    replace(f);
    ++stats_.interventions;
    ++stats_.by_reason[static_cast<std::size_t>(reason)];
    stats_.last_reason = reason;
    sent = kind_ == PortTxKind::kAngle && have_last_ ? last_command_ : 0.0;
    sent_request = false;
  }
  const dbc::E2ECheck e = dbc::verify_e2e(d.e2e, d.id, std::span<const std::uint8_t>(f.data.data(), d.length));
  have_last_ = true;
  last_request_ = sent_request;
  last_command_ = sent;
  last_counter_ = e.counter;
  // The real-time window (panda): a release, or the first frame, starts one at 0; a requesting frame once the
  // window's interval has passed (judged against it first) starts the next one at its own torque.
  const std::int64_t interval_ns = static_cast<std::int64_t>(tx_.rt_interval_ms) * 1'000'000;
  if (!sent_request || !have_rt_) {
    have_rt_ = true;
    rt_torque_ = 0.0;
    rt_start_ns_ = f.timestamp_ns;
  } else if (f.timestamp_ns - rt_start_ns_ > interval_ns) {
    rt_torque_ = sent;
    rt_start_ns_ = f.timestamp_ns;
  }
  return reason;
}

}  // namespace latctl::app
