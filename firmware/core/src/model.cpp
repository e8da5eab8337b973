// Error-dynamics matrices of docs/theory.md, section 3; C_f, C_r are the config's per-axle stiffness (2 C_alpha).
#include "latctl/core/model.hpp"

namespace latctl::core {

ErrorModel error_model(const VehicleParams& p, double vx_mps) noexcept {
  const double cf = p.cf_axle_n_per_rad;
  const double cr = p.cr_axle_n_per_rad;
  const double m = p.mass_kg;
  const double iz = p.yaw_inertia_kgm2;
  const double lf = p.lf_m;
  const double lr = p.lr_m;
  const double v = vx_mps;

  ErrorModel em;
  em.a(0, 1) = 1.0;
  em.a(1, 1) = -(cf + cr) / (m * v);
  em.a(1, 2) = (cf + cr) / m;
  em.a(1, 3) = (-cf * lf + cr * lr) / (m * v);
  em.a(2, 3) = 1.0;
  em.a(3, 1) = -(cf * lf - cr * lr) / (iz * v);
  em.a(3, 2) = (cf * lf - cr * lr) / iz;
  em.a(3, 3) = -(cf * lf * lf + cr * lr * lr) / (iz * v);

  em.b1(1) = cf / m;
  em.b1(3) = cf * lf / iz;

  em.b2(1) = -(cf * lf - cr * lr) / (m * v) - v;
  em.b2(3) = -(cf * lf * lf + cr * lr * lr) / (iz * v);
  return em;
}

}  // namespace latctl::core
