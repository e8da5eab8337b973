// The plant's own parameters: the optional [plant] section of the vehicle TOML (and its sub-tables), validated
// strictly like [vehicle]. Every key is optional; the defaults are documented in docs/plant.md.
#pragma once

#include <cstdint>

#include "latctl/config/toml_section.hpp"
#include "latctl/config/vehicle_file.hpp"
#include "latctl/core/vehicle.hpp"
#include "latctl/plant/camera.hpp"
#include "latctl/plant/eps.hpp"
#include "latctl/plant/motion_sensor.hpp"
#include "latctl/plant/single_track.hpp"
#include "latctl/plant/torque_eps.hpp"
#include "latctl/plant/tyre.hpp"

namespace latctl::plant {

// What the EPS takes as its command: a steering-wheel angle (EpsActuator) or a normalised torque (TorqueEps).
enum class SteeringMode : std::uint8_t { kAngle, kTorque };

struct SteeringParams {
  SteeringMode mode = SteeringMode::kAngle;
  double natural_frequency_hz = 10.0;
  double damping_ratio = 0.7;
  double transport_delay_s = 0.02;
  double driver_compliance_rad_per_nm = 0.05;  // config key in deg per N*m
  double status_rate_hz = 100.0;               // EPS_STATUS publication rate
  double angle_sensor_offset_rad = 0.0;        // config key in degrees: measured - true steering-wheel angle
  // [plant.steering.torque], mode torque only. Its steering_ratio, max_swa_rad, transport_delay_s and
  // angle_sensor_offset_rad are not read from there: torque_eps_params() takes them from [vehicle] and the keys above.
  TorqueEpsParams torque{};
};

struct PlantParams {
  double integration_rate_hz = 1000.0;
  double low_speed_mps = 1.0;
  double lka_switch_rate_hz = 20.0;
  double friction_coefficient = 1.0;
  TyreShape tyre{};
  SteeringParams steering{};
  CameraParams camera{};
  MotionSensorParams motion{};
  SideLoad side_load{};  // [plant.environment]: crosswind and road bank

  [[nodiscard]] double step_s() const noexcept { return 1.0 / integration_rate_hz; }
};

// [plant] with sub-tables tyre, steering (and steering.torque), camera, motion_sensor, environment. `plant` may be
// absent (all defaults). With `vehicle`, the torque EPS's stability rule includes the aligning torque's stiffness
// from the front cornering stiffness and steering ratio. Throws config::ConfigError naming file, key and value.
[[nodiscard]] PlantParams parse_plant_section(const config::TomlSection& plant,
                                              const core::VehicleParams* vehicle = nullptr);

// The [plant] section of an already loaded vehicle file (its root keeps the whole document).
[[nodiscard]] PlantParams plant_params(const config::VehicleFile& file);

// The actuator's parameters: servo and delay from [plant.steering], limits from [vehicle].
[[nodiscard]] EpsParams eps_params(const PlantParams& p, const core::VehicleParams& vehicle) noexcept;

// The torque EPS's parameters: [plant.steering.torque], the shared delay and sensor offset of [plant.steering], the
// steering ratio and end stops from [vehicle].
[[nodiscard]] TorqueEpsParams torque_eps_params(const PlantParams& p, const core::VehicleParams& vehicle) noexcept;

}  // namespace latctl::plant
