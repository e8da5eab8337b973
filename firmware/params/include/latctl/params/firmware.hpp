// [rx], [rt] and [watchdog] of the firmware file: the declared keys (rx.def, rt.def, watchdog.def) as tables of
// ParamInfo, and the defaults the app's structs take from them.
#pragma once

#include <cstddef>
#include <cstdint>

#include "latctl/params/param_spec.hpp"

namespace latctl::params {

inline constexpr ParamInfo kRx[] = {
#define LATCTL_PARAM(key, type, field, unit, to_si, def, lo, hi, doc) \
  info<type>(#key, unit, to_si, static_cast<double>(def), lo, hi, doc),
#include "latctl/params/rx.def"
#undef LATCTL_PARAM
};
static_assert(well_formed(kRx));

inline constexpr ParamInfo kRt[] = {
#define LATCTL_PARAM(key, type, field, unit, to_si, def, lo, hi, doc) \
  info<type>(#key, unit, to_si, static_cast<double>(def), lo, hi, doc),
#include "latctl/params/rt.def"
#undef LATCTL_PARAM
};
static_assert(well_formed(kRt));

inline constexpr ParamInfo kWatchdog[] = {
#define LATCTL_PARAM(key, type, field, unit, to_si, def, lo, hi, doc) \
  info<type>(#key, unit, to_si, static_cast<double>(def), lo, hi, doc),
#include "latctl/params/watchdog.def"
#undef LATCTL_PARAM
};
static_assert(well_formed(kWatchdog));

}  // namespace latctl::params
