// The Kalman estimator (lane_estimator.hpp) against physics derived here, not read from the code: the single-track
// model's steady cornering, a numerical integration of its continuous model, camera frames of a known straight
// lane at 10-30 Hz and 40-120 ms latency, and sensor errors it has to find (gyro bias, angle-sensor offset).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "controller_test_support.hpp"
#include "latctl/core/lane_estimator.hpp"

namespace latctl::core {
namespace {

constexpr double kDt = 0.01;

// Steady cornering of the single-track model (docs/theory.md, sections 2 and 5), written from the formulas: the
// front-wheel angle delta gives the yaw rate r = v delta / (L + Kv v^2) and the lateral velocity
// vy = (lr - lf m v^2 / (Cr L)) r.
TEST(LaneEstimatorModel, SteadyStateOfTheMotionRowsIsSteadyCornering) {
  const VehicleParams v = testing::mkz();
  for (double speed : {5.0, 15.0, 25.0, 35.0}) {
    const EstimatorModel m = estimator_model(v, EstimatorNoise{}, speed);
    const double swa = 0.05;  // rad at the wheel
    // 0 = a_mm [vy r]' + b_m swa
    Eigen::Matrix2d amm;
    amm << m.a(est::kVy, est::kVy), m.a(est::kVy, est::kYawRate), m.a(est::kYawRate, est::kVy),
        m.a(est::kYawRate, est::kYawRate);
    const Eigen::Vector2d x = amm.lu().solve(-Eigen::Vector2d(m.b(est::kVy), m.b(est::kYawRate)) * swa);
    const double l = v.lf_m + v.lr_m;
    const double kv = v.lr_m * v.mass_kg / (v.cf_axle_n_per_rad * l) - v.lf_m * v.mass_kg / (v.cr_axle_n_per_rad * l);
    const double delta = swa / v.steering_ratio;
    const double r = speed * delta / (l + kv * speed * speed);
    const double vy = (v.lr_m - v.lf_m * v.mass_kg * speed * speed / (v.cr_axle_n_per_rad * l)) * r;
    EXPECT_NEAR(x(1), r, 1e-9 * std::fabs(r)) << speed;
    EXPECT_NEAR(x(0), vy, 1e-9 * std::fabs(r) * l) << speed;
  }
}

// A sensor offset is an angle the wheel does not have: the model takes it off the measured angle.
TEST(LaneEstimatorModel, TheAngleOffsetActsAsMinusTheMeasuredAngle) {
  const EstimatorModel m = estimator_model(testing::mkz(), EstimatorNoise{}, 20.0);
  EXPECT_EQ(m.a(est::kVy, est::kSwaOffset), -m.b(est::kVy));
  EXPECT_EQ(m.a(est::kYawRate, est::kSwaOffset), -m.b(est::kYawRate));
  EXPECT_GT(m.b(est::kVy), 0.0);
  EXPECT_GT(m.b(est::kYawRate), 0.0);
}

// Below the model's speed there is no single-track dynamics and no steering input.
TEST(LaneEstimatorModel, BelowTheModelSpeedTheLateralVelocityDecaysAndNothingIsSteered) {
  const EstimatorModel m = estimator_model(testing::mkz(), EstimatorNoise{}, 0.5 * kMinModelSpeed_mps);
  EXPECT_EQ(m.a(est::kVy, est::kVy), -1.0 / kSlowDecay_s);
  EXPECT_EQ(m.b(est::kVy), 0.0);
  EXPECT_EQ(m.b(est::kYawRate), 0.0);
  EXPECT_EQ(m.a(est::kYawRate, est::kYawRate), 0.0);
}

// phi and gamma against a fine RK4 integration of dx/dt = a x + b u from each unit vector and from u = 1.
TEST(LaneEstimatorModel, DiscretisationMatchesRk4Integration) {
  const VehicleParams v = testing::mkz();
  for (double speed : {4.0, 25.0}) {
    const EstimatorModel m = estimator_model(v, EstimatorNoise{}, speed);
    const Discrete d = discretise(m, kDt);
    const auto integrate = [&](EstVec x, double u) {
      const int n = 1000;
      const double h = kDt / n;
      const auto f = [&](const EstVec& s) -> EstVec { return m.a * s + m.b * u; };
      for (int i = 0; i < n; ++i) {
        const EstVec k1 = f(x);
        const EstVec k2 = f(x + 0.5 * h * k1);
        const EstVec k3 = f(x + 0.5 * h * k2);
        const EstVec k4 = f(x + h * k3);
        x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      }
      return x;
    };
    for (int j = 0; j < kEstStates; ++j) {
      const EstVec col = integrate(EstVec::Unit(j), 0.0);
      EXPECT_LT((col - d.phi.col(j)).cwiseAbs().maxCoeff(), 1e-10) << speed << " column " << j;
    }
    const EstVec g = integrate(EstVec::Zero(), 1.0);
    EXPECT_LT((g - d.gamma).cwiseAbs().maxCoeff(), 1e-10 * g.cwiseAbs().maxCoeff()) << speed;
  }
}

EstimatorParams params_with(double gyro_noise) {
  EstimatorParams p;
  p.noise.gyro_noise_rad_s = gyro_noise;
  return p;
}

// A straight lane in the world (y = 0), the car driving straight along heading psi from lateral position y0:
// the lane in the vehicle frame at time t.
LanePolynomial straight_lane_seen(double y0, double psi, double speed, double t) {
  const double y = y0 + speed * std::sin(psi) * t;
  return {-y / std::cos(psi), -std::tan(psi), 0.0, 0.0};
}

// Frames at any rate and latency are corrected at their exposure: with the car crossing the lane at 1 deg and
// 25 m/s (0.44 m/s sideways), a frame 120 ms late taken as current would be 5 cm off.
TEST(LaneEstimator, FramesAtTenToThirtyHertzAndFortyToOneHundredTwentyMsAreCorrectedAtTheirExposure) {
  const double speed = 25.0;
  const double psi = 1.0 * 3.14159265358979 / 180.0;
  for (double rate : {10.0, 20.0, 30.0}) {
    for (double latency : {0.04, 0.08, 0.12}) {
      LaneEstimator e;
      e.configure(testing::mkz(), params_with(1e-4));
      double next_exposure = 0.0;
      double worst_c0 = 0.0;
      double worst_c1 = 0.0;
      for (int k = 0; k <= 1000; ++k) {
        const double t = k * kDt;
        e.predict(t, kDt, speed, 0.0, true, 0.0);
        // Every frame whose arrival (exposure + latency) falls in this cycle.
        while (next_exposure + latency <= t + 1e-9) {
          const CentreMeasurement m{straight_lane_seen(0.0, psi, speed, next_exposure), next_exposure, true};
          // The exposure falls between cycles at 30 Hz: the filter takes the cycle at or before it, at most 10 ms
          // (4.4 mm at 0.44 m/s) early.
          EXPECT_TRUE(e.correct(m));
          next_exposure += 1.0 / rate;
        }
        if (t >= 5.0) {
          const LanePolynomial truth = straight_lane_seen(0.0, psi, speed, t);
          worst_c0 = std::max(worst_c0, std::fabs(e.centre().c0 - truth.c0));
          worst_c1 = std::max(worst_c1, std::fabs(e.centre().c1 - truth.c1));
        }
      }
      EXPECT_LT(worst_c0, 0.006) << rate << " Hz, " << latency << " s";
      EXPECT_LT(worst_c1, 2e-4) << rate << " Hz, " << latency << " s";
    }
  }
}

// A gyro that reads 0.005 rad/s on a car that does not turn: the lane's constant slope says r = 0, so the filter
// moves the reading into the bias.
TEST(LaneEstimator, AGyroBiasConverges) {
  LaneEstimator e;
  e.configure(testing::mkz(), params_with(1.5e-3));
  std::mt19937_64 rng(7);
  std::normal_distribution<double> gyro_noise(0.0, 1.5e-3);
  const double bias = 0.005;
  for (int k = 0; k <= 3000; ++k) {
    const double t = k * kDt;
    e.predict(t, kDt, 20.0, 0.0, true, bias + gyro_noise(rng));
    if (k % 5 == 0) {
      ASSERT_TRUE(e.correct(CentreMeasurement{straight_lane_seen(0.3, 0.0, 20.0, t), t, true}));
    }
  }
  EXPECT_NEAR(e.state()(est::kGyroBias), bias, 5e-4);
  EXPECT_NEAR(e.state()(est::kYawRate), 0.0, 5e-4);
}

// An angle sensor that reads +0.5 deg on a car that drives straight: the model would turn the car, the lane says
// it does not, and the difference is the offset (60 s: its time constant is about 10 s).
TEST(LaneEstimator, ASteeringAngleOffsetConverges) {
  LaneEstimator e;
  e.configure(testing::mkz(), params_with(1.5e-3));
  const double offset = 0.5 * 3.14159265358979 / 180.0;
  for (int k = 0; k <= 6000; ++k) {
    const double t = k * kDt;
    e.predict(t, kDt, 20.0, offset, true, 0.0);
    if (k % 5 == 0) {
      ASSERT_TRUE(e.correct(CentreMeasurement{straight_lane_seen(0.3, 0.0, 20.0, t), t, true}));
    }
  }
  EXPECT_NEAR(e.state()(est::kSwaOffset), offset, 0.05 * offset);
  EXPECT_NEAR(e.state()(est::kVy), 0.0, 2e-3);
  EXPECT_NEAR(e.centre().c0, -0.3, 0.005);
}

// 3 s of prediction at the given speeds (cycled) and steps, with a steering angle and a yaw rate the model has to
// carry, and the 20 Hz frames of a straight lane 0.3 m to the left (exposed on the 10 ms grid).
struct Estimate {
  EstVec x;
  EstMat p;
};
Estimate predicted(const std::vector<double>& speeds, const std::vector<double>& steps, bool frames) {
  LaneEstimator e;
  e.configure(testing::mkz(), EstimatorParams{});
  double t = 0.0;
  for (int k = 0; k <= 300; ++k) {
    const double dt = steps[static_cast<std::size_t>(k) % steps.size()];
    t += k == 0 ? 0.0 : dt;
    e.predict(t, k == 0 ? 0.0 : dt, speeds[static_cast<std::size_t>(k) % speeds.size()], 0.02, true, 0.01);
    if (frames && k % 5 == 0) (void)e.correct(CentreMeasurement{straight_lane_seen(0.3, 0.0, 20.0, t), t, true});
  }
  return {e.state(), e.covariance()};
}

// The discretisation is a function of the speed on a 0.02 m/s grid and of the step rounded to 0.1 ms: speeds that
// wander inside one cell of the grid, and a step with wake-up jitter, give bit for bit the estimate of the cell's
// own speed and the exact step, whatever speeds came before.
TEST(LaneEstimator, TheStepDependsOnTheSpeedsGridCellAndTheRoundedStepAlone) {
  const Estimate exact = predicted({20.0}, {0.01}, true);
  const Estimate wandering = predicted({20.003, 20.009, 19.991, 19.9901, 20.0099}, {0.01}, true);
  EXPECT_EQ(wandering.x, exact.x);
  EXPECT_EQ(wandering.p, exact.p);
  // The next cell is computed at its own speed, 20.02 m/s, from either end of it.
  const Estimate next_low = predicted({20.0101}, {0.01}, true);
  const Estimate next_high = predicted({20.0299}, {0.01}, true);
  EXPECT_EQ(next_low.x, next_high.x);
  EXPECT_NE(next_low.x, exact.x);
  EXPECT_EQ(predicted({20.02}, {0.01}, true).x, next_low.x);
  // More cells than the cache holds (eight), visited in turn: each is still its own speed's.
  std::vector<double> many;
  for (int i = 0; i < 12; ++i) many.push_back(20.0 + 0.02 * i);
  const Estimate cycled = predicted(many, {0.01}, false);
  std::vector<double> many_off;
  for (int i = 0; i < 12; ++i) many_off.push_back(20.0 + 0.02 * i + (i % 2 == 0 ? 0.009 : -0.009));
  EXPECT_EQ(predicted(many_off, {0.01}, false).x, cycled.x);
  // Jitter of +-40 us on the step (no frames: their exposure would fall on other cycles).
  EXPECT_EQ(predicted({20.0}, {0.01 + 4e-5, 0.01 - 4e-5}, false).x, predicted({20.0}, {0.01}, false).x);
  EXPECT_NE(predicted({20.0}, {0.0102}, false).x, predicted({20.0}, {0.01}, false).x);
}

// The grid does not carry a speed across kMinModelSpeed_mps, where the model changes: 1.995 m/s rounds to the 2.00
// cell but is predicted with the slow model, as 1.9999 m/s is; 2.0 and 2.009 m/s are the single-track model's.
TEST(LaneEstimator, TheSpeedGridKeepsEachSpeedOnItsSideOfTheModelSpeed) {
  const Estimate slow = predicted({1.995}, {0.01}, false);
  EXPECT_EQ(predicted({1.9999}, {0.01}, false).x, slow.x);
  const Estimate fast = predicted({2.0}, {0.01}, false);
  EXPECT_EQ(predicted({2.009}, {0.01}, false).x, fast.x);
  EXPECT_NE(slow.x, fast.x);
  // Alternating across the boundary: each cycle takes its own side's model, as a run on that side alone would.
  EXPECT_NE(predicted({1.995, 2.005}, {0.01}, false).x, slow.x);
  EXPECT_NE(predicted({1.995, 2.005}, {0.01}, false).x, fast.x);
}

TEST(LaneEstimator, FramesOutsideTheHistoryOrNotFiniteAreRefusedAndChangeNothing) {
  LaneEstimator e;
  e.configure(testing::mkz(), EstimatorParams{});
  const CentreMeasurement early{straight_lane_seen(0.0, 0.0, 20.0, 0.0), 0.0, true};
  EXPECT_FALSE(e.correct(early));  // nothing recorded yet
  for (int k = 0; k <= 100; ++k) e.predict(k * kDt, kDt, 20.0, 0.0, true, 0.0);
  ASSERT_TRUE(e.correct(CentreMeasurement{LanePolynomial{0.2, 0.0, 0.0, 0.0}, 0.95, true}));
  const EstVec before = e.state();
  EXPECT_FALSE(e.correct(CentreMeasurement{LanePolynomial{0.2, 0.0, 0.0, 0.0}, 1.0 - 0.65, true}));  // > 64 cycles
  EXPECT_FALSE(e.correct(CentreMeasurement{LanePolynomial{0.2, 0.0, 0.0, 0.0}, 1.02, true}));        // the future
  EXPECT_FALSE(e.correct(CentreMeasurement{LanePolynomial{std::nan(""), 0.0, 0.0, 0.0}, 0.99, true}));
  EXPECT_EQ(e.state(), before);
  EXPECT_EQ(e.frames(), 1u);
}

// A frame whose centre is further than reset_m from the prediction is another line: the lane starts again there.
TEST(LaneEstimator, AJumpBeyondTheResetDistanceRestartsTheLane) {
  LaneEstimator e;
  EstimatorParams p;
  p.reset_m = 0.5;
  e.configure(testing::mkz(), p);
  for (int k = 0; k <= 100; ++k) {
    e.predict(k * kDt, kDt, 20.0, 0.0, true, 0.0);
    if (k % 5 == 0) {
      ASSERT_TRUE(e.correct(CentreMeasurement{LanePolynomial{0.2, 0.0, 0.0, 0.0}, k * kDt, true}));
    }
  }
  EXPECT_NEAR(e.centre().c0, 0.2, 0.01);
  e.predict(1.01, kDt, 20.0, 0.0, true, 0.0);
  ASSERT_TRUE(e.correct(CentreMeasurement{LanePolynomial{-3.4, 0.0, 0.0, 0.0}, 1.01, true}));
  EXPECT_TRUE(e.last_frame_reset());
  EXPECT_EQ(e.resets(), 1u);
  EXPECT_EQ(e.centre().c0, -3.4);
}

// The filter's innovations are as large as its covariance says: truth drawn from the filter's own noise model
// (independent draws of process and sensor noise), mean NIS over 2000 frames inside the 99 % band of chi2(4 N) / N.
TEST(LaneEstimator, NormalisedInnovationIsChiSquareWithFourDegreesOfFreedom) {
  const VehicleParams v = testing::mkz();
  EstimatorParams p;
  const EstimatorNoise& n = p.noise;
  LaneEstimator e;
  e.configure(v, p);
  const double speed = 20.0;
  const EstimatorModel m = estimator_model(v, n, speed);
  const Discrete d = discretise(m, kDt);
  const EstMat q = step_noise(m.q, d, n, kDt);
  const Eigen::LLT<EstMat> llt(q + 1e-30 * EstMat::Identity());
  const EstMat lq = llt.matrixL();
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  EstVec x = EstVec::Zero();
  x(est::kC0) = 0.1;
  double sum = 0.0;
  int frames = 0;
  for (int k = 0; k <= 60000; ++k) {
    const double t = k * kDt;
    if (k > 0) {
      EstVec w;
      for (int i = 0; i < kEstStates; ++i) w(i) = g(rng);
      x = d.phi * x + lq * w;
    }
    e.predict(t, kDt, speed, 0.0, true, x(est::kYawRate) + x(est::kGyroBias) + n.gyro_noise_rad_s * g(rng));
    if (k % 5 == 0) {
      LanePolynomial z{x(0), x(1), x(2), x(3)};
      z.c0 += n.camera[0] / std::sqrt(2.0) * g(rng);
      z.c1 += n.camera[1] / std::sqrt(2.0) * g(rng);
      z.c2 += n.camera[2] / std::sqrt(2.0) * g(rng);
      z.c3 += n.camera[3] / std::sqrt(2.0) * g(rng);
      ASSERT_TRUE(e.correct(CentreMeasurement{z, t, true}));
      if (t >= 20.0) {
        sum += e.last_nis();
        ++frames;
      }
    }
  }
  ASSERT_GT(frames, 2000);
  // chi2(4 N) / N has mean 4 and standard deviation sqrt(8 / N); 2.58 sigma is the two-sided 99 % band.
  const double band = 2.58 * std::sqrt(8.0 / frames);
  EXPECT_NEAR(sum / frames, 4.0, band) << frames << " frames";
}

}  // namespace
}  // namespace latctl::core
