// Nonlinear single-track (bicycle) vehicle: states X, Y, psi, vx, vy, r; magic-formula axle forces on static normal
// loads; longitudinal speed prescribed (kinematic); RK4 integration; kinematic fallback at very low speed. A steady
// side load (crosswind force with its yaw moment, road bank) acts on the body besides the tyres.
#pragma once

#include "latctl/core/vehicle.hpp"
#include "latctl/plant/tyre.hpp"

namespace latctl::plant {

struct VehicleState {
  double x_m = 0.0;  // world position of the centre of gravity
  double y_m = 0.0;
  double psi_rad = 0.0;  // yaw, CCW from world x
  double vx_mps = 0.0;   // body-frame velocity of the centre of gravity
  double vy_mps = 0.0;
  double r_rad_s = 0.0;  // yaw rate
};

// What the tyres see and produce for one state and front-wheel angle.
struct AxleForces {
  double front_slip_rad = 0.0;
  double rear_slip_rad = 0.0;
  double front_force_n = 0.0;  // lateral force in the wheel frame
  double rear_force_n = 0.0;
  double lateral_accel_mps2 = 0.0;  // body-frame a_y = vy_dot + vx r at the centre of gravity (every load)
};

// Steady loads on the body that are not the tyres' (docs/plant.md, "Environment"). A crosswind pushes the body
// sideways at its centre of pressure, ahead of the centre of gravity; a banked road tilts gravity into the lateral
// direction (the road's cross slope; positive when its left edge is higher, so the car is pulled to the right).
struct SideLoad {
  double crosswind_force_n = 0.0;  // + pushes left
  double crosswind_arm_m = 0.0;    // centre of pressure ahead of the CG (yaw moment F * arm)
  double bank_slope = 0.0;         // tan of the bank angle (0.04: a 4 % cross slope)

  // Lateral acceleration of the body from gravity on the bank: -g sin(phi).
  [[nodiscard]] double gravity_lateral_mps2() const noexcept;
};

struct SingleTrackOptions {
  double friction_coefficient = 1.0;
  TyreShape shape{};
  SideLoad side_load{};
  // Below this speed the lateral states follow the no-slip kinematic single-track (see docs/plant.md).
  double low_speed_mps = 1.0;
};

class SingleTrack {
 public:
  SingleTrack(const core::VehicleParams& vehicle, const SingleTrackOptions& options);

  [[nodiscard]] AxleForces forces(const VehicleState& s, double delta_rad) const noexcept;

  // d/dt of the state for front-wheel angle delta and prescribed longitudinal acceleration ax.
  [[nodiscard]] VehicleState derivative(const VehicleState& s, double delta_rad, double ax_mps2) const noexcept;

  // Advances by dt. The front-wheel angle moves linearly from delta0 to delta1 over the step and vx linearly from
  // s.vx to vx1 (the speed profile), so that RK4 sees the actuator's motion inside the step. vx ends exactly at vx1.
  [[nodiscard]] VehicleState step(const VehicleState& s, double dt_s, double delta0_rad, double delta1_rad,
                                  double vx1_mps) const noexcept;

  // The no-slip values of vy and r for speed vx and front-wheel angle delta (kinematic bicycle at the CG).
  [[nodiscard]] VehicleState kinematic_lateral(const VehicleState& s, double delta_rad) const noexcept;

  [[nodiscard]] const core::VehicleParams& vehicle() const noexcept { return vehicle_; }
  [[nodiscard]] const AxleTyre& front_tyre() const noexcept { return front_; }
  [[nodiscard]] const AxleTyre& rear_tyre() const noexcept { return rear_; }
  [[nodiscard]] double front_normal_load_n() const noexcept { return fzf_; }
  [[nodiscard]] double rear_normal_load_n() const noexcept { return fzr_; }

 private:
  core::VehicleParams vehicle_;
  SingleTrackOptions options_;
  double fzf_ = 0.0;
  double fzr_ = 0.0;
  AxleTyre front_;
  AxleTyre rear_;
};

}  // namespace latctl::plant
