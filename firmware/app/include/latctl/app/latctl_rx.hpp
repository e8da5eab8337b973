// The controller's receive set from dbc/latctl.dbc: which messages, in which table order, with which timeouts.
// The order is fixed (LatctlRx) so that the signal store can address messages by index without a search.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "latctl/app/rx_checks.hpp"
#include "latctl/params/firmware.hpp"

namespace latctl::app {

enum class LatctlRx : std::uint8_t {
  kVehicleDynamics = 0,
  kEpsStatus,
  kLkaRequest,
  kLeftLaneA,
  kLeftLaneB,
  kRightLaneA,
  kRightLaneB,
  kCount
};

inline constexpr std::size_t kLatctlRxCount = static_cast<std::size_t>(LatctlRx::kCount);

[[nodiscard]] constexpr std::uint8_t index_of(LatctlRx m) noexcept { return static_cast<std::uint8_t>(m); }

// Timeouts in periods of each message's GenMsgCycleTime; defaults and ranges declared in latctl/params/rx.def.
struct RxTimeouts {
  std::uint32_t vehicle_dynamics_periods =
      params::default_of<std::uint32_t>(params::kRx, "vehicle_dynamics_timeout_periods");
  std::uint32_t eps_status_periods = params::default_of<std::uint32_t>(params::kRx, "eps_status_timeout_periods");
  std::uint32_t lka_request_periods = params::default_of<std::uint32_t>(params::kRx, "lka_request_timeout_periods");
  std::uint32_t lane_periods = params::default_of<std::uint32_t>(params::kRx, "lane_timeout_periods");
};

[[nodiscard]] std::array<RxSpec, kLatctlRxCount> latctl_rx_table(const RxTimeouts& timeouts = {}) noexcept;

// The command ids latctl transmits (STEERING_COMMAND): one of them arriving from the bus is the relay-malfunction
// fault. Only the command: the status ids carry no authority (and 0x210 / 0x211 are taken by other nodes on some
// cars' buses, e.g. the RAV4 recording).
[[nodiscard]] std::span<const std::uint32_t> latctl_command_ids() noexcept;

}  // namespace latctl::app
