// What the candump parser (candump_line.cpp) and formatter (candump_format.cpp) share: the id flag bits, the
// interface-name rule, character classes and the hex digits. Internal to the HAL.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string_view>

namespace latctl::hal::candump::text {

constexpr std::uint32_t kCanErrFlag = 0x20000000U;     // linux/can.h CAN_ERR_FLAG
constexpr std::uint32_t kCanIdFlagBits = 0xC0000000U;  // CAN_EFF_FLAG | CAN_RTR_FLAG: never printed in an id
constexpr std::size_t kMaxInterfaceName = 15;          // IFNAMSIZ - 1
constexpr std::int64_t kNsPerS = 1'000'000'000;
constexpr std::int64_t kMaxSeconds = std::numeric_limits<std::int64_t>::max() / kNsPerS - 1;

constexpr int hex_value(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}
constexpr bool is_blank(char c) noexcept { return c == ' ' || c == '\t'; }
constexpr bool is_digit(char c) noexcept { return c >= '0' && c <= '9'; }

// Linux rejects '/', ':' and white space in interface names (dev_valid_name); control bytes cannot be written back
// to a line either. '#' is refused too: a name holding '#' is a frame where the name should be.
constexpr bool is_interface_char(char c) noexcept {
  const auto u = static_cast<unsigned char>(c);
  return u > 0x20 && u != 0x7F && c != '/' && c != ':' && c != '#';
}
inline bool valid_interface_name(std::string_view name) noexcept {
  if (name.empty() || name.size() > kMaxInterfaceName) return false;
  for (char c : name) {
    if (!is_interface_char(c)) return false;
  }
  return true;
}

constexpr char kHexUpper[] = "0123456789ABCDEF";

}  // namespace latctl::hal::candump::text
