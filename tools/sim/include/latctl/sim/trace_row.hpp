// One trace row from what a closed-loop cycle knows: the plant's truth and the two ends of the bus (what the vehicle
// sent the controller, what it decoded back). The SIL loop (sim_run.cpp) and the HIL plant (tools/hil) both record
// through it, so their trace.csv columns mean exactly the same.
#pragma once

#include "latctl/plant/plant.hpp"
#include "latctl/sim/trace.hpp"
#include "latctl/sim/vehicle_frames.hpp"

namespace latctl::sim {

// Every column but jerk_y_mps3 (fill_jerk adds it from the previous row).
[[nodiscard]] TraceRow make_trace_row(double t_s, const plant::Truth& truth, const EcuFrameDecoder& decoder,
                                      const VehicleFrameEncoder& encoder);

}  // namespace latctl::sim
