// SocketCAN syscalls: one function per kernel interaction, each reporting errno rather than interpreting it.
#include "latctl/hal/socketcan_sys.hpp"

#include <fcntl.h>
#include <linux/can/raw.h>
#include <linux/net_tstamp.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace latctl::hal::socketcan::sys {
namespace {

template <typename T>
bool set_opt(int fd, int level, int name, const T& value) noexcept {
  return ::setsockopt(fd, level, name, &value, sizeof(value)) == 0;
}

OpenResult failed(int fd, const char* step) noexcept {
  OpenResult r;
  r.err = errno;
  r.step = step;
  if (fd >= 0) ::close(fd);
  return r;
}

// Any datagram socket will do for interface ioctls; AF_INET exists on every kernel the firmware runs on,
// AF_UNIX is the fallback for minimal kernels.
int ioctl_socket() noexcept {
  int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  return fd;
}

bool copy_name(const char* name, ifreq& ifr) noexcept {
  std::memset(&ifr, 0, sizeof(ifr));
  const std::size_t n = std::strlen(name);
  if (n == 0 || n >= IFNAMSIZ) return false;
  std::memcpy(ifr.ifr_name, name, n);
  return true;
}

}  // namespace

OpenResult open_raw(const char* interface_name, const SocketOptions& o) noexcept {
  ifreq ifr{};
  if (!copy_name(interface_name, ifr)) {
    errno = EINVAL;
    return failed(-1, "interface name (1..15 characters)");
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return failed(fd, "socket(PF_CAN, SOCK_RAW, CAN_RAW)");
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) return failed(fd, "ioctl(SIOCGIFINDEX)");

  if (!o.accept_all_ids) {
    // An empty filter list is valid: it receives no data frames (error frames still follow CAN_RAW_ERR_FILTER).
    const void* data = o.filters.empty() ? nullptr : o.filters.data();
    const auto len = static_cast<socklen_t>(o.filters.size_bytes());
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, data, len) != 0) return failed(fd, "setsockopt(CAN_RAW_FILTER)");
  }
  if (!set_opt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, o.error_mask)) return failed(fd, "setsockopt(CAN_RAW_ERR_FILTER)");
  const int loopback = o.loopback ? 1 : 0;
  if (!set_opt(fd, SOL_CAN_RAW, CAN_RAW_LOOPBACK, loopback)) return failed(fd, "setsockopt(CAN_RAW_LOOPBACK)");
  const int own = o.receive_own ? 1 : 0;
  if (!set_opt(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, own)) return failed(fd, "setsockopt(CAN_RAW_RECV_OWN_MSGS)");
  if (o.fd_frames) {
    const int on = 1;
    if (!set_opt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, on)) return failed(fd, "setsockopt(CAN_RAW_FD_FRAMES)");
  }
  if (o.hardware_timestamps) {
    const int flags = SOF_TIMESTAMPING_SOFTWARE | SOF_TIMESTAMPING_RX_SOFTWARE | SOF_TIMESTAMPING_RX_HARDWARE |
                      SOF_TIMESTAMPING_RAW_HARDWARE;
    if (!set_opt(fd, SOL_SOCKET, SO_TIMESTAMPING_OLD, flags)) return failed(fd, "setsockopt(SO_TIMESTAMPING)");
  } else {
    const int on = 1;
    if (!set_opt(fd, SOL_SOCKET, SO_TIMESTAMPNS_OLD, on)) return failed(fd, "setsockopt(SO_TIMESTAMPNS)");
  }
  const int on = 1;
  if (!set_opt(fd, SOL_SOCKET, SO_RXQ_OVFL, on)) return failed(fd, "setsockopt(SO_RXQ_OVFL)");
  if (o.send_buffer_bytes > 0 && !set_opt(fd, SOL_SOCKET, SO_SNDBUF, o.send_buffer_bytes)) {
    return failed(fd, "setsockopt(SO_SNDBUF)");
  }
  if (o.receive_buffer_bytes > 0 && !set_opt(fd, SOL_SOCKET, SO_RCVBUF, o.receive_buffer_bytes)) {
    return failed(fd, "setsockopt(SO_RCVBUF)");
  }

  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) return failed(fd, "bind(AF_CAN)");
  OpenResult ok;
  ok.fd = fd;
  return ok;
}

void close_fd(int fd) noexcept {
  if (fd >= 0) ::close(fd);
}

LinkState query_link(const char* interface_name, int& err) noexcept {
  err = 0;
  ifreq ifr{};
  if (!copy_name(interface_name, ifr)) {
    err = EINVAL;
    return LinkState::kMissing;
  }
  const int s = ioctl_socket();
  if (s < 0) {
    err = errno;
    return LinkState::kUnknown;
  }
  const int rc = ::ioctl(s, SIOCGIFFLAGS, &ifr);
  const int e = errno;
  ::close(s);
  if (rc < 0) {
    err = e;
    return e == ENODEV || e == ENXIO ? LinkState::kMissing : LinkState::kUnknown;
  }
  return (ifr.ifr_flags & IFF_UP) != 0 ? LinkState::kUp : LinkState::kDown;
}

int set_link_up(const char* interface_name, bool up) noexcept {
  ifreq ifr{};
  if (!copy_name(interface_name, ifr)) return EINVAL;
  const int s = ioctl_socket();
  if (s < 0) return errno;
  int result = 0;
  if (::ioctl(s, SIOCGIFFLAGS, &ifr) < 0) {
    result = errno;
  } else {
    if (up) {
      ifr.ifr_flags = static_cast<short>(ifr.ifr_flags | IFF_UP);
    } else {
      ifr.ifr_flags = static_cast<short>(ifr.ifr_flags & ~IFF_UP);
    }
    if (::ioctl(s, SIOCSIFFLAGS, &ifr) < 0) result = errno;
  }
  ::close(s);
  return result;
}

int send_frame(int fd, const KernelFrame& frame, std::size_t nbytes) noexcept {
  for (;;) {
    const ssize_t n = ::send(fd, &frame, nbytes, MSG_DONTWAIT);
    if (n == static_cast<ssize_t>(nbytes)) return 0;
    if (n >= 0) return EIO;  // CAN_RAW writes whole frames or nothing; a short write means a foreign socket
    if (errno != EINTR) return errno;
  }
}

RecvBatch::RecvBatch(std::size_t capacity)
    : frames_(capacity == 0 ? 1 : capacity), iov_(frames_.size()), control_(frames_.size()), messages_(frames_.size()) {
  for (std::size_t i = 0; i < frames_.size(); ++i) {
    iov_[i].iov_base = &frames_[i];
    iov_[i].iov_len = sizeof(KernelFrame);
  }
}

int RecvBatch::receive(int fd, std::size_t max_frames) noexcept {
  const std::size_t n = max_frames < frames_.size() ? max_frames : frames_.size();
  if (n == 0) return 0;
  for (std::size_t i = 0; i < n; ++i) {
    msghdr& h = messages_[i].msg_hdr;
    h = msghdr{};
    h.msg_iov = &iov_[i];
    h.msg_iovlen = 1;
    h.msg_control = control_[i].bytes;
    h.msg_controllen = sizeof(control_[i].bytes);  // the kernel shrinks it: reset before every call
    messages_[i].msg_len = 0;
  }
  for (;;) {
    const int got = ::recvmmsg(fd, messages_.data(), static_cast<unsigned int>(n), MSG_DONTWAIT, nullptr);
    if (got >= 0) return got;
    if (errno != EINTR) return -errno;
  }
}

std::size_t RecvBatch::bytes(std::size_t i) const noexcept { return messages_[i].msg_len; }
const msghdr& RecvBatch::header(std::size_t i) const noexcept { return messages_[i].msg_hdr; }
bool RecvBatch::truncated(std::size_t i) const noexcept { return (messages_[i].msg_hdr.msg_flags & MSG_TRUNC) != 0; }

}  // namespace latctl::hal::socketcan::sys
