// Test plant: the linear error model of docs/theory.md, section 3, discretised exactly (ZOH, the LQR library's
// discretize) including the B2 psi_dot_des disturbance, wrapped so that it produces the controller's Inputs (lane lines
// in the vehicle frame built from the error state) and takes its command through an ideal EPS.
#pragma once

#include <cmath>

#include "latctl/config/vehicle_file.hpp"
#include "latctl/core/inputs.hpp"
#include "latctl/core/model.hpp"
#include "latctl/core/types.hpp"
#include "latctl/lqr/lqr.hpp"

namespace latctl::core::testing {

class LinearLanePlant {
 public:
  // curvature: the road's (constant) curvature, left positive.
  LinearLanePlant(const VehicleParams& v, double speed_mps, double curvature_per_m, double period_s)
      : vehicle_(v), speed_(speed_mps), curvature_(curvature_per_m) {
    const ErrorModel m = error_model(v, speed_mps);
    const lqr::DiscreteModel d1 = lqr::discretize(m, period_s, config::Discretization::kZoh);
    ErrorModel m2 = m;
    m2.b1 = m.b2;  // the same exact discretisation for the disturbance input
    const lqr::DiscreteModel d2 = lqr::discretize(m2, period_s, config::Discretization::kZoh);
    ad_ = d1.ad;
    bd1_ = d1.bd;
    bd2_ = d2.bd;
  }

  // Advances one period with front-wheel angle delta held constant over it.
  void step(double delta_front_rad) {
    e = ad_ * e + bd1_ * (delta_front_rad + steer_bias_rad) + bd2_ * (speed_ * curvature_);
  }
  // A steering misalignment the controller's model does not know (the wheels point this far off the command).
  double steer_bias_rad = 0.0;

  // Yaw rate psi_dot = e2_dot + psi_dot_des.
  [[nodiscard]] double yaw_rate_rad_s() const { return e(3) + speed_ * curvature_; }

  // Lane lines for error state `state`: the centre line passes at distance e1 with relative heading e2 and curvature
  // kappa; its cubic is the circle's third-order Taylor expansion at x = 0 (y' = -tan e2, y'' = kappa g^(3/2),
  // y''' = 3 y' y''^2 / g with g = 1 + y'^2), so the controller sees exactly e1, e2 and kappa.
  [[nodiscard]] LaneLineInput line(const Vec4& state, double side_offset_m, double arrival_time_s) const {
    const double y1 = -std::tan(state(2));
    const double g = 1.0 + y1 * y1;
    const double y2 = curvature_ * g * std::sqrt(g);
    LaneLineInput l;
    l.c0_m = -state(0) / std::cos(state(2)) + side_offset_m;
    l.c1_rad = y1;
    l.c2_per_m = 0.5 * y2;
    l.c3_per_m2 = 0.5 * y1 * y2 * y2 / g;
    l.quality = 3;
    l.view_range_m = 60.0;
    l.arrival_time_s = arrival_time_s;
    l.health = Health::kFresh;
    return l;
  }

  // Everything fresh, request on, camera frame of the current state taken now.
  [[nodiscard]] Inputs inputs(double t, double swa_meas_deg) const {
    Inputs in;
    in.time_s = t;
    in.speed_mps = speed_;
    in.speed_health = Health::kFresh;
    in.yaw_rate_rad_s = yaw_rate_rad_s();
    in.yaw_rate_health = Health::kFresh;
    in.left_lane = line(e, 1.8, t);
    in.right_lane = line(e, -1.8, t);
    in.swa_meas_deg = swa_meas_deg;
    in.eps_state = EpsState::kReady;
    in.eps_health = Health::kFresh;
    in.lka_request = true;
    in.request_health = Health::kFresh;
    return in;
  }

  [[nodiscard]] double speed_mps() const { return speed_; }
  [[nodiscard]] const VehicleParams& vehicle() const { return vehicle_; }

  Vec4 e = Vec4::Zero();  // [e1, e1_dot, e2, e2_dot]

 private:
  VehicleParams vehicle_;
  double speed_;
  double curvature_;
  Mat4 ad_;
  Vec4 bd1_;
  Vec4 bd2_;
};

}  // namespace latctl::core::testing
