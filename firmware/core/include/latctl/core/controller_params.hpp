// Tuning, thresholds and times of the controller step ([controller] in the vehicle or firmware TOML file), in SI
// units. Every field, its key, unit, default, range and doc are declared once in latctl/params/controller.def; the
// struct below, its defaults and first_invalid_field() are expanded from there (docs/controller.md lists them).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "latctl/params/controller.hpp"

namespace latctl::core {

using params::kMaxLaneLookBack_s;

struct ControllerParams {
#define LATCTL_PARAM(key, type, field, unit, to_si, def, lo, hi, doc) \
  type field = ::latctl::params::struct_default<type>(def, to_si);
#include "latctl/params/controller.def"
#undef LATCTL_PARAM
};

// Field access for every declared key, in the order of params::kController.
inline constexpr params::Access<ControllerParams> kControllerParamAccess[] = {
#define LATCTL_PARAM(key, type, field, unit, to_si, def, lo, hi, doc)      \
  {[](const ControllerParams& p) { return static_cast<double>(p.field); }, \
   [](ControllerParams& p, double v) { p.field = ::latctl::params::from_si<type>(v); }},
#include "latctl/params/controller.def"
#undef LATCTL_PARAM
};
static_assert(std::size(kControllerParamAccess) == std::size(params::kController));

// nullptr when every field is usable, else the key of the first field that is not (finite, inside its declared
// range, the rules against other keys: ordered ranges, engage torque below the override threshold, latency plus
// lane age inside the pose history). The config loader reports per key with the same rules; this is the
// controller's own last line of defence.
[[nodiscard]] const char* first_invalid_field(const ControllerParams& p) noexcept;

}  // namespace latctl::core
