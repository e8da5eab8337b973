// Real-time playback of a candump log as a CanBus.
#include "latctl/hal/candump_bus.hpp"

#include <utility>

#include "latctl/hal/candump.hpp"

namespace latctl::hal {

CandumpBus::CandumpBus(CandumpBusOptions options)
    : CanBus("candump:" + options.path.string()), options_(std::move(options)) {}

std::int64_t CandumpBus::now_ns() const noexcept {
  return options_.clock != nullptr ? options_.clock->now_ns() : monotonic_.now_ns();
}

bool CandumpBus::do_open() {
  health_ = BusHealth{};
  frames_.clear();
  try {
    candump::LogReader reader(options_.path);
    candump::LogRecord r;
    std::int64_t first = 0;
    std::int64_t previous = 0;
    while (reader.next(r)) {
      if (!options_.interface_filter.empty() && r.interface_name != options_.interface_filter) continue;
      if (r.frame.error) continue;  // recorded error frames describe another controller's health, not data
      if (frames_.empty()) first = r.frame.timestamp_ns;
      if (r.frame.timestamp_ns < previous) {
        throw candump::CandumpError(reader.file_name(), r.line, "timestamp goes backwards", "");
      }
      previous = r.frame.timestamp_ns;
      r.frame.timestamp_ns -= first;
      frames_.push_back(r.frame);
    }
    health_.counters.rx_dropped = reader.stats().dropped_frames;  // the recording itself says what it lost
  } catch (const candump::CandumpError& e) {
    status_message_ = e.what();
    health_.state = BusState::kFault;
    frames_.clear();
    return false;
  }
  if (frames_.empty()) {
    status_message_ =
        options_.path.string() + ": no frames" +
        (options_.interface_filter.empty() ? std::string() : " on interface " + options_.interface_filter);
    health_.state = BusState::kFault;
    return false;
  }
  next_ = 0;
  started_ = false;
  status_message_ = options_.path.string() + ": " + std::to_string(frames_.size()) + " frames";
  return true;
}

void CandumpBus::do_close() noexcept {
  next_ = 0;
  started_ = false;
}

std::size_t CandumpBus::do_receive(std::span<CanFrame> out) noexcept {
  const std::int64_t now = now_ns();
  if (!started_) {
    started_ = true;
    start_ns_ = now;  // playback starts at the first receive, so set-up time does not eat into the log
  }
  const std::int64_t elapsed = now - start_ns_;
  std::size_t n = 0;
  while (n < out.size() && next_ < frames_.size() && frames_[next_].timestamp_ns <= elapsed) {
    out[n] = frames_[next_];
    out[n].timestamp_ns = start_ns_ + frames_[next_].timestamp_ns;
    ++n;
    ++next_;
  }
  return n;
}

SendResult CandumpBus::do_send(const CanFrame& frame) noexcept {
  if (!is_well_formed(frame)) {
    ++health_.counters.tx_errors;
    return SendResult::kInvalid;
  }
  ++health_.counters.tx_frames;
  return SendResult::kSent;
}

}  // namespace latctl::hal
