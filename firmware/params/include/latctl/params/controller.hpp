// [controller]: the declared keys (controller.def) as a table of ParamInfo, for every reader of the metadata
// (the core's validation, the TOML reader, the docs and params.json).
#pragma once

#include <cstdint>

#include "latctl/params/param_spec.hpp"

namespace latctl::params {

// How far back a lane frame's pose can be looked up (camera latency + lane age): the controller's odometry
// history (64 poses at 10 ms), less a few cycles of margin.
inline constexpr double kMaxLaneLookBack_s = 0.6;

inline constexpr ParamInfo kController[] = {
#define LATCTL_PARAM(key, type, field, unit, to_si, def, lo, hi, doc) \
  info<type>(#key, unit, to_si, static_cast<double>(def), lo, hi, doc),
#include "latctl/params/controller.def"
#undef LATCTL_PARAM
};
static_assert(well_formed(kController));

}  // namespace latctl::params
