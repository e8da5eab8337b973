// CanBus: the one interface the firmware and tools use to talk to a CAN bus, whatever is behind it (SocketCAN,
// a candump file, the in-memory simulation bus, the null bus). Owns the lifecycle, the health report and the
// counters; implementations supply the I/O.
//
// Lifecycle (as ros2_control's hardware components): kUnconfigured --open()--> kInactive (receiving only)
// --activate()--> kActive (transmitting) --deactivate()--> kInactive --close()--> kUnconfigured. Frames are sent
// only while kActive; a bus fault (bus-off, interface down) does not change the lifecycle state but is reported
// by health() and makes send() refuse until the implementation has recovered.
//
// Real-time contract: receive(), send() and health() are noexcept and allocate nothing. open()/close() may
// allocate and may be slow.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "latctl/hal/can_frame.hpp"

namespace latctl::hal {

enum class Lifecycle : std::uint8_t { kUnconfigured, kInactive, kActive };

// The bus's condition, worst first when several apply (an interface that is down is not also "bus-off").
enum class BusState : std::uint8_t {
  kOk,             // error-active, or no error information at all (virtual buses)
  kErrorWarning,   // a controller error counter reached 96
  kErrorPassive,   // a controller error counter reached 128: the node may not send active error flags
  kBusOff,         // the controller left the bus (TEC > 255); it sends nothing until restarted
  kInterfaceDown,  // the network interface is down or gone; the implementation retries periodically
  kFault,          // any other failure (socket could not be opened, unexpected errno, log file exhausted...)
};

[[nodiscard]] const char* to_string(BusState state) noexcept;
[[nodiscard]] const char* to_string(Lifecycle state) noexcept;

// Which clock the frames' timestamp_ns comes from.
enum class TimestampClock : std::uint8_t {
  kRealtime,   // kernel receive time, CLOCK_REALTIME (what candump logs)
  kMonotonic,  // CLOCK_MONOTONIC
  kSimulated,  // a caller-supplied simulated clock
};

struct BusCounters {
  std::uint64_t rx_frames = 0;        // frames handed to the caller
  std::uint64_t rx_dropped = 0;       // frames lost before the caller saw them (kernel SO_RXQ_OVFL, full queue)
  std::uint64_t rx_errors = 0;        // receive calls that failed with something other than "nothing there"
  std::uint64_t tx_frames = 0;        // frames accepted for transmission
  std::uint64_t tx_dropped = 0;       // sends refused because the queue was full (ENOBUFS / EAGAIN): not fatal
  std::uint64_t tx_errors = 0;        // sends that failed otherwise (interface down, invalid frame, ...)
  std::uint64_t tx_refused = 0;       // sends attempted while not kActive
  std::uint64_t error_frames = 0;     // CAN error frames received (they are not passed on as data)
  std::uint64_t reopen_attempts = 0;  // attempts to reopen a faulted interface
  std::uint64_t reopens = 0;          // successful reopens
};

// Controller-level detail from the last error frames (linux/can/error.h classes), for diagnostics.
struct ControllerStatus {
  std::uint32_t error_classes_seen = 0;  // OR of CAN_ERR_* class bits over all error frames received
  std::uint8_t tx_error_counter = 0;     // last reported TEC / REC (when the driver reports them)
  std::uint8_t rx_error_counter = 0;
  std::uint32_t rx_overflows = 0;  // controller RX buffer overflows reported by error frames
  std::uint32_t tx_overflows = 0;
};

struct BusHealth {
  BusState state = BusState::kOk;
  int last_errno = 0;  // errno behind the current kFault / kInterfaceDown, 0 otherwise
  ControllerStatus controller;
  BusCounters counters;
  [[nodiscard]] bool can_transmit() const noexcept {
    return state == BusState::kOk || state == BusState::kErrorWarning || state == BusState::kErrorPassive;
  }
};

enum class SendResult : std::uint8_t {
  kSent,
  kDropped,    // queue full (ENOBUFS / EAGAIN): counted in tx_dropped, try again next cycle
  kNotActive,  // lifecycle is not kActive
  kBusFault,   // bus-off, interface down or another fault: see health()
  kInvalid,    // the frame cannot be sent on this bus (length, id range, FD on a classic bus)
};

[[nodiscard]] const char* to_string(SendResult result) noexcept;

class CanBus {
 public:
  virtual ~CanBus() = default;
  CanBus(const CanBus&) = delete;
  CanBus& operator=(const CanBus&) = delete;

  // kUnconfigured -> kInactive. False (and health() says why) when the bus cannot be opened.
  bool open();
  // kInactive -> kActive. False when not open.
  bool activate() noexcept;
  // kActive -> kInactive: stop transmitting, keep receiving.
  void deactivate() noexcept;
  // any -> kUnconfigured.
  void close() noexcept;

  // Copies up to out.size() pending frames into `out` without blocking; returns how many. Error frames are
  // consumed into health(), not returned. Nothing is returned while kUnconfigured.
  [[nodiscard]] std::size_t receive(std::span<CanFrame> out) noexcept;
  [[nodiscard]] SendResult send(const CanFrame& frame) noexcept;

  [[nodiscard]] Lifecycle lifecycle() const noexcept { return lifecycle_; }
  [[nodiscard]] const BusHealth& health() const noexcept { return health_; }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] virtual TimestampClock timestamp_clock() const noexcept = 0;
  // A human-readable reason for the current state (e.g. "socket(PF_CAN): Address family not supported").
  [[nodiscard]] const std::string& status_message() const noexcept { return status_message_; }

 protected:
  explicit CanBus(std::string name) : name_(std::move(name)) {}

  // Implementation hooks. do_open returns false on failure after setting health_/status_message_.
  virtual bool do_open() = 0;
  virtual void do_close() noexcept = 0;
  virtual std::size_t do_receive(std::span<CanFrame> out) noexcept = 0;
  virtual SendResult do_send(const CanFrame& frame) noexcept = 0;

  BusHealth health_;
  std::string status_message_;  // set in open paths only (may allocate); the RT paths leave it alone

 private:
  std::string name_;
  Lifecycle lifecycle_ = Lifecycle::kUnconfigured;
};

}  // namespace latctl::hal
