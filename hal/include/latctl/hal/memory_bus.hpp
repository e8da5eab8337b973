// The in-memory CAN bus for simulation and tests: several endpoints on one medium, each a CanBus that receives
// what the others send (and its own frames when loopback is set), stamped with a caller-supplied clock, into a
// bounded per-endpoint queue whose overflow is counted. All memory is taken when the endpoint is created; sending
// and receiving allocate nothing. Single-threaded: one simulation loop drives every endpoint.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "latctl/hal/can_bus.hpp"
#include "latctl/hal/clock.hpp"

namespace latctl::hal {

class MemoryBus;

struct MemoryEndpointOptions {
  bool loopback = false;  // receive own frames too (as CAN_RAW_RECV_OWN_MSGS)
  std::size_t queue_capacity = 1024;
  bool fd = true;  // accept CAN FD frames
};

class MemoryEndpoint final : public CanBus {
 public:
  ~MemoryEndpoint() override;  // leaves the bus
  [[nodiscard]] TimestampClock timestamp_clock() const noexcept override { return TimestampClock::kSimulated; }
  [[nodiscard]] std::size_t queued() const noexcept { return size_; }

 private:
  friend class MemoryBus;
  MemoryEndpoint(MemoryBus& bus, std::string name, const MemoryEndpointOptions& options);

  bool do_open() override { return true; }
  void do_close() noexcept override { head_ = size_ = 0; }
  std::size_t do_receive(std::span<CanFrame> out) noexcept override;
  SendResult do_send(const CanFrame& frame) noexcept override;
  void enqueue(const CanFrame& frame) noexcept;

  MemoryBus* bus_;
  MemoryEndpointOptions options_;
  std::vector<CanFrame> ring_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

class MemoryBus {
 public:
  // `clock` must outlive the bus; the bus must outlive its endpoints.
  MemoryBus(std::string name, const Clock& clock);
  ~MemoryBus();
  MemoryBus(const MemoryBus&) = delete;
  MemoryBus& operator=(const MemoryBus&) = delete;

  // A new node on this bus (set-up time: allocates its queue). It receives only while open.
  [[nodiscard]] std::unique_ptr<MemoryEndpoint> connect(std::string endpoint_name, MemoryEndpointOptions options = {});

  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] std::uint64_t frames_carried() const noexcept { return carried_; }
  [[nodiscard]] std::size_t endpoints() const noexcept { return endpoints_.size(); }

 private:
  friend class MemoryEndpoint;
  void deliver(const MemoryEndpoint& from, const CanFrame& frame) noexcept;
  void disconnect(const MemoryEndpoint* endpoint) noexcept;

  std::string name_;
  const Clock& clock_;
  std::vector<MemoryEndpoint*> endpoints_;
  std::uint64_t carried_ = 0;
};

// A bus that accepts every well-formed frame and never receives one: for loop-timing runs without CAN.
class NullBus final : public CanBus {
 public:
  NullBus() : CanBus("null") {}
  [[nodiscard]] TimestampClock timestamp_clock() const noexcept override { return TimestampClock::kMonotonic; }

 private:
  bool do_open() override { return true; }
  void do_close() noexcept override {}
  std::size_t do_receive(std::span<CanFrame>) noexcept override { return 0; }
  SendResult do_send(const CanFrame& frame) noexcept override;
};

}  // namespace latctl::hal
