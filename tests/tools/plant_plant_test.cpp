// The assembled plant: sensor schedule and latency, truth against the road, steady-state cornering through the
// EPS and steering ratio, scripted events as the bus would show them, and reproducibility from the seed.
#include <gtest/gtest.h>

#include <cmath>
#include <variant>
#include <vector>

#include "latctl/config/vehicle_file.hpp"
#include "latctl/plant/plant.hpp"
#include "support/test_paths.hpp"

namespace latctl::plant {
namespace {

struct CarSetup {
  core::VehicleParams vehicle;
  PlantParams params;
};

CarSetup mkz() {
  const auto f = config::load_vehicle_file(test::vehicle_config("lincoln_mkz").string());
  return {f.vehicle, plant_params(f)};
}

Scenario shipped(const std::string& name) { return load_scenario_file(resolve_scenario(name)); }

TEST(Plant, PublishesEverySensorOnItsScheduleWithItsLatency) {
  const CarSetup s = mkz();
  Plant p(s.vehicle, s.params, shipped("offset_left_20mps"), 1);
  int camera = 0;
  int motion = 0;
  int eps = 0;
  int lka = 0;
  double last_publish = -1.0;
  for (int cycle = 1; cycle <= 200; ++cycle) {
    p.advance_to(cycle * 0.01);
    for (const SensorMessage& m : p.take_messages()) {
      const double pt = publish_time_s(m);
      ASSERT_GE(pt, last_publish);
      ASSERT_LE(pt, p.time_s() + 1e-9);
      last_publish = pt;
      if (const auto* c = std::get_if<CameraFrame>(&m)) {
        EXPECT_NEAR(c->publish_time_s - c->exposure_time_s, 0.06, 1e-12);
        EXPECT_NEAR(std::remainder(c->exposure_time_s, 0.05), 0.0, 1e-9);
        ++camera;
      } else if (const auto* mo = std::get_if<MotionSample>(&m)) {
        EXPECT_NEAR(std::remainder(mo->time_s, 0.01), 0.0, 1e-9);
        ++motion;
      } else if (std::holds_alternative<EpsSample>(m)) {
        ++eps;
      } else {
        ++lka;
      }
    }
  }
  // 2 s: samples at t = 0 .. 2.00 inclusive; camera frames up to 1.94 s have arrived (1.95 arrives at 2.01).
  EXPECT_EQ(motion, 201);
  EXPECT_EQ(eps, 201);
  EXPECT_EQ(lka, 41);
  EXPECT_EQ(camera, 39);
}

TEST(Plant, ACameraRateThatDoesNotDivideTheGridExposesOnTheNearestStep) {
  CarSetup s = mkz();
  s.params.camera.rate_hz = 30.0;
  Plant p(s.vehicle, s.params, shipped("offset_left_20mps"), 1);
  std::vector<double> exposures;
  p.advance_to(2.0);
  for (const SensorMessage& m : p.take_messages()) {
    if (const auto* c = std::get_if<CameraFrame>(&m)) exposures.push_back(c->exposure_time_s);
  }
  // Frames k = 0 .. 58 have arrived by 2 s (frame 58 is exposed at 1.933 s and arrives at 1.993 s; 59 at 2.027 s).
  ASSERT_EQ(exposures.size(), 59u);
  for (std::size_t k = 0; k < exposures.size(); ++k) {
    EXPECT_NEAR(exposures[k], std::round(1000.0 * static_cast<double>(k) / 30.0) / 1000.0, 1e-12) << k;
  }
}

TEST(Plant, TruthStartsAtTheScenariosOffsetAndDriftsNowhereOnAStraight) {
  const CarSetup s = mkz();
  Plant p(s.vehicle, s.params, shipped("offset_right_20mps"), 1);
  Truth t = p.truth();
  EXPECT_NEAR(t.lateral_error_m, -0.5, 1e-12);
  EXPECT_NEAR(t.heading_error_rad, 0.0, 1e-15);
  EXPECT_EQ(t.state.vx_mps, 20.0);
  p.advance_to(3.0);  // no command: the EPS holds the centred wheel
  t = p.truth();
  EXPECT_NEAR(t.lateral_error_m, -0.5, 1e-9);
  EXPECT_NEAR(t.s_m, 60.0, 1e-9);
  EXPECT_FALSE(t.eps_following);
}

TEST(Plant, CameraSeesTheOffsetTheTruthReports) {
  const CarSetup s = mkz();
  PlantParams quiet = s.params;
  quiet.camera.c0_noise_std_m = 0.0;
  quiet.camera.c1_noise_std_rad = 0.0;
  Plant p(s.vehicle, quiet, shipped("offset_left_20mps"), 1);
  p.advance_to(0.1);
  for (const SensorMessage& m : p.take_messages()) {
    if (const auto* c = std::get_if<CameraFrame>(&m)) {
      EXPECT_NEAR(c->left.c0_m, 1.8 - 0.5, 1e-9);
      EXPECT_NEAR(c->right.c0_m, -1.8 - 0.5, 1e-9);
      EXPECT_EQ(c->left.quality, 3);
    }
  }
}

// Arc of radius r reached through a clothoid; the steady-state steering-wheel angle of the linear model is commanded
// from the start, so the car settles on a circle of the same curvature (not on the road: this is open loop).
TEST(Plant, HeldSteadyStateCommandGivesTheLinearModelsYawRate) {
  const CarSetup s = mkz();
  Scenario sc;
  sc.name = "steady";
  sc.duration_s = 20.0;
  sc.segments = {{SegmentKind::kStraight, 2000.0, 0.0, 0.0}};
  sc.speed = SpeedProfile({0.0}, {22.0});
  Plant p(s.vehicle, s.params, sc, 1);
  const core::VehicleParams& v = s.vehicle;
  const double kappa = 1.0 / 800.0;  // a_y = 0.6 m/s^2
  const double l = v.lf_m + v.lr_m;
  const double kv = v.lr_m * v.mass_kg / (v.cf_axle_n_per_rad * l) - v.lf_m * v.mass_kg / (v.cr_axle_n_per_rad * l);
  const double swa = kappa * (l + kv * 22.0 * 22.0) * v.steering_ratio;
  for (int i = 1; i <= 1000; ++i) {
    p.command_steering(swa, true);
    p.advance_to(i * 0.01);
  }
  const Truth t = p.truth();
  EXPECT_TRUE(t.eps_following);
  EXPECT_NEAR(t.swa_rad, swa, 1e-9);
  EXPECT_NEAR(t.state.r_rad_s, 22.0 * kappa, 2e-3 * 22.0 * kappa);
  EXPECT_NEAR(t.lateral_accel_mps2, 22.0 * 22.0 * kappa, 2e-3 * 22.0 * 22.0 * kappa);
  EXPECT_NEAR(t.lateral_jerk_mps3, 0.0, 1e-3);
}

TEST(Plant, FaultAndOverrideEventsReachTheEpsStatus) {
  const CarSetup s = mkz();
  Plant f(s.vehicle, s.params, shipped("eps_fault"), 1);
  f.advance_to(6.0);
  bool saw_ready = false;
  bool saw_fault = false;
  for (const SensorMessage& m : f.take_messages()) {
    if (const auto* e = std::get_if<EpsSample>(&m)) {
      EXPECT_EQ(e->state, e->time_s < 5.0 - 1e-9 ? EpsState::kReady : EpsState::kFault) << e->time_s;
      saw_ready |= e->state == EpsState::kReady;
      saw_fault |= e->state == EpsState::kFault;
    }
  }
  EXPECT_TRUE(saw_ready && saw_fault);

  Plant d(s.vehicle, s.params, shipped("driver_override"), 1);
  d.advance_to(7.0);
  for (const SensorMessage& m : d.take_messages()) {
    if (const auto* e = std::get_if<EpsSample>(&m)) {
      const bool inside = e->time_s >= 5.2 && e->time_s <= 5.8;  // past the 0.2 s ramps up and down
      const bool outside = e->time_s < 5.0 || e->time_s >= 6.0;
      if (inside) {
        EXPECT_NEAR(e->driver_torque_nm, 3.0, 1e-12) << e->time_s;
      }
      if (outside) {
        EXPECT_EQ(e->driver_torque_nm, 0.0) << e->time_s;
      }
    }
  }
}

TEST(Plant, LaneDropoutBlanksOnlyTheScriptedLineAndWindow) {
  const CarSetup s = mkz();
  Plant p(s.vehicle, s.params, shipped("lane_loss_left"), 1);
  p.advance_to(11.0);
  int blanked = 0;
  for (const SensorMessage& m : p.take_messages()) {
    if (const auto* c = std::get_if<CameraFrame>(&m)) {
      const bool in_window = c->exposure_time_s >= 8.0 - 1e-9 && c->exposure_time_s < 9.5 - 1e-9;
      EXPECT_EQ(c->left.quality, in_window ? 0 : 3) << c->exposure_time_s;
      EXPECT_EQ(c->right.quality, 3);
      blanked += in_window;
    }
  }
  EXPECT_EQ(blanked, 30);  // 1.5 s at 20 Hz
}

// Drives a plant with a simple feedback on its own sensor stream; returns everything it published, flattened.
std::vector<double> drive(std::uint64_t seed) {
  const CarSetup s = mkz();
  Plant p(s.vehicle, s.params, shipped("clothoid_r250_25mps"), seed);
  std::vector<double> out;
  double c0 = 0.0;
  for (int i = 1; i <= 600; ++i) {
    p.command_steering(-2.0 * c0, true);
    p.advance_to(i * 0.01);
    for (const SensorMessage& m : p.take_messages()) {
      std::visit(
          [&](const auto& v) {
            using T = std::decay_t<decltype(v)>;
            out.push_back(v.publish_time_s);
            if constexpr (std::is_same_v<T, CameraFrame>) {
              c0 = 0.5 * (v.left.c0_m + v.right.c0_m);
              for (const auto* l : {&v.left, &v.right}) {
                out.insert(out.end(), {l->c0_m, l->c1_rad, l->c2_per_m, l->c3_per_m2, l->view_range_m,
                                       static_cast<double>(l->quality)});
              }
            } else if constexpr (std::is_same_v<T, MotionSample>) {
              out.insert(out.end(), {v.speed_mps, v.yaw_rate_rad_s});
            } else if constexpr (std::is_same_v<T, EpsSample>) {
              out.insert(out.end(), {v.swa_rad, v.swa_rate_rad_s, v.driver_torque_nm});
            }
          },
          m);
    }
    out.push_back(p.truth().lateral_error_m);
  }
  return out;
}

TEST(Plant, SameSeedGivesABitIdenticalRunAndAnotherSeedDoesNot) {
  const std::vector<double> a = drive(11);
  const std::vector<double> b = drive(11);
  const std::vector<double> c = drive(12);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << "index " << i;
  ASSERT_EQ(a.size(), c.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differ += a[i] != c[i];
  EXPECT_GT(differ, a.size() / 4);
}

TEST(Plant, NonFiniteSteeringCommandsDoNotReachTheState) {
  const CarSetup s = mkz();
  Plant p(s.vehicle, s.params, shipped("offset_left_20mps"), 1);
  p.command_steering(std::nan(""), true);
  p.advance_to(1.0);
  const Truth t = p.truth();
  EXPECT_TRUE(std::isfinite(t.state.y_m));
  EXPECT_EQ(t.swa_rad, 0.0);
}

TEST(WrapAngle, MapsIntoHalfOpenInterval) {
  const double pi = 3.14159265358979323846;
  EXPECT_DOUBLE_EQ(wrap_angle(pi), pi);
  EXPECT_DOUBLE_EQ(wrap_angle(-pi), pi);
  EXPECT_NEAR(wrap_angle(3.0 * pi + 0.1), -pi + 0.1, 1e-12);
  EXPECT_NEAR(wrap_angle(-0.2), -0.2, 1e-15);
}

}  // namespace
}  // namespace latctl::plant
