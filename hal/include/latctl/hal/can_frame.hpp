// One CAN or CAN FD frame as every layer above the OS sees it (SocketCAN, candump files, the in-memory bus).
#pragma once

#include <array>
#include <cstdint>

namespace latctl::hal {

struct CanFrame {
  std::int64_t timestamp_ns = 0;  // receive time (kernel timestamp, log time, or simulated time)
  std::uint32_t id = 0;           // 11- or 29-bit identifier, no flag bits
  bool extended = false;
  bool remote = false;
  bool error = false;  // error frame: id carries the CAN_ERR_* class bits, data the details
  bool fd = false;
  std::uint8_t fd_flags = 0;  // CANFD_BRS (0x1) | CANFD_ESI (0x2), as candump writes them
  std::uint8_t len = 0;       // payload bytes (0..8 classic, 0..64 FD; remote: the requested DLC)
  std::array<std::uint8_t, 64> data{};
  // Classic CAN only: the raw DLC 9..15 that a controller may put on the wire for an 8-byte payload
  // (SocketCAN's len8_dlc, candump's `_D` suffix). 0 when the DLC is simply `len`.
  std::uint8_t len8_dlc = 0;
  // Which of the node's buses the frame came on (a vehicle port's bus order: 0 is the bus the command goes out on).
  // Set by whoever owns several buses (the replay's interface map); a single-bus node leaves it 0.
  std::uint8_t bus = 0;
};

// CAN FD payload lengths the DLC can express (ISO 11898-1: 0..8, 12, 16, 20, 24, 32, 48, 64).
[[nodiscard]] constexpr bool is_valid_fd_length(std::uint8_t len) noexcept {
  return len <= 8 || len == 12 || len == 16 || len == 20 || len == 24 || len == 32 || len == 48 || len == 64;
}

inline constexpr std::uint32_t kMaxStandardId = 0x7FFU;       // 11-bit
inline constexpr std::uint32_t kMaxExtendedId = 0x1FFFFFFFU;  // 29-bit

// A frame some bus could carry: id in range for its format, length valid for its kind, FD without remote,
// raw DLC 9..15 only on an 8-byte classic frame, error frames classic with at most 8 bytes.
[[nodiscard]] constexpr bool is_well_formed(const CanFrame& f) noexcept {
  if (f.id > (f.extended || f.error ? kMaxExtendedId : kMaxStandardId)) return false;
  if (f.fd) {
    if (f.remote || f.error || f.len8_dlc != 0 || f.fd_flags > 0xF) return false;
    return is_valid_fd_length(f.len);
  }
  if (f.len > 8) return false;
  if (f.error && (f.remote || f.extended)) return false;
  return f.len8_dlc == 0 || (f.len == 8 && f.len8_dlc >= 9 && f.len8_dlc <= 15);
}

}  // namespace latctl::hal
