// The latctl.dbc receive table, straight from the generated descriptors.
#include "latctl/app/latctl_rx.hpp"

#include "latctl/dbc/latctl_messages.hpp"

namespace latctl::app {

namespace msg = dbc::latctl_if;

std::array<RxSpec, kLatctlRxCount> latctl_rx_table(const RxTimeouts& t) noexcept {
  std::array<RxSpec, kLatctlRxCount> table{};
  table[index_of(LatctlRx::kVehicleDynamics)] = {&msg::VehicleDynamics::kDesc, t.vehicle_dynamics_periods};
  table[index_of(LatctlRx::kEpsStatus)] = {&msg::EpsStatus::kDesc, t.eps_status_periods};
  table[index_of(LatctlRx::kLkaRequest)] = {&msg::LkaRequest::kDesc, t.lka_request_periods};
  table[index_of(LatctlRx::kLeftLaneA)] = {&msg::LkaLeftLaneA::kDesc, t.lane_periods};
  table[index_of(LatctlRx::kLeftLaneB)] = {&msg::LkaLeftLaneB::kDesc, t.lane_periods};
  table[index_of(LatctlRx::kRightLaneA)] = {&msg::LkaRightLaneA::kDesc, t.lane_periods};
  table[index_of(LatctlRx::kRightLaneB)] = {&msg::LkaRightLaneB::kDesc, t.lane_periods};
  return table;
}

std::span<const std::uint32_t> latctl_command_ids() noexcept {
  static constexpr std::uint32_t kIds[] = {msg::SteeringCommand::kId};
  return kIds;
}

// Every message the DBC says LATCTL receives is in the table, and nothing else.
static_assert(msg::kRxIds.size() == kLatctlRxCount, "latctl.dbc's RX set changed: update LatctlRx and the store");
static_assert(msg::kRxIds[0] == msg::VehicleDynamics::kId && msg::kRxIds[1] == msg::EpsStatus::kId &&
                  msg::kRxIds[2] == msg::LkaRequest::kId && msg::kRxIds[3] == msg::LkaLeftLaneA::kId &&
                  msg::kRxIds[4] == msg::LkaLeftLaneB::kId && msg::kRxIds[5] == msg::LkaRightLaneA::kId &&
                  msg::kRxIds[6] == msg::LkaRightLaneB::kId,
              "latctl.dbc's RX set changed: update LatctlRx and the store");

}  // namespace latctl::app
