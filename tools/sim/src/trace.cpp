// trace.csv.
#include "latctl/sim/trace.hpp"

#include <cstdio>
#include <fstream>
#include <ostream>
#include <stdexcept>

namespace latctl::sim {

const std::vector<std::string>& trace_columns() {
  static const std::vector<std::string> cols{"t",
                                             "x",
                                             "y",
                                             "psi",
                                             "e_lat_true_m",
                                             "e_heading_true_rad",
                                             "swa_cmd_deg",
                                             "swa_meas_deg",
                                             "speed_mps",
                                             "a_y_mps2",
                                             "jerk_y_mps3",
                                             "mode",
                                             "steer_request",
                                             "fault_bits",
                                             "s_m",
                                             "road_curvature_per_m",
                                             "swa_rate_deg_s",
                                             "speed_bus_mps",
                                             "swa_meas_bus_deg",
                                             "e_lat_ctrl_m",
                                             "swa_cmd_ctrl_deg"};
  return cols;
}

void fill_jerk(const TraceRow* previous, TraceRow& row) noexcept {
  if (previous == nullptr || !(row.t_s > previous->t_s)) {
    row.jerk_y_mps3 = 0.0;
    return;
  }
  row.jerk_y_mps3 = (row.a_y_mps2 - previous->a_y_mps2) / (row.t_s - previous->t_s);
}

void write_trace_csv(std::ostream& os, const std::vector<TraceRow>& rows) {
  const auto& cols = trace_columns();
  for (std::size_t i = 0; i < cols.size(); ++i) os << (i ? "," : "") << cols[i];
  os << "\n";
  char buf[512];
  for (const TraceRow& r : rows) {
    // %.9g keeps sub-millimetre detail without printing noise digits; the same doubles give the same text.
    const int n = std::snprintf(
        buf, sizeof buf,
        "%.3f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%s,%d,%u,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", r.t_s,
        r.x_m, r.y_m, r.psi_rad, r.e_lat_true_m, r.e_heading_true_rad, r.swa_cmd_deg, r.swa_meas_deg, r.speed_mps,
        r.a_y_mps2, r.jerk_y_mps3, core::to_string(r.mode), r.steer_request ? 1 : 0,
        static_cast<unsigned>(r.fault_bits), r.s_m, r.road_curvature_per_m, r.swa_rate_deg_s, r.speed_bus_mps,
        r.swa_meas_bus_deg, r.e_lat_ctrl_m, r.swa_cmd_ctrl_deg);
    if (n < 0 || static_cast<std::size_t>(n) >= sizeof buf) throw std::runtime_error("trace row does not fit");
    os << buf;
  }
}

void write_trace_csv(const std::string& path, const std::vector<TraceRow>& rows, config::StagedFiles& staged) {
  std::ofstream f(staged.stage(path), std::ios::binary | std::ios::trunc);
  if (!f) throw std::runtime_error(path + ": cannot open for writing");
  write_trace_csv(f, rows);
  f.close();
  if (!f) throw std::runtime_error(path + ": write failed");
}

}  // namespace latctl::sim
