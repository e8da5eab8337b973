// The latest-value store: the last accepted payload of every message a vehicle port maps, with the time it arrived;
// each controller input computed from it as the port says (sum or mean of signals, scale, offset, value sets) with
// its age and its health (the worst of its messages'); the lane lines assembled from their Mobileye A/B frame pairs
// and converted to ISO 8855. fill() turns it into one cycle's core::Inputs. Real-time safe: noexcept, no heap.
#pragma once

#include <array>
#include <cstdint>

#include "latctl/app/latctl_rx.hpp"
#include "latctl/app/port.hpp"
#include "latctl/app/rx_checks.hpp"
#include "latctl/core/inputs.hpp"
#include "latctl/hal/can_frame.hpp"
#include "latctl/params/firmware.hpp"

namespace latctl::app {

enum class SignalId : std::uint8_t {
  kSpeed = 0,
  kYawRate,
  kSwaMeas,
  kSwaRate,
  kDriverTorque,
  kEpsState,
  kLkaSwitch,
  kLeftLane,  // the assembled line (A + B)
  kRightLane,
  kCount
};

inline constexpr std::size_t kSignalCount = static_cast<std::size_t>(SignalId::kCount);

[[nodiscard]] const char* to_string(SignalId s) noexcept;

struct StoreParams {
  // A and B frames of one lane line belong together when their times differ by at most this ([rx]
  // lane_pair_window_s, latctl/params/rx.def).
  std::int64_t lane_pair_window_ns = params::default_of<std::int64_t>(params::kRx, "lane_pair_window_s");
};

struct LaneAssemblyStats {
  std::uint64_t pairs = 0;     // complete lines published
  std::uint64_t unpaired = 0;  // halves discarded because their partner never came (or came too late)
};

class SignalStore {
 public:
  // The port must outlive the store (FwCycle owns both); the RX table indices are the port's message indices.
  void configure(const StoreParams& params, const Port& port) noexcept;
  void reset() noexcept;  // forget every value, statistics zero

  // A frame the RX checks accepted, as the port's message index. The values were range-checked already.
  void accept(std::uint8_t index, const hal::CanFrame& frame, std::int64_t rx_time_ns) noexcept;

  // One cycle's inputs at now_ns. Times become seconds since epoch_ns (the loop clock's origin) so that the
  // doubles keep sub-microsecond resolution whatever the clock's absolute value.
  void fill(const RxChecker& rx, std::int64_t now_ns, std::int64_t epoch_ns, core::Inputs& out) const noexcept;

  // A scalar input (not the lane lines): has every message it reads been received; its value as the port computes
  // it (0 until then; eps_state and lka_switch as their raw signal values); the arrival of its oldest message.
  [[nodiscard]] bool has_value(SignalId s) const noexcept;
  [[nodiscard]] double value(SignalId s) const noexcept;
  [[nodiscard]] std::int64_t time_ns(SignalId s) const noexcept;
  [[nodiscard]] double age_s(SignalId s, std::int64_t now_ns) const noexcept;
  [[nodiscard]] core::Health health(SignalId s, const RxChecker& rx, std::int64_t now_ns) const noexcept;
  // The same for any formula over the port's messages (e.g. a car port's measured EPS torque).
  [[nodiscard]] bool has_value(const PortScalar& sc) const noexcept;
  [[nodiscard]] double value(const PortScalar& sc) const noexcept;
  [[nodiscard]] core::Health health(const PortScalar& sc, const RxChecker& rx, std::int64_t now_ns) const noexcept;

  // The assembled lines (ISO 8855), with the time the frame arrived (its first half) in ns on the loop clock.
  struct Lane {
    bool valid = false;
    double c0_m = 0.0, c1_rad = 0.0, c2_per_m = 0.0, c3_per_m2 = 0.0;
    std::uint8_t quality = 0;
    double view_range_m = 0.0;
    std::int64_t arrival_time_ns = 0;
  };
  [[nodiscard]] const Lane& left_lane() const noexcept { return lanes_[0].line; }
  [[nodiscard]] const Lane& right_lane() const noexcept { return lanes_[1].line; }
  [[nodiscard]] const LaneAssemblyStats& lane_stats(bool left) const noexcept { return lanes_[left ? 0 : 1].stats; }

 private:
  struct Slot {
    bool valid = false;
    std::uint8_t len = 0;
    std::int64_t time_ns = 0;
    std::array<std::uint8_t, dbc::kMaxPayloadBytes> payload{};
  };
  // Half of a lane line waiting for its partner.
  struct HalfA {
    bool pending = false;
    std::int64_t time_ns = 0;
    double c0_m = 0.0, c2_per_m = 0.0, c3_per_m2 = 0.0;
    std::uint8_t quality = 0;
  };
  struct HalfB {
    bool pending = false;
    std::int64_t time_ns = 0;
    double c1_rad = 0.0;
    double view_range_m = 0.0;
  };
  struct LaneAssembly {
    HalfA a;
    HalfB b;
    Lane line;
    LaneAssemblyStats stats;
  };

  [[nodiscard]] const PortScalar* scalar(SignalId s) const noexcept;
  [[nodiscard]] bool e2e_failed(const RxChecker& rx, PortInput input) const noexcept;
  [[nodiscard]] bool lane_e2e_failed(const RxChecker& rx, bool left) const noexcept;
  void lane_half_a(LaneAssembly& l, const HalfA& a) noexcept;
  void lane_half_b(LaneAssembly& l, const HalfB& b) noexcept;
  void try_complete(LaneAssembly& l) noexcept;

  StoreParams params_{};
  const Port* port_ = nullptr;
  std::array<Slot, kMaxRxMessages> slots_{};  // by port message index
  std::array<LaneAssembly, 2> lanes_{};       // 0 left, 1 right
};

}  // namespace latctl::app
