// SciPy cross-check, live: the lane estimator's model and discretisation at four speeds go to scipy_kalman_check.py
// (under /usr/bin/python3), which re-discretises with scipy.linalg.expm and solves the filter's steady-state
// covariance with scipy.linalg.solve_discrete_are; the C++ filter, run with a camera frame every cycle until its
// covariance stops changing, must agree. No frozen reference numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "latctl/config/vehicle_file.hpp"
#include "latctl/core/lane_estimator.hpp"
#include "support/exact_text.hpp"
#include "support/scratch.hpp"
#include "support/test_paths.hpp"

namespace latctl::core {
namespace {

using test::put;
using test::put_all;

TEST(EstimatorScipy, SteadyStateCovarianceIsSolveDiscreteAresToOneInABillion) {
  const auto file = config::load_vehicle_file(test::vehicle_config("lincoln_mkz"));
  const EstimatorParams params;  // the defaults, which are [controller]'s
  const EstimatorNoise& n = params.noise;
  const double dt = 0.01;
  std::ostringstream cases;
  int count = 0;
  for (double speed : {5.0, 15.0, 25.0, 35.0}) {
    LaneEstimator e;
    e.configure(file.vehicle, params);
    EstMat last = EstMat::Zero();
    bool converged = false;
    for (int k = 0; k < 200000 && !converged; ++k) {
      const double t = k * dt;
      e.predict(t, dt, speed, 0.0, true, 0.0);
      ASSERT_TRUE(e.correct(CentreMeasurement{LanePolynomial{}, t, true}));
      if (k % 1000 == 999) {
        const EstMat& p = e.covariance();
        const Eigen::Matrix<double, kEstStates, 1> d = p.diagonal().cwiseSqrt();
        const double change = ((p - last).cwiseAbs().array() / (d * d.transpose()).array()).maxCoeff();
        converged = change < 1e-12;
        last = p;
      }
    }
    ASSERT_TRUE(converged) << speed;
    const EstimatorModel m = estimator_model(file.vehicle, n, speed);
    const Discrete d = discretise(m, dt);
    put(cases, speed);
    put(cases, dt);
    put_all(cases, m.a);
    put_all(cases, m.b);
    for (int i = 0; i < kEstStates; ++i) put(cases, m.q(i, i));
    put_all(cases, d.phi);
    put_all(cases, d.gamma);
    put(cases, n.gyro_noise_rad_s);
    put(cases, n.swa_noise_rad);
    for (double c : n.camera) put(cases, c);
    put_all(cases, e.covariance());
    cases << '\n';
    ++count;
  }
  test::ScratchDir dir;
  test::write_text(dir / "cases.txt", cases.str());
  const auto script = test::source_dir() / "tests" / "tools" / "scipy_kalman_check.py";
  const auto r = test::run_command(test::python() + " " + test::quote(script) + " " + test::quote(dir / "cases.txt"),
                                   /*merge_stderr=*/false);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::istringstream lines(r.output);
  double v = 0, rel_phi = 0, rel_gamma = 0, rel_p = 0;
  int seen = 0;
  while (lines >> v >> rel_phi >> rel_gamma >> rel_p) {
    ++seen;
    EXPECT_LE(rel_phi, 1e-12) << v;
    EXPECT_LE(rel_gamma, 1e-12) << v;
    EXPECT_LE(rel_p, 1e-9) << v;  // measured 1e-12 to 3.4e-12
    std::printf("%.0f m/s: phi %.2g, gamma %.2g, P %.2g\n", v, rel_phi, rel_gamma, rel_p);
  }
  EXPECT_EQ(seen, count) << r.output;
}

}  // namespace
}  // namespace latctl::core
