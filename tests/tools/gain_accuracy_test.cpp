// Interpolation accuracy of the shipped grids: the firmware's GainTable lookup against the exact DARE at 1000
// random speeds in [min, max], for both vehicles and both discretisations, with the shipped R(v) schedule and with
// constant R. Error per speed:
// ||K_table - K_exact||_inf / ||K_exact||_inf (docs/gain-table.md); the bar is 1e-4.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <random>

#include "latctl/config/vehicle_file.hpp"
#include "latctl/lqr/lqr.hpp"
#include "lqr_test_util.hpp"
#include "support/test_paths.hpp"

namespace latctl::lqr {
namespace {

struct Case {
  const char* vehicle;
  config::Discretization disc;
  bool scheduled;  // the shipped R(v) schedule, or constant R = r
};

class GainAccuracy : public ::testing::TestWithParam<Case> {};

TEST_P(GainAccuracy, ShippedGridMeetsTheOneInTenThousandBar) {
  auto f = config::load_vehicle_file(test::vehicle_config(GetParam().vehicle));
  f.lqr.discretization = GetParam().disc;
  ASSERT_TRUE(f.lqr.r_scheduled());
  if (!GetParam().scheduled) f.lqr.r_speed_exponent = 0.0;
  const GainGrid grid = generate_gain_grid(f.vehicle, f.lqr);
  auto table = std::make_unique<core::GainTable>();
  fill_table(grid, *table);

  std::mt19937_64 rng(20260101);
  std::uniform_real_distribution<double> speed(f.lqr.speed_min_mps, f.lqr.speed_max_mps);
  double worst = 0.0, worst_at = 0.0;
  for (int i = 0; i < 1000; ++i) {
    const double v = speed(rng);
    const double e = test::relative_gain_error(table->lookup(v), solve_at_speed(f.vehicle, f.lqr, v).k);
    if (e > worst) {
      worst = e;
      worst_at = v;
    }
  }
  std::printf("%s %s %s step %g: worst relative error %.3g at %.4f m/s\n", GetParam().vehicle,
              config::to_string(GetParam().disc), GetParam().scheduled ? "R(v)" : "constant R", f.lqr.speed_step_mps,
              worst, worst_at);
  RecordProperty("worst_relative_error", std::to_string(worst));
  EXPECT_LE(worst, 1e-4) << "at " << worst_at << " m/s";
}

INSTANTIATE_TEST_SUITE_P(BothVehiclesBothDiscretisations, GainAccuracy,
                         ::testing::Values(Case{"lincoln_mkz", config::Discretization::kZoh, true},
                                           Case{"lincoln_mkz", config::Discretization::kTustin, true},
                                           Case{"rajamani_sedan", config::Discretization::kZoh, true},
                                           Case{"rajamani_sedan", config::Discretization::kTustin, true},
                                           Case{"lincoln_mkz", config::Discretization::kZoh, false},
                                           Case{"rajamani_sedan", config::Discretization::kTustin, false}),
                         [](const auto& info) {
                           return std::string(info.param.vehicle) + "_" + config::to_string(info.param.disc) +
                                  (info.param.scheduled ? "_scheduled" : "_constant_r");
                         });

}  // namespace
}  // namespace latctl::lqr
