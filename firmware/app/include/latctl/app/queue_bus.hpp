// A bus that is a queue: the host side (a trace reader, a simulated car) pushes frames, FwCycle::run() drains them
// exactly as it drains a socket, so replay and the fault campaign apply the firmware's own per-cycle RX limit and
// drop policy. What the cycle sends is taken from FwCycle::tx_frames() after the cycle; send() only counts.
// Host tools only: push() allocates.
#pragma once

#include <deque>
#include <span>

#include "latctl/hal/can_bus.hpp"

namespace latctl::app {

class QueueBus final : public hal::CanBus {
 public:
  explicit QueueBus(const char* name) : hal::CanBus(name) {}
  [[nodiscard]] hal::TimestampClock timestamp_clock() const noexcept override {
    return hal::TimestampClock::kMonotonic;
  }
  void push(const hal::CanFrame& f) { queue_.push_back(f); }

 private:
  bool do_open() override { return true; }
  void do_close() noexcept override {}
  std::size_t do_receive(std::span<hal::CanFrame> out) noexcept override {
    std::size_t n = 0;
    while (n < out.size() && !queue_.empty()) {
      out[n++] = queue_.front();
      queue_.pop_front();
    }
    return n;
  }
  hal::SendResult do_send(const hal::CanFrame&) noexcept override { return hal::SendResult::kSent; }

  std::deque<hal::CanFrame> queue_;
};

}  // namespace latctl::app
