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

core::EpsState to_core(msg::EpsStatus::EpsState s) noexcept {
  switch (s) {
    case msg::EpsStatus::EpsState::kReady:
    case msg::EpsStatus::EpsState::kActive: return core::EpsState::ready;  // following commands: ready to
    case msg::EpsStatus::EpsState::kFault: return core::EpsState::fault;
    case msg::EpsStatus::EpsState::kNotReady: break;
  }
  return core::EpsState::not_ready;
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

LatctlRx source_message(SignalId s) noexcept {
  switch (s) {
    case SignalId::kSpeed:
    case SignalId::kYawRate: return LatctlRx::kVehicleDynamics;
    case SignalId::kSwaMeas:
    case SignalId::kSwaRate:
    case SignalId::kDriverTorque:
    case SignalId::kEpsState: return LatctlRx::kEpsStatus;
    case SignalId::kLkaSwitch: return LatctlRx::kLkaRequest;
    case SignalId::kLeftLane: return LatctlRx::kLeftLaneA;
    case SignalId::kRightLane:
    case SignalId::kCount: break;
  }
  return LatctlRx::kRightLaneA;
}

void SignalStore::configure(const StoreParams& params) noexcept {
  params_ = params;
  reset();
}

void SignalStore::reset() noexcept {
  slots_ = {};
  lanes_ = {};
}

void SignalStore::accept(std::uint8_t index, const hal::CanFrame& f, std::int64_t t) noexcept {
  switch (static_cast<LatctlRx>(index)) {
    case LatctlRx::kVehicleDynamics: {
      msg::VehicleDynamics m;
      (void)msg::decode(payload_of(f), m);
      set(SignalId::kSpeed, m.vehicle_speed_mps, t);
      set(SignalId::kYawRate, m.yaw_rate_rad_s, t);
      return;
    }
    case LatctlRx::kEpsStatus: {
      msg::EpsStatus m;
      (void)msg::decode(payload_of(f), m);
      set(SignalId::kSwaMeas, m.steer_angle_deg, t);
      set(SignalId::kSwaRate, m.steer_rate_deg_s, t);
      set(SignalId::kDriverTorque, m.driver_torque_nm, t);
      set(SignalId::kEpsState, static_cast<double>(to_core(m.eps_state)), t);
      return;
    }
    case LatctlRx::kLkaRequest: {
      msg::LkaRequest m;
      (void)msg::decode(payload_of(f), m);
      set(SignalId::kLkaSwitch, m.lka_switch ? 1.0 : 0.0, t);
      return;
    }
    case LatctlRx::kLeftLaneA: {
      HalfA a;
      decode_half_a<msg::LkaLeftLaneA>(f, t, a);
      lane_half_a(lanes_[0], a);
      return;
    }
    case LatctlRx::kLeftLaneB: {
      HalfB b;
      decode_half_b<msg::LkaLeftLaneB>(f, t, b);
      lane_half_b(lanes_[0], b);
      return;
    }
    case LatctlRx::kRightLaneA: {
      HalfA a;
      decode_half_a<msg::LkaRightLaneA>(f, t, a);
      lane_half_a(lanes_[1], a);
      return;
    }
    case LatctlRx::kRightLaneB: {
      HalfB b;
      decode_half_b<msg::LkaRightLaneB>(f, t, b);
      lane_half_b(lanes_[1], b);
      return;
    }
    case LatctlRx::kCount: return;
  }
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

double SignalStore::age_s(SignalId s, std::int64_t now_ns) const noexcept {
  std::int64_t t = 0;
  if (s == SignalId::kLeftLane || s == SignalId::kRightLane) {
    const Lane& l = s == SignalId::kLeftLane ? lanes_[0].line : lanes_[1].line;
    if (!l.valid) return std::numeric_limits<double>::infinity();
    t = l.arrival_time_ns;
  } else {
    if (!slots_[idx(s)].valid) return std::numeric_limits<double>::infinity();
    t = slots_[idx(s)].time_ns;
  }
  return static_cast<double>(now_ns - t) * 1e-9;
}

core::Health SignalStore::health(SignalId s, const RxChecker& rx, std::int64_t now_ns) const noexcept {
  if (s == SignalId::kLeftLane || s == SignalId::kRightLane) {
    const Lane& l = s == SignalId::kLeftLane ? lanes_[0].line : lanes_[1].line;
    if (!l.valid) return core::Health::invalid;
    // A line is as fresh as its camera frame; both halves share the lane timeout.
    const std::int64_t timeout = rx.timeout_ns(index_of(source_message(s)));
    return now_ns - l.arrival_time_ns <= timeout ? core::Health::fresh : core::Health::stale;
  }
  if (!slots_[idx(s)].valid) return core::Health::invalid;
  return rx.health(index_of(source_message(s)), now_ns);
}

void SignalStore::fill(const RxChecker& rx, std::int64_t now_ns, std::int64_t epoch_ns,
                       core::Inputs& in) const noexcept {
  in.time_s = seconds_since(now_ns, epoch_ns);

  in.speed_mps = value(SignalId::kSpeed);
  in.speed_health = health(SignalId::kSpeed, rx, now_ns);
  in.yaw_rate_rps = value(SignalId::kYawRate);
  in.yaw_rate_health = health(SignalId::kYawRate, rx, now_ns);

  in.swa_meas_deg = value(SignalId::kSwaMeas);
  in.swa_rate_meas_deg_s = value(SignalId::kSwaRate);
  in.driver_torque_nm = value(SignalId::kDriverTorque);
  in.eps_state = static_cast<core::EpsState>(static_cast<std::uint8_t>(value(SignalId::kEpsState)));
  in.eps_health = health(SignalId::kSwaMeas, rx, now_ns);

  in.lka_request = value(SignalId::kLkaSwitch) != 0.0;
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

  in.e2e.vehicle_dynamics = rx.e2e_failed(index_of(LatctlRx::kVehicleDynamics));
  in.e2e.eps_status = rx.e2e_failed(index_of(LatctlRx::kEpsStatus));
  in.e2e.lka_request = rx.e2e_failed(index_of(LatctlRx::kLkaRequest));
  in.e2e.lane_left = rx.e2e_failed(index_of(LatctlRx::kLeftLaneA)) || rx.e2e_failed(index_of(LatctlRx::kLeftLaneB));
  in.e2e.lane_right = rx.e2e_failed(index_of(LatctlRx::kRightLaneA)) || rx.e2e_failed(index_of(LatctlRx::kRightLaneB));
  in.relay_malfunction = rx.relay_malfunction();
}

}  // namespace latctl::app
