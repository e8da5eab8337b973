// The Kalman estimator in closed loop on the plant: a steady side force on the design model with perfect sensors
// leaves no offset. Dead reckoning takes the lateral velocity from the yaw rate (zero on a straight) while the car
// crabs, so each camera frame's held line drifts and the integral drives the controller's estimate of the offset,
// not the offset, to zero; the estimator has the lateral velocity and the side force (as an angle offset) in its
// state.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "latctl/plant/plant.hpp"
#include "latctl/sim/sim_run.hpp"
#include "support/scratch.hpp"
#include "support/test_paths.hpp"

namespace plant = latctl::plant;
namespace sim = latctl::sim;

namespace {

double steady_offset(bool kalman, const plant::Scenario& sc) {
  sim::SimSetup s = sim::load_sim_setup(latctl::test::vehicle_config("lincoln_mkz").string());
  s.controller.estimator_kalman = kalman;
  s.plant.side_load.crosswind_force_n = 600.0;
  s.plant.side_load.crosswind_arm_m = 0.3;
  s.plant.motion.speed_noise_std_mps = 0.0;
  s.plant.motion.yaw_rate_noise_std_rad_s = 0.0;
  s.plant.motion.yaw_rate_bias_rad_s = 0.0;
  s.plant.camera.c0_noise_std_m = 0.0;
  s.plant.camera.c1_noise_std_rad = 0.0;
  const sim::RunResult r = sim::run_scenario(s, sc, sim::ControllerKind::kLqr);
  EXPECT_EQ(r.summary.limit_violations, 0U);
  EXPECT_GT(r.summary.active_fraction, 0.99);
  EXPECT_TRUE(r.summary.steady_state_mean_lateral_error_m.has_value());
  return std::fabs(r.summary.steady_state_mean_lateral_error_m.value_or(1.0));
}

TEST(EstimatorClosedLoop, ASteadySideForceLeavesNoOffsetOnTheDesignModelWithPerfectSensors) {
  const latctl::test::ScratchDir dir;
  const auto path = dir / "side_wind.toml";
  std::ofstream(path) << "[scenario]\nname = \"side_wind\"\ndescription = \"600 N side wind, 25 m/s\"\n"
                         "duration_s = 40.0\nseed = 1\n[road]\ntype = \"segments\"\n[[segment]]\ntype = "
                         "\"straight\"\nlength_m = 1200.0\n[speed]\nconstant_mps = 25.0\n[metrics]\n"
                         "steady_state_from_m = 750.0\nsteady_state_to_m = 1000.0\n";
  const plant::Scenario sc = plant::load_scenario_file(path.string());
  const double with_estimator = steady_offset(true, sc);
  const double dead_reckoning = steady_offset(false, sc);
  // Measured: 2.0 mm against 8.0 mm.
  EXPECT_LT(with_estimator, 0.003);
  EXPECT_LT(with_estimator, 0.5 * dead_reckoning);
}

}  // namespace

namespace {

// The estimator's consistency is reported per run (summary.json "estimator_frames", "estimator_mean_nis"): every
// frame of the 20 Hz camera from 2 s on is counted. On the suite's plant the filter is conservative (mean NIS
// 1.5-2.1 against the 4 of a consistent one; docs/controller.md, "The estimator").
TEST(EstimatorClosedLoop, EachRunReportsTheFramesItCorrectedWithAndTheirMeanNis) {
  const sim::SimSetup s = sim::load_sim_setup(latctl::test::vehicle_config("lincoln_mkz").string());
  ASSERT_TRUE(s.controller.estimator_kalman);
  const plant::Scenario sc = plant::load_scenario_file(plant::resolve_scenario("arc_r500_25mps"));
  const sim::RunResult r = sim::run_scenario(s, sc, sim::ControllerKind::kLqr);
  // 30 s at 20 Hz, from 2 s on: 560 frames.
  EXPECT_NEAR(static_cast<double>(r.stats.estimator_frames), 560.0, 1.0);
  EXPECT_GT(r.stats.estimator_mean_nis, 0.5);
  EXPECT_LT(r.stats.estimator_mean_nis, 4.0);
}

}  // namespace
