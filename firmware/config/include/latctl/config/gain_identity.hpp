// The identity of a gain table: the hash of everything its gains were made from, computed from a vehicle file.
// `latctl gaingen` writes it into every table it makes; the firmware, replay, the simulator and the HIL plant
// compute it from the vehicle file they run with and refuse a table whose hash differs (docs/gain-table.md,
// "Identity").
#pragma once

#include <cstdint>
#include <string>

#include "latctl/config/vehicle_file.hpp"
#include "latctl/core/vehicle.hpp"

namespace latctl::config {

// The canonical text the hash is taken over: one "key=value" line per input, every number in %.17g (exact), in a
// fixed order, headed by the binary format version. Inputs: the whole [vehicle] model (mass, yaw inertia, axle
// distances, axle cornering stiffnesses, steering ratio, steering-wheel angle and rate limits) and the whole
// [lqr] design (period, Q, R and its speed schedule, the speed grid, the discretisation). Not the name: a table
// belongs to numbers, never to a label.
[[nodiscard]] std::string gain_table_inputs(const core::VehicleParams& v, const LqrSettings& s);

// FNV-1a 64 (latctl/hash/fnv1a64.hpp) of gain_table_inputs(v, s).
[[nodiscard]] std::uint64_t gain_input_hash(const core::VehicleParams& v, const LqrSettings& s);
[[nodiscard]] std::uint64_t gain_input_hash(const VehicleFile& f);

// "0x" and 16 lower-case hex digits.
[[nodiscard]] std::string hash_text(std::uint64_t h);

}  // namespace latctl::config
