// STEERING_COMMAND and LATCTL_STATUS encoding.
#include "latctl/app/tx_encoder.hpp"

#include "latctl/dbc/e2e.hpp"
#include "latctl/dbc/latctl_messages.hpp"

namespace latctl::app {

namespace msg = dbc::latctl_if;

namespace {

void frame_header(std::uint32_t id, std::uint8_t len, std::int64_t t_ns, hal::CanFrame& f) noexcept {
  f = hal::CanFrame{};
  f.timestamp_ns = t_ns;
  f.id = id;
  f.len = len;
}

}  // namespace

void TxEncoder::reset() noexcept {
  counter_ = 0;
  stats_ = {};
}

void TxEncoder::steering_command(const core::Outputs& out, bool allow_request, std::int64_t t_ns,
                                 hal::CanFrame& f) noexcept {
  frame_header(msg::SteeringCommand::kId, msg::SteeringCommand::kLength, t_ns, f);
  const std::span<std::uint8_t> payload(f.data.data(), msg::SteeringCommand::kLength);
  msg::SteeringCommand m;
  m.steer_request = allow_request && out.steer_request;
  m.steer_angle_cmd_deg = out.swa_cmd_deg;
  dbc::EncodeReport r = msg::encode(m, counter_, payload);
  if (!r.ok()) {
    ++stats_.command_encode_failures;
    m.steer_request = false;
    m.steer_angle_cmd_deg = 0.0;
    r = msg::encode(m, counter_, payload);
  } else if (r.saturated() && m.steer_request) {
    // The EPS would follow an angle other than the one the limiter approved: hand the wheel back instead.
    ++stats_.command_saturations;
    m.steer_request = false;
    r = msg::encode(m, counter_, payload);
  }
  counter_ = dbc::next_counter(counter_);
  ++stats_.steering_commands;
}

void TxEncoder::status(const core::Outputs& out, const LoopReport& loop, std::int64_t t_ns, hal::CanFrame& f) noexcept {
  frame_header(msg::LatctlStatus::kId, msg::LatctlStatus::kLength, t_ns, f);
  msg::LatctlStatus m;
  m.mode = static_cast<msg::LatctlStatus::Mode>(static_cast<std::uint8_t>(out.mode));
  m.loop_overruns = static_cast<std::uint8_t>(loop.overruns > 255 ? 255 : loop.overruns);
  m.fault_bits = out.fault_bits;
  m.lateral_error_m = out.diag.e_d_m;
  m.heading_error_rad = out.diag.e_phi_rad;
  m.wakeup_latency_max_us = static_cast<double>(loop.max_wakeup_latency_ns > 0 ? loop.max_wakeup_latency_ns : 0) * 1e-3;
  dbc::EncodeReport r = msg::encode(m, std::span<std::uint8_t>(f.data.data(), msg::LatctlStatus::kLength));
  if (!r.ok()) {
    // Only a non-finite diagnostic can fail here: send it as 0 rather than drop the status.
    m.lateral_error_m = 0.0;
    m.heading_error_rad = 0.0;
    r = msg::encode(m, std::span<std::uint8_t>(f.data.data(), msg::LatctlStatus::kLength));
  }
  if (r.saturated()) ++stats_.status_saturations;
  ++stats_.status_frames;
}

void TxEncoder::safety(const TxGuardStats& guard, bool relay_malfunction, std::uint32_t e2e_score_max,
                       std::int64_t t_ns, hal::CanFrame& f) noexcept {
  frame_header(msg::LatctlSafety::kId, msg::LatctlSafety::kLength, t_ns, f);
  msg::LatctlSafety m;
  m.tx_guard_interventions = static_cast<std::uint16_t>(guard.interventions > 65535 ? 65535 : guard.interventions);
  using Reason = msg::LatctlSafety::TxGuardLastReason;
  m.tx_guard_last_reason = static_cast<Reason>(static_cast<std::uint8_t>(guard.last_reason));
  m.tx_guard_replaced = guard.replaced_last;
  m.relay_malfunction = relay_malfunction;
  m.rx_e2e_score_max = static_cast<std::uint8_t>(e2e_score_max > 255 ? 255 : e2e_score_max);
  (void)msg::encode(m, std::span<std::uint8_t>(f.data.data(), msg::LatctlSafety::kLength));
  ++stats_.safety_frames;
}

}  // namespace latctl::app
