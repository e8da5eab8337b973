// One trace row from what a closed-loop cycle knows: the plant's truth and the two ends of the bus (what the vehicle
// sent the controller, what it decoded back). The SIL loop (sim_run.cpp) and the HIL plant (tools/hil) both record
// through it, so their trace.csv columns mean exactly the same.
#pragma once

#include "latctl/plant/plant.hpp"
#include "latctl/sim/port_vehicle.hpp"
#include "latctl/sim/trace.hpp"
#include "latctl/sim/vehicle_frames.hpp"

namespace latctl::sim {

// Every column but jerk_y_mps3 (fill_jerk adds it from the previous row).
[[nodiscard]] TraceRow make_trace_row(double t_s, const plant::Truth& truth, const EcuFrameDecoder& decoder,
                                      const VehicleFrameEncoder& encoder);

// On a car port the bus columns come from the car's frames: the command as the EPS decoded it (an angle port's
// angle; a torque port's wire value is a torque, so swa_cmd_deg and swa_cmd_ctrl_deg are NaN), its request bit, and
// the speed and angle the firmware reads. A car's bus carries no LATCTL_STATUS: mode, fault_bits and e_lat_ctrl_m
// are left as no status gives them (OFF, 0, 0); the SIL loop fills them from the firmware itself.
void fill_port_columns(const PortVehicle& car, bool torque_port, TraceRow& row);

}  // namespace latctl::sim
