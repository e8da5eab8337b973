// [controller] keys -> core::ControllerParams, from their declaration (latctl/params/controller.def): degrees
// converted once, on load, by the declared factor.
#include "latctl/config/controller_section.hpp"

#include "latctl/config/param_reader.hpp"

namespace latctl::config {

core::ControllerParams parse_controller_section(const TomlSection& s) {
  core::ControllerParams p{};
  read_params<core::ControllerParams>(s, params::kController, core::kControllerParamAccess, p);
  return p;
}

}  // namespace latctl::config
