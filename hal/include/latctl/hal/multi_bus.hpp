// A node on several CAN buses as one CanBus: a car's powertrain bus and its camera bus, each a CanBus of its own
// (SocketCAN on two interfaces, two candump playbacks, ...). Received frames carry the index of the bus they came
// on in CanFrame::bus; a frame is sent on the bus its `bus` field names. The lifecycle applies to every member
// (open() opens them all, or none stays open); health() is the worst member's state with the counters summed, as of
// the last receive() or send(). Every member must stamp frames on the same clock.
// Real-time contract as CanBus: receive() and send() are noexcept and allocate nothing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "latctl/hal/can_bus.hpp"

namespace latctl::hal {

class MultiBus final : public CanBus {
 public:
  // At most 255 members, none null (std::invalid_argument).
  MultiBus(std::string name, std::vector<std::unique_ptr<CanBus>> members);
  [[nodiscard]] TimestampClock timestamp_clock() const noexcept override;
  [[nodiscard]] std::size_t size() const noexcept { return members_.size(); }
  [[nodiscard]] const CanBus& member(std::size_t i) const noexcept { return *members_[i]; }

 private:
  bool do_open() override;
  void do_close() noexcept override;
  std::size_t do_receive(std::span<CanFrame> out) noexcept override;
  SendResult do_send(const CanFrame& frame) noexcept override;
  void refresh_health() noexcept;

  std::vector<std::unique_ptr<CanBus>> members_;
  std::size_t first_ = 0;              // the member read first by the next receive(), in turn, so none starves another
  std::uint64_t members_refused_ = 0;  // the members' tx_refused as of the last refresh
};

}  // namespace latctl::hal
