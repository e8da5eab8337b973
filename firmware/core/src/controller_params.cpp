// The controller's own check of its parameters (configure() refuses a set that fails it): the declared rules of
// latctl/params/controller.def, applied by the generic check.
#include "latctl/core/controller_params.hpp"

namespace latctl::core {

const char* first_invalid_field(const ControllerParams& p) noexcept {
  const std::size_t i = params::first_violation<ControllerParams>(params::kController, kControllerParamAccess, p);
  return i < std::size(params::kController) ? params::kController[i].key : nullptr;
}

}  // namespace latctl::core
