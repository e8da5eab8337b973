// Lateral error dynamics of the linear single-track model (docs/theory.md, section 3), the model the LQR is designed
// on.
#pragma once

#include "latctl/core/types.hpp"
#include "latctl/core/vehicle.hpp"

namespace latctl::core {

// d/dt e = A(vx) e + B1 delta + B2(vx) psi_dot_des, e = [e1, e1_dot, e2, e2_dot].
struct ErrorModel {
  Mat4 a = Mat4::Zero();
  Vec4 b1 = Vec4::Zero();
  Vec4 b2 = Vec4::Zero();
};

// Continuous-time matrices at longitudinal speed vx_mps. The model is singular at standstill: callers must not
// evaluate it below the configured minimum speed (the gain table never does).
[[nodiscard]] ErrorModel error_model(const VehicleParams& p, double vx_mps) noexcept;

}  // namespace latctl::core
