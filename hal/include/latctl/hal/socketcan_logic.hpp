// The parts of the SocketCAN bus that need no kernel: CAN_RAW filter building, error-frame decoding into health,
// errno classification and send accounting, receive-timestamp extraction from control messages, frame
// conversion, and the reopen back-off schedule. Pure functions and plain state, unit-tested on hosts without CAN;
// socketcan_sys.hpp holds the syscalls and socketcan_bus.hpp puts both together.
#pragma once

#include <linux/can.h>
#include <sys/socket.h>

#include <cstddef>
#include <cstdint>
#include <span>

#include "latctl/hal/can_bus.hpp"
#include "latctl/hal/can_frame.hpp"

namespace latctl::hal::socketcan {

// ---- Receive filters -----------------------------------------------------------------------------------------

struct RxId {
  std::uint32_t id = 0;
  bool extended = false;
};

struct FilterBuild {
  enum class Error : std::uint8_t { kNone, kIdOutOfRange, kTooMany };
  std::size_t count = 0;       // filters written
  std::size_t bad_index = 0;   // index into the ids where building stopped (when error != kNone)
  Error error = Error::kNone;  // kTooMany: more distinct ids than `out` holds or than kMaxFilters
  [[nodiscard]] bool ok() const noexcept { return error == Error::kNone; }
};

// Kernel limit on CAN_RAW_FILTER entries (net/can/raw.c CAN_RAW_FILTER_MAX).
inline constexpr std::size_t kMaxFilters = 512;

// One exact-match filter per distinct id: data frames only (RTR bit must be 0) of exactly that format (the EFF bit
// is part of the mask, so a 29-bit 0x00000123 does not pass a filter for the 11-bit 0x123). Duplicates are
// written once; order follows the input.
[[nodiscard]] FilterBuild build_filters(std::span<const RxId> ids, std::span<can_filter> out) noexcept;

// Error classes the bus subscribes to with CAN_RAW_ERR_FILTER: everything (CAN_ERR_MASK), so that the health
// report sees bus-off, controller state changes, protocol violations, transceiver and ACK problems.
inline constexpr can_err_mask_t kErrorMask = CAN_ERR_MASK;

// ---- Error frames --------------------------------------------------------------------------------------------

struct ErrorFrameInfo {
  std::uint32_t classes = 0;  // can_id & CAN_ERR_MASK: CAN_ERR_* class bits
  bool tx_timeout = false;
  bool lost_arbitration = false;
  bool controller_problem = false;
  bool protocol_violation = false;
  bool transceiver_problem = false;
  bool no_ack = false;
  bool bus_off = false;
  bool bus_error = false;
  bool restarted = false;    // controller restarted after bus-off
  bool rx_overflow = false;  // data[1] CAN_ERR_CRTL_RX_OVERFLOW
  bool tx_overflow = false;
  bool warning = false;         // data[1] RX/TX_WARNING
  bool passive = false;         // data[1] RX/TX_PASSIVE
  bool back_to_active = false;  // data[1] CAN_ERR_CRTL_ACTIVE
  bool counters_valid = false;  // CAN_ERR_CNT: data[6]/data[7] hold TEC/REC
  std::uint8_t tx_error_counter = 0;
  std::uint8_t rx_error_counter = 0;
  std::uint8_t protocol_type = 0;       // data[2] CAN_ERR_PROT_*
  std::uint8_t protocol_location = 0;   // data[3] CAN_ERR_PROT_LOC_*
  std::uint8_t transceiver_status = 0;  // data[4] CAN_ERR_TRX_*
};

// Decodes an error frame (can_id has CAN_ERR_FLAG) as linux/can/error.h defines it. A frame without
// CAN_ERR_FLAG decodes to all-false.
[[nodiscard]] ErrorFrameInfo decode_error_frame(const can_frame& frame) noexcept;

// The bus state after an error frame. Link-level states (kInterfaceDown, kFault) are not changed by error
// frames. Bus-off holds until the controller reports a restart. Otherwise the controller's own report
// (warning / passive / back to active) sets the level; error counters, when valid, set it by the ISO 11898-1
// thresholds (96 warning, 128 passive) if the frame carries no state report.
[[nodiscard]] BusState next_state(BusState current, const ErrorFrameInfo& info) noexcept;

// Folds an error frame into the health report: state, controller status, counters.
void apply_error_frame(const ErrorFrameInfo& info, BusHealth& health) noexcept;

// ---- errno ---------------------------------------------------------------------------------------------------

enum class ErrnoClass : std::uint8_t {
  kWouldBlock,   // EAGAIN / EWOULDBLOCK: nothing to read, or socket send buffer full
  kNoBuffers,    // ENOBUFS: the interface's transmit queue is full
  kLinkDown,     // ENETDOWN / ENODEV / ENXIO: interface down or removed
  kInterrupted,  // EINTR
  kInvalid,      // EINVAL / EMSGSIZE: the kernel refused this frame
  kOther,
};

[[nodiscard]] ErrnoClass classify_errno(int err) noexcept;

// Accounting for a failed send: queue-full errors count as tx_dropped and are not faults; link errors put the
// bus into kInterfaceDown; anything else counts as a tx error. Returns what send() reports.
[[nodiscard]] SendResult account_send_error(int err, BusHealth& health) noexcept;

// ---- Receive metadata (control messages) ---------------------------------------------------------------------

struct RxMeta {
  std::int64_t software_ns = -1;  // SCM_TIMESTAMPNS, SCM_TIMESTAMPING[0] or SCM_TIMESTAMP; -1 when absent
  std::int64_t hardware_ns = -1;  // SCM_TIMESTAMPING[2] when non-zero; -1 when absent
  bool has_drop_count = false;    // SO_RXQ_OVFL
  std::uint32_t drop_count = 0;   // the socket's cumulative drop counter
};

// Walks the control messages of one received message. Short or truncated control messages are ignored.
[[nodiscard]] RxMeta extract_rx_meta(const msghdr& message) noexcept;

// Frames dropped since the previous SO_RXQ_OVFL value (the counter is a wrapping u32).
[[nodiscard]] constexpr std::uint32_t drops_since(std::uint32_t previous, std::uint32_t now) noexcept {
  return now - previous;
}

// ---- Frames --------------------------------------------------------------------------------------------------

// The kernel's frame buffer: CAN_MTU bytes for classic frames, CANFD_MTU for FD.
union KernelFrame {
  can_frame classic;
  canfd_frame fd;
};

// CanFrame -> kernel frame. Returns the number of bytes to write (CAN_MTU / CANFD_MTU), or 0 when the frame is
// not well formed or is FD while FD is not enabled.
[[nodiscard]] std::size_t to_kernel(const CanFrame& frame, bool fd_enabled, KernelFrame& out) noexcept;

// Kernel frame of `nbytes` -> CanFrame (error frames included: CanFrame::error set, id = class bits).
// False for a size that is neither CAN_MTU nor CANFD_MTU or a length the kernel would never deliver.
[[nodiscard]] bool from_kernel(const KernelFrame& in, std::size_t nbytes, std::int64_t timestamp_ns,
                               CanFrame& out) noexcept;

// ---- Reopen schedule -----------------------------------------------------------------------------------------

struct ReopenPolicy {
  std::int64_t first_delay_ns = 100'000'000;  // first retry 100 ms after the fault
  std::int64_t max_delay_ns = 2'000'000'000;  // back-off doubles up to 2 s
};

// When to try reopening a faulted interface: first_delay after the fault, then doubling to max_delay after each
// failed attempt; a successful reopen resets it. Time is passed in, so the schedule is a pure state machine.
class ReopenSchedule {
 public:
  explicit ReopenSchedule(ReopenPolicy policy = {}) noexcept;
  void on_fault(std::int64_t now_ns) noexcept;  // no effect when already faulted
  [[nodiscard]] bool due(std::int64_t now_ns) const noexcept;
  void on_attempt_failed(std::int64_t now_ns) noexcept;  // next attempt after the doubled delay
  void on_recovered() noexcept;
  [[nodiscard]] bool faulted() const noexcept { return faulted_; }
  [[nodiscard]] std::int64_t next_attempt_ns() const noexcept { return next_ns_; }
  [[nodiscard]] std::int64_t current_delay_ns() const noexcept { return delay_ns_; }

 private:
  ReopenPolicy policy_;
  bool faulted_ = false;
  std::int64_t delay_ns_;
  std::int64_t next_ns_ = 0;
};

}  // namespace latctl::hal::socketcan
