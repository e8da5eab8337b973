// The car port's command message (port_tx.hpp has the rules).
#include "latctl/app/port_tx.hpp"

#include <cmath>
#include <span>

#include "latctl/dbc/codec.hpp"
#include "latctl/dbc/e2e.hpp"

namespace latctl::app {

namespace {

bool finite_positive(double v) noexcept { return std::isfinite(v) && v > 0.0; }

// v at x, linear between the breakpoints, constant outside.
double interpolate(const std::array<double, kMaxRatePoints>& xs, const std::array<double, kMaxRatePoints>& ys,
                   std::size_t n, double x) noexcept {
  if (x <= xs[0]) return ys[0];
  for (std::size_t i = 1; i < n; ++i) {
    if (x <= xs[i]) return ys[i - 1] + (ys[i] - ys[i - 1]) * (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
  }
  return ys[n - 1];
}

}  // namespace

const char* to_string(PortTxConfigStatus s) noexcept {
  switch (s) {
    case PortTxConfigStatus::kOk: return "ok";
    case PortTxConfigStatus::kNotCarPort: return "the port sends no car command message";
    case PortTxConfigStatus::kBadMessage: return "the port's command message is not usable (E2E, signals)";
    case PortTxConfigStatus::kBadPeriod: return "the command message's period is not a whole number of loop periods";
    case PortTxConfigStatus::kBadLimits: return "the port's steering limits or torque-loop gains are not valid";
  }
  return "?";
}

double port_angle_rate_deg(const PortTx& tx, double speed_mps, bool growing) noexcept {
  const auto& ys = growing ? tx.rate_up_deg : tx.rate_down_deg;
  if (tx.rate_points == 0) return 0.0;
  if (!std::isfinite(speed_mps) || speed_mps < 0.0) return ys[tx.rate_points - 1];
  return interpolate(tx.rate_speeds_mps, ys, tx.rate_points, speed_mps);
}

PortTxConfigStatus PortTxStage::configure(const Port& port, std::int64_t loop_period_ns) noexcept {
  configured_ = false;
  if (!port.car_command()) return PortTxConfigStatus::kNotCarPort;
  tx_ = port.tx_message;
  tx_.message.desc.signals = std::span<const dbc::SignalDesc>(tx_.message.signals.data(), tx_.message.signal_count);
  kind_ = port.tx;
  const dbc::MessageDesc& d = tx_.message.desc;
  const std::size_t n = d.signals.size();
  bool ok = d.e2e.profile != dbc::E2EProfile::kNone && dbc::e2e_is_valid(d.e2e, d.length) && tx_.command < n &&
            tx_.request_count >= 1 && finite_positive(d.signals[tx_.command].factor);
  for (std::size_t i = 0; ok && i < tx_.request_count; ++i) ok = tx_.request[i] < n;
  for (std::size_t i = 0; ok && i < tx_.constant_count; ++i) ok = tx_.constants[i].signal < n;
  for (std::size_t i = 0; ok && i < tx_.while_request_count; ++i) ok = tx_.while_request[i].signal < n;
  if (!ok) return PortTxConfigStatus::kBadMessage;
  const std::int64_t period_ns = static_cast<std::int64_t>(tx_.period_ms) * 1'000'000;
  if (loop_period_ns <= 0 || period_ns <= 0 || period_ns % loop_period_ns != 0) return PortTxConfigStatus::kBadPeriod;
  every_ = static_cast<std::uint32_t>(period_ns / loop_period_ns);
  frame_dt_s_ = static_cast<double>(period_ns) * 1e-9;
  quantum_ = d.signals[tx_.command].factor;
  if (kind_ == PortTxKind::kAngle) {
    bool limits = finite_positive(tx_.max_angle_deg) && tx_.rate_points >= 1 && tx_.rate_points <= kMaxRatePoints;
    for (std::size_t i = 0; limits && i < tx_.rate_points; ++i) {
      limits = std::isfinite(tx_.rate_speeds_mps[i]) && finite_positive(tx_.rate_up_deg[i]) &&
               finite_positive(tx_.rate_down_deg[i]) && tx_.rate_up_deg[i] >= quantum_ &&
               tx_.rate_down_deg[i] >= quantum_ && (i == 0 || tx_.rate_speeds_mps[i] > tx_.rate_speeds_mps[i - 1]);
    }
    if (!limits) return PortTxConfigStatus::kBadLimits;
  } else {
    // Whole command units, as the wire carries them: the limits are integers.
    const core::TorqueLoopParams& p = tx_.torque;
    const bool whole = quantum_ == 1.0 && p.max == std::floor(p.max) &&
                       p.rate_up_per_frame == std::floor(p.rate_up_per_frame) &&
                       p.rate_down_per_frame == std::floor(p.rate_down_per_frame);
    if (!whole || !loop_.configure(p)) return PortTxConfigStatus::kBadLimits;
  }
  configured_ = true;
  reset();
  return PortTxConfigStatus::kOk;
}

void PortTxStage::reset() noexcept {
  loop_.reset();
  cycle_ = 0;
  counter_ = 0;
  last_request_ = false;
  last_command_ = 0.0;
  stats_ = {};
}

double PortTxStage::angle_command(const core::Outputs& out, const core::Inputs& in, bool& request) noexcept {
  const bool measured = in.eps_health == core::Health::kFresh && std::isfinite(in.swa_meas_deg);
  const double q = quantum_;
  const double meas_q = measured ? std::nearbyint(in.swa_meas_deg / q) * q : last_command_;
  if (!request) return meas_q;
  if (!measured) {
    ++stats_.release_no_measured;
    request = false;
    return last_command_;
  }
  if (!std::isfinite(out.swa_cmd_deg)) {
    ++stats_.encode_failures;
    request = false;
    return meas_q;
  }
  // Rate-limit against the last frame sent, or the measured angle when this frame starts a request.
  const double prev = last_request_ ? last_command_ : meas_q;
  const double target = out.swa_cmd_deg;
  const bool growing = prev * target >= 0.0 && std::fabs(target) > std::fabs(prev);
  const double speed = in.speed_health == core::Health::kFresh ? in.speed_mps : -1.0;
  const double step = port_angle_rate_deg(tx_, speed, growing);
  double a = target;
  if (a > prev + step) a = prev + step;
  if (a < prev - step) a = prev - step;
  if (a > tx_.max_angle_deg) a = tx_.max_angle_deg;
  if (a < -tx_.max_angle_deg) a = -tx_.max_angle_deg;
  // A whole number of quanta, toward the previous frame where rounding would leave the allowed band.
  double w = std::nearbyint(a / q) * q;
  const double hi = (prev + step < tx_.max_angle_deg ? prev + step : tx_.max_angle_deg);
  const double lo = (prev - step > -tx_.max_angle_deg ? prev - step : -tx_.max_angle_deg);
  if (w > hi) w = std::floor(hi / q) * q;
  if (w < lo) w = std::ceil(lo / q) * q;
  if (std::fabs(w - target) > 0.5 * q) ++stats_.limited;
  return w;
}

double PortTxStage::torque_command(const core::Outputs& out, const core::Inputs& in, const MeasuredTorque& torque,
                                   bool& request) noexcept {
  const bool measured = in.eps_health == core::Health::kFresh && std::isfinite(in.swa_meas_deg) &&
                        std::isfinite(in.swa_rate_meas_deg_s) &&
                        (tx_.torque.max_error_to_measured <= 0.0 || torque.valid);
  if (request && !measured) {
    ++stats_.release_no_measured;
    request = false;
  }
  if (request && !std::isfinite(out.swa_cmd_deg)) {
    ++stats_.encode_failures;
    request = false;
  }
  core::TorqueLoopInput li;
  li.request = request;
  li.swa_cmd_deg = out.swa_cmd_deg;
  li.swa_meas_deg = in.swa_meas_deg;
  li.swa_rate_meas_deg_s = in.swa_rate_meas_deg_s;
  li.eps_torque_meas = torque.value;
  li.dt_s = last_request_ ? frame_dt_s_ : 0.0;
  const core::TorqueLoopOutput o = loop_.step(li);
  if (request && o.limited) ++stats_.limited;
  if (request && o.measured_limited) ++stats_.measured_limited;
  return o.command;
}

bool PortTxStage::step(const core::Outputs& out, const core::Inputs& in, const MeasuredTorque& torque,
                       std::int64_t t_ns, hal::CanFrame& frame) noexcept {
  if (!configured_) return false;
  const bool due = cycle_ % every_ == 0;
  ++cycle_;
  if (!due) return false;
  bool request = out.steer_request;
  const double command =
      kind_ == PortTxKind::kAngle ? angle_command(out, in, request) : torque_command(out, in, torque, request);
  encode(request, command, frame, t_ns);
  return true;
}

void PortTxStage::release(const core::Inputs& in, std::int64_t t_ns, hal::CanFrame& frame) noexcept {
  if (!configured_) return;
  bool request = false;
  core::Outputs none{};
  const double command = kind_ == PortTxKind::kAngle ? angle_command(none, in, request) : 0.0;
  if (kind_ == PortTxKind::kTorque) loop_.reset();
  encode(false, command, frame, t_ns);
}

void PortTxStage::encode(bool request, double command, hal::CanFrame& f, std::int64_t t_ns) noexcept {
  const dbc::MessageDesc& d = tx_.message.desc;
  f = hal::CanFrame{};
  f.timestamp_ns = t_ns;
  f.id = d.id;
  f.extended = d.extended;
  f.len = d.length;
  const std::span<std::uint8_t> payload(f.data.data(), d.length);
  for (std::size_t i = 0; i < tx_.constant_count; ++i)
    (void)dbc::encode_signal(d.signals[tx_.constants[i].signal], tx_.constants[i].value, payload);
  for (std::size_t i = 0; i < tx_.while_request_count; ++i) {
    const PortTxConstant& c = tx_.while_request[i];
    (void)dbc::encode_signal(d.signals[c.signal], request ? c.value : 0.0, payload);
  }
  const dbc::EncodeResult r = dbc::encode_signal(d.signals[tx_.command], command, payload);
  if (!r.ok() || (r.saturated && request)) {
    // The car would follow another value than the one the limits approved: release at a value it can carry.
    ++stats_.encode_failures;
    request = false;
    command = kind_ == PortTxKind::kAngle && r.ok() ? command : 0.0;
    (void)dbc::encode_signal(d.signals[tx_.command], command, payload);
    for (std::size_t i = 0; i < tx_.while_request_count; ++i)
      (void)dbc::encode_signal(d.signals[tx_.while_request[i].signal], 0.0, payload);
    if (kind_ == PortTxKind::kTorque) loop_.reset();
  }
  for (std::size_t i = 0; i < tx_.request_count; ++i)
    (void)dbc::encode_signal(d.signals[tx_.request[i]], request ? 1.0 : 0.0, payload);
  (void)dbc::fill_e2e(d.e2e, d.id, counter_, payload);
  counter_ = static_cast<std::uint8_t>((counter_ + 1U) % dbc::counter_modulus(d.e2e));
  ++stats_.frames;
  if (request) ++stats_.requesting;
  last_request_ = request;
  last_command_ = command;
}

}  // namespace latctl::app
