// [vehicle]: the declared keys (vehicle.def) as a table of ParamInfo.
#pragma once

#include "latctl/params/param_spec.hpp"

namespace latctl::params {

inline constexpr ParamInfo kVehicle[] = {
#define LATCTL_PARAM(key, type, field, unit, to_si, def, lo, hi, doc) \
  info<type>(#key, unit, to_si, static_cast<double>(def), lo, hi, doc),
#include "latctl/params/vehicle.def"
#undef LATCTL_PARAM
};
static_assert(well_formed(kVehicle));

}  // namespace latctl::params
