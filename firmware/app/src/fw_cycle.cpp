// The firmware cycle: RX checks and store, controller step, TX encoding, bus I/O.
#include "latctl/app/fw_cycle.hpp"

#include <cmath>

namespace latctl::app {

const char* describe(const FwConfigureResult& r) noexcept {
  switch (r.status) {
    case FwConfigureStatus::kOk: return "ok";
    case FwConfigureStatus::kController: return core::to_string(r.controller);
    case FwConfigureStatus::kRxTable: return to_string(r.rx);
    case FwConfigureStatus::kBadParams: return "max_rx_frames_per_cycle must be >= 1";
    case FwConfigureStatus::kTxGuard: return "the TX guard refused the command message or the limits";
    case FwConfigureStatus::kPortTx: return to_string(r.port_tx);
  }
  return "?";
}

FwConfigureResult FwCycle::configure(const core::VehicleParams& vehicle, const core::ControllerParams& params,
                                     const core::GainTable& table, const FwCycleParams& cycle) noexcept {
  if (cycle.max_rx_frames_per_cycle == 0) return configure_rest(core::ConfigureStatus::kOk, cycle);
  return configure_rest(controller_.configure(vehicle, params, table), cycle);
}

FwConfigureResult FwCycle::configure(const core::VehicleParams& vehicle, const core::ControllerParams& params,
                                     core::LateralLaw& law, const FwCycleParams& cycle) noexcept {
  if (cycle.max_rx_frames_per_cycle == 0) return configure_rest(core::ConfigureStatus::kOk, cycle);
  return configure_rest(controller_.configure(vehicle, params, law), cycle);
}

FwConfigureResult FwCycle::configure_rest(core::ConfigureStatus controller, const FwCycleParams& cycle) noexcept {
  FwConfigureResult r;
  if (cycle.max_rx_frames_per_cycle == 0) {
    r.status = FwConfigureStatus::kBadParams;
    return r;
  }
  r.controller = controller;
  if (r.controller != core::ConfigureStatus::kOk) {
    r.status = FwConfigureStatus::kController;
    return r;
  }
  // The checker and the store point into this object's copy of the port.
  params_ = cycle;
  port_ = cycle.port != nullptr ? *cycle.port : latctl_port();
  params_.port = nullptr;
  const auto rx_table = port_rx_table(port_, params_.timeouts);
  r.rx = rx_.configure(std::span<const RxSpec>(rx_table.data(), port_.message_count), params_.e2e, port_.own_ids());
  if (r.rx != RxTableStatus::kOk) {
    r.status = FwConfigureStatus::kRxTable;
    return r;
  }
  // The guard's limits from the same vehicle and [controller] data, the wire quantum from the command signal's DBC
  // factor; the controller's limiter quantises to that same quantum, so the limits hold on the wire.
  if (guard_.configure(latctl_steering_command(), guard_limits(controller_.vehicle(), controller_.params())) !=
          TxGuardConfigStatus::kOk ||
      !controller_.set_command_quantum(guard_.quantum_deg() * core::kRadPerDeg)) {
    r.status = FwConfigureStatus::kTxGuard;
    return r;
  }
  if (port_.car_command()) {
    r.port_tx = port_tx_.configure(port_, period_ns());
    if (r.port_tx == PortTxConfigStatus::kOk && !port_guard_.configure(port_))
      r.port_tx = PortTxConfigStatus::kBadLimits;
    if (r.port_tx != PortTxConfigStatus::kOk) {
      r.status = FwConfigureStatus::kPortTx;
      return r;
    }
    // An angle port's wire quantum is its angle signal's; the controller's limiter rounds to it.
    if (port_.tx == PortTxKind::kAngle && !controller_.set_command_quantum(port_tx_.quantum() * core::kRadPerDeg)) {
      r.status = FwConfigureStatus::kTxGuard;
      return r;
    }
  }
  store_.configure(params_.store, port_);
  ring_.assign(cycle.max_rx_frames_per_cycle, hal::CanFrame{});  // start-up: the only allocation of the cycle
  start(0);
  return r;
}

std::int64_t FwCycle::period_ns() const noexcept { return std::llround(controller_.params().nominal_period_s * 1e9); }

void FwCycle::start(std::int64_t epoch_ns) noexcept {
  epoch_ns_ = epoch_ns;
  controller_.reset();
  rx_.reset();
  store_.reset();
  encoder_.reset();
  guard_.reset();
  port_tx_.reset();
  port_guard_.reset();
  eps_torque_ = {};
  inputs_ = core::Inputs{};
  outputs_ = core::Outputs{};
  last_mode_ = core::Mode::kOff;
  tx_ = {};
  send_stats_ = {};
  counters_ = {};
  dropped_before_ = 0;
}

RxResult FwCycle::receive(const hal::CanFrame& frame, std::int64_t rx_time_ns) noexcept {
  const RxChecker::Verdict v = rx_.check(frame, rx_time_ns);
  if (v.result == RxResult::kAccepted) store_.accept(v.index, frame, rx_time_ns);
  return v.result;
}

const TxFrames& FwCycle::step(std::int64_t now_ns, const LoopReport& loop) noexcept {
  rx_.update(now_ns);
  store_.fill(rx_, now_ns, epoch_ns_, inputs_);
  controller_.step(inputs_, outputs_);
  if (port_.car_command()) {
    car_command(now_ns);
  } else {
    encoder_.steering_command(outputs_, true, now_ns, tx_.steering_command);
    (void)guard_.check(tx_.steering_command, outputs_, inputs_);
    encoder_.status(outputs_, loop, now_ns, tx_.status);
    encoder_.safety(guard_.stats(), rx_.relay_malfunction(), rx_.e2e_score_max(), now_ns, tx_.safety);
  }

  ++counters_.cycles;
  const auto mode = static_cast<std::size_t>(outputs_.mode);
  if (mode < counters_.cycles_in_mode.size()) ++counters_.cycles_in_mode[mode];
  if (counters_.cycles > 1 && outputs_.mode != last_mode_) ++counters_.mode_transitions;
  last_mode_ = outputs_.mode;
  for (std::size_t b = 0; b < counters_.cycles_with_fault_bit.size(); ++b) {
    if (((static_cast<unsigned>(outputs_.fault_bits) >> b) & 1U) != 0U) ++counters_.cycles_with_fault_bit[b];
  }
  return tx_;
}

void FwCycle::car_command(std::int64_t now_ns) noexcept {
  const PortScalar& torque = port_.tx_message.eps_torque;
  eps_torque_.valid = store_.has_value(torque) && store_.health(torque, rx_, now_ns) == core::Health::kFresh;
  eps_torque_.value = eps_torque_.valid ? store_.value(torque) : 0.0;
  tx_.car_command_due = port_tx_.step(outputs_, inputs_, eps_torque_, now_ns, tx_.car_command);
  if (tx_.car_command_due) (void)port_guard_.check(tx_.car_command, outputs_, inputs_, eps_torque_);
}

const hal::CanFrame& FwCycle::release(std::int64_t now_ns) noexcept {
  if (port_.car_command()) {
    port_tx_.release(inputs_, now_ns, tx_.car_command);
    core::Outputs released = outputs_;
    released.steer_request = false;
    (void)port_guard_.check(tx_.car_command, released, inputs_, eps_torque_);
    return tx_.car_command;
  }
  encoder_.steering_command(outputs_, false, now_ns, tx_.steering_command);
  (void)guard_.check(tx_.steering_command, outputs_, inputs_);
  return tx_.steering_command;
}

void FwCycle::run(hal::CanBus& bus, std::int64_t now_ns, const LoopReport& loop,
                  std::int64_t rx_clock_offset_ns) noexcept {
  // Read up to kRxDrainFactor x the limit, keeping the newest `limit` frames in a ring; then check those in order.
  const std::size_t limit = ring_.size();
  std::size_t drain = limit * kRxDrainFactor;
  std::size_t head = 0;
  std::size_t count = 0;
  bool more = true;
  while (drain > 0 && more) {
    const std::size_t want = drain < batch_.size() ? drain : batch_.size();
    const std::size_t n = bus.receive(std::span<hal::CanFrame>(batch_.data(), want));
    for (std::size_t i = 0; i < n; ++i) {
      if (count < limit) {
        ring_[(head + count) % limit] = batch_[i];
        ++count;
      } else {
        ring_[head] = batch_[i];  // overwrite the oldest
        head = (head + 1) % limit;
        ++counters_.frames_dropped_backlog;
      }
    }
    counters_.frames_drained += n;
    drain -= n;
    more = n == want;
  }
  if (more || counters_.frames_dropped_backlog != dropped_before_) ++counters_.cycles_with_backlog;
  dropped_before_ = counters_.frames_dropped_backlog;
  for (std::size_t k = 0; k < count; ++k) {
    const hal::CanFrame& f = ring_[(head + k) % limit];
    std::int64_t t = f.timestamp_ns - rx_clock_offset_ns;
    if (t > now_ns) {
      ++counters_.frames_future_stamped;
      t = now_ns;
    }
    (void)receive(f, t);
  }

  const TxFrames& tx = step(now_ns, loop);
  if (!transmits()) return;
  if (port_.car_command()) {
    if (tx.car_command_due) send(bus, tx.car_command);
    return;
  }
  send(bus, tx.steering_command);
  send(bus, tx.status);
  send(bus, tx.safety);
}

void FwCycle::send_release(hal::CanBus& bus, std::int64_t now_ns) noexcept {
  const hal::CanFrame& f = release(now_ns);
  if (transmits()) send(bus, f);
}

void FwCycle::send(hal::CanBus& bus, const hal::CanFrame& f) noexcept {
  switch (bus.send(f)) {
    case hal::SendResult::kSent: ++send_stats_.sent; return;
    case hal::SendResult::kDropped: ++send_stats_.dropped; return;
    case hal::SendResult::kNotActive: ++send_stats_.not_active; return;
    case hal::SendResult::kBusFault: ++send_stats_.bus_fault; return;
    case hal::SendResult::kInvalid: ++send_stats_.invalid; return;
  }
}

}  // namespace latctl::app
