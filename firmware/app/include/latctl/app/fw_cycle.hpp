// One firmware cycle: drain RX -> checks -> latest-value store -> controller step -> encode TX. The same object
// runs inside latctl-fw (on a CanBus, at 100 Hz on CLOCK_MONOTONIC), `latctl replay` (frames from a trace, on
// the trace's clock) and the simulator, for latctl's LQR law and for the simulator's baseline laws alike (they
// differ only in the core::LateralLaw the controller calls). Everything after configure() is real-time safe:
// noexcept, no heap, no I/O other than the bus, bounded time.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "latctl/app/latctl_rx.hpp"
#include "latctl/app/port.hpp"
#include "latctl/app/port_tx.hpp"
#include "latctl/app/port_tx_guard.hpp"
#include "latctl/app/rx_checks.hpp"
#include "latctl/app/signal_store.hpp"
#include "latctl/app/tx_encoder.hpp"
#include "latctl/app/tx_guard.hpp"
#include "latctl/core/controller.hpp"
#include "latctl/core/inputs.hpp"
#include "latctl/core/outputs.hpp"
#include "latctl/hal/can_bus.hpp"

namespace latctl::app {

struct FwCycleParams {
  // The car's matrix: which messages and signals are the inputs, on which buses, what is transmitted. nullptr is
  // latctl's own matrix (dbc/latctl.dbc, latctl_port()); a port file (app/port_file.hpp) gives a car's. configure()
  // copies it: it need only live until then.
  const Port* port = nullptr;
  RxTimeouts timeouts{};
  RxCheckParams e2e{};
  StoreParams store{};
  // Frames checked per cycle at most (a flood cannot stretch the cycle). run() reads up to kRxDrainFactor times
  // as many from the bus and checks the newest max_rx_frames_per_cycle of them: the oldest are dropped and
  // counted, so the backlog cannot outlive the flood by more than a cycle or two.
  std::size_t max_rx_frames_per_cycle = params::default_of<std::size_t>(params::kRx, "max_frames_per_cycle");
};

enum class FwConfigureStatus : std::uint8_t { kOk, kController, kRxTable, kBadParams, kTxGuard, kPortTx };

struct FwConfigureResult {
  FwConfigureStatus status = FwConfigureStatus::kOk;
  core::ConfigureStatus controller = core::ConfigureStatus::kOk;
  RxTableStatus rx = RxTableStatus::kOk;
  PortTxConfigStatus port_tx = PortTxConfigStatus::kOk;
  [[nodiscard]] bool ok() const noexcept { return status == FwConfigureStatus::kOk; }
};

// Human-readable reason (static storage).
[[nodiscard]] const char* describe(const FwConfigureResult& r) noexcept;

inline constexpr std::size_t kRxDrainFactor = 4;

struct TxFrames {
  // The port latctl: STEERING_COMMAND, LATCTL_STATUS and LATCTL_SAFETY, every cycle.
  hal::CanFrame steering_command;  // as the TX guard let it out (or replaced it)
  hal::CanFrame status;
  hal::CanFrame safety;  // LATCTL_SAFETY: the guard's state after this cycle's command
  // A car port: the car's command message, when one is due this cycle (its period may span several cycles), as the
  // port's TX guard let it out. latctl's own frames are not sent on a car's bus.
  hal::CanFrame car_command;
  bool car_command_due = false;
};

struct TxSendStats {
  std::uint64_t sent = 0;
  std::uint64_t dropped = 0;  // queue full: try again next cycle
  std::uint64_t not_active = 0;
  std::uint64_t bus_fault = 0;
  std::uint64_t invalid = 0;
};

// What the cycles did, for the exit report and the replay summary.
struct CycleCounters {
  std::uint64_t cycles = 0;
  std::array<std::uint64_t, 5> cycles_in_mode{};  // indexed by core::Mode
  std::array<std::uint64_t, 16> cycles_with_fault_bit{};
  std::uint64_t mode_transitions = 0;
  std::uint64_t frames_drained = 0;
  std::uint64_t cycles_with_backlog = 0;     // more frames were waiting than the cycle checks
  std::uint64_t frames_dropped_backlog = 0;  // the oldest frames of such a cycle, read and not checked
  std::uint64_t frames_future_stamped = 0;   // a frame stamped after the cycle time (clamped to it)
};

class FwCycle {
 public:
  FwCycle() = default;
  FwCycle(const FwCycle&) = delete;
  FwCycle& operator=(const FwCycle&) = delete;

  // Not real-time. latctl's LQR law with this table; takes copies of everything (the gain table included).
  [[nodiscard]] FwConfigureResult configure(const core::VehicleParams& vehicle, const core::ControllerParams& params,
                                            const core::GainTable& table, const FwCycleParams& cycle = {}) noexcept;
  // Another law in place of the LQR (not owned: it must outlive the cycle or the next configure()).
  [[nodiscard]] FwConfigureResult configure(const core::VehicleParams& vehicle, const core::ControllerParams& params,
                                            core::LateralLaw& law, const FwCycleParams& cycle = {}) noexcept;

  // Begin a run: all state and statistics cleared, times measured from epoch_ns on the loop clock.
  void start(std::int64_t epoch_ns) noexcept;

  // --- The cycle in pieces (replay feeds frames itself) ---
  // One received frame at rx_time_ns (loop clock). Returns what the checks decided.
  RxResult receive(const hal::CanFrame& frame, std::int64_t rx_time_ns) noexcept;
  // Timeouts, Inputs, controller step and TX encoding at now_ns. The frames are valid until the next call.
  const TxFrames& step(std::int64_t now_ns, const LoopReport& loop) noexcept;
  // The last command: request bit off, at the last commanded angle.
  const hal::CanFrame& release(std::int64_t now_ns) noexcept;

  // --- The whole cycle on a bus ---
  // rx_clock_offset_ns: (bus timestamp clock) - (loop clock), subtracted from every frame's timestamp; frames
  // stamped after now_ns are taken as received at now_ns.
  // A receive-only port (PortTxKind::kNone) sends nothing: the cycle still computes its frames (tx_frames()).
  void run(hal::CanBus& bus, std::int64_t now_ns, const LoopReport& loop, std::int64_t rx_clock_offset_ns) noexcept;
  // Sends the release frame on the bus.
  void send_release(hal::CanBus& bus, std::int64_t now_ns) noexcept;

  [[nodiscard]] const core::Inputs& inputs() const noexcept { return inputs_; }
  [[nodiscard]] const core::Outputs& outputs() const noexcept { return outputs_; }
  [[nodiscard]] const TxFrames& tx_frames() const noexcept { return tx_; }
  [[nodiscard]] const RxChecker& rx() const noexcept { return rx_; }
  [[nodiscard]] const SignalStore& store() const noexcept { return store_; }
  [[nodiscard]] const TxEncoder& tx_encoder() const noexcept { return encoder_; }
  [[nodiscard]] const TxGuard& tx_guard() const noexcept { return guard_; }
  [[nodiscard]] const PortTxStage& port_tx() const noexcept { return port_tx_; }
  [[nodiscard]] const PortTxGuard& port_tx_guard() const noexcept { return port_guard_; }
  // The measured EPS torque of a torque port this cycle (command units; invalid when not fresh or not mapped).
  [[nodiscard]] const MeasuredTorque& eps_torque() const noexcept { return eps_torque_; }
  [[nodiscard]] const TxSendStats& tx_send_stats() const noexcept { return send_stats_; }
  [[nodiscard]] const CycleCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const core::Controller& controller() const noexcept { return controller_; }
  [[nodiscard]] const Port& port() const noexcept { return port_; }
  [[nodiscard]] bool transmits() const noexcept { return port_.tx != PortTxKind::kNone; }
  [[nodiscard]] std::int64_t epoch_ns() const noexcept { return epoch_ns_; }
  // The loop period: the controller's nominal_period_s (which configure() checked against the gain table's), in ns.
  // latctl-fw's timer, replay's ticks and the reports all take it from here.
  [[nodiscard]] std::int64_t period_ns() const noexcept;

 private:
  [[nodiscard]] FwConfigureResult configure_rest(core::ConfigureStatus controller, const FwCycleParams& cycle) noexcept;
  void send(hal::CanBus& bus, const hal::CanFrame& f) noexcept;
  void car_command(std::int64_t now_ns) noexcept;  // a car port's command frame of this cycle, through its guard

  core::Controller controller_;
  RxChecker rx_;
  SignalStore store_;
  TxEncoder encoder_;
  TxGuard guard_;
  PortTxStage port_tx_;
  PortTxGuard port_guard_;
  MeasuredTorque eps_torque_{};
  FwCycleParams params_{};
  Port port_ = latctl_port();
  std::array<hal::CanFrame, 64> batch_{};
  std::vector<hal::CanFrame> ring_;  // the newest max_rx_frames_per_cycle frames of a cycle (sized in configure())

  std::int64_t epoch_ns_ = 0;
  core::Inputs inputs_{};
  core::Outputs outputs_{};
  core::Mode last_mode_ = core::Mode::kOff;
  TxFrames tx_{};
  TxSendStats send_stats_{};
  CycleCounters counters_{};
  std::uint64_t dropped_before_ = 0;
};

}  // namespace latctl::app
