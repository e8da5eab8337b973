// SciPy cross-check, live: the C++ Ad, Bd, Q, K and R settings of both vehicles x both discretisations x {the
// shipped R(v) schedule, constant R} x 25 speeds go to scipy.linalg.solve_discrete_are (scipy_dare_check.py under
// /usr/bin/python3), which computes R(v) from the formula itself. No frozen reference numbers.
#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>

#include "latctl/config/vehicle_file.hpp"
#include "latctl/lqr/lqr.hpp"
#include "lqr_test_util.hpp"
#include "support/exact_text.hpp"
#include "support/test_paths.hpp"

namespace latctl::lqr {
namespace {

using test::put;

TEST(LqrScipy, GainsMatchSolveDiscreteAreToOneInABillion) {
  // Dense at low speed, where the gains change fastest and the closed loop is slowest.
  const double speeds[] = {1.0,  1.05, 1.1,  1.25, 1.5,  2.0,  2.5,  3.0,  4.0,  5.0,  6.5,  8.0, 10.0,
                           12.5, 15.0, 17.5, 20.0, 22.5, 25.0, 27.5, 30.0, 33.0, 36.0, 38.5, 40.0};
  std::ostringstream cases;
  int n = 0;
  for (const char* name : {"lincoln_mkz", "rajamani_sedan"}) {
    const auto shipped = config::load_vehicle_file(test::vehicle_config(name));
    ASSERT_TRUE(shipped.lqr.r_scheduled()) << name;
    for (bool scheduled : {true, false}) {
      for (auto d : {config::Discretization::kZoh, config::Discretization::kTustin}) {
        auto f = shipped;
        if (!scheduled) f.lqr.r_speed_exponent = 0.0;
        f.lqr.discretization = d;
        for (double v : speeds) {
          const core::ErrorModel m = core::error_model(f.vehicle, v);
          const DiscreteModel dm = discretize(m, f.lqr.period_s, d);
          const DareSolution s = solve_at_speed(f.vehicle, f.lqr, v);
          cases << name << ' ' << config::to_string(d);
          put(cases, v);
          put(cases, f.lqr.period_s);
          for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) put(cases, m.a(i, j));
          for (int i = 0; i < 4; ++i) put(cases, m.b1(i));
          for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) put(cases, dm.ad(i, j));
          for (int i = 0; i < 4; ++i) put(cases, dm.bd(i));
          for (double q : f.lqr.q) put(cases, q);
          // The settings, not R(v): the script applies the schedule formula on its own.
          put(cases, f.lqr.r);
          put(cases, f.lqr.r_speed_exponent);
          put(cases, f.lqr.r_reference_speed_mps);
          for (int i = 0; i < 4; ++i) put(cases, s.k(i));
          cases << '\n';
          ++n;
        }
      }
    }
  }
  ASSERT_EQ(n, 200);
  test::ScratchDir dir;
  test::write_text(dir / "cases.txt", cases.str());
  const auto script = test::source_dir() / "tests" / "tools" / "scipy_dare_check.py";
  const auto r = test::run_command(test::python() + " " + test::quote(script) + " " + test::quote(dir / "cases.txt"),
                                   /*merge_stderr=*/false);
  ASSERT_EQ(r.exit_code, 0) << r.output;

  std::istringstream lines(r.output);
  std::string name, disc;
  double v = 0, rel_k = 0, rel_ad = 0, rel_bd = 0, worst = 0;
  int seen = 0;
  while (lines >> name >> disc >> v >> rel_k >> rel_ad >> rel_bd) {
    ++seen;
    EXPECT_LE(rel_k, 1e-9) << name << ' ' << disc << ' ' << v;
    EXPECT_LE(rel_ad, 1e-12) << name << ' ' << disc << ' ' << v;
    EXPECT_LE(rel_bd, 1e-12) << name << ' ' << disc << ' ' << v;
    worst = std::max(worst, rel_k);
  }
  EXPECT_EQ(seen, n) << r.output;
  std::printf("worst max|dK|/max|K| vs SciPy over %d cases: %.3g\n", seen, worst);
  RecordProperty("worst_rel_k_vs_scipy", std::to_string(worst));
}

}  // namespace
}  // namespace latctl::lqr
