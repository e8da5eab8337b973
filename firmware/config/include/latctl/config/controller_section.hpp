// [controller]: thresholds, times and tuning of the controller step, with units in every key. An absent section
// or key takes the declared default (latctl/params/controller.def, listed in docs/controller.md); a present key is
// validated like [vehicle]: wrong type, non-finite, out of range, a broken rule against another key or an unknown
// key is a ConfigError naming file, key, value and rule.
#pragma once

#include "latctl/config/toml_section.hpp"
#include "latctl/core/controller_params.hpp"

namespace latctl::config {

[[nodiscard]] core::ControllerParams parse_controller_section(const TomlSection& s);

}  // namespace latctl::config
