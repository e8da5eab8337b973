// The per-cycle inputs CSV of a replay (`latctl replay --inputs-csv`): one row per cycle with the core::Inputs the
// firmware built from the frames it accepted, in SI units and ISO 8855 signs, so a replay can be checked against a
// recording's ground truth signal by signal. Host side: allocates and throws.
//
// Columns: t_s (the cycle's tick on the trace's clock, exact to the nanosecond), speed_mps, yaw_rate_rad_s, swa_rad,
// swa_rate_rad_s, driver_torque_nm, eps_state (0 not ready, 1 ready, 2 fault), engage_request (0/1), the health of
// each message (0 fresh, 1 stale, 2 invalid: speed_health, yaw_rate_health, eps_health, request_health), and
// per lane line c0_m, c1_rad and health (left_*, right_*). Numbers are the shortest text that reads back as the
// same double.
#pragma once

#include <cstdint>
#include <fstream>
#include <string>

#include "latctl/core/inputs.hpp"

namespace latctl::app {

class InputsCsvWriter {
 public:
  // Opens (truncates) path and writes the header. Throws std::runtime_error naming the file when it cannot.
  explicit InputsCsvWriter(const std::string& path);
  // One row: the cycle at tick_ns (trace clock) with the inputs it ran on.
  void row(std::int64_t tick_ns, const core::Inputs& in);
  // Flushes and checks the stream; throws std::runtime_error naming the file on a write error.
  void close();

  [[nodiscard]] static const char* header() noexcept;

 private:
  std::string path_;
  std::ofstream out_;
  std::string line_;
};

}  // namespace latctl::app
