// Candump traces for the replay and firmware tests, written line by line with printf from hand-built frames
// (not with the HAL's writer): a car driving straight, 0.3 m left of the lane centre, switch on.
#pragma once

#include <cstdio>
#include <fstream>
#include <functional>
#include <string>

#include "hand_frames.hpp"

namespace latctl::apptest {

inline std::string candump_line(std::int64_t t_ns, const char* iface, const hal::CanFrame& f) {
  char buf[128];
  int n = std::snprintf(buf, sizeof buf, "(%lld.%06lld) %s %03X#", static_cast<long long>(t_ns / 1'000'000'000),
                        static_cast<long long>((t_ns % 1'000'000'000) / 1000), iface, static_cast<unsigned>(f.id));
  for (int i = 0; i < f.len; ++i)
    n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), "%02X", f.data[static_cast<std::size_t>(i)]);
  return std::string(buf, static_cast<std::size_t>(n)) + "\n";
}

struct TraceOptions {
  std::int64_t start_ns = 1'700'000'000'000'000'000LL;
  int ticks = 300;                     // 10 ms each
  std::int64_t offset_ns = 3'000'000;  // frames 3 ms into each tick
  // Called per tick with the frames about to be written; may edit or add (e.g. corrupt one).
  std::function<void(int tick, std::string& lines, std::int64_t t_ns)> extra;
};

// Vehicle 20 m/s, EPS ready at 0 deg, switch on, lines at +1.5 / -2.1 m (ISO): the car is 0.3 m left of centre.
inline void write_driving_trace(const std::string& path, const TraceOptions& o = {}) {
  std::ofstream out(path, std::ios::binary);
  std::uint8_t c_vd = 0, c_eps = 0, c_req = 0;
  for (int k = 0; k < o.ticks; ++k) {
    const std::int64_t t = o.start_ns + static_cast<std::int64_t>(k) * 10'000'000 + o.offset_ns;
    std::string lines;
    lines += candump_line(t, "can0", vehicle_dynamics(c_vd, 20.0, 0.0));
    c_vd = static_cast<std::uint8_t>((c_vd + 1) % 16);
    lines += candump_line(t, "can0", eps_status(c_eps, 1, 0.0, 0.0, 0.0));
    c_eps = static_cast<std::uint8_t>((c_eps + 1) % 16);
    if (k % 5 == 0) {
      lines += candump_line(t, "can0", lka_request(c_req, true));
      c_req = static_cast<std::uint8_t>((c_req + 1) % 16);
      lines += candump_line(t, "can0", lane_a(0x766, 3, -1.5, 0.0, 0.0));
      lines += candump_line(t, "can0", lane_b(0x767, 0.0, 60.0, true));
      lines += candump_line(t, "can0", lane_a(0x768, 3, 2.1, 0.0, 0.0));
      lines += candump_line(t, "can0", lane_b(0x769, 0.0, 60.0, true));
    }
    if (o.extra) o.extra(k, lines, t);
    out << lines;
  }
}

}  // namespace latctl::apptest
