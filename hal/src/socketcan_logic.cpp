// Kernel-free SocketCAN logic: filters, error frames, errno accounting, control messages, frame conversion,
// reopen schedule. The constants are those of linux/can.h, linux/can/error.h and the socket(7) cmsg types.
#include "latctl/hal/socketcan_logic.hpp"

#include <linux/can/error.h>
#include <linux/errqueue.h>
#include <sys/time.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>

namespace latctl::hal::socketcan {

FilterBuild build_filters(std::span<const RxId> ids, std::span<can_filter> out) noexcept {
  FilterBuild result;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const RxId& r = ids[i];
    if (r.id > (r.extended ? kMaxExtendedId : kMaxStandardId)) {
      result.error = FilterBuild::Error::kIdOutOfRange;
      result.bad_index = i;
      return result;
    }
    const canid_t id = r.extended ? (r.id | CAN_EFF_FLAG) : r.id;
    const canid_t mask = (r.extended ? CAN_EFF_MASK : CAN_SFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG;
    bool duplicate = false;
    for (std::size_t k = 0; k < result.count; ++k) {
      if (out[k].can_id == id && out[k].can_mask == mask) {
        duplicate = true;
        break;
      }
    }
    if (duplicate) continue;
    if (result.count >= out.size() || result.count >= kMaxFilters) {
      result.error = FilterBuild::Error::kTooMany;
      result.bad_index = i;
      return result;
    }
    out[result.count++] = can_filter{id, mask};
  }
  return result;
}

ErrorFrameInfo decode_error_frame(const can_frame& f) noexcept {
  ErrorFrameInfo e;
  if ((f.can_id & CAN_ERR_FLAG) == 0) return e;
  const std::uint32_t c = f.can_id & CAN_ERR_MASK;
  e.classes = c;
  e.tx_timeout = (c & CAN_ERR_TX_TIMEOUT) != 0;
  e.lost_arbitration = (c & CAN_ERR_LOSTARB) != 0;
  e.controller_problem = (c & CAN_ERR_CRTL) != 0;
  e.protocol_violation = (c & CAN_ERR_PROT) != 0;
  e.transceiver_problem = (c & CAN_ERR_TRX) != 0;
  e.no_ack = (c & CAN_ERR_ACK) != 0;
  e.bus_off = (c & CAN_ERR_BUSOFF) != 0;
  e.bus_error = (c & CAN_ERR_BUSERROR) != 0;
  e.restarted = (c & CAN_ERR_RESTARTED) != 0;
  // The payload bytes are only defined up to the frame's length (drivers always send CAN_ERR_DLC = 8).
  const std::uint8_t len = f.len > CAN_ERR_DLC ? static_cast<std::uint8_t>(CAN_ERR_DLC) : f.len;
  auto byte = [&](std::size_t i) -> std::uint8_t { return i < len ? f.data[i] : 0; };
  if (e.controller_problem) {
    const std::uint8_t d1 = byte(1);
    e.rx_overflow = (d1 & CAN_ERR_CRTL_RX_OVERFLOW) != 0;
    e.tx_overflow = (d1 & CAN_ERR_CRTL_TX_OVERFLOW) != 0;
    e.warning = (d1 & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0;
    e.passive = (d1 & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0;
    e.back_to_active = (d1 & CAN_ERR_CRTL_ACTIVE) != 0;
  }
  if (e.protocol_violation) {
    e.protocol_type = byte(2);
    e.protocol_location = byte(3);
  }
  if (e.transceiver_problem) e.transceiver_status = byte(4);
#ifdef CAN_ERR_CNT
  e.counters_valid = (c & CAN_ERR_CNT) != 0;
#else
  e.counters_valid = (c & 0x200U) != 0;  // CAN_ERR_CNT, Linux 5.19+
#endif
  if (e.counters_valid) {
    e.tx_error_counter = byte(6);
    e.rx_error_counter = byte(7);
  }
  return e;
}

BusState next_state(BusState current, const ErrorFrameInfo& info) noexcept {
  if (current == BusState::kInterfaceDown || current == BusState::kFault) return current;
  if (info.bus_off) return BusState::kBusOff;
  if (info.restarted) current = BusState::kOk;
  if (current == BusState::kBusOff) return current;
  if (info.passive) return BusState::kErrorPassive;
  if (info.warning) return BusState::kErrorWarning;
  if (info.back_to_active) return BusState::kOk;
  if (info.counters_valid) {
    const std::uint8_t worst = std::max(info.tx_error_counter, info.rx_error_counter);
    if (worst >= 128) return BusState::kErrorPassive;
    if (worst >= 96) return BusState::kErrorWarning;
    return BusState::kOk;
  }
  return current;
}

void apply_error_frame(const ErrorFrameInfo& info, BusHealth& health) noexcept {
  ++health.counters.error_frames;
  health.state = next_state(health.state, info);
  ControllerStatus& c = health.controller;
  c.error_classes_seen |= info.classes;
  if (info.rx_overflow) ++c.rx_overflows;
  if (info.tx_overflow) ++c.tx_overflows;
  if (info.counters_valid) {
    c.tx_error_counter = info.tx_error_counter;
    c.rx_error_counter = info.rx_error_counter;
  }
}

ErrnoClass classify_errno(int err) noexcept {
  switch (err) {
    case EAGAIN:
#if EWOULDBLOCK != EAGAIN
    case EWOULDBLOCK:
#endif
      return ErrnoClass::kWouldBlock;
    case ENOBUFS: return ErrnoClass::kNoBuffers;
    case ENETDOWN:
    case ENODEV:
    case ENXIO: return ErrnoClass::kLinkDown;
    case EINTR: return ErrnoClass::kInterrupted;
    case EINVAL:
    case EMSGSIZE: return ErrnoClass::kInvalid;
    default: return ErrnoClass::kOther;
  }
}

SendResult account_send_error(int err, BusHealth& health) noexcept {
  switch (classify_errno(err)) {
    case ErrnoClass::kWouldBlock:
    case ErrnoClass::kNoBuffers:
    case ErrnoClass::kInterrupted:  // the frame was not queued: same as a full queue for this cycle
      ++health.counters.tx_dropped;
      return SendResult::kDropped;
    case ErrnoClass::kLinkDown:
      ++health.counters.tx_errors;
      health.state = BusState::kInterfaceDown;
      health.last_errno = err;
      return SendResult::kBusFault;
    case ErrnoClass::kInvalid: ++health.counters.tx_errors; return SendResult::kInvalid;
    case ErrnoClass::kOther: break;
  }
  ++health.counters.tx_errors;
  health.last_errno = err;
  return SendResult::kBusFault;
}

namespace {
std::int64_t to_ns(const timespec& ts) noexcept {
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}
template <typename T>
bool cmsg_payload(const cmsghdr* c, T* out, std::size_t count = 1) noexcept {
  if (c->cmsg_len < CMSG_LEN(sizeof(T) * count)) return false;
  std::memcpy(out, CMSG_DATA(c), sizeof(T) * count);  // CMSG_DATA need not be aligned for T
  return true;
}
}  // namespace

RxMeta extract_rx_meta(const msghdr& message) noexcept {
  RxMeta meta;
  // CMSG_FIRSTHDR/CMSG_NXTHDR take a non-const msghdr but only read it.
  auto* m = const_cast<msghdr*>(&message);  // NOLINT(cppcoreguidelines-pro-type-const-cast): see above
  for (cmsghdr* c = CMSG_FIRSTHDR(m); c != nullptr; c = CMSG_NXTHDR(m, c)) {
    if (c->cmsg_level != SOL_SOCKET) continue;
    if (c->cmsg_type == SO_TIMESTAMPNS_OLD) {
      timespec ts{};
      if (cmsg_payload(c, &ts)) meta.software_ns = to_ns(ts);
    } else if (c->cmsg_type == SO_TIMESTAMPING_OLD) {
      timespec ts[3]{};
      if (cmsg_payload(c, ts, 3)) {
        if (ts[0].tv_sec != 0 || ts[0].tv_nsec != 0) meta.software_ns = to_ns(ts[0]);
        if (ts[2].tv_sec != 0 || ts[2].tv_nsec != 0) meta.hardware_ns = to_ns(ts[2]);
      }
    } else if (c->cmsg_type == SO_TIMESTAMP_OLD) {
      timeval tv{};
      if (cmsg_payload(c, &tv)) {
        meta.software_ns = static_cast<std::int64_t>(tv.tv_sec) * 1'000'000'000LL + tv.tv_usec * 1000LL;
      }
    } else if (c->cmsg_type == SO_RXQ_OVFL) {
      std::uint32_t n = 0;
      if (cmsg_payload(c, &n)) {
        meta.has_drop_count = true;
        meta.drop_count = n;
      }
    }
  }
  return meta;
}

std::size_t to_kernel(const CanFrame& f, bool fd_enabled, KernelFrame& out) noexcept {
  if (!is_well_formed(f) || (f.fd && !fd_enabled)) return 0;
  std::memset(&out, 0, sizeof(out));
  canid_t id = f.id;
  if (f.error) {
    id |= CAN_ERR_FLAG;
  } else if (f.extended) {
    id |= CAN_EFF_FLAG;
  }
  if (f.remote) id |= CAN_RTR_FLAG;
  if (f.fd) {
    out.fd.can_id = id;
    out.fd.len = f.len;
    out.fd.flags = f.fd_flags;
    std::memcpy(out.fd.data, f.data.data(), f.len);
    return CANFD_MTU;
  }
  out.classic.can_id = id;
  out.classic.len = f.len;
  out.classic.len8_dlc = f.len8_dlc;
  if (!f.remote) std::memcpy(out.classic.data, f.data.data(), f.len);
  return CAN_MTU;
}

bool from_kernel(const KernelFrame& in, std::size_t nbytes, std::int64_t timestamp_ns, CanFrame& out) noexcept {
  out = CanFrame{};
  out.timestamp_ns = timestamp_ns;
  canid_t id = 0;
  if (nbytes == CAN_MTU) {
    const can_frame& c = in.classic;
    if (c.len > CAN_MAX_DLEN) return false;
    id = c.can_id;
    out.len = c.len;
    if (c.len == CAN_MAX_DLEN && c.len8_dlc > CAN_MAX_DLEN && c.len8_dlc <= CAN_MAX_RAW_DLC) {
      out.len8_dlc = c.len8_dlc;
    }
    if ((id & CAN_RTR_FLAG) == 0) std::memcpy(out.data.data(), c.data, c.len);
  } else if (nbytes == CANFD_MTU) {
    const canfd_frame& d = in.fd;
    if (!is_valid_fd_length(d.len)) return false;
    id = d.can_id;
    out.fd = true;
    out.fd_flags = static_cast<std::uint8_t>(d.flags & 0x0FU);
    out.len = d.len;
    std::memcpy(out.data.data(), d.data, d.len);
  } else {
    return false;
  }
  if ((id & CAN_ERR_FLAG) != 0) {
    out.error = true;
    out.id = id & CAN_ERR_MASK;
    return !out.fd;
  }
  out.extended = (id & CAN_EFF_FLAG) != 0;
  out.remote = (id & CAN_RTR_FLAG) != 0;
  out.id = id & (out.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  return !(out.fd && out.remote);
}

ReopenSchedule::ReopenSchedule(ReopenPolicy policy) noexcept : policy_(policy), delay_ns_(policy.first_delay_ns) {
  if (policy_.first_delay_ns <= 0) policy_.first_delay_ns = 1;
  if (policy_.max_delay_ns < policy_.first_delay_ns) policy_.max_delay_ns = policy_.first_delay_ns;
  delay_ns_ = policy_.first_delay_ns;
}

void ReopenSchedule::on_fault(std::int64_t now_ns) noexcept {
  if (faulted_) return;
  faulted_ = true;
  delay_ns_ = policy_.first_delay_ns;
  next_ns_ = now_ns + delay_ns_;
}

bool ReopenSchedule::due(std::int64_t now_ns) const noexcept { return faulted_ && now_ns >= next_ns_; }

void ReopenSchedule::on_attempt_failed(std::int64_t now_ns) noexcept {
  if (!faulted_) return;
  delay_ns_ = delay_ns_ > policy_.max_delay_ns / 2 ? policy_.max_delay_ns : delay_ns_ * 2;
  next_ns_ = now_ns + delay_ns_;
}

void ReopenSchedule::on_recovered() noexcept {
  faulted_ = false;
  delay_ns_ = policy_.first_delay_ns;
}

}  // namespace latctl::hal::socketcan
