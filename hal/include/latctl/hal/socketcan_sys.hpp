// The thin syscall layer under the SocketCAN bus: open and configure a CAN_RAW socket, batch-receive datagrams
// with their control messages (recvmmsg), send one frame, query and set the interface's up flag. No policy lives
// here (that is socketcan_logic.hpp); every function returns the errno it saw instead of deciding what it means.
// The receive batch works on any datagram socket, which is how it is tested on hosts without CAN.
#pragma once

#include <linux/can.h>
#include <sys/socket.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "latctl/hal/socketcan_logic.hpp"

namespace latctl::hal::socketcan::sys {

struct SocketOptions {
  bool accept_all_ids = true;           // no CAN_RAW_FILTER: the kernel default (everything)
  std::span<const can_filter> filters;  // used when !accept_all_ids (empty: no data frames at all)
  can_err_mask_t error_mask = kErrorMask;
  bool fd_frames = false;            // CAN_RAW_FD_FRAMES
  bool loopback = true;              // CAN_RAW_LOOPBACK: other sockets on this host see our frames
  bool receive_own = false;          // CAN_RAW_RECV_OWN_MSGS
  bool hardware_timestamps = false;  // SO_TIMESTAMPING with raw hardware stamps, else SO_TIMESTAMPNS
  int send_buffer_bytes = 0;         // SO_SNDBUF when > 0 (the kernel doubles it and applies a minimum)
  int receive_buffer_bytes = 0;      // SO_RCVBUF when > 0
};

struct OpenResult {
  int fd = -1;
  int err = 0;            // errno of the failing call when fd < 0
  const char* step = "";  // which call failed, e.g. "socket(PF_CAN, SOCK_RAW, CAN_RAW)"
};

// socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW), options, bind to `interface_name`.
[[nodiscard]] OpenResult open_raw(const char* interface_name, const SocketOptions& options) noexcept;
void close_fd(int fd) noexcept;

enum class LinkState : std::uint8_t { kUp, kDown, kMissing, kUnknown };
// The interface's IFF_UP flag via SIOCGIFFLAGS; `err` gets the errno when kMissing / kUnknown.
[[nodiscard]] LinkState query_link(const char* interface_name, int& err) noexcept;
// Sets or clears IFF_UP (needs CAP_NET_ADMIN). Returns 0 or the errno. Used by the kernel-level tests.
[[nodiscard]] int set_link_up(const char* interface_name, bool up) noexcept;

// One frame: write() of CAN_MTU or CANFD_MTU bytes on a non-blocking socket. Returns 0 or the errno.
[[nodiscard]] int send_frame(int fd, const KernelFrame& frame, std::size_t nbytes) noexcept;

// Buffers for recvmmsg, allocated once at construction; receive() allocates nothing.
class RecvBatch {
 public:
  explicit RecvBatch(std::size_t capacity);
  // Receives up to min(max_frames, capacity()) datagrams without blocking. Returns how many, or -errno
  // (-EAGAIN when none was waiting).
  [[nodiscard]] int receive(int fd, std::size_t max_frames) noexcept;
  [[nodiscard]] std::size_t capacity() const noexcept { return frames_.size(); }
  [[nodiscard]] const KernelFrame& frame(std::size_t i) const noexcept { return frames_[i]; }
  [[nodiscard]] std::size_t bytes(std::size_t i) const noexcept;
  [[nodiscard]] const msghdr& header(std::size_t i) const noexcept;
  [[nodiscard]] bool truncated(std::size_t i) const noexcept;  // MSG_TRUNC: the datagram was larger than a frame

 private:
  // Room for SO_TIMESTAMPING (3 timespecs) or SO_TIMESTAMPNS, plus SO_RXQ_OVFL, with spare.
  static constexpr std::size_t kControlBytes = 128;
  struct Control {
    alignas(cmsghdr) unsigned char bytes[kControlBytes];
  };
  std::vector<KernelFrame> frames_;
  std::vector<iovec> iov_;
  std::vector<Control> control_;
  std::vector<mmsghdr> messages_;
};

}  // namespace latctl::hal::socketcan::sys
