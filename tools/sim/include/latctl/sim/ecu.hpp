// The controller side of the simulated bus: the firmware's own cycle (app::FwCycle: drain the bus, RX checks with
// their per-cycle frame limit and counters, latest-value store, core::Controller::step, STEERING_COMMAND +
// LATCTL_STATUS out) for every controller of the suite. `lqr` is that cycle with latctl's LQR law and the gain
// table; a baseline is the same cycle with its law (control_laws.hpp) in place of the LQR. Every input reaches
// the controller through the real codec and checks.
#pragma once

#include <cstdint>
#include <memory>

#include "latctl/core/controller_params.hpp"
#include "latctl/core/gain_table.hpp"
#include "latctl/core/outputs.hpp"
#include "latctl/core/vehicle.hpp"
#include "latctl/hal/can_bus.hpp"
#include "latctl/sim/control_laws.hpp"

namespace latctl::app {
class FwCycle;
struct Port;
}  // namespace latctl::app

namespace latctl::sim {

struct EcuRxCounters {
  std::uint64_t frames = 0;
  std::uint64_t accepted = 0;
  std::uint64_t rejected = 0;             // failed a check (length, CRC, counter, range)
  std::uint64_t ignored = 0;              // not a controller input
  std::uint64_t cycles_with_backlog = 0;  // the per-cycle frame limit left frames for the next cycle
};

class Ecu {
 public:
  // Throw std::runtime_error naming the reason when the firmware refuses the configuration. `port`: a car's matrix
  // (null: latctl's own); copied.
  Ecu(const core::VehicleParams& vehicle, const core::ControllerParams& params, const core::GainTable& table,
      const app::Port* port = nullptr);
  Ecu(const core::VehicleParams& vehicle, const core::ControllerParams& params, std::unique_ptr<BaselineLaw> law,
      const app::Port* port = nullptr);
  ~Ecu();
  Ecu(const Ecu&) = delete;
  Ecu& operator=(const Ecu&) = delete;

  // One cycle at now_ns (the bus stamps frames on the same simulated clock).
  void cycle(hal::CanBus& bus, std::int64_t now_ns) noexcept;
  [[nodiscard]] const core::Outputs& outputs() const noexcept;
  [[nodiscard]] EcuRxCounters rx_counters() const noexcept;
  [[nodiscard]] const app::FwCycle& firmware() const noexcept { return *fw_; }
  // The baseline's law (null for lqr), for its statistics.
  [[nodiscard]] const BaselineLaw* law() const noexcept { return law_.get(); }

 private:
  std::unique_ptr<BaselineLaw> law_;  // declared before fw_: the cycle refers to it and is destroyed first
  std::unique_ptr<app::FwCycle> fw_;
};

}  // namespace latctl::sim
