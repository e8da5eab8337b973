// The simulated controller ECU: the firmware cycle with latctl's LQR law or a baseline law.
#include "latctl/sim/ecu.hpp"

#include <stdexcept>
#include <string>

#include "latctl/app/fw_cycle.hpp"

namespace latctl::sim {

namespace {

void require(const app::FwConfigureResult& r, const char* what) {
  if (!r.ok())
    throw std::runtime_error(std::string("firmware cycle refused the configuration (") + what +
                             "): " + app::describe(r));
}

}  // namespace

Ecu::Ecu(const core::VehicleParams& v, const core::ControllerParams& p, const core::GainTable& t, const app::Port* port)
    : fw_(std::make_unique<app::FwCycle>()) {
  app::FwCycleParams cycle;
  cycle.port = port;
  require(fw_->configure(v, p, t, cycle), "lqr");
  fw_->start(0);
}

Ecu::Ecu(const core::VehicleParams& v, const core::ControllerParams& p, std::unique_ptr<BaselineLaw> law,
         const app::Port* port)
    : law_(std::move(law)), fw_(std::make_unique<app::FwCycle>()) {
  if (!law_) throw std::invalid_argument("Ecu: no law");
  app::FwCycleParams cycle;
  cycle.port = port;
  require(fw_->configure(v, p, *law_, cycle), law_->name());
  fw_->start(0);
}

Ecu::~Ecu() = default;

void Ecu::cycle(hal::CanBus& bus, std::int64_t now_ns) noexcept { fw_->run(bus, now_ns, app::LoopReport{}, 0); }

const core::Outputs& Ecu::outputs() const noexcept { return fw_->outputs(); }

EcuRxCounters Ecu::rx_counters() const noexcept {
  const app::RxChecker& rx = fw_->rx();
  EcuRxCounters c;
  c.frames = rx.frames_checked();
  c.accepted = rx.total(app::RxResult::kAccepted);
  c.rejected = rx.frames_rejected();
  c.ignored = rx.frames_ignored();
  c.cycles_with_backlog = fw_->counters().cycles_with_backlog;
  return c;
}

}  // namespace latctl::sim
