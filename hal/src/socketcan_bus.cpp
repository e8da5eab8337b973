// SocketCanBus: the policy that joins the kernel-free logic to the syscalls. The receive and send paths allocate
// nothing; reopen attempts (rate-limited by the back-off schedule) are syscalls only.
#include "latctl/hal/socketcan_bus.hpp"

#include <net/if.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <string>
#include <utility>

namespace latctl::hal {

using socketcan::ErrnoClass;
namespace sys = socketcan::sys;

SocketCanBus::SocketCanBus(SocketCanOptions options)
    : CanBus("socketcan:" + options.interface_name),
      options_(std::move(options)),
      batch_(options_.batch_size),
      schedule_(options_.reopen) {}

SocketCanBus::~SocketCanBus() { sys::close_fd(fd_); }

std::int64_t SocketCanBus::now_ns() const noexcept {
  return options_.clock != nullptr ? options_.clock->now_ns() : monotonic_.now_ns();
}

sys::SocketOptions SocketCanBus::socket_options() const noexcept {
  sys::SocketOptions o;
  o.accept_all_ids = !options_.rx_ids.has_value();
  o.filters = filters_;
  o.fd_frames = options_.fd;
  o.loopback = options_.loopback;
  o.receive_own = options_.receive_own;
  o.hardware_timestamps = options_.hardware_timestamps;
  o.send_buffer_bytes = options_.send_buffer_bytes;
  o.receive_buffer_bytes = options_.receive_buffer_bytes;
  return o;
}

bool SocketCanBus::do_open() {
  health_ = BusHealth{};
  const std::string& ifname = options_.interface_name;
  if (ifname.empty() || ifname.size() >= IFNAMSIZ) {
    status_message_ = "socketcan: interface name '" + ifname + "' must be 1 to 15 characters";
    health_.state = BusState::kFault;
    health_.last_errno = EINVAL;
    return false;
  }
  filters_.clear();
  if (options_.rx_ids) {
    filters_.resize(std::min(options_.rx_ids->size(), socketcan::kMaxFilters));
    const socketcan::FilterBuild fb = socketcan::build_filters(*options_.rx_ids, filters_);
    if (!fb.ok()) {
      status_message_ = fb.error == socketcan::FilterBuild::Error::kTooMany
                            ? "socketcan: more than " + std::to_string(socketcan::kMaxFilters) +
                                  " receive ids (kernel CAN_RAW_FILTER_MAX)"
                            : "socketcan: receive id " + std::to_string((*options_.rx_ids)[fb.bad_index].id) +
                                  " is out of range for its format";
      health_.state = BusState::kFault;
      health_.last_errno = EINVAL;
      return false;
    }
    filters_.resize(fb.count);
  }

  const sys::OpenResult r = sys::open_raw(ifname.c_str(), socket_options());
  if (r.fd < 0) {
    status_message_ = "socketcan:" + ifname + ": " + r.step + ": " + std::strerror(r.err);
    if (r.err == EAFNOSUPPORT || r.err == EPROTONOSUPPORT) {
      status_message_ += " (this kernel has no SocketCAN: CONFIG_CAN / can-raw module missing)";
    }
    health_.state = BusState::kFault;
    health_.last_errno = r.err;
    return false;
  }
  fd_ = r.fd;
  last_drop_count_ = 0;
  int err = 0;
  if (sys::query_link(ifname.c_str(), err) == sys::LinkState::kDown) {
    // Bound to an interface that is down: open (so the firmware can wait for the link) but report it.
    status_message_ = "socketcan:" + ifname + ": interface is down; retrying";
    mark_down(ENETDOWN);
    return true;
  }
  status_message_ = "socketcan:" + ifname + ": open";
  return true;
}

void SocketCanBus::do_close() noexcept {
  sys::close_fd(fd_);
  fd_ = -1;
  schedule_.on_recovered();
}

void SocketCanBus::mark_down(int err) noexcept {
  sys::close_fd(fd_);
  fd_ = -1;
  health_.state = BusState::kInterfaceDown;
  health_.last_errno = err;
  schedule_.on_fault(now_ns());
}

void SocketCanBus::maybe_reopen() noexcept {
  const std::int64_t now = now_ns();
  if (!schedule_.due(now)) return;
  ++health_.counters.reopen_attempts;
  int err = 0;
  const sys::LinkState link = sys::query_link(options_.interface_name.c_str(), err);
  if (link != sys::LinkState::kUp) {
    health_.last_errno = link == sys::LinkState::kDown ? ENETDOWN : err;
    schedule_.on_attempt_failed(now);
    return;
  }
  const sys::OpenResult r = sys::open_raw(options_.interface_name.c_str(), socket_options());
  if (r.fd < 0) {
    health_.last_errno = r.err;
    schedule_.on_attempt_failed(now);
    return;
  }
  fd_ = r.fd;
  last_drop_count_ = 0;  // a new socket counts its drops from zero
  ++health_.counters.reopens;
  schedule_.on_recovered();
  health_.state = BusState::kOk;
  health_.last_errno = 0;
}

std::size_t SocketCanBus::do_receive(std::span<CanFrame> out) noexcept {
  if (fd_ < 0) {
    maybe_reopen();
    if (fd_ < 0) return 0;
  }
  std::size_t count = 0;
  while (count < out.size()) {
    const std::size_t want = out.size() - count;
    const int got = batch_.receive(fd_, want);
    if (got < 0) {
      const int err = -got;
      const ErrnoClass c = socketcan::classify_errno(err);
      if (c == ErrnoClass::kLinkDown) {
        mark_down(err);
      } else if (c != ErrnoClass::kWouldBlock) {
        ++health_.counters.rx_errors;
        health_.last_errno = err;
      }
      break;
    }
    for (std::size_t i = 0; i < static_cast<std::size_t>(got); ++i) {
      const socketcan::RxMeta meta = socketcan::extract_rx_meta(batch_.header(i));
      if (meta.has_drop_count) {
        health_.counters.rx_dropped += socketcan::drops_since(last_drop_count_, meta.drop_count);
        last_drop_count_ = meta.drop_count;
      }
      std::int64_t ts = options_.hardware_timestamps && meta.hardware_ns >= 0 ? meta.hardware_ns : meta.software_ns;
      if (ts < 0) {
        ++untimestamped_;
        ts = realtime_now_ns();
      }
      CanFrame frame;
      if (batch_.truncated(i) || !socketcan::from_kernel(batch_.frame(i), batch_.bytes(i), ts, frame)) {
        ++health_.counters.rx_errors;
        continue;
      }
      if (frame.error) {
        can_frame ef{};
        std::memcpy(&ef, &batch_.frame(i).classic, sizeof(ef));
        socketcan::apply_error_frame(socketcan::decode_error_frame(ef), health_);
        continue;
      }
      out[count++] = frame;
    }
    if (static_cast<std::size_t>(got) < std::min(want, batch_.capacity())) break;  // queue drained
  }
  return count;
}

SendResult SocketCanBus::do_send(const CanFrame& frame) noexcept {
  if (fd_ < 0) maybe_reopen();
  if (fd_ < 0 || !health_.can_transmit()) {
    ++health_.counters.tx_errors;
    return SendResult::kBusFault;
  }
  socketcan::KernelFrame kf{};
  const std::size_t n = socketcan::to_kernel(frame, options_.fd, kf);
  if (n == 0) {
    ++health_.counters.tx_errors;
    return SendResult::kInvalid;
  }
  const int err = sys::send_frame(fd_, kf, n);
  if (err == 0) {
    ++health_.counters.tx_frames;
    return SendResult::kSent;
  }
  const SendResult r = socketcan::account_send_error(err, health_);
  if (socketcan::classify_errno(err) == ErrnoClass::kLinkDown) mark_down(err);
  return r;
}

}  // namespace latctl::hal
