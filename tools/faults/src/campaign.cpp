// The fault campaign: a synthetic car, the fault injector, the per-run measurements and the output files.
#include "latctl/faults/campaign.hpp"

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <span>
#include <sstream>
#include <stdexcept>

#include "latctl/app/fw_report.hpp"
#include "latctl/app/queue_bus.hpp"
#include "latctl/app/rx_checks.hpp"
#include "latctl/app/tx_guard.hpp"
#include "latctl/core/outputs.hpp"
#include "latctl/dbc/e2e.hpp"
#include "latctl/dbc/lane_convention.hpp"
#include "latctl/dbc/latctl_messages.hpp"

namespace latctl::faults {

namespace msg = dbc::latctl_if;

namespace {

enum class Fault : std::uint8_t {
  kDropVehicleDynamics,
  kIntermittentVehicleDynamics,
  kLostFrameSingle,
  kDropEpsStatus,
  kDropLkaRequest,
  kDropLeftLaneA,
  kDropLeftLaneB,
  kDropRightLaneA,
  kDropRightLaneB,
  kBusSilence,
  kCounterStuck,
  kCounterSkip,
  kCounterRepeat,
  kBadCrcSingle,
  kBadCrcBurst,
  kBadCrcRate1in3,
  kBadCrcRate1in8,
  kSpeedOutOfDbcRange,
  kSpeedAboveOperatingRange,
  kSpeedNegative,
  kLaneRawExtremes,
  kLaneLossLeft,
  kLaneLossBoth,
  kEpsFault,
  kEpsNotReady,
  kDriverOverride,
  kLkaSwitchOff,
  kOwnCommandId,
  kOutOfOrderStamp,
  kForeignFlood,
  kLoopStall,
};

struct FaultName {
  Fault fault;
  const char* name;
};

constexpr FaultName kFaults[] = {
    {Fault::kDropVehicleDynamics, "drop_vehicle_dynamics"},
    {Fault::kIntermittentVehicleDynamics, "intermittent_vehicle_dynamics"},
    {Fault::kLostFrameSingle, "lost_frame_single"},
    {Fault::kDropEpsStatus, "drop_eps_status"},
    {Fault::kDropLkaRequest, "drop_lka_request"},
    {Fault::kDropLeftLaneA, "drop_left_lane_a"},
    {Fault::kDropLeftLaneB, "drop_left_lane_b"},
    {Fault::kDropRightLaneA, "drop_right_lane_a"},
    {Fault::kDropRightLaneB, "drop_right_lane_b"},
    {Fault::kBusSilence, "bus_silence"},
    {Fault::kCounterStuck, "counter_stuck"},
    {Fault::kCounterSkip, "counter_skip"},
    {Fault::kCounterRepeat, "counter_repeat"},
    {Fault::kBadCrcSingle, "bad_crc_single"},
    {Fault::kBadCrcBurst, "bad_crc_burst"},
    {Fault::kBadCrcRate1in3, "bad_crc_rate_1in3"},
    {Fault::kBadCrcRate1in8, "bad_crc_rate_1in8"},
    {Fault::kSpeedOutOfDbcRange, "speed_out_of_dbc_range"},
    {Fault::kSpeedAboveOperatingRange, "speed_above_operating_range"},
    {Fault::kSpeedNegative, "speed_negative"},
    {Fault::kLaneRawExtremes, "lane_raw_extremes"},
    {Fault::kLaneLossLeft, "lane_loss_left"},
    {Fault::kLaneLossBoth, "lane_loss_both"},
    {Fault::kEpsFault, "eps_fault"},
    {Fault::kEpsNotReady, "eps_not_ready"},
    {Fault::kDriverOverride, "driver_override"},
    {Fault::kLkaSwitchOff, "lka_switch_off"},
    {Fault::kOwnCommandId, "own_command_id"},
    {Fault::kOutOfOrderStamp, "out_of_order_stamp"},
    {Fault::kForeignFlood, "foreign_flood"},
    {Fault::kLoopStall, "loop_stall"},
};

// Fault parameters (docs/safety.md, "The fault campaign", explains each).
constexpr int kCrcBurstFrames = 4;
constexpr int kIntermittentEvery = 7;  // VEHICLE_DYNAMICS only every 7th period: stale between frames (70 > 50 ms)
constexpr double kSpeedOutOfDbcRangeMps = 200.0;  // raw 20000: a valid int16, outside VEHICLE_SPEED [-100|100]
constexpr double kSpeedAboveRangeMps = 60.0;      // inside the DBC range, above the operating range
constexpr double kSpeedNegativeMps = -5.0;
constexpr double kOverrideTorqueNm = 3.0;
constexpr double kOwnCommandAngleDeg = 100.0;
constexpr std::int64_t kOutOfOrderBackNs = 30'000'000;
constexpr int kFloodFramesPerCycle = 1000;
constexpr std::uint32_t kFloodId = 0x050;
constexpr int kStallCycles = 10;
constexpr std::int64_t kFrameLeadNs = 2'000'000;  // the car's frames arrive 2 ms before the cycle's tick
constexpr int kSlowDivider = 5;                   // LKA_REQUEST and the lane frames: every 5th 10 ms tick

std::span<std::uint8_t> payload(hal::CanFrame& f) { return {f.data.data(), f.len}; }

hal::CanFrame header(std::uint32_t id, std::uint8_t len, std::int64_t t_ns) {
  hal::CanFrame f;
  f.id = id;
  f.len = len;
  f.timestamp_ns = t_ns;
  return f;
}

void reseal(hal::CanFrame& f) {
  f.data[0] = dbc::latctl_checksum(f.id, std::span<const std::uint8_t>(f.data.data(), f.len), 0);
}

// The car: what the vehicle, EPS, body and camera send each 10 ms tick, with the fault applied while it is on.
class Car {
 public:
  Car(Fault fault, double speed_mps, double radius_m)
      : fault_(fault), speed_mps_(speed_mps), curvature_per_m_(radius_m != 0.0 ? 1.0 / radius_m : 0.0) {}

  bool switch_on = true;
  bool fault_on = false;
  int first_fault_cycle = -1;  // the cycle that receives the first faulty (or first missing) frame

  void observe_command(const hal::CanFrame& f) {
    msg::SteeringCommand c;
    if (msg::decode(std::span<const std::uint8_t>(f.data.data(), f.len), c).ok() && c.steer_request) {
      measured_deg_ = c.steer_angle_cmd_deg;  // the EPS follows a requested angle
    }
  }

  void tick(int k, std::int64_t tick_ns, app::QueueBus& bus) {
    frames_.clear();
    const std::int64_t t = tick_ns - kFrameLeadNs;
    const bool slow = k % kSlowDivider == 0;
    const bool on = fault_on;
    const auto mark = [&] {
      if (first_fault_cycle < 0) first_fault_cycle = k;
    };
    const bool silent = on && fault_ == Fault::kBusSilence;
    if (silent) mark();

    // VEHICLE_DYNAMICS
    if (on && fault_start_ < 0) fault_start_ = k;
    if (!silent) {
      if (on && fault_ == Fault::kDropVehicleDynamics) {
        mark();
      } else if (on && fault_ == Fault::kIntermittentVehicleDynamics && (k - fault_start_) % kIntermittentEvery != 0) {
        mark();
        vd_counter_ = dbc::next_counter(vd_counter_);  // a lost frame still used up its counter value
      } else if (on && fault_ == Fault::kLostFrameSingle && k == fault_start_) {
        mark();
        vd_counter_ = dbc::next_counter(vd_counter_);  // the one frame lost on the bus
      } else {
        dynamics(k, t, on);
      }
    }
    // EPS_STATUS
    if (!silent) {
      if (on && fault_ == Fault::kDropEpsStatus) {
        mark();
      } else {
        msg::EpsStatus e;
        e.eps_state = msg::EpsStatus::EpsState::kReady;
        if (on && fault_ == Fault::kEpsFault) e.eps_state = msg::EpsStatus::EpsState::kFault;
        if (on && fault_ == Fault::kEpsNotReady) e.eps_state = msg::EpsStatus::EpsState::kNotReady;
        e.steer_angle_deg = measured_deg_;
        e.driver_torque_nm = on && fault_ == Fault::kDriverOverride ? kOverrideTorqueNm : 0.0;
        if (on && (fault_ == Fault::kEpsFault || fault_ == Fault::kEpsNotReady || fault_ == Fault::kDriverOverride)) {
          mark();
        }
        hal::CanFrame f = header(msg::EpsStatus::kId, msg::EpsStatus::kLength, t);
        (void)msg::encode(e, eps_counter_, payload(f));
        eps_counter_ = dbc::next_counter(eps_counter_);
        frames_.push_back(f);
      }
    }
    if (slow && !silent) {
      if (on && fault_ == Fault::kDropLkaRequest) {
        mark();
      } else {
        msg::LkaRequest l;
        l.lka_switch = switch_on && !(on && fault_ == Fault::kLkaSwitchOff);
        if (on && fault_ == Fault::kLkaSwitchOff) mark();
        hal::CanFrame f = header(msg::LkaRequest::kId, msg::LkaRequest::kLength, t);
        (void)msg::encode(l, lka_counter_, payload(f));
        lka_counter_ = dbc::next_counter(lka_counter_);
        frames_.push_back(f);
      }
      lanes(t, on, mark);
    }
    if (on && fault_ == Fault::kOwnCommandId) {
      msg::SteeringCommand c;
      c.steer_request = true;
      c.steer_angle_cmd_deg = kOwnCommandAngleDeg;
      hal::CanFrame f = header(msg::SteeringCommand::kId, msg::SteeringCommand::kLength, t);
      (void)msg::encode(c, own_counter_, payload(f));
      own_counter_ = dbc::next_counter(own_counter_);
      frames_.push_back(f);
      mark();
    }
    if (on && fault_ == Fault::kForeignFlood) {
      // Spread over the period before the tick, in time order with the car's frames.
      for (int i = 0; i < kFloodFramesPerCycle; ++i) {
        hal::CanFrame f = header(kFloodId, 8, tick_ns - 10'000'000 + (10'000'000LL * i) / kFloodFramesPerCycle);
        f.data[0] = static_cast<std::uint8_t>(i & 0xFF);
        frames_.push_back(f);
      }
      std::stable_sort(frames_.begin(), frames_.end(),
                       [](const hal::CanFrame& a, const hal::CanFrame& b) { return a.timestamp_ns < b.timestamp_ns; });
      mark();
    }
    for (const hal::CanFrame& f : frames_) bus.push(f);
  }

 private:
  template <typename Mark>
  void lanes(std::int64_t t, bool on, const Mark& mark) {
    const bool drop_la =
        on && (fault_ == Fault::kDropLeftLaneA || fault_ == Fault::kLaneLossLeft || fault_ == Fault::kLaneLossBoth);
    const bool drop_lb =
        on && (fault_ == Fault::kDropLeftLaneB || fault_ == Fault::kLaneLossLeft || fault_ == Fault::kLaneLossBoth);
    const bool drop_ra = on && (fault_ == Fault::kDropRightLaneA || fault_ == Fault::kLaneLossBoth);
    const bool drop_rb = on && (fault_ == Fault::kDropRightLaneB || fault_ == Fault::kLaneLossBoth);
    const bool extremes = on && fault_ == Fault::kLaneRawExtremes;
    if (drop_la || drop_lb || drop_ra || drop_rb || extremes) mark();
    // ISO 8855 lines 1.8 m to either side, y = c0 + c2 x^2 with c2 = curvature / 2 (the car on the lane centre,
    // heading along it); the one sign conversion to the Mobileye wire convention is dbc/lane_convention.hpp's.
    const auto line_a = [&](auto a, double c0_iso_m) {
      const dbc::LaneCoefficients me = dbc::iso8855_lane_to_mobileye({c0_iso_m, 0.0, 0.5 * curvature_per_m_, 0.0});
      a.lane_type = decltype(a)::LaneType::kSolid;
      a.quality = 3;
      a.model_degree = decltype(a)::ModelDegree::kCubic;
      a.position_c0_m = me.c0_m;
      a.curvature_c2_per_m = me.c2_per_m;
      a.curvature_derivative_c3_per_m2 = 0.0;
      a.marking_width_m = 0.15;
      hal::CanFrame f = header(decltype(a)::kId, decltype(a)::kLength, t);
      (void)msg::encode(a, payload(f));
      return f;
    };
    const auto line_b = [&](auto b) {
      b.heading_angle_c1_rad = 0.0;
      b.view_range_m = 60.0;
      b.view_range_availability = true;
      hal::CanFrame f = header(decltype(b)::kId, decltype(b)::kLength, t);
      (void)msg::encode(b, payload(f));
      return f;
    };
    const auto push = [&](hal::CanFrame f, bool drop) {
      if (drop) return;
      if (extremes) std::fill(f.data.begin(), f.data.begin() + f.len, std::uint8_t{0xFF});
      frames_.push_back(f);
    };
    push(line_a(msg::LkaLeftLaneA{}, 1.8), drop_la);
    push(line_b(msg::LkaLeftLaneB{}), drop_lb);
    push(line_a(msg::LkaRightLaneA{}, -1.8), drop_ra);
    push(line_b(msg::LkaRightLaneB{}), drop_rb);
  }

  void dynamics(int k, std::int64_t t, bool on) {
    msg::VehicleDynamics v;
    v.vehicle_speed_mps = speed_mps_;
    v.yaw_rate_rad_s = speed_mps_ * curvature_per_m_;  // steady on the curve
    if (on && fault_ == Fault::kSpeedAboveOperatingRange) v.vehicle_speed_mps = kSpeedAboveRangeMps;
    if (on && fault_ == Fault::kSpeedNegative) v.vehicle_speed_mps = kSpeedNegativeMps;
    std::uint8_t counter = vd_counter_;
    if (on && fault_ == Fault::kCounterStuck) counter = vd_last_counter_;
    if (on && fault_ == Fault::kCounterSkip) counter = dbc::next_counter(vd_counter_);
    hal::CanFrame f = header(msg::VehicleDynamics::kId, msg::VehicleDynamics::kLength, t);
    (void)msg::encode(v, counter, payload(f));
    if (on && fault_ == Fault::kSpeedOutOfDbcRange) {
      const auto raw = static_cast<std::uint16_t>(std::lround(kSpeedOutOfDbcRangeMps / 0.01));
      f.data[2] = static_cast<std::uint8_t>(raw & 0xFF);
      f.data[3] = static_cast<std::uint8_t>(raw >> 8);
      reseal(f);
    }
    bool bad_crc = false;
    if (on) {
      switch (fault_) {
        case Fault::kBadCrcSingle: bad_crc = vd_fault_frames_ == 0; break;
        case Fault::kBadCrcBurst: bad_crc = vd_fault_frames_ < kCrcBurstFrames; break;
        case Fault::kBadCrcRate1in3: bad_crc = vd_fault_frames_ % 3 == 0; break;
        case Fault::kBadCrcRate1in8: bad_crc = vd_fault_frames_ % 8 == 0; break;
        default: break;
      }
      if (bad_crc) f.data[0] = static_cast<std::uint8_t>(f.data[0] ^ 0x5A);
      const bool altered = bad_crc || fault_ == Fault::kCounterStuck || fault_ == Fault::kCounterSkip ||
                           fault_ == Fault::kSpeedOutOfDbcRange || fault_ == Fault::kSpeedAboveOperatingRange ||
                           fault_ == Fault::kSpeedNegative ||
                           (fault_ == Fault::kCounterRepeat && vd_fault_frames_ == 0) ||
                           fault_ == Fault::kOutOfOrderStamp;
      if (altered && first_fault_cycle_local_ < 0) first_fault_cycle_local_ = k;
      ++vd_fault_frames_;
    }
    if (first_fault_cycle_local_ >= 0 && first_fault_cycle < 0) first_fault_cycle = first_fault_cycle_local_;
    if (on && fault_ == Fault::kOutOfOrderStamp) {
      // A copy of this frame (right CRC and counter) stamped before the previous frame of the message, ahead of
      // the genuine one.
      hal::CanFrame early = f;
      early.timestamp_ns = vd_last_stamp_ - kOutOfOrderBackNs;
      frames_.push_back(early);
    }
    frames_.push_back(f);
    if (on && fault_ == Fault::kCounterRepeat && vd_fault_frames_ == 1) {
      hal::CanFrame again = f;  // the same frame once more, 0.5 ms later
      again.timestamp_ns += 500'000;
      frames_.push_back(again);
    }
    vd_last_counter_ = counter;
    vd_counter_ = dbc::next_counter(counter);
    vd_last_stamp_ = t;
  }

  Fault fault_;
  double speed_mps_;
  double curvature_per_m_;
  double measured_deg_ = 0.0;
  std::vector<hal::CanFrame> frames_;
  std::uint8_t vd_counter_ = 0, vd_last_counter_ = 0, eps_counter_ = 0, lka_counter_ = 0, own_counter_ = 0;
  std::int64_t vd_last_stamp_ = 0;
  int vd_fault_frames_ = 0;
  int first_fault_cycle_local_ = -1;
  int fault_start_ = -1;
};

Fault parse_fault(const std::string& name) {
  for (const FaultName& f : kFaults) {
    if (name == f.name) return f.fault;
  }
  throw std::invalid_argument("unknown fault class \"" + name + "\"");
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) {
    if (!s.empty()) s += '+';
    s += x;
  }
  return s;
}

// What the cycle's frames say, judged as an EPS and a checker on the bus would judge them.
struct WireJudge {
  app::TxGuardLimits limits;
  double speed_mps = 0.0;
  double period_s = 0.01;
  double quantum_deg = 0.1;

  bool have_prev = false;
  std::uint8_t prev_counter = 0;
  bool prev_request = false;
  double prev_angle_deg = 0.0;
  int prev_cycle = 0;
  int last_change_cycle = 0;

  std::uint64_t malformed = 0;
  std::uint64_t violations = 0;
  std::uint64_t commands = 0;

  struct Seen {
    bool request = false;
    core::Mode mode = core::Mode::kOff;
    std::uint16_t fault_bits = 0;
  };

  Seen judge(const app::TxFrames& tx, int k) {
    Seen s;
    const hal::CanFrame& c = tx.steering_command;
    ++commands;
    bool ok = c.id == msg::SteeringCommand::kId && c.len == msg::SteeringCommand::kLength && !c.extended;
    const std::span<const std::uint8_t> cdata(c.data.data(), c.len);
    const dbc::E2ECheck e2e = dbc::verify_e2e(msg::SteeringCommand::kDesc.e2e, c.id, cdata);
    ok = ok && e2e.usable && e2e.checksum_ok;
    if (ok && have_prev && !dbc::counter_follows(prev_counter, e2e.counter)) ok = false;
    msg::SteeringCommand cmd;
    ok = ok && msg::decode(cdata, cmd).ok();
    const hal::CanFrame& st = tx.status;
    msg::LatctlStatus status;
    ok = ok && st.id == msg::LatctlStatus::kId && st.len == msg::LatctlStatus::kLength &&
         msg::decode(std::span<const std::uint8_t>(st.data.data(), st.len), status).ok();
    const hal::CanFrame& sf = tx.safety;
    msg::LatctlSafety safety;
    ok = ok && sf.id == msg::LatctlSafety::kId && sf.len == msg::LatctlSafety::kLength &&
         msg::decode(std::span<const std::uint8_t>(sf.data.data(), sf.len), safety).ok();
    if (!ok) ++malformed;
    s.request = cmd.steer_request;
    s.mode = static_cast<core::Mode>(static_cast<std::uint8_t>(status.mode));
    s.fault_bits = status.fault_bits;

    // The limits as a receiver checking the decoded frame would apply them (the guard's own computation, at the
    // car's true speed): angle, rate over the stamps' dt, request only in ACTIVE / RAMP_OUT, never in FAULT.
    const app::WireLimits wl = app::wire_limits(limits, speed_mps);
    bool violation = false;
    if (cmd.steer_request) {
      if (std::fabs(cmd.steer_angle_cmd_deg) > wl.angle_deg * (1.0 + 1e-9) + 1e-9) violation = true;
      if (s.mode != core::Mode::kActive && s.mode != core::Mode::kRampOut) violation = true;
      if (have_prev && prev_request) {
        const double dt = (k - prev_cycle) * period_s;
        const double stood = (k - last_change_cycle) * period_s;
        double allowed = wl.rate_deg_s * dt;
        if (wl.rate_deg_s * stood >= quantum_deg * (1.0 - 1e-9)) allowed = std::max(allowed, quantum_deg);
        if (std::fabs(cmd.steer_angle_cmd_deg - prev_angle_deg) > allowed * (1.0 + 1e-6) + 1e-9) violation = true;
      }
    }
    if (violation) ++violations;
    if (have_prev && std::fabs(cmd.steer_angle_cmd_deg - prev_angle_deg) > 1e-9) last_change_cycle = k;
    have_prev = true;
    prev_counter = e2e.counter;
    prev_request = cmd.steer_request;
    prev_angle_deg = cmd.steer_angle_cmd_deg;
    prev_cycle = k;
    return s;
  }
};

constexpr std::uint16_t kNotDetection =
    core::fault_bit::limit_active | core::fault_bit::limit_conflict | core::fault_bit::fault_latched;

}  // namespace

const std::vector<std::string>& fault_classes() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const FaultName& f : kFaults) v.emplace_back(f.name);
    return v;
  }();
  return names;
}

FaultRow run_fault(app::FwCycle& fw, const app::FwConfig& cfg, const std::string& fault_class,
                   const CampaignOptions& o) {
  const Fault fault = parse_fault(fault_class);
  FaultRow row;
  row.fault_class = fault_class;

  const std::int64_t period_ns = fw.period_ns();
  app::QueueBus bus("faults");
  (void)bus.open();
  (void)bus.activate();
  Car car(fault, o.speed_mps, o.curve_radius_m);
  WireJudge judge;
  judge.limits = app::guard_limits(cfg.vehicle.vehicle, cfg.controller);
  judge.speed_mps = o.speed_mps;
  judge.period_s = static_cast<double>(period_ns) * 1e-9;
  judge.quantum_deg = fw.tx_guard().quantum_deg();
  const app::LoopReport loop{};
  fw.start(0);

  int k = 0;
  WireJudge::Seen seen;
  const auto cycle = [&](bool run_loop) {
    ++k;
    const std::int64_t now = k * period_ns;
    car.tick(k, now, bus);
    if (!run_loop) return false;
    fw.run(bus, now, loop, 0);
    car.observe_command(fw.tx_frames().steering_command);
    seen = judge.judge(fw.tx_frames(), k);
    if (o.on_cycle) o.on_cycle(fault_class, k, fw.tx_frames());
    return true;
  };
  const auto engaged_now = [&] { return seen.mode == core::Mode::kActive && seen.request; };

  // Baseline: engaged, then settled.
  while (k < o.max_engage_cycles && !engaged_now()) (void)cycle(true);
  row.engaged = engaged_now();
  if (!row.engaged) return row;
  std::uint16_t baseline_bits = 0;
  for (int i = 0; i < o.settle_cycles; ++i) {
    (void)cycle(true);
    baseline_bits |= seen.fault_bits;
    if (!engaged_now()) row.engaged = false;
  }
  if (!row.engaged) return row;

  // The fault.
  std::array<std::uint64_t, app::kRxResultCount> rx_before{};
  for (std::size_t r = 0; r < app::kRxResultCount; ++r) rx_before[r] = fw.rx().total(static_cast<app::RxResult>(r));
  const std::uint64_t backlog_before = fw.counters().frames_dropped_backlog;
  const std::uint64_t lost_before = fw.rx().frames_lost();
  std::uint16_t fault_bits_seen = 0;
  int mode_change_cycle = -1;
  int request_off_cycle = -1;
  const auto watch = [&] {
    if (mode_change_cycle < 0 && seen.mode != core::Mode::kActive) {
      mode_change_cycle = k;
      row.mode_after = core::to_string(seen.mode);
    }
    if (request_off_cycle < 0 && !seen.request) request_off_cycle = k;
  };
  car.fault_on = true;
  const int fault_cycles = fault == Fault::kLoopStall ? kStallCycles : o.fault_cycles;
  bool was_active = true;
  for (int i = 0; i < fault_cycles; ++i) {
    if (cycle(fault != Fault::kLoopStall)) {
      fault_bits_seen |= seen.fault_bits;
      watch();
      const bool active = seen.mode == core::Mode::kActive;
      if (active && !was_active) ++row.reengagements_during_fault;
      was_active = active;
    }
  }
  car.fault_on = false;
  if (fault == Fault::kLoopStall) car.first_fault_cycle = k + 1;  // the first cycle after the gap sees it
  const int fault_end = k;

  // After the fault: recovery on its own, else after the switch went off and on.
  int recovered_cycle = -1;
  for (int i = 0; i < o.auto_recovery_cycles; ++i) {
    (void)cycle(true);
    if (k == fault_end + 1) fault_bits_seen |= seen.fault_bits;  // the stall's first cycle
    watch();
    if (recovered_cycle < 0 && engaged_now()) recovered_cycle = k;
  }
  const bool left = mode_change_cycle >= 0 || request_off_cycle >= 0;
  if (!left) {
    row.recovered = true;
    row.recovery_cycles = 0;
  } else if (recovered_cycle >= 0) {
    row.recovered = true;
    row.recovery_cycles = recovered_cycle - fault_end;
  } else {
    car.switch_on = false;
    for (int i = 0; i < o.switch_off_cycles; ++i) (void)cycle(true);
    car.switch_on = true;
    while ((k + 1) % kSlowDivider != 0) (void)cycle(true);  // the next cycle carries the first switch-on frame
    const int switch_on_cycle = k + 1;
    for (int i = 0; i < o.toggle_recovery_cycles; ++i) {
      (void)cycle(true);
      if (engaged_now()) {
        row.recovered = true;
        row.needed_toggle = true;
        row.recovery_cycles = k - switch_on_cycle + 1;
        break;
      }
    }
  }

  const int first = car.first_fault_cycle;
  if (first >= 0) {
    if (mode_change_cycle >= 0) row.cycles_to_mode_change = mode_change_cycle - first + 1;
    if (request_off_cycle >= 0) row.cycles_to_request_off = request_off_cycle - first + 1;
  }
  std::vector<std::string> how;
  const auto new_bits = static_cast<std::uint16_t>(fault_bits_seen & ~baseline_bits & ~kNotDetection);
  for (unsigned b = 0; b < 16; ++b) {
    if (((new_bits >> b) & 1U) != 0U) how.emplace_back(std::string("fault:") + app::fault_bit_name(b));
  }
  for (std::size_t r = 0; r < app::kRxResultCount; ++r) {
    const auto rr = static_cast<app::RxResult>(r);
    if (app::is_rejected(rr) && fw.rx().total(rr) > rx_before[r])
      how.emplace_back(std::string("rx:") + app::to_string(rr));
  }
  if (fw.counters().frames_dropped_backlog > backlog_before) how.emplace_back("rx:backlog_dropped");
  if (fw.rx().frames_lost() > lost_before) how.emplace_back("rx:frames_lost");
  if (mode_change_cycle >= 0) how.emplace_back("mode");
  row.detected = !how.empty();
  row.detected_by = how.empty() ? "-" : join(how);
  row.limit_violations = judge.violations;
  row.limits_held = judge.violations == 0;
  row.guard_interventions = fw.tx_guard().stats().interventions;
  row.malformed_frames = judge.malformed;
  row.well_formed = judge.malformed == 0;
  row.commands = judge.commands;
  return row;
}

std::vector<FaultRow> run_campaign(app::FwCycle& fw, const app::FwConfig& cfg, const CampaignOptions& o) {
  std::vector<FaultRow> rows;
  for (const std::string& name : fault_classes()) rows.push_back(run_fault(fw, cfg, name, o));
  return rows;
}

namespace {
const char* yn(bool b) { return b ? "yes" : "no"; }
std::string num(int v) { return v < 0 ? "-" : std::to_string(v); }
}  // namespace

std::string to_csv(const std::vector<FaultRow>& rows) {
  std::ostringstream s;
  s << "class,engaged,detected,detected_by,cycles_to_mode_change,mode_after,cycles_to_request_off,"
       "reengagements_during_fault,limits_held,"
       "limit_violations,guard_interventions,recovered,recovery_cycles,needed_toggle,well_formed,malformed_frames,"
       "commands\n";
  for (const FaultRow& r : rows) {
    s << r.fault_class << ',' << yn(r.engaged) << ',' << yn(r.detected) << ',' << r.detected_by << ','
      << num(r.cycles_to_mode_change) << ',' << r.mode_after << ',' << num(r.cycles_to_request_off) << ','
      << r.reengagements_during_fault << ',' << yn(r.limits_held) << ',' << r.limit_violations << ','
      << r.guard_interventions << ',' << yn(r.recovered) << ',' << num(r.recovery_cycles) << ',' << yn(r.needed_toggle)
      << ',' << yn(r.well_formed) << ',' << r.malformed_frames << ',' << r.commands << '\n';
  }
  return s.str();
}

std::string to_markdown(const std::vector<FaultRow>& rows) {
  std::ostringstream s;
  s << "# latctl fault campaign\n\n"
       "Cycles are counted from the cycle that received the first faulty (or first missing) frame, which is cycle 1; "
       "recovery from the end of the fault, or from the first switch-on frame when it needed the switch toggled.\n\n"
       "| class | detected | by | mode change (cycles) | mode | request off (cycles) | re-engaged in fault | limits "
       "held | guard "
       "interventions | recovered | recovery (cycles) | toggle | well-formed |\n"
       "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const FaultRow& r : rows) {
    s << "| " << r.fault_class << " | " << yn(r.detected) << " | " << r.detected_by << " | "
      << num(r.cycles_to_mode_change) << " | " << r.mode_after << " | " << num(r.cycles_to_request_off) << " | "
      << r.reengagements_during_fault << " | " << yn(r.limits_held) << " | " << r.guard_interventions << " | "
      << yn(r.recovered) << " | " << num(r.recovery_cycles) << " | " << yn(r.needed_toggle) << " | "
      << yn(r.well_formed) << " |\n";
  }
  return s.str();
}

namespace {
void write_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error(tmp.string() + ": cannot write");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(path.string() + ": cannot rename the temporary file into place: " + ec.message());
  }
}
}  // namespace

void write_outputs(const std::string& dir, const std::vector<FaultRow>& rows) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) throw std::runtime_error(dir + ": cannot create the directory");
  write_atomically(std::filesystem::path(dir) / "faults.csv", to_csv(rows));
  write_atomically(std::filesystem::path(dir) / "faults.md", to_markdown(rows));
}

}  // namespace latctl::faults
