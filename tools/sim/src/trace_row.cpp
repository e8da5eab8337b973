// Trace rows from the truth and the bus (docs/sim.md defines each column).
#include "latctl/sim/trace_row.hpp"

#include <limits>

#include "latctl/core/types.hpp"

namespace latctl::sim {

TraceRow make_trace_row(double t_s, const plant::Truth& truth, const EcuFrameDecoder& decoder,
                        const VehicleFrameEncoder& encoder) {
  const SteeringCommandRx& cmd = decoder.command();
  TraceRow row;
  row.t_s = t_s;
  row.x_m = truth.state.x_m;
  row.y_m = truth.state.y_m;
  row.psi_rad = truth.state.psi_rad;
  row.e_lat_true_m = truth.lateral_error_m;
  row.e_heading_true_rad = truth.heading_error_rad;
  row.swa_cmd_deg = cmd.swa_cmd_deg;
  row.swa_meas_deg = truth.swa_rad * core::kDegPerRad;
  row.speed_mps = truth.state.vx_mps;
  row.a_y_mps2 = truth.lateral_accel_mps2;
  row.mode = decoder.status().mode;
  row.steer_request = cmd.request;
  row.fault_bits = decoder.status().fault_bits;
  row.s_m = truth.s_m;
  row.road_curvature_per_m = truth.road_curvature_per_m;
  row.swa_rate_deg_s = truth.swa_rate_rad_s * core::kDegPerRad;
  row.speed_bus_mps = encoder.sent().speed_mps;
  row.swa_meas_bus_deg = encoder.sent().swa_deg;
  row.e_lat_ctrl_m = decoder.status().lateral_error_m;
  row.swa_cmd_ctrl_deg = cmd.swa_cmd_deg;  // the SIL loop puts the controller's own value here
  return row;
}

void fill_port_columns(const PortVehicle& car, bool torque_port, TraceRow& row) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  row.swa_cmd_deg = torque_port ? nan : car.command().value;
  row.swa_cmd_ctrl_deg = row.swa_cmd_deg;
  row.steer_request = car.command().request;
  row.speed_bus_mps = car.sent_speed_mps();
  row.swa_meas_bus_deg = car.sent_swa_deg();
}

}  // namespace latctl::sim
