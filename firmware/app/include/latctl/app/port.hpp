// A vehicle port: which CAN messages of a car's matrix carry the controller's inputs, how each input is computed
// from their signals (a sum or mean of a few signals, scaled into the core's SI units and ISO 8855 signs), which
// values of an enumerated signal mean EPS ready, active or fault and which mean "the driver asks for lane keeping",
// the E2E scheme and period of each message, and on which of the node's buses each is received.
//
// This is the run-time form: plain fixed-size data with no heap, built once at start-up, either from the generated
// latctl.dbc tables (latctl_port(): the port `latctl`, exactly the controller's own matrix) or from a port file
// (app/port_file.hpp). The signal store and the RX checks read it on the 100 Hz path.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "latctl/app/rx_checks.hpp"
#include "latctl/core/torque_loop.hpp"
#include "latctl/dbc/signal_desc.hpp"

namespace latctl::app {

// The controller inputs a port maps. Each is one value per cycle; its health is the worst of its messages'.
enum class PortInput : std::uint8_t {
  kSpeed = 0,     // m/s, >= 0 forward
  kYawRate,       // rad/s, counter-clockwise positive
  kSwa,           // steering-wheel angle, deg, left positive
  kSwaRate,       // its rate, deg/s
  kDriverTorque,  // Nm on the wheel, left positive
  kEpsState,      // the EPS's state signal (raw value, classified by eps_ready / eps_active / eps_fault)
  kEngage,        // the driver's lane-keeping request (raw value, classified by engage_on)
  kCount
};
inline constexpr std::size_t kPortInputCount = static_cast<std::size_t>(PortInput::kCount);
[[nodiscard]] const char* to_string(PortInput input) noexcept;  // the port file's key, e.g. "speed_mps"

// The input groups of core::E2eFailures and of the [rx] timeouts a message inherits.
enum class PortGroup : std::uint8_t { kVehicleDynamics, kEps, kRequest, kLane };
[[nodiscard]] PortGroup group_of(PortInput input) noexcept;

// Which half of a Mobileye-layout lane line a message is (the lane frames are always latctl.dbc's LKA_*_LANE_A/B).
enum class LaneRole : std::uint8_t { kNone, kLeftA, kLeftB, kRightA, kRightB };

inline constexpr std::size_t kMaxPortSignals = 16;  // signals per received message
inline constexpr std::size_t kMaxPortTerms = 4;     // signals per input
inline constexpr std::size_t kMaxPortValues = 8;    // values per value set
inline constexpr std::size_t kMaxPortName = 40;     // message and port names, with the terminating NUL

struct PortMessage {
  dbc::MessageDesc desc{};  // desc.signals views `signals` (re-pointed by Port's copy operations)
  std::array<dbc::SignalDesc, kMaxPortSignals> signals{};
  std::uint8_t signal_count = 0;
  std::uint8_t bus = 0;
  std::uint32_t timeout_periods = 0;  // 0: the [rx] timeout of the group the message feeds
  PortGroup group = PortGroup::kVehicleDynamics;
  LaneRole lane = LaneRole::kNone;
  std::array<char, kMaxPortName> name{};
};

// physical value of `signal` in `message`, times weight.
struct PortTerm {
  std::uint8_t message = 0;
  dbc::SignalDesc signal{};
  double weight = 1.0;
  std::array<char, kMaxPortName> signal_name{};  // the DBC's name, for reports
};

// input = scale * sum(weight_i * signal_i) + offset. A mean is a sum with weights 1/n.
struct PortScalar {
  std::array<PortTerm, kMaxPortTerms> terms{};
  std::uint8_t count = 0;  // 0: the port does not map this input (it stays invalid)
  double scale = 1.0;
  double offset = 0.0;
};

struct PortValueSet {
  std::array<std::int64_t, kMaxPortValues> values{};
  std::uint8_t count = 0;
  [[nodiscard]] bool contains(double v) const noexcept;
  bool add(std::int64_t v) noexcept;  // false when full
};

enum class PortTxKind : std::uint8_t {
  kNone,         // receive only: the firmware computes but transmits nothing (replay of a car's recording)
  kLatctlAngle,  // latctl.dbc's STEERING_COMMAND, LATCTL_STATUS and LATCTL_SAFETY
  kAngle,        // the car's own angle command message ([tx] of the port file), with the car's limits
  kTorque,       // the car's own torque command message, through the torque inner loop (core/torque_loop.hpp)
};

inline constexpr std::size_t kMaxTxConstants = 8;  // signals the command message sets to fixed values
inline constexpr std::size_t kMaxTxRequestSignals = 2;
inline constexpr std::size_t kMaxRatePoints = 4;  // speed breakpoints of an angle-rate table

struct PortTxConstant {
  std::uint8_t signal = 0;  // index in the command message
  double value = 0.0;
};

// The car's command message and the car's limits for it (the port file's [tx]); see docs/ports.md.
struct PortTx {
  PortMessage message{};  // descriptor, signals (with the port's ranges), E2E; bus 0
  std::uint32_t period_ms = 0;
  std::array<std::uint8_t, kMaxTxRequestSignals> request{};  // the request bits (each 1 while steering)
  std::uint8_t request_count = 0;
  std::uint8_t command = 0;                                 // the angle (deg) or torque (command units) signal
  std::array<PortTxConstant, kMaxTxConstants> constants{};  // always these values
  std::uint8_t constant_count = 0;
  std::array<PortTxConstant, kMaxTxConstants> while_request{};  // these values while requesting, 0 otherwise
  std::uint8_t while_request_count = 0;
  // Angle: |angle| <= max_angle_deg; per frame, a growing |angle| moves at most rate_up_deg(v), any other move at most
  // rate_down_deg(v), both linear in the speed between the breakpoints and constant outside them.
  double max_angle_deg = 0.0;
  std::array<double, kMaxRatePoints> rate_speeds_mps{};
  std::array<double, kMaxRatePoints> rate_up_deg{};
  std::array<double, kMaxRatePoints> rate_down_deg{};
  std::uint8_t rate_points = 0;
  // Torque: the inner loop's gains and the car's limits (max, rates, error to the measured torque), command units.
  core::TorqueLoopParams torque{};
  PortScalar eps_torque{};  // the torque the EPS reports, in command units (count 0: none)
  // Torque, a panda-style real-time check (0: none): within every rt_interval_ms the torque stays within
  // rt_max_delta of the torque at the window's start (toward zero: of 0).
  double rt_max_delta = 0.0;
  std::uint32_t rt_interval_ms = 0;
};

// The port's data; Port adds the one thing a plain copy gets wrong (each message's descriptor views its own
// signal storage, so a copy must be re-pointed at its own).
struct PortData {
  std::array<char, kMaxPortName> name{};
  std::uint8_t bus_count = 1;
  std::array<std::array<char, kMaxPortName>, kMaxBuses> bus_names{};
  std::array<PortMessage, kMaxRxMessages> messages{};
  std::uint8_t message_count = 0;
  std::array<PortScalar, kPortInputCount> inputs{};
  PortValueSet eps_ready, eps_active, eps_fault;  // EPS state values; any other value is "not ready"
  PortValueSet engage_on;                         // engage values that mean "on"
  bool has_lanes = false;                         // the four Mobileye-layout lane messages are in `messages`
  PortTxKind tx = PortTxKind::kNone;
  PortTx tx_message{};  // kAngle and kTorque: the command message and its limits
  // The standard ids the port transmits on bus 0: received there, another node sends on them (relay malfunction).
  std::array<std::uint32_t, kMaxOwnTxIds> own_tx_ids{};
  std::uint8_t own_tx_count = 0;
};

struct Port : PortData {
  Port() = default;
  Port(const Port& other) noexcept : PortData(other) { bind(); }
  Port& operator=(const Port& other) noexcept {
    if (this != &other) {
      PortData::operator=(other);
      bind();
    }
    return *this;
  }
  ~Port() = default;

  static constexpr std::uint8_t kNoIndex = 0xFF;

  [[nodiscard]] std::string_view port_name() const noexcept { return name.data(); }
  // The index of the bus of that name, kNoIndex when the port has none.
  [[nodiscard]] std::uint8_t find_bus(std::string_view bus_name) const noexcept;
  [[nodiscard]] std::string_view message_name(std::size_t i) const noexcept { return messages[i].name.data(); }
  [[nodiscard]] std::span<const std::uint32_t> own_ids() const noexcept { return {own_tx_ids.data(), own_tx_count}; }
  // The port sends the car's own command message (kAngle or kTorque), not latctl's.
  [[nodiscard]] bool car_command() const noexcept { return tx == PortTxKind::kAngle || tx == PortTxKind::kTorque; }
  [[nodiscard]] const PortScalar& input(PortInput i) const noexcept { return inputs[static_cast<std::size_t>(i)]; }
  [[nodiscard]] PortScalar& input(PortInput i) noexcept { return inputs[static_cast<std::size_t>(i)]; }
  // Re-points every message's desc.signals at its own storage (after the messages were filled or copied).
  void bind() noexcept;

  // Appends a message (copying the descriptor and its signals); returns its index, or kNoIndex when full or
  // the descriptor has more than kMaxPortSignals signals.
  std::uint8_t add_message(std::string_view message_name, const dbc::MessageDesc& desc, std::uint8_t bus_index,
                           LaneRole lane = LaneRole::kNone) noexcept;
};

// Copies a name into a fixed field (truncated to fit).
void set_name(std::array<char, kMaxPortName>& field, std::string_view text) noexcept;

// The port `latctl`: dbc/latctl.dbc's receive set on one bus, from the generated descriptors, with the [rx]
// timeouts unresolved (0, taken from FwCycleParams as for every port), transmitting latctl's command.
[[nodiscard]] Port latctl_port() noexcept;

// The RX table of a port with each message's timeout resolved (its own, or its group's from `timeouts`).
struct RxTimeouts;
[[nodiscard]] std::array<RxSpec, kMaxRxMessages> port_rx_table(const Port& port, const RxTimeouts& timeouts) noexcept;

}  // namespace latctl::app
