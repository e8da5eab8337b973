// One closed-loop run as a table: a row per controller cycle with the truth (pose, errors against the true centre
// line, lateral acceleration), what went over the bus (command, request bit, mode, the speed the controller was
// sent) and the steering wheel. Written as DIR/trace.csv by `latctl sim` and by the HIL plant alike.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "latctl/config/staged_files.hpp"
#include "latctl/core/outputs.hpp"

namespace latctl::sim {

struct TraceRow {
  // The columns of trace.csv (docs/sim.md), in their order.
  double t_s = 0.0;
  double x_m = 0.0;
  double y_m = 0.0;
  double psi_rad = 0.0;
  double e_lat_true_m = 0.0;           // centre of gravity vs the true centre line, + left
  double e_heading_true_rad = 0.0;     // heading minus road heading
  double swa_cmd_deg = 0.0;            // STEERING_COMMAND as the EPS decoded it
  double swa_meas_deg = 0.0;           // the steering wheel (plant truth)
  double speed_mps = 0.0;              // true longitudinal speed
  double a_y_mps2 = 0.0;               // body lateral acceleration at the CG
  double jerk_y_mps3 = 0.0;            // (a_y - previous row's a_y) / (t - previous t); 0 on the first row
  core::Mode mode = core::Mode::kOff;  // LATCTL_STATUS as the vehicle decoded it
  // Further columns (docs/sim.md).
  bool steer_request = false;
  std::uint16_t fault_bits = 0;
  double s_m = 0.0;  // arc length of the foot point on the road
  double road_curvature_per_m = 0.0;
  double swa_rate_deg_s = 0.0;    // the steering wheel's rate (plant truth)
  double speed_bus_mps = 0.0;     // the last VEHICLE_DYNAMICS speed the vehicle put on the bus
  double swa_meas_bus_deg = 0.0;  // the last EPS_STATUS angle the vehicle put on the bus
  double e_lat_ctrl_m = 0.0;      // the controller's own e_d (LATCTL_STATUS)
  // The controller's command before STEERING_COMMAND rounds it to 0.1 deg (SIL reads it off the ECU; where only the
  // bus is visible, as in HIL, the decoded command). Rates of the command are taken from it: the wire's step alone
  // would make a command that drifts by 1 deg/s read as 10 deg/s one cycle in ten.
  double swa_cmd_ctrl_deg = 0.0;
};

// Column names of trace.csv, in order.
[[nodiscard]] const std::vector<std::string>& trace_columns();

// Header line plus one line per row; numbers in a fixed format so that equal runs give equal bytes.
void write_trace_csv(std::ostream& os, const std::vector<TraceRow>& rows);
// Stages `path` in `staged` and writes the rows to it. Throws std::runtime_error naming the path on a write error.
void write_trace_csv(const std::string& path, const std::vector<TraceRow>& rows, config::StagedFiles& staged);

// Fills jerk_y_mps3 of `row` from the previous row (the recorder calls it as rows are appended).
void fill_jerk(const TraceRow* previous, TraceRow& row) noexcept;

}  // namespace latctl::sim
