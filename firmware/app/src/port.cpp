// The run-time vehicle port and the built-in port `latctl`.
#include "latctl/app/port.hpp"

#include <cmath>

#include "latctl/app/latctl_rx.hpp"
#include "latctl/dbc/latctl_messages.hpp"

namespace latctl::app {

namespace msg = dbc::latctl_if;

const char* to_string(PortInput input) noexcept {
  switch (input) {
    case PortInput::kSpeed: return "speed_mps";
    case PortInput::kYawRate: return "yaw_rate_rad_s";
    case PortInput::kSwa: return "swa_deg";
    case PortInput::kSwaRate: return "swa_rate_deg_s";
    case PortInput::kDriverTorque: return "driver_torque_nm";
    case PortInput::kEpsState: return "eps_state";
    case PortInput::kEngage: return "engage";
    case PortInput::kCount: break;
  }
  return "?";
}

PortGroup group_of(PortInput input) noexcept {
  switch (input) {
    case PortInput::kSpeed:
    case PortInput::kYawRate: return PortGroup::kVehicleDynamics;
    case PortInput::kEngage: return PortGroup::kRequest;
    case PortInput::kSwa:
    case PortInput::kSwaRate:
    case PortInput::kDriverTorque:
    case PortInput::kEpsState:
    case PortInput::kCount: break;
  }
  return PortGroup::kEps;
}

bool PortValueSet::contains(double v) const noexcept {
  for (std::size_t i = 0; i < count; ++i) {
    if (static_cast<double>(values[i]) == v) return true;
  }
  return false;
}

bool PortValueSet::add(std::int64_t v) noexcept {
  if (count >= values.size()) return false;
  values[count++] = v;
  return true;
}

void set_name(std::array<char, kMaxPortName>& field, std::string_view text) noexcept {
  field.fill('\0');
  const std::size_t n = text.size() < field.size() - 1 ? text.size() : field.size() - 1;
  for (std::size_t i = 0; i < n; ++i) field[i] = text[i];
}

std::uint8_t Port::find_bus(std::string_view bus_name) const noexcept {
  for (std::size_t i = 0; i < bus_count; ++i) {
    if (bus_name == bus_names[i].data()) return static_cast<std::uint8_t>(i);
  }
  return kNoIndex;
}

void Port::bind() noexcept {
  for (PortMessage& m : messages) m.desc.signals = std::span<const dbc::SignalDesc>(m.signals.data(), m.signal_count);
  PortMessage& t = tx_message.message;
  t.desc.signals = std::span<const dbc::SignalDesc>(t.signals.data(), t.signal_count);
}

std::uint8_t Port::add_message(std::string_view message_name, const dbc::MessageDesc& desc, std::uint8_t bus_index,
                               LaneRole lane) noexcept {
  if (message_count >= messages.size() || desc.signals.size() > kMaxPortSignals) return kNoIndex;
  PortMessage& m = messages[message_count];
  m = PortMessage{};
  m.desc = desc;
  for (std::size_t i = 0; i < desc.signals.size(); ++i) m.signals[i] = desc.signals[i];
  m.signal_count = static_cast<std::uint8_t>(desc.signals.size());
  m.bus = bus_index;
  m.lane = lane;
  m.group = lane == LaneRole::kNone ? PortGroup::kVehicleDynamics : PortGroup::kLane;
  set_name(m.name, message_name);
  m.desc.signals = std::span<const dbc::SignalDesc>(m.signals.data(), m.signal_count);
  return message_count++;
}

namespace {

template <typename M>
void term(Port& p, PortInput input, std::uint8_t message, std::size_t signal, std::string_view name, PortGroup group) {
  PortScalar& s = p.input(input);
  PortTerm& t = s.terms[s.count++];
  t.message = message;
  t.signal = M::kSignals[signal];
  set_name(t.signal_name, name);
  p.messages[message].group = group;
}

}  // namespace

Port latctl_port() noexcept {
  Port p;
  set_name(p.name, "latctl");
  p.bus_count = 1;
  set_name(p.bus_names[0], "can");
  // The table order of LatctlRx, so that per-message reports read as they always have.
  const std::uint8_t vd = p.add_message(msg::VehicleDynamics::kName, msg::VehicleDynamics::kDesc, 0);
  const std::uint8_t eps = p.add_message(msg::EpsStatus::kName, msg::EpsStatus::kDesc, 0);
  const std::uint8_t req = p.add_message(msg::LkaRequest::kName, msg::LkaRequest::kDesc, 0);
  (void)p.add_message(msg::LkaLeftLaneA::kName, msg::LkaLeftLaneA::kDesc, 0, LaneRole::kLeftA);
  (void)p.add_message(msg::LkaLeftLaneB::kName, msg::LkaLeftLaneB::kDesc, 0, LaneRole::kLeftB);
  (void)p.add_message(msg::LkaRightLaneA::kName, msg::LkaRightLaneA::kDesc, 0, LaneRole::kRightA);
  (void)p.add_message(msg::LkaRightLaneB::kName, msg::LkaRightLaneB::kDesc, 0, LaneRole::kRightB);
  p.has_lanes = true;

  using VD = msg::VehicleDynamics;
  using ES = msg::EpsStatus;
  using LR = msg::LkaRequest;
  term<VD>(p, PortInput::kSpeed, vd, VD::kVehicleSpeed, "VEHICLE_SPEED", PortGroup::kVehicleDynamics);
  term<VD>(p, PortInput::kYawRate, vd, VD::kYawRate, "YAW_RATE", PortGroup::kVehicleDynamics);
  term<ES>(p, PortInput::kSwa, eps, ES::kSteerAngle, "STEER_ANGLE", PortGroup::kEps);
  term<ES>(p, PortInput::kSwaRate, eps, ES::kSteerRate, "STEER_RATE", PortGroup::kEps);
  term<ES>(p, PortInput::kDriverTorque, eps, ES::kDriverTorque, "DRIVER_TORQUE", PortGroup::kEps);
  term<ES>(p, PortInput::kEpsState, eps, ES::kEpsState, "EPS_STATE", PortGroup::kEps);
  term<LR>(p, PortInput::kEngage, req, LR::kLkaSwitch, "LKA_SWITCH", PortGroup::kRequest);
  (void)p.eps_ready.add(static_cast<std::int64_t>(ES::EpsState::kReady));
  (void)p.eps_active.add(static_cast<std::int64_t>(ES::EpsState::kActive));
  (void)p.eps_fault.add(static_cast<std::int64_t>(ES::EpsState::kFault));
  (void)p.engage_on.add(1);

  p.tx = PortTxKind::kLatctlAngle;
  const auto own = latctl_command_ids();
  for (std::size_t i = 0; i < own.size(); ++i) p.own_tx_ids[i] = own[i];
  p.own_tx_count = static_cast<std::uint8_t>(own.size());
  return p;
}

std::array<RxSpec, kMaxRxMessages> port_rx_table(const Port& port, const RxTimeouts& t) noexcept {
  std::array<RxSpec, kMaxRxMessages> table{};
  for (std::size_t i = 0; i < port.message_count; ++i) {
    const PortMessage& m = port.messages[i];
    std::uint32_t periods = m.timeout_periods;
    if (periods == 0) {
      switch (m.group) {
        case PortGroup::kVehicleDynamics: periods = t.vehicle_dynamics_periods; break;
        case PortGroup::kEps: periods = t.eps_status_periods; break;
        case PortGroup::kRequest: periods = t.lka_request_periods; break;
        case PortGroup::kLane: periods = t.lane_periods; break;
      }
    }
    table[i] = {&m.desc, periods, m.bus};
  }
  return table;
}

}  // namespace latctl::app
