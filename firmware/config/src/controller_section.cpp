// [controller] keys -> core::ControllerParams, from their declaration (latctl/params/controller.def): degrees
// converted once, on load, by the declared factor.
#include "latctl/config/controller_section.hpp"

#include "latctl/config/param_reader.hpp"

namespace latctl::config {

core::ControllerParams parse_controller_section(const TomlSection& s) {
  core::ControllerParams p{};
  // The one key renamed when the tree took a single unit dialect (rad/s is _rad_s everywhere).
  if (s.has("max_plausible_yaw_rate_rps")) {
    s.fail_value("max_plausible_yaw_rate_rps",
                 "renamed max_plausible_yaw_rate_rad_s (every rate in rad/s ends in _rad_s)");
  }
  read_params<core::ControllerParams>(s, params::kController, core::kControllerParamAccess, p);
  return p;
}

}  // namespace latctl::config
