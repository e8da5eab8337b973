// The start-up check of a gain table against the vehicle model (core/gain_check.hpp). References: the zero-order
// hold discretisation and the closed-loop spectral radii are SciPy's (scipy.linalg.expm of the augmented matrix,
// numpy.linalg.eigvals), computed from the error-model formulas typed into the script below, not from latctl:
//
//   m, iz, lf, lr, cf, cr = 2080.0, 4208.0, 1.4224, 1.4224, 155494.663, 155494.663   # lincoln_mkz.toml
//   v, T = 20.0, 0.01
//   A[0,1]=1; A[1,1]=-(cf+cr)/(m*v); A[1,2]=(cf+cr)/m; A[1,3]=(-cf*lf+cr*lr)/(m*v); A[2,3]=1
//   A[3,1]=-(cf*lf-cr*lr)/(iz*v); A[3,2]=(cf*lf-cr*lr)/iz; A[3,3]=-(cf*lf*lf+cr*lr*lr)/(iz*v)
//   B[1]=cf/m; B[3]=cf*lf/iz
//   E = expm([[A*T, B*T], [0, 0]]); Ad, Bd = E[:4,:4], E[:4,4]
//   K = DARE gain for Q = I, R = 10 (scipy.linalg.solve_discrete_are)
//   max(abs(eigvals(Ad - outer(Bd, s*K)))) for s = 1, -1, 100, 0, 0.001, 0.003
//
// The tables are the offline generator's (lqr::generate_gain_grid on the shipped vehicle files) and copies of them
// changed the way a corrupted or hand-edited file would be (all zero, x100, one entry 9e5, grid +30 m/s, negated).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "latctl/config/vehicle_file.hpp"
#include "latctl/core/gain_check.hpp"
#include "latctl/core/model.hpp"
#include "latctl/lqr/lqr.hpp"
#include "support/test_paths.hpp"

namespace latctl::core {
namespace {

VehicleParams mkz() {
  VehicleParams v;
  v.mass_kg = 2080.0;
  v.yaw_inertia_kgm2 = 4208.0;
  v.lf_m = 1.4224;
  v.lr_m = 1.4224;
  v.cf_axle_n_per_rad = 155494.663;
  v.cr_axle_n_per_rad = 155494.663;
  v.steering_ratio = 16.0;
  v.max_swa_rad = 470.0 * M_PI / 180.0;
  v.max_swa_rate_rad_s = 490.0 * M_PI / 180.0;
  return v;
}

const Gain kScipyK(0.27631745381435824, 0.18521218416372603, 2.2777845704188495, 0.18262235153036416);

TEST(GainCheck, ZeroOrderHoldMatchesScipyExpm) {
  Mat4 ad;
  Vec4 bd;
  ASSERT_TRUE(zoh_discretize(error_model(mkz(), 20.0), 0.01, ad, bd));
  const double ref_ad[4][4] = {{1.0, 9.6353576052605003e-03, 7.2928478947900032e-03, 2.4008095523803942e-05},
                               {0.0, 9.2796890943680443e-01, 1.4406218112639122e+00, 7.1133576069767040e-03},
                               {0.0, 0.0, 1.0, 9.6353321421449676e-03},
                               {0.0, 0.0, 0.0, 9.2796394292685180e-01}};
  const double ref_bd[4] = {0.00364960223934369, 0.7215727889827246, 0.00256375040674237, 0.5064402212679143};
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(ad(i, j), ref_ad[i][j], 1e-13) << i << "," << j;
    EXPECT_NEAR(bd(i), ref_bd[i], 1e-13) << i;
  }
}

TEST(GainCheck, SpectralRadiusMatchesNumpy) {
  Mat4 ad;
  Vec4 bd;
  ASSERT_TRUE(zoh_discretize(error_model(mkz(), 20.0), 0.01, ad, bd));
  EXPECT_NEAR(closed_loop_radius(ad, bd, kScipyK), 0.990047400852397, 1e-10);
  EXPECT_NEAR(closed_loop_radius(ad, bd, -kScipyK), 1.2408923790836341, 1e-10);
  EXPECT_NEAR(closed_loop_radius(ad, bd, 100.0 * kScipyK), 22.306334924968656, 1e-8);
  EXPECT_NEAR(closed_loop_radius(ad, bd, Gain::Zero()), 1.0, 1e-12);
  EXPECT_NEAR(closed_loop_radius(ad, bd, 0.001 * kScipyK), 0.9998282844165549, 1e-10);
  EXPECT_NEAR(closed_loop_radius(ad, bd, 0.003 * kScipyK), 0.9994813908582559, 1e-10);
}

// A table of one constant K over 1..40 m/s (the grid of the shipped vehicle files).
std::unique_ptr<GainTable> constant_table(const Gain& k, double v0 = 1.0, double v1 = 40.0, double step = 1.0) {
  std::vector<double> speeds;
  std::vector<GainRow> rows;
  for (double v = v0; v <= v1 + 1e-9; v += step) {
    speeds.push_back(v);
    rows.push_back({k(0), k(1), k(2), k(3)});
  }
  auto t = std::make_unique<GainTable>();
  EXPECT_EQ(t->assign(speeds, rows), GainTable::Status::kOk);
  return t;
}

TEST(GainCheck, TheMarginRefusesAStableLoopThatDecaysTooSlowly) {
  // exp(-0.01 / 30) = 0.99966672: 0.003 K (radius 0.99948 at 20 m/s) is inside it there, 0.001 K (0.99983) is not.
  const double limit = std::exp(-0.01 / kGainCheckMaxTimeConstant_s);
  EXPECT_NEAR(limit, 0.99966672221605, 1e-13);
  const auto slow = constant_table(0.001 * kScipyK, 20.0, 21.0);
  const GainCheckResult r = check_gain_table(*slow, mkz(), 0.01, 20.0, 21.0);
  EXPECT_EQ(r.status, GainCheck::kUnstable);
  EXPECT_DOUBLE_EQ(r.speed_mps, 20.0);
  EXPECT_NEAR(r.value, 0.9998282844165549, 1e-10);
  EXPECT_DOUBLE_EQ(r.limit, limit);
  // 0.003 K: radius 0.99948 at 20 m/s, 0.99947 at 20.5 (the midpoint), 0.99945 at 21 (SciPy): inside the margin.
  const auto enough = constant_table(0.003 * kScipyK, 20.0, 21.0);
  const GainCheckResult ok = check_gain_table(*enough, mkz(), 0.01, 20.0, 21.0);
  EXPECT_EQ(ok.status, GainCheck::kOk);
  EXPECT_EQ(ok.points_checked, 3u);
  EXPECT_NEAR(ok.worst_radius, 0.9994813908582559, 1e-10);
  EXPECT_DOUBLE_EQ(ok.worst_radius_speed_mps, 20.0);
}

struct Shipped {
  config::VehicleFile file;
  std::unique_ptr<GainTable> table = std::make_unique<GainTable>();
};

Shipped shipped(const char* name, config::Discretization d = config::Discretization::kZoh) {
  Shipped s{config::load_vehicle_file(test::vehicle_config(name).string())};
  s.file.lqr.discretization = d;
  lqr::fill_table(lqr::generate_gain_grid(s.file.vehicle, s.file.lqr), *s.table);
  return s;
}

GainCheckResult check(const Shipped& s, const GainTable& t) {
  return check_gain_table(t, s.file.vehicle, s.file.lqr.period_s, s.file.controller.engage_speed_min_mps,
                          s.file.controller.speed_max_mps);
}

// The same grid with other rows or speeds (GainTable::assign's own bounds still apply).
std::unique_ptr<GainTable> changed(const GainTable& t, double speed_shift, void (*row_edit)(std::size_t, GainRow&)) {
  std::vector<double> speeds;
  std::vector<GainRow> rows;
  for (std::size_t i = 0; i < t.size(); ++i) {
    speeds.push_back(t.speed(i) + speed_shift);
    GainRow r = t.row(i);
    if (row_edit) row_edit(i, r);
    rows.push_back(r);
  }
  auto out = std::make_unique<GainTable>();
  EXPECT_EQ(out->assign(speeds, rows), GainTable::Status::kOk);
  return out;
}

TEST(GainCheck, TheShippedVehiclesTablesPassWithBothDiscretisations) {
  for (const char* name : {"lincoln_mkz", "rajamani_sedan"}) {
    for (const auto d : {config::Discretization::kZoh, config::Discretization::kTustin}) {
      const Shipped s = shipped(name, d);
      const GainCheckResult r = check(s, *s.table);
      EXPECT_TRUE(r.ok()) << name << ": " << to_string(r.status) << " at " << r.speed_mps << ", value " << r.value;
      // Every grid speed and every interval midpoint went through the eigenvalue check.
      EXPECT_EQ(r.points_checked, 2 * s.table->size() - 1) << name;
      EXPECT_LT(r.worst_radius, r.limit) << name;
      EXPECT_GT(r.worst_radius, 0.99) << name;  // a real LQR loop at 100 Hz: slow modes near 1, not a degenerate 0
    }
  }
}

TEST(GainCheck, AllZeroGainsAreRefusedAtTheFirstGridSpeed) {
  const Shipped s = shipped("lincoln_mkz");
  const auto t = changed(*s.table, 0.0, [](std::size_t, GainRow& r) { r = {0.0, 0.0, 0.0, 0.0}; });
  const GainCheckResult r = check(s, *t);
  EXPECT_EQ(r.status, GainCheck::kWrongSign);  // k_ed = 0: no restoring action on an offset (radius exactly 1)
  EXPECT_DOUBLE_EQ(r.speed_mps, 1.0);
  EXPECT_EQ(r.gain_index, 0);
  EXPECT_EQ(r.value, 0.0);
}

TEST(GainCheck, NegatedGainsAreRefusedForTheirSign) {
  const Shipped s = shipped("lincoln_mkz");
  const auto t = changed(*s.table, 0.0, [](std::size_t, GainRow& r) {
    for (double& g : r) g = -g;
  });
  const GainCheckResult r = check(s, *t);
  EXPECT_EQ(r.status, GainCheck::kWrongSign);
  EXPECT_DOUBLE_EQ(r.speed_mps, 1.0);
  EXPECT_EQ(r.gain_index, 0);
  EXPECT_LT(r.value, 0.0);
  EXPECT_EQ(r.limit, 1.0);  // the model requires k_ed > 0
  // Only k_ephi negated, at one speed: the heading would be steered further away.
  const auto heading = changed(*s.table, 0.0, [](std::size_t i, GainRow& r) {
    if (i == 150) r[2] = -r[2];
  });
  const GainCheckResult h = check(s, *heading);
  EXPECT_EQ(h.status, GainCheck::kWrongSign);
  EXPECT_DOUBLE_EQ(h.speed_mps, s.table->speed(150));
  EXPECT_EQ(h.gain_index, 2);
}

TEST(GainCheck, GainsTimesAHundredMakeTheLoopUnstable) {
  const Shipped s = shipped("lincoln_mkz");
  const auto t = changed(*s.table, 0.0, [](std::size_t, GainRow& r) {
    for (double& g : r) g *= 100.0;
  });
  const GainCheckResult r = check(s, *t);
  EXPECT_EQ(r.status, GainCheck::kUnstable);
  EXPECT_GT(r.value, 1.0);
  // Reported at a grid speed, with the radius of that speed's loop.
  bool on_grid = false;
  for (std::size_t i = 0; i < t->size(); ++i) on_grid = on_grid || t->speed(i) == r.speed_mps;
  EXPECT_TRUE(on_grid) << r.speed_mps;
  Mat4 ad;
  Vec4 bd;
  ASSERT_TRUE(zoh_discretize(error_model(s.file.vehicle, r.speed_mps), 0.01, ad, bd));
  EXPECT_DOUBLE_EQ(r.value, closed_loop_radius(ad, bd, t->lookup(r.speed_mps)));
}

TEST(GainCheck, OneEntryOf9e5IsAboveItsBound) {
  const Shipped s = shipped("lincoln_mkz");
  const auto t = changed(*s.table, 0.0, [](std::size_t i, GainRow& r) {
    if (i == 200) r[0] = 9e5;
  });
  const GainCheckResult r = check(s, *t);
  EXPECT_EQ(r.status, GainCheck::kOutOfBounds);
  EXPECT_DOUBLE_EQ(r.speed_mps, s.table->speed(200));
  EXPECT_EQ(r.gain_index, 0);
  EXPECT_EQ(r.value, 9e5);
  // The bound by hand: 470 deg / 16 of front-wheel angle for a 1 cm offset.
  EXPECT_NEAR(r.limit, (470.0 * M_PI / 180.0 / 16.0) / 0.01, 1e-9);
}

TEST(GainCheck, AGridShiftedBy30MetresPerSecondDoesNotCoverTheEngageSpeeds) {
  const Shipped s = shipped("lincoln_mkz");
  const auto t = changed(*s.table, 30.0, nullptr);
  const GainCheckResult r = check(s, *t);
  EXPECT_EQ(r.status, GainCheck::kGridLow);
  EXPECT_DOUBLE_EQ(r.value, 31.0);
  EXPECT_EQ(r.limit, s.file.controller.engage_speed_min_mps);
  // A grid that ends below the highest engage speed.
  const auto short_grid = constant_table(kScipyK, 1.0, 30.0);
  const GainCheckResult h = check(s, *short_grid);
  EXPECT_EQ(h.status, GainCheck::kGridHigh);
  EXPECT_DOUBLE_EQ(h.value, 30.0);
  EXPECT_EQ(h.limit, s.file.controller.speed_max_mps);
}

TEST(GainCheck, UnusableInputsAreRefusedNotEvaluated) {
  const Shipped s = shipped("lincoln_mkz");
  static const GainTable empty;
  EXPECT_EQ(check_gain_table(empty, s.file.vehicle, 0.01, 4.0, 40.0).status, GainCheck::kNoTable);
  EXPECT_EQ(check_gain_table(*s.table, s.file.vehicle, 0.0, 4.0, 40.0).status, GainCheck::kBadSetup);
  EXPECT_EQ(check_gain_table(*s.table, s.file.vehicle, NAN, 4.0, 40.0).status, GainCheck::kBadSetup);
  EXPECT_EQ(check_gain_table(*s.table, s.file.vehicle, 0.01, 40.0, 4.0).status, GainCheck::kBadSetup);
  // A grid starting at standstill, where the error model divides by the speed.
  const auto standstill = constant_table(kScipyK, 0.0, 40.0);
  const GainCheckResult r = check_gain_table(*standstill, s.file.vehicle, 0.01, 4.0, 40.0);
  EXPECT_EQ(r.status, GainCheck::kSpeedTooLow);
  EXPECT_EQ(r.speed_mps, 0.0);
}

}  // namespace
}  // namespace latctl::core
