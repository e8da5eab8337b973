// CanBus on Linux SocketCAN (CAN_RAW): receive filters from the caller's RX id set, kernel receive timestamps,
// error frames decoded into health, queue-full sends counted and not fatal, interface down -> health fault and
// periodic reopen with back-off. Kernel-free logic is in socketcan_logic.hpp, syscalls in socketcan_sys.hpp.
#pragma once

#include <linux/can.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "latctl/hal/can_bus.hpp"
#include "latctl/hal/clock.hpp"
#include "latctl/hal/socketcan_logic.hpp"
#include "latctl/hal/socketcan_sys.hpp"

namespace latctl::hal {

struct SocketCanOptions {
  std::string interface_name;                          // e.g. "vcan0", "can0"
  std::optional<std::vector<socketcan::RxId>> rx_ids;  // nullopt: every id; empty: no data frames
  bool fd = false;                                     // accept and send CAN FD frames
  bool loopback = true;                                // other sockets on this host see what we send
  bool receive_own = false;                            // we see what we send
  bool hardware_timestamps = false;                    // prefer NIC timestamps where the driver has them
  int send_buffer_bytes = 0;                           // SO_SNDBUF when > 0
  int receive_buffer_bytes = 0;                        // SO_RCVBUF when > 0
  std::size_t batch_size = 64;                         // frames per recvmmsg
  socketcan::ReopenPolicy reopen{};
  const Clock* clock = nullptr;  // for the reopen schedule; CLOCK_MONOTONIC when null
};

class SocketCanBus final : public CanBus {
 public:
  explicit SocketCanBus(SocketCanOptions options);
  ~SocketCanBus() override;

  [[nodiscard]] TimestampClock timestamp_clock() const noexcept override { return TimestampClock::kRealtime; }
  [[nodiscard]] const SocketCanOptions& options() const noexcept { return options_; }
  [[nodiscard]] const socketcan::ReopenSchedule& reopen_schedule() const noexcept { return schedule_; }
  [[nodiscard]] int fd() const noexcept { return fd_; }  // for poll()/epoll by the caller; -1 while down
  // Frames received without any kernel timestamp (stamped with CLOCK_REALTIME on arrival instead).
  [[nodiscard]] std::uint64_t frames_without_kernel_timestamp() const noexcept { return untimestamped_; }

 private:
  bool do_open() override;
  void do_close() noexcept override;
  std::size_t do_receive(std::span<CanFrame> out) noexcept override;
  SendResult do_send(const CanFrame& frame) noexcept override;

  [[nodiscard]] std::int64_t now_ns() const noexcept;
  [[nodiscard]] socketcan::sys::SocketOptions socket_options() const noexcept;
  void mark_down(int err) noexcept;
  void maybe_reopen() noexcept;

  SocketCanOptions options_;
  MonotonicClock monotonic_;
  std::vector<can_filter> filters_;
  socketcan::sys::RecvBatch batch_;
  socketcan::ReopenSchedule schedule_;
  int fd_ = -1;
  std::uint32_t last_drop_count_ = 0;
  std::uint64_t untimestamped_ = 0;
};

}  // namespace latctl::hal
