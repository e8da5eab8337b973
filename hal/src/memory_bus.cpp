// In-memory bus: a list of endpoints and a fixed ring per endpoint; the null bus.
#include "latctl/hal/memory_bus.hpp"

#include <algorithm>
#include <utility>

namespace latctl::hal {

MemoryEndpoint::MemoryEndpoint(MemoryBus& bus, std::string name, const MemoryEndpointOptions& options)
    : CanBus(std::move(name)),
      bus_(&bus),
      options_(options),
      ring_(options.queue_capacity == 0 ? 1 : options.queue_capacity) {}

MemoryEndpoint::~MemoryEndpoint() {
  if (bus_ != nullptr) bus_->disconnect(this);
}

void MemoryEndpoint::enqueue(const CanFrame& frame) noexcept {
  if (size_ == ring_.size()) {
    ++health_.counters.rx_dropped;  // the newest frame is lost, as a full kernel socket queue loses it
    return;
  }
  ring_[(head_ + size_) % ring_.size()] = frame;
  ++size_;
}

std::size_t MemoryEndpoint::do_receive(std::span<CanFrame> out) noexcept {
  std::size_t n = 0;
  while (n < out.size() && size_ > 0) {
    out[n++] = ring_[head_];
    head_ = (head_ + 1) % ring_.size();
    --size_;
  }
  return n;
}

SendResult MemoryEndpoint::do_send(const CanFrame& frame) noexcept {
  if (!is_well_formed(frame) || (frame.fd && !options_.fd)) {
    ++health_.counters.tx_errors;
    return SendResult::kInvalid;
  }
  if (bus_ == nullptr) {
    ++health_.counters.tx_errors;
    return SendResult::kBusFault;
  }
  ++health_.counters.tx_frames;
  bus_->deliver(*this, frame);
  return SendResult::kSent;
}

MemoryBus::MemoryBus(std::string name, const Clock& clock) : name_(std::move(name)), clock_(clock) {}

MemoryBus::~MemoryBus() {
  for (MemoryEndpoint* e : endpoints_) e->bus_ = nullptr;  // endpoints outliving the bus can no longer send
}

std::unique_ptr<MemoryEndpoint> MemoryBus::connect(std::string endpoint_name, MemoryEndpointOptions options) {
  std::unique_ptr<MemoryEndpoint> e(new MemoryEndpoint(*this, std::move(endpoint_name), options));
  // Not dangling: the caller owns the endpoint, and its destructor removes it from endpoints_ (disconnect).
  // cppcheck-suppress danglingLifetime
  endpoints_.push_back(e.get());
  return e;
}

void MemoryBus::disconnect(const MemoryEndpoint* endpoint) noexcept {
  endpoints_.erase(std::remove(endpoints_.begin(), endpoints_.end(), endpoint), endpoints_.end());
}

void MemoryBus::deliver(const MemoryEndpoint& from, const CanFrame& frame) noexcept {
  CanFrame stamped = frame;
  stamped.timestamp_ns = clock_.now_ns();
  ++carried_;
  for (MemoryEndpoint* e : endpoints_) {
    if (e == &from && !e->options_.loopback) continue;
    if (e->lifecycle() == Lifecycle::kUnconfigured) continue;
    if (stamped.fd && !e->options_.fd) continue;  // a classic-only node does not see FD frames
    e->enqueue(stamped);
  }
}

SendResult NullBus::do_send(const CanFrame& frame) noexcept {
  if (!is_well_formed(frame)) {
    ++health_.counters.tx_errors;
    return SendResult::kInvalid;
  }
  ++health_.counters.tx_frames;
  return SendResult::kSent;
}

}  // namespace latctl::hal
