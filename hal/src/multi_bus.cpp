// A node on several buses (multi_bus.hpp).
#include "latctl/hal/multi_bus.hpp"

#include <stdexcept>

namespace latctl::hal {

namespace {

// Worse first, as BusState orders them.
BusState worse(BusState a, BusState b) noexcept { return static_cast<int>(b) > static_cast<int>(a) ? b : a; }

void add(BusCounters& sum, const BusCounters& c) noexcept {
  sum.rx_frames += c.rx_frames;
  sum.rx_dropped += c.rx_dropped;
  sum.rx_errors += c.rx_errors;
  sum.tx_frames += c.tx_frames;
  sum.tx_dropped += c.tx_dropped;
  sum.tx_errors += c.tx_errors;
  sum.tx_refused += c.tx_refused;
  sum.error_frames += c.error_frames;
  sum.reopen_attempts += c.reopen_attempts;
  sum.reopens += c.reopens;
}

}  // namespace

MultiBus::MultiBus(std::string name, std::vector<std::unique_ptr<CanBus>> members)
    : CanBus(std::move(name)), members_(std::move(members)) {
  if (members_.empty() || members_.size() > 255) throw std::invalid_argument("MultiBus: 1..255 member buses");
  for (const auto& m : members_) {
    if (!m) throw std::invalid_argument("MultiBus: a member bus is null");
  }
}

TimestampClock MultiBus::timestamp_clock() const noexcept { return members_.front()->timestamp_clock(); }

bool MultiBus::do_open() {
  for (std::size_t i = 0; i < members_.size(); ++i) {
    CanBus& m = *members_[i];
    if (m.timestamp_clock() != members_.front()->timestamp_clock()) {
      status_message_ = "bus " + std::to_string(i) + " (" + m.name() + ") stamps frames on another clock than bus 0 (" +
                        members_.front()->name() + ")";
    } else if (m.open() && m.activate()) {
      continue;
    } else {
      status_message_ = "bus " + std::to_string(i) + " (" + m.name() + "): " + m.status_message();
    }
    for (std::size_t j = 0; j <= i; ++j) members_[j]->close();
    refresh_health();
    if (health_.state == BusState::kOk) health_.state = BusState::kFault;
    return false;
  }
  refresh_health();
  return true;
}

void MultiBus::do_close() noexcept {
  for (auto& m : members_) m->close();
}

std::size_t MultiBus::do_receive(std::span<CanFrame> out) noexcept {
  std::size_t count = 0;
  const std::size_t n = members_.size();
  for (std::size_t k = 0; k < n && count < out.size(); ++k) {
    const std::size_t i = (first_ + k) % n;
    const std::size_t got = members_[i]->receive(out.subspan(count));
    for (std::size_t j = count; j < count + got; ++j) out[j].bus = static_cast<std::uint8_t>(i);
    count += got;
  }
  first_ = (first_ + 1) % n;
  refresh_health();
  health_.counters.rx_frames -= count;  // CanBus::receive() adds them again: each member counted them already
  return count;
}

SendResult MultiBus::do_send(const CanFrame& frame) noexcept {
  if (frame.bus >= members_.size()) return SendResult::kInvalid;
  CanFrame f = frame;
  f.bus = 0;  // each member is one bus
  const SendResult r = members_[frame.bus]->send(f);
  refresh_health();
  return r;
}

void MultiBus::refresh_health() noexcept {
  // Sends refused by this bus itself (not active) are its own; the rest is the members'.
  const std::uint64_t own_refused = health_.counters.tx_refused - members_refused_;
  BusHealth h;
  for (const auto& m : members_) {
    const BusHealth& mh = m->health();
    if (static_cast<int>(mh.state) > static_cast<int>(h.state)) {
      h.last_errno = mh.last_errno;
      h.controller = mh.controller;
    }
    h.state = worse(h.state, mh.state);
    add(h.counters, mh.counters);
  }
  members_refused_ = h.counters.tx_refused;
  h.counters.tx_refused += own_refused;
  health_ = h;
}

}  // namespace latctl::hal
