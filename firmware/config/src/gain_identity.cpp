// The gain table's input hash.
#include "latctl/config/gain_identity.hpp"

#include <cinttypes>
#include <cstdio>

#include "latctl/core/gain_table_blob.hpp"
#include "latctl/hash/fnv1a64.hpp"

namespace latctl::config {

namespace {

std::string exact(double x) {
  char buf[40];
  (void)std::snprintf(buf, sizeof buf, "%.17g", x);  // 40 bytes hold any %.17g
  return buf;
}

}  // namespace

std::string gain_table_inputs(const core::VehicleParams& v, const LqrSettings& s) {
  std::string t = "latctl gain table inputs; blob format " + std::to_string(core::kGainBlobVersion) + "\n";
  // append() rather than operator+ chains: GCC 12 -O3 reports a false -Wrestrict on the latter.
  auto add = [&](const char* key, double x) { t.append(key).append("=").append(exact(x)).append("\n"); };
  // [vehicle]. The steering ratio and the actuator limits do not enter K, but the table is judged with them: the
  // R(v) schedule is chosen so that the gains stay inside the ISO 11270 limits, which reach the wheel through the
  // ratio and the actuator's angle and rate. A table signed off for one set is not known to be good for another.
  add("mass_kg", v.mass_kg);
  add("yaw_inertia_kgm2", v.yaw_inertia_kgm2);
  add("cg_to_front_axle_m", v.lf_m);
  add("cg_to_rear_axle_m", v.lr_m);
  add("cornering_stiffness_front_axle_n_per_rad", v.cf_axle_n_per_rad);
  add("cornering_stiffness_rear_axle_n_per_rad", v.cr_axle_n_per_rad);
  add("steering_ratio", v.steering_ratio);
  add("max_steering_wheel_angle_rad", v.max_swa_rad);
  add("max_steering_wheel_rate_rad_s", v.max_swa_rate_rad_s);
  // [lqr]: every key, the schedule's too (also while its exponent is 0, so the text has one fixed shape).
  add("period_s", s.period_s);
  add("q0", s.q[0]);
  add("q1", s.q[1]);
  add("q2", s.q[2]);
  add("q3", s.q[3]);
  add("r", s.r);
  add("r_speed_exponent", s.r_speed_exponent);
  add("r_reference_speed_mps", s.r_reference_speed_mps);
  add("speed_min_mps", s.speed_min_mps);
  add("speed_max_mps", s.speed_max_mps);
  add("speed_step_mps", s.speed_step_mps);
  t.append("discretization=").append(to_string(s.discretization)).append("\n");
  return t;
}

std::uint64_t gain_input_hash(const core::VehicleParams& v, const LqrSettings& s) {
  return hash::fnv1a64(gain_table_inputs(v, s));
}

std::uint64_t gain_input_hash(const VehicleFile& f) { return gain_input_hash(f.vehicle, f.lqr); }

std::string hash_text(std::uint64_t h) {
  char buf[24];
  (void)std::snprintf(buf, sizeof buf, "0x%016" PRIx64, h);  // always 18 characters
  return buf;
}

}  // namespace latctl::config
