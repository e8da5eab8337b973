// [plant] parsing and validation.
#include "latctl/plant/plant_params.hpp"

#include <cmath>
#include <string>

#include "latctl/core/types.hpp"

namespace latctl::plant {
namespace {

using config::TomlSection;

std::string num(double v) {
  std::string s = std::to_string(v);
  while (s.size() > 1 && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

double in_range(const TomlSection& s, const char* key, double fallback, double lo, double hi) {
  const double v = s.number_or(key, fallback);
  if (!(v >= lo && v <= hi)) s.fail_value(key, "must be in [" + num(lo) + ", " + num(hi) + "]");
  return v;
}

// A publication rate whose period is a whole number of integration steps, so sample times fall on the grid.
double rate(const TomlSection& s, const char* key, double fallback, double integration_rate_hz) {
  const double r = s.positive_or(key, fallback);
  const double ratio = integration_rate_hz / r;
  if (r > integration_rate_hz || std::abs(ratio - std::round(ratio)) > 1e-9 * ratio) {
    s.fail_value(key, "must divide the integration rate " + num(integration_rate_hz) + " Hz into whole steps");
  }
  return r;
}

// [plant.steering.torque]. The ranges bound each value to what a car's steering can be; the stability rule bounds
// their combination, so that RK4 at the integration step stays accurate (torque_eps_fastest_rate_per_s).
void parse_torque_eps(const TomlSection& s, PlantParams& p, const core::VehicleParams* vehicle) {
  TorqueEpsParams& t = p.steering.torque;
  t.inertia_kgm2 = in_range(s, "inertia_kgm2", t.inertia_kgm2, 0.005, 1.0);
  t.damping_nm_s_per_rad = in_range(s, "damping_nm_s_per_rad", t.damping_nm_s_per_rad, 0.0, 20.0);
  t.hands_stiffness_nm_per_rad = in_range(s, "hands_stiffness_nm_per_rad", t.hands_stiffness_nm_per_rad, 0.0, 500.0);
  t.hands_damping_nm_s_per_rad = in_range(s, "hands_damping_nm_s_per_rad", t.hands_damping_nm_s_per_rad, 0.0, 20.0);
  t.pneumatic_trail_m = in_range(s, "pneumatic_trail_m", t.pneumatic_trail_m, 0.0, 0.1);
  t.mechanical_trail_m = in_range(s, "mechanical_trail_m", t.mechanical_trail_m, 0.0, 0.1);
  t.full_command_torque_nm = in_range(s, "full_command_torque_nm", t.full_command_torque_nm, 0.1, 50.0);
  t.motor_bandwidth_hz = in_range(s, "motor_bandwidth_hz", t.motor_bandwidth_hz, 1.0, 200.0);
  s.finish();
  if (p.steering.mode != SteeringMode::kTorque) return;
  TorqueEpsParams check = t;
  if (vehicle) check.steering_ratio = vehicle->steering_ratio;
  const double cf = vehicle ? vehicle->cf_axle_n_per_rad : 0.0;
  const double rate_step = torque_eps_fastest_rate_per_s(check, cf) * p.step_s();
  if (rate_step > kTorqueEpsMaxRateStep) {
    s.fail_value("inertia_kgm2",
                 "too small for the damping and stiffness at integration_rate_hz = " + num(p.integration_rate_hz) +
                     " (needs ((B + c_hands)/J + sqrt((k_hands + trail*C_f/ratio^2)/J)) * step <= "
                     "0.5, is " +
                     num(rate_step) + ")");
  }
}

}  // namespace

PlantParams parse_plant_section(const TomlSection& plant, const core::VehicleParams* vehicle) {
  PlantParams p;
  p.integration_rate_hz = in_range(plant, "integration_rate_hz", p.integration_rate_hz, 1000.0, 100000.0);
  p.low_speed_mps = in_range(plant, "low_speed_mps", p.low_speed_mps, 0.0, 5.0);
  p.lka_switch_rate_hz = rate(plant, "lka_switch_rate_hz", p.lka_switch_rate_hz, p.integration_rate_hz);

  const TomlSection tyre = plant.subsection("tyre");
  p.friction_coefficient = in_range(tyre, "friction_coefficient", p.friction_coefficient, 0.05, 2.0);
  p.tyre.shape_factor_c = in_range(tyre, "shape_factor_c", p.tyre.shape_factor_c, 1.0, 1.999);
  p.tyre.curvature_factor_e = in_range(tyre, "curvature_factor_e", p.tyre.curvature_factor_e, -10.0, 1.0);
  tyre.finish();

  const TomlSection steer = plant.subsection("steering");
  SteeringParams& st = p.steering;
  st.mode =
      steer.choice_or("mode", {"angle", "torque"}, "angle") == "torque" ? SteeringMode::kTorque : SteeringMode::kAngle;
  if (st.mode == SteeringMode::kTorque) {
    for (const char* key : {"natural_frequency_hz", "damping_ratio", "driver_compliance_deg_per_nm"}) {
      if (steer.has(key)) steer.fail_value(key, "applies to mode = \"angle\" only (the torque EPS has no servo)");
    }
  } else if (steer.has("torque")) {
    steer.fail_value("torque", "applies to mode = \"torque\" only (set [plant.steering] mode = \"torque\")");
  }
  st.natural_frequency_hz = steer.positive_or("natural_frequency_hz", st.natural_frequency_hz);
  // RK4 on the servo needs wn * dt well inside its stability region; 0.5 keeps the step error negligible.
  const double wn_dt = 2.0 * core::kPi * st.natural_frequency_hz / p.integration_rate_hz;
  if (wn_dt > 0.5) {
    steer.fail_value("natural_frequency_hz", "too high for integration_rate_hz = " + num(p.integration_rate_hz) +
                                                 " (needs 2*pi*f/rate <= 0.5)");
  }
  st.damping_ratio = in_range(steer, "damping_ratio", st.damping_ratio, 0.05, 5.0);
  st.transport_delay_s = in_range(steer, "transport_delay_s", st.transport_delay_s, 0.0, 1.0);
  st.driver_compliance_rad_per_nm =
      in_range(steer, "driver_compliance_deg_per_nm", st.driver_compliance_rad_per_nm * core::kDegPerRad, 0.0, 90.0) *
      core::kRadPerDeg;
  st.status_rate_hz = rate(steer, "status_rate_hz", st.status_rate_hz, p.integration_rate_hz);
  st.angle_sensor_offset_rad =
      in_range(steer, "angle_sensor_offset_deg", st.angle_sensor_offset_rad * core::kDegPerRad, -10.0, 10.0) *
      core::kRadPerDeg;
  parse_torque_eps(steer.subsection("torque"), p, vehicle);
  steer.finish();

  const TomlSection cam = plant.subsection("camera");
  CameraParams& c = p.camera;
  // Any frame rate: exposures fall on the integration step nearest k / rate (at 1 kHz, 30 Hz jitters by 0.3 ms).
  c.rate_hz = in_range(cam, "rate_hz", c.rate_hz, 1.0, 100.0);
  c.latency_s = in_range(cam, "latency_s", c.latency_s, 0.0, 1.0);
  c.view_range_m = in_range(cam, "view_range_m", c.view_range_m, 10.0, 250.0);
  c.c0_noise_std_m = in_range(cam, "c0_noise_std_m", c.c0_noise_std_m, 0.0, 1.0);
  c.c1_noise_std_rad = in_range(cam, "c1_noise_std_rad", c.c1_noise_std_rad, 0.0, 0.2);
  c.c2_noise_std_per_m = in_range(cam, "c2_noise_std_per_m", c.c2_noise_std_per_m, 0.0, 0.01);
  c.c3_noise_std_per_m2 = in_range(cam, "c3_noise_std_per_m2", c.c3_noise_std_per_m2, 0.0, 1e-3);
  c.sample_spacing_m = in_range(cam, "sample_spacing_m", c.sample_spacing_m, 0.05, c.view_range_m / 16.0);
  cam.finish();

  const TomlSection mot = plant.subsection("motion_sensor");
  MotionSensorParams& m = p.motion;
  m.rate_hz = rate(mot, "rate_hz", m.rate_hz, p.integration_rate_hz);
  m.latency_s = in_range(mot, "latency_s", m.latency_s, 0.0, 1.0);
  m.speed_noise_std_mps = in_range(mot, "speed_noise_std_mps", m.speed_noise_std_mps, 0.0, 5.0);
  m.yaw_rate_noise_std_rad_s = in_range(mot, "yaw_rate_noise_std_rad_s", m.yaw_rate_noise_std_rad_s, 0.0, 1.0);
  m.yaw_rate_bias_rad_s = in_range(mot, "yaw_rate_bias_rad_s", m.yaw_rate_bias_rad_s, -0.5, 0.5);
  mot.finish();

  const TomlSection env = plant.subsection("environment");
  SideLoad& load = p.side_load;
  load.crosswind_force_n = in_range(env, "crosswind_force_n", load.crosswind_force_n, -1e4, 1e4);
  load.crosswind_arm_m = in_range(env, "crosswind_centre_of_pressure_m", load.crosswind_arm_m, -3.0, 3.0);
  load.bank_slope = 0.01 * in_range(env, "bank_percent", 100.0 * load.bank_slope, -15.0, 15.0);
  env.finish();

  plant.finish();
  return p;
}

PlantParams plant_params(const config::VehicleFile& file) {
  const toml::node* node = file.root.get("plant");
  if (node && !node->is_table()) throw config::ConfigError(file.path + ": plant: expected a table [plant]");
  return parse_plant_section(TomlSection(file.path, "plant", node ? node->as_table() : nullptr), &file.vehicle);
}

EpsParams eps_params(const PlantParams& p, const core::VehicleParams& vehicle) noexcept {
  EpsParams e;
  e.natural_frequency_hz = p.steering.natural_frequency_hz;
  e.damping_ratio = p.steering.damping_ratio;
  e.transport_delay_s = p.steering.transport_delay_s;
  e.driver_compliance_rad_per_nm = p.steering.driver_compliance_rad_per_nm;
  e.max_swa_rad = vehicle.max_swa_rad;
  e.max_swa_rate_rad_s = vehicle.max_swa_rate_rad_s;
  e.angle_sensor_offset_rad = p.steering.angle_sensor_offset_rad;
  return e;
}

TorqueEpsParams torque_eps_params(const PlantParams& p, const core::VehicleParams& vehicle) noexcept {
  TorqueEpsParams t = p.steering.torque;
  t.transport_delay_s = p.steering.transport_delay_s;
  t.angle_sensor_offset_rad = p.steering.angle_sensor_offset_rad;
  t.steering_ratio = vehicle.steering_ratio;
  t.max_swa_rad = vehicle.max_swa_rad;
  return t;
}

}  // namespace latctl::plant
