// The vehicle side of a car port's bus (port_vehicle.hpp).
#include "latctl/sim/port_vehicle.hpp"

#include <cmath>
#include <span>
#include <stdexcept>
#include <variant>

#include "latctl/core/types.hpp"
#include "latctl/dbc/codec.hpp"
#include "latctl/dbc/e2e.hpp"

namespace latctl::sim {

namespace {

double clamp(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

// The signal values that make the formula give y: a mean sets each to the same value, a sum fills them in order.
std::vector<double> invert(const app::PortScalar& sc, double y) {
  std::vector<double> s(sc.count, 0.0);
  const double z = (y - sc.offset) / sc.scale;
  bool mean = sc.count > 1;
  for (std::size_t i = 0; i < sc.count; ++i) mean = mean && sc.terms[i].weight == 1.0 / sc.count;
  if (mean) {
    for (double& v : s) v = z;
    return s;
  }
  double rest = z;
  for (std::size_t i = 0; i < sc.count; ++i) {
    const app::PortTerm& t = sc.terms[i];
    double v = rest / t.weight;
    if (i + 1 < sc.count) {
      const dbc::SignalDesc& d = t.signal;
      v = std::nearbyint((v - d.offset) / d.factor) * d.factor + d.offset;
      v = clamp(v, d.minimum, d.maximum);
    }
    s[i] = v;
    rest -= t.weight * v;
  }
  return s;
}

std::int64_t first_not_in(const app::PortValueSet& set) {
  for (std::int64_t v = 0;; ++v) {
    if (!set.contains(static_cast<double>(v))) return v;
  }
}

}  // namespace

PortVehicle::PortVehicle(const app::Port& port) : port_(port) {
  if (!port_.car_command())
    throw std::invalid_argument("PortVehicle: the port " + std::string(port_.port_name()) +
                                " sends no car command message");
  next_due_ns_.assign(port_.message_count, 0);
  counters_.assign(port_.message_count, 0);
}

bool PortVehicle::value_of(app::PortInput input, double& v) const {
  using I = app::PortInput;
  switch (input) {
    case I::kSpeed:
      if (!latest_.motion) return false;
      v = latest_.motion->speed_mps;
      return true;
    case I::kYawRate:
      if (!latest_.motion) return false;
      v = latest_.motion->yaw_rate_rad_s;
      return true;
    case I::kSwa:
      if (!latest_.eps) return false;
      v = latest_.eps->swa_rad * core::kDegPerRad;
      return true;
    case I::kSwaRate:
      if (!latest_.eps) return false;
      v = latest_.eps->swa_rate_rad_s * core::kDegPerRad;
      return true;
    case I::kDriverTorque:
      if (!latest_.eps) return false;
      v = latest_.eps->driver_torque_nm;
      return true;
    case I::kEpsState: {
      if (!latest_.eps) return false;
      const bool fault = latest_.eps->state == plant::EpsState::kFault;
      const app::PortValueSet& set = fault && port_.eps_fault.count > 0 ? port_.eps_fault : port_.eps_ready;
      v = static_cast<double>(fault && port_.eps_fault.count == 0 ? first_not_in(port_.eps_ready) : set.values[0]);
      return true;
    }
    case I::kEngage:
      if (!latest_.lka) return false;
      v = static_cast<double>(latest_.lka->on ? port_.engage_on.values[0] : first_not_in(port_.engage_on));
      return true;
    case I::kCount: break;
  }
  return false;
}

void PortVehicle::take(const plant::SensorMessage& message, std::vector<hal::CanFrame>& out) {
  std::visit(
      [&](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, plant::MotionSample>) {
          latest_.motion = m;
        } else if constexpr (std::is_same_v<T, plant::EpsSample>) {
          latest_.eps = m;
        } else if constexpr (std::is_same_v<T, plant::LkaSwitchSample>) {
          latest_.lka = m;
        } else {
          if (!port_.has_lanes) return;
          std::uint8_t bus = 0;
          for (std::size_t i = 0; i < port_.message_count; ++i) {
            if (port_.messages[i].lane != app::LaneRole::kNone) bus = port_.messages[i].bus;
          }
          const std::size_t first = out.size();
          lanes_.encode(message, out);
          for (std::size_t i = first; i < out.size(); ++i) out[i].bus = bus;
          stats_.frames += out.size() - first;
        }
      },
      message);
}

void PortVehicle::encode_message(std::size_t index, std::int64_t t_ns, std::vector<hal::CanFrame>& out) {
  const app::PortMessage& pm = port_.messages[index];
  hal::CanFrame f;
  f.timestamp_ns = t_ns;
  f.id = pm.desc.id;
  f.extended = pm.desc.extended;
  f.len = pm.desc.length;
  f.bus = pm.bus;
  const std::span<std::uint8_t> payload(f.data.data(), pm.desc.length);
  // Every formula that reads this message: the inputs, and a torque port's measured EPS torque.
  std::vector<std::pair<const app::PortScalar*, double>> formulas;
  for (std::size_t k = 0; k < app::kPortInputCount; ++k) {
    const auto input = static_cast<app::PortInput>(k);
    const app::PortScalar& sc = port_.input(input);
    bool reads = false;
    for (std::size_t t = 0; t < sc.count; ++t) reads = reads || sc.terms[t].message == index;
    if (!reads) continue;
    double v = 0.0;
    if (!value_of(input, v)) return;  // not yet sampled: the message waits
    formulas.emplace_back(&sc, v);
  }
  const app::PortScalar& torque = port_.tx_message.eps_torque;
  for (std::size_t t = 0; t < torque.count; ++t) {
    if (torque.terms[t].message != index) continue;
    if (!latest_.eps) return;
    formulas.emplace_back(&torque, latest_.eps->motor_torque_fraction * port_.tx_message.torque.max);
    break;
  }
  for (const auto& [sc, y] : formulas) {
    const std::vector<double> s = invert(*sc, y);
    for (std::size_t t = 0; t < sc->count; ++t) {
      if (sc->terms[t].message == index) (void)dbc::encode_signal(sc->terms[t].signal, s[t], payload);
    }
  }
  (void)dbc::fill_e2e(pm.desc.e2e, pm.desc.id, counters_[index], payload);
  counters_[index] = static_cast<std::uint8_t>((counters_[index] + 1U) % dbc::counter_modulus(pm.desc.e2e));
  // What the firmware will read back for the trace's bus columns.
  for (const auto& [sc, y] : formulas) {
    double back = 0.0;
    bool here = true;
    for (std::size_t t = 0; t < sc->count; ++t) {
      here = here && sc->terms[t].message == index;
      back += sc->terms[t].weight * dbc::decode_signal(sc->terms[t].signal, payload).value;
    }
    if (!here) continue;
    back = sc->scale * back + sc->offset;
    if (sc == &port_.input(app::PortInput::kSpeed)) sent_speed_mps_ = back;
    if (sc == &port_.input(app::PortInput::kSwa)) sent_swa_deg_ = back;
  }
  out.push_back(f);
  ++stats_.frames;
}

void PortVehicle::publish_due(std::int64_t now_ns, std::vector<hal::CanFrame>& out) {
  for (;;) {
    // The earliest due message first, so the frames leave in time order.
    std::size_t next = port_.message_count;
    for (std::size_t i = 0; i < port_.message_count; ++i) {
      if (port_.messages[i].lane != app::LaneRole::kNone) continue;
      if (next_due_ns_[i] <= now_ns && (next == port_.message_count || next_due_ns_[i] < next_due_ns_[next])) next = i;
    }
    if (next == port_.message_count) return;
    encode_message(next, next_due_ns_[next], out);
    next_due_ns_[next] += static_cast<std::int64_t>(port_.messages[next].desc.cycle_time_ms) * 1'000'000;
  }
}

void PortVehicle::read(const hal::CanFrame& f) {
  const app::PortTx& tx = port_.tx_message;
  const dbc::MessageDesc& d = tx.message.desc;
  if (f.bus != 0 || f.extended != d.extended || f.id != d.id || f.remote || f.error || f.fd) {
    ++stats_.ignored;
    return;
  }
  const std::span<const std::uint8_t> payload(f.data.data(), d.length);
  const dbc::E2ECheck e = f.len == d.length ? dbc::verify_e2e(d.e2e, d.id, payload) : dbc::E2ECheck{};
  if (!e.usable || !e.checksum_ok) {
    ++stats_.bad_commands;
    return;
  }
  if (have_counter_ && dbc::has_counter(d.e2e) && e.counter != (last_counter_ + 1U) % dbc::counter_modulus(d.e2e))
    ++stats_.counter_errors;
  have_counter_ = true;
  last_counter_ = e.counter;
  bool request = true;
  for (std::size_t i = 0; i < tx.request_count; ++i)
    request = request && dbc::decode_signal(d.signals[tx.request[i]], payload).value != 0.0;
  command_.valid = true;
  command_.time_ns = f.timestamp_ns;
  command_.request = request;
  command_.value = dbc::decode_signal(d.signals[tx.command], payload).value;
  command_.fraction = port_.tx == app::PortTxKind::kTorque ? command_.value / tx.torque.max : 0.0;
  ++stats_.commands;
}

}  // namespace latctl::sim
