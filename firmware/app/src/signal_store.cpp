// Latest-value store: typed decode of accepted frames, lane A/B assembly, and the Inputs of one cycle.
#include "latctl/app/signal_store.hpp"

#include <limits>

#include "latctl/dbc/lane_convention.hpp"
#include "latctl/dbc/latctl_messages.hpp"

namespace latctl::app {

namespace msg = dbc::latctl_if;

namespace {

std::span<const std::uint8_t> payload_of(const hal::CanFrame& f) noexcept { return {f.data.data(), f.len}; }

double seconds_since(std::int64_t t_ns, std::int64_t epoch_ns) noexcept {
  return static_cast<double>(t_ns - epoch_ns) * 1e-9;
}

template <typename A>
void decode_half_a(const hal::CanFrame& f, std::int64_t t, auto& half) noexcept {
  A m;
  (void)msg::decode(payload_of(f), m);
  half.pending = true;
  half.time_ns = t;
  half.c0_m = m.position_c0_m;
  half.c2_per_m = m.curvature_c2_per_m;
  half.c3_per_m2 = m.curvature_derivative_c3_per_m2;
  half.quality = m.quality;
}

template <typename B>
void decode_half_b(const hal::CanFrame& f, std::int64_t t, auto& half) noexcept {
  B m;
  (void)msg::decode(payload_of(f), m);
  half.pending = true;
  half.time_ns = t;
  half.c1_rad = m.heading_angle_c1_rad;
  // Without the availability bit the range means nothing: 0 m, which no line passes as usable.
  half.view_range_m = m.view_range_availability ? m.view_range_m : 0.0;
}

}  // namespace

const char* to_string(SignalId s) noexcept {
  switch (s) {
    case SignalId::kSpeed: return "speed";
    case SignalId::kYawRate: return "yaw_rate";
    case SignalId::kSwaMeas: return "swa_meas";
    case SignalId::kSwaRate: return "swa_rate";
    case SignalId::kDriverTorque: return "driver_torque";
    case SignalId::kEpsState: return "eps_state";
    case SignalId::kLkaSwitch: return "lka_switch";
    case SignalId::kLeftLane: return "left_lane";
    case SignalId::kRightLane: return "right_lane";
    case SignalId::kCount: break;
  }
  return "?";
}

namespace {

PortInput to_input(SignalId s) noexcept {
  switch (s) {
    case SignalId::kSpeed: return PortInput::kSpeed;
    case SignalId::kYawRate: return PortInput::kYawRate;
    case SignalId::kSwaMeas: return PortInput::kSwa;
    case SignalId::kSwaRate: return PortInput::kSwaRate;
    case SignalId::kDriverTorque: return PortInput::kDriverTorque;
    case SignalId::kEpsState: return PortInput::kEpsState;
    case SignalId::kLkaSwitch: return PortInput::kEngage;
    case SignalId::kLeftLane:
    case SignalId::kRightLane:
    case SignalId::kCount: break;
  }
  return PortInput::kCount;
}

}  // namespace

void SignalStore::configure(const StoreParams& params, const Port& port) noexcept {
  params_ = params;
  port_ = &port;
  reset();
}

void SignalStore::reset() noexcept {
  slots_ = {};
  lanes_ = {};
}

void SignalStore::accept(std::uint8_t index, const hal::CanFrame& f, std::int64_t t) noexcept {
  if (port_ == nullptr || index >= port_->message_count) return;
  Slot& slot = slots_[index];
  slot.valid = true;
  slot.time_ns = t;
  slot.len = f.len < slot.payload.size() ? f.len : static_cast<std::uint8_t>(slot.payload.size());
  for (std::size_t i = 0; i < slot.len; ++i) slot.payload[i] = f.data[i];
  switch (port_->messages[index].lane) {
    case LaneRole::kNone: return;
    case LaneRole::kLeftA: {
      HalfA a;
      decode_half_a<msg::LkaLeftLaneA>(f, t, a);
      lane_half_a(lanes_[0], a);
      return;
    }
    case LaneRole::kLeftB: {
      HalfB b;
      decode_half_b<msg::LkaLeftLaneB>(f, t, b);
      lane_half_b(lanes_[0], b);
      return;
    }
    case LaneRole::kRightA: {
      HalfA a;
      decode_half_a<msg::LkaRightLaneA>(f, t, a);
      lane_half_a(lanes_[1], a);
      return;
    }
    case LaneRole::kRightB: {
      HalfB b;
      decode_half_b<msg::LkaRightLaneB>(f, t, b);
      lane_half_b(lanes_[1], b);
      return;
    }
  }
}

const PortScalar* SignalStore::scalar(SignalId s) const noexcept {
  const PortInput input = to_input(s);
  if (port_ == nullptr || input == PortInput::kCount) return nullptr;
  const PortScalar& sc = port_->input(input);
  return sc.count == 0 ? nullptr : &sc;
}

bool SignalStore::has_value(SignalId s) const noexcept {
  const PortScalar* sc = scalar(s);
  return sc != nullptr && has_value(*sc);
}

bool SignalStore::has_value(const PortScalar& sc) const noexcept {
  if (sc.count == 0) return false;
  for (std::size_t i = 0; i < sc.count; ++i) {
    if (!slots_[sc.terms[i].message].valid) return false;
  }
  return true;
}

double SignalStore::value(SignalId s) const noexcept {
  const PortScalar* sc = scalar(s);
  return sc != nullptr ? value(*sc) : 0.0;
}

double SignalStore::value(const PortScalar& sc) const noexcept {
  if (!has_value(sc)) return 0.0;
  double sum = 0.0;
  for (std::size_t i = 0; i < sc.count; ++i) {
    const PortTerm& term = sc.terms[i];
    const Slot& slot = slots_[term.message];
    // An accepted frame: the layout fits and the value passed the range check, so the decode is kOk.
    sum += term.weight * dbc::decode_signal(term.signal, {slot.payload.data(), slot.len}).value;
  }
  return sc.scale * sum + sc.offset;
}

std::int64_t SignalStore::time_ns(SignalId s) const noexcept {
  if (!has_value(s)) return 0;
  const PortScalar& sc = *scalar(s);
  std::int64_t oldest = slots_[sc.terms[0].message].time_ns;
  for (std::size_t i = 1; i < sc.count; ++i) {
    const std::int64_t t = slots_[sc.terms[i].message].time_ns;
    oldest = t < oldest ? t : oldest;
  }
  return oldest;
}

void SignalStore::lane_half_a(LaneAssembly& l, const HalfA& a) noexcept {
  if (l.a.pending) ++l.stats.unpaired;  // the previous A never found its B
  l.a = a;
  try_complete(l);
}

void SignalStore::lane_half_b(LaneAssembly& l, const HalfB& b) noexcept {
  if (l.b.pending) ++l.stats.unpaired;
  l.b = b;
  try_complete(l);
}

void SignalStore::try_complete(LaneAssembly& l) noexcept {
  if (!l.a.pending || !l.b.pending) return;
  const std::int64_t gap = l.a.time_ns - l.b.time_ns;
  if (gap > params_.lane_pair_window_ns || -gap > params_.lane_pair_window_ns) {
    // Halves of different camera frames: drop the older one and wait for the newer one's partner.
    ++l.stats.unpaired;
    if (gap > 0) {
      l.b.pending = false;
    } else {
      l.a.pending = false;
    }
    return;
  }
  // The single place where the camera's convention (y right) becomes ISO 8855 (y left).
  const dbc::LaneCoefficients iso = dbc::mobileye_lane_to_iso8855({l.a.c0_m, l.b.c1_rad, l.a.c2_per_m, l.a.c3_per_m2});
  l.line.valid = true;
  l.line.c0_m = iso.c0_m;
  l.line.c1_rad = iso.c1;
  l.line.c2_per_m = iso.c2_per_m;
  l.line.c3_per_m2 = iso.c3_per_m2;
  l.line.quality = l.a.quality;
  l.line.view_range_m = l.b.view_range_m;
  // The frame arrived with its first half. That is its arrival, not its exposure: core::Inputs wants the arrival
  // and the controller takes the camera's latency off it (nothing here subtracts it).
  l.line.arrival_time_ns = l.a.time_ns < l.b.time_ns ? l.a.time_ns : l.b.time_ns;
  l.a.pending = false;
  l.b.pending = false;
  ++l.stats.pairs;
}

namespace {

core::Health worse(core::Health a, core::Health b) noexcept {
  return static_cast<std::uint8_t>(a) >= static_cast<std::uint8_t>(b) ? a : b;
}

}  // namespace

double SignalStore::age_s(SignalId s, std::int64_t now_ns) const noexcept {
  std::int64_t t = 0;
  if (s == SignalId::kLeftLane || s == SignalId::kRightLane) {
    const Lane& l = s == SignalId::kLeftLane ? lanes_[0].line : lanes_[1].line;
    if (!l.valid) return std::numeric_limits<double>::infinity();
    t = l.arrival_time_ns;
  } else {
    if (!has_value(s)) return std::numeric_limits<double>::infinity();
    t = time_ns(s);
  }
  return static_cast<double>(now_ns - t) * 1e-9;
}

core::Health SignalStore::health(SignalId s, const RxChecker& rx, std::int64_t now_ns) const noexcept {
  if (s == SignalId::kLeftLane || s == SignalId::kRightLane) {
    const Lane& l = s == SignalId::kLeftLane ? lanes_[0].line : lanes_[1].line;
    if (!l.valid || port_ == nullptr) return core::Health::kInvalid;
    // A line is as fresh as its camera frame; both halves share the lane timeout (the A half's).
    const LaneRole role = s == SignalId::kLeftLane ? LaneRole::kLeftA : LaneRole::kRightA;
    std::int64_t timeout = 0;
    for (std::size_t i = 0; i < port_->message_count; ++i) {
      if (port_->messages[i].lane == role) timeout = rx.timeout_ns(static_cast<std::uint8_t>(i));
    }
    return now_ns - l.arrival_time_ns <= timeout ? core::Health::kFresh : core::Health::kStale;
  }
  const PortScalar* sc = scalar(s);
  return sc != nullptr ? health(*sc, rx, now_ns) : core::Health::kInvalid;
}

core::Health SignalStore::health(const PortScalar& sc, const RxChecker& rx, std::int64_t now_ns) const noexcept {
  if (sc.count == 0) return core::Health::kInvalid;
  core::Health h = core::Health::kFresh;
  for (std::size_t i = 0; i < sc.count; ++i) {
    const std::uint8_t m = sc.terms[i].message;
    h = worse(h, slots_[m].valid ? rx.health(m, now_ns) : core::Health::kInvalid);
  }
  return h;
}

bool SignalStore::e2e_failed(const RxChecker& rx, PortInput input) const noexcept {
  const PortScalar& sc = port_->input(input);
  for (std::size_t i = 0; i < sc.count; ++i) {
    if (rx.e2e_failed(sc.terms[i].message)) return true;
  }
  return false;
}

bool SignalStore::lane_e2e_failed(const RxChecker& rx, bool left) const noexcept {
  for (std::size_t i = 0; i < port_->message_count; ++i) {
    const LaneRole r = port_->messages[i].lane;
    const bool side =
        left ? (r == LaneRole::kLeftA || r == LaneRole::kLeftB) : (r == LaneRole::kRightA || r == LaneRole::kRightB);
    if (side && rx.e2e_failed(static_cast<std::uint8_t>(i))) return true;
  }
  return false;
}

void SignalStore::fill(const RxChecker& rx, std::int64_t now_ns, std::int64_t epoch_ns,
                       core::Inputs& in) const noexcept {
  in.time_s = seconds_since(now_ns, epoch_ns);
  if (port_ == nullptr) return;

  in.speed_mps = value(SignalId::kSpeed);
  in.speed_health = health(SignalId::kSpeed, rx, now_ns);
  in.yaw_rate_rad_s = value(SignalId::kYawRate);
  in.yaw_rate_health = health(SignalId::kYawRate, rx, now_ns);

  in.swa_meas_deg = value(SignalId::kSwaMeas);
  in.swa_rate_meas_deg_s = value(SignalId::kSwaRate);
  in.driver_torque_nm = value(SignalId::kDriverTorque);
  // The EPS state as the port classifies its signal: ready and active both mean "would follow commands".
  const double eps = value(SignalId::kEpsState);
  in.eps_state = core::EpsState::kNotReady;  // also any value the port does not list
  if (has_value(SignalId::kEpsState)) {
    if (port_->eps_fault.contains(eps)) {
      in.eps_state = core::EpsState::kFault;
    } else if (port_->eps_ready.contains(eps) || port_->eps_active.contains(eps)) {
      in.eps_state = core::EpsState::kReady;
    }
  }
  // One health for everything the EPS reports (angle, rate, torque, state): the worst of them.
  in.eps_health = worse(worse(health(SignalId::kSwaMeas, rx, now_ns), health(SignalId::kSwaRate, rx, now_ns)),
                        worse(health(SignalId::kDriverTorque, rx, now_ns), health(SignalId::kEpsState, rx, now_ns)));

  in.lka_request = has_value(SignalId::kLkaSwitch) && port_->engage_on.contains(value(SignalId::kLkaSwitch));
  in.request_health = health(SignalId::kLkaSwitch, rx, now_ns);

  const auto lane = [&](SignalId id, const Lane& l, core::LaneLineInput& out) {
    out.c0_m = l.c0_m;
    out.c1_rad = l.c1_rad;
    out.c2_per_m = l.c2_per_m;
    out.c3_per_m2 = l.c3_per_m2;
    out.quality = l.quality;
    out.view_range_m = l.view_range_m;
    out.arrival_time_s = seconds_since(l.arrival_time_ns, epoch_ns);
    out.health = health(id, rx, now_ns);
  };
  lane(SignalId::kLeftLane, lanes_[0].line, in.left_lane);
  lane(SignalId::kRightLane, lanes_[1].line, in.right_lane);

  in.e2e.vehicle_dynamics = e2e_failed(rx, PortInput::kSpeed) || e2e_failed(rx, PortInput::kYawRate);
  in.e2e.eps_status = e2e_failed(rx, PortInput::kSwa) || e2e_failed(rx, PortInput::kSwaRate) ||
                      e2e_failed(rx, PortInput::kDriverTorque) || e2e_failed(rx, PortInput::kEpsState);
  in.e2e.lka_request = e2e_failed(rx, PortInput::kEngage);
  in.e2e.lane_left = lane_e2e_failed(rx, true);
  in.e2e.lane_right = lane_e2e_failed(rx, false);
  in.relay_malfunction = rx.relay_malfunction();
}

}  // namespace latctl::app
