// Offline LQR library against closed forms: ZOH and Tustin of systems whose exponentials are known by hand, a
// DARE whose solution reduces to a scalar quadratic, the failure modes (every one an LqrError), the grid, and the
// Riccati residual of every shipped grid point recomputed here from the equation itself.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "latctl/config/vehicle_file.hpp"
#include "latctl/lqr/apollo_style.hpp"
#include "latctl/lqr/lqr.hpp"
#include "lqr_test_util.hpp"
#include "support/test_paths.hpp"

namespace latctl::lqr {
namespace {

using config::Discretization;
using core::Mat4;
using core::Vec4;

constexpr double kT = 0.01;

TEST(Discretize, DoubleIntegratorsExactly) {
  // A^2 = 0, so exp(A T) = I + A T and the ZOH input is [T^2/2, T]; Tustin's (I - AT/2)^-1 (I + AT/2) = I + AT too.
  core::ErrorModel m;
  m.a(0, 1) = 1.0;
  m.a(2, 3) = 1.0;
  m.b1 = Vec4(0.0, 1.0, 0.0, 1.0);
  const Mat4 expected_ad = Mat4::Identity() + m.a * kT;
  const DiscreteModel z = discretize(m, kT, Discretization::kZoh);
  const DiscreteModel t = discretize(m, kT, Discretization::kTustin);
  EXPECT_LT((z.ad - expected_ad).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((z.bd - Vec4(kT * kT / 2, kT, kT * kT / 2, kT)).cwiseAbs().maxCoeff(), 1e-17);
  EXPECT_LT((t.ad - expected_ad).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((t.bd - Vec4(0.0, kT, 0.0, kT)).cwiseAbs().maxCoeff(), 1e-18);
}

TEST(Discretize, FirstOrderLagsExactly) {
  const double a[4] = {0.5, 3.0, 40.0, 900.0};  // up to a*T = 9: scaling and squaring must hold up
  core::ErrorModel m;
  for (int i = 0; i < 4; ++i) m.a(i, i) = -a[i];
  m.b1 = Vec4(1.0, 2.0, -1.0, 0.5);
  const DiscreteModel z = discretize(m, kT, Discretization::kZoh);
  const DiscreteModel t = discretize(m, kT, Discretization::kTustin);
  for (int i = 0; i < 4; ++i) {
    const double e = std::exp(-a[i] * kT);
    EXPECT_NEAR(z.ad(i, i), e, 1e-15);
    EXPECT_NEAR(z.bd(i), m.b1(i) * (1.0 - e) / a[i], 1e-16);
    EXPECT_NEAR(t.ad(i, i), (1.0 - a[i] * kT / 2) / (1.0 + a[i] * kT / 2), 1e-15);
    EXPECT_NEAR(t.bd(i), m.b1(i) * kT, 1e-18);
  }
  EXPECT_LT((z.ad - Mat4(z.ad.diagonal().asDiagonal())).cwiseAbs().maxCoeff(), 1e-17);
}

TEST(Discretize, RejectsABadPeriod) {
  const core::ErrorModel m;
  EXPECT_THROW((void)discretize(m, 0.0, Discretization::kZoh), LqrError);
  EXPECT_THROW((void)discretize(m, std::numeric_limits<double>::quiet_NaN(), Discretization::kTustin), LqrError);
}

// Ad = diag(a, a2, a3, a4), Bd = [b 0 0 0]: only the first mode is controlled, the others are stable and free.
// Then P = diag(p1, q2/(1-a2^2), ...) with p1 the positive root of b^2 p^2 + (r(1-a^2) - q b^2) p - q r = 0,
// and K = [a b p1 / (r + b^2 p1), 0, 0, 0].
TEST(SolveDare, DecoupledSystemMatchesTheScalarClosedForm) {
  const double a = 1.05, b = 0.2, r = 3.0;  // an unstable controlled mode
  const std::array<double, 4> q{2.0, 1.0, 0.5, 4.0};
  const double a_free[3] = {0.9, -0.5, 0.99};
  DiscreteModel dm{Mat4::Zero(), Vec4(b, 0.0, 0.0, 0.0)};
  dm.ad(0, 0) = a;
  for (int i = 0; i < 3; ++i) dm.ad(i + 1, i + 1) = a_free[i];

  const double lin = r * (1.0 - a * a) - q[0] * b * b;
  const double p1 = (-lin + std::sqrt(lin * lin + 4.0 * b * b * q[0] * r)) / (2.0 * b * b);
  const DareSolution s = solve_dare(dm, q, r);
  EXPECT_NEAR(s.p(0, 0), p1, 1e-12 * p1);
  for (int i = 0; i < 3; ++i) {
    const double pii = q[static_cast<std::size_t>(i + 1)] / (1.0 - a_free[i] * a_free[i]);
    EXPECT_NEAR(s.p(i + 1, i + 1), pii, 1e-12 * pii);
  }
  EXPECT_NEAR(s.k(0), a * b * p1 / (r + b * b * p1), 1e-13);
  EXPECT_EQ(s.k(1), 0.0);
  EXPECT_EQ(s.k(2), 0.0);
  EXPECT_EQ(s.k(3), 0.0);
  EXPECT_LE(s.residual, 1e-14);
  EXPECT_GT(s.iterations, 0);
}

TEST(SolveDare, UnstabilisableSystemIsAnError) {
  // An unstable mode the input cannot reach: no stabilising solution exists.
  for (double a_free : {1.2, 1.0}) {
    DiscreteModel dm{Mat4::Identity() * 0.5, Vec4(1.0, 0.0, 0.0, 0.0)};
    dm.ad(1, 1) = a_free;
    EXPECT_THROW((void)solve_dare(dm, {1.0, 1.0, 1.0, 1.0}, 1.0), LqrError) << a_free;
  }
}

TEST(SolveDare, RejectsNonPositiveWeights) {
  const DiscreteModel dm{Mat4::Identity() * 0.5, Vec4(1.0, 1.0, 1.0, 1.0)};
  EXPECT_THROW((void)solve_dare(dm, {1.0, 0.0, 1.0, 1.0}, 1.0), LqrError);
  EXPECT_THROW((void)solve_dare(dm, {1.0, 1.0, 1.0, 1.0}, -1.0), LqrError);
  EXPECT_THROW((void)solve_dare(dm, {1.0, 1.0, std::numeric_limits<double>::quiet_NaN(), 1.0}, 1.0), LqrError);
}

TEST(CheckSolution, RejectsIndefinitePAndUnstableClosedLoop) {
  DiscreteModel dm{Mat4::Identity() * 1.1, Vec4(1.0, 1.0, 1.0, 1.0)};
  DareSolution s;
  s.p = Mat4::Identity();
  s.k = core::Gain::Zero();  // Ad - Bd*0 has eigenvalues 1.1
  EXPECT_THROW(check_solution(dm, s), LqrError);
  dm.ad = Mat4::Identity() * 0.5;
  EXPECT_NO_THROW(check_solution(dm, s));
  s.p(2, 2) = -1.0;
  EXPECT_THROW(check_solution(dm, s), LqrError);
  s.p = Mat4::Identity();
  s.p(0, 1) = 0.5;  // not symmetric
  EXPECT_THROW(check_solution(dm, s), LqrError);
}

config::VehicleFile vehicle(const std::string& name) { return config::load_vehicle_file(test::vehicle_config(name)); }

TEST(SolveAtSpeed, ErrorsNameTheSpeed) {
  const auto f = vehicle("lincoln_mkz");
  for (double v : {0.0, -2.5, std::numeric_limits<double>::quiet_NaN()}) {
    try {
      (void)solve_at_speed(f.vehicle, f.lqr, v);
      ADD_FAILURE() << "no error at " << v;
    } catch (const LqrError& e) {
      const std::string what = e.what();
      const std::string expected = std::isnan(v) ? "speed nan m/s" : (v == 0.0 ? "speed 0 m/s" : "speed -2.5 m/s");
      EXPECT_NE(what.find(expected), std::string::npos) << what;
    }
  }
}

TEST(GridSpeeds, MultiplesOfTheStepEndingAtMax) {
  config::LqrSettings s;
  s.speed_min_mps = 1.0;
  s.speed_max_mps = 40.0;
  s.speed_step_mps = 0.1;  // 39 / 0.1 is 389.99999999999994 in doubles: the last point must not be lost
  const auto v = grid_speeds(s);
  ASSERT_EQ(v.size(), 391u);
  EXPECT_EQ(v.front(), 1.0);
  EXPECT_EQ(v.back(), 40.0);
  EXPECT_NEAR(v[150], 16.0, 1e-12);
  s.speed_min_mps = 1.0;
  s.speed_max_mps = 2.0;
  s.speed_step_mps = 0.3;  // does not divide: 1, 1.3, 1.6, 1.9, then 2
  const auto w = grid_speeds(s);
  ASSERT_EQ(w.size(), 5u);
  EXPECT_NEAR(w[3], 1.9, 1e-15);
  EXPECT_EQ(w[4], 2.0);
  s.speed_step_mps = 1.0 / 2000.0;  // 2001 entries > capacity
  EXPECT_THROW((void)grid_speeds(s), LqrError);
}

// Residual of the Riccati equation and of the gain formula, computed here (not through the library's helpers).
void expect_exact(const DiscreteModel& dm, const DareSolution& s, const config::LqrSettings& l, double v) {
  Mat4 q = Mat4::Zero();
  for (int i = 0; i < 4; ++i) q(i, i) = l.q[static_cast<std::size_t>(i)];
  const Mat4& a = dm.ad;
  const Vec4& b = dm.bd;
  const Mat4& p = s.p;
  // R(v) from the documented formula, written out here rather than through LqrSettings::r_at.
  const double r =
      l.r_speed_exponent > 0.0 ? l.r * (1.0 + std::pow(v / l.r_reference_speed_mps, l.r_speed_exponent)) : l.r;
  const double g = r + (b.transpose() * p * b)(0, 0);
  const Mat4 rhs = q + a.transpose() * p * a - (a.transpose() * p * b) * (b.transpose() * p * a) / g;
  EXPECT_LE((rhs - p).cwiseAbs().maxCoeff() / p.cwiseAbs().maxCoeff(), 1e-12) << "v=" << v;
  const core::Gain k = (b.transpose() * p * a) / g;
  EXPECT_LE((k - s.k).cwiseAbs().maxCoeff() / k.cwiseAbs().maxCoeff(), 1e-13) << "v=" << v;
  Eigen::EigenSolver<Mat4> es(a - b * s.k);
  EXPECT_LT(es.eigenvalues().cwiseAbs().maxCoeff(), 1.0) << "v=" << v;
}

TEST(SolveAtSpeed, EveryShippedGridPointSatisfiesTheRiccatiEquation) {
  for (const char* name : {"lincoln_mkz", "rajamani_sedan"}) {
    auto f = vehicle(name);
    for (Discretization d : {Discretization::kZoh, Discretization::kTustin}) {
      f.lqr.discretization = d;
      for (double v : grid_speeds(f.lqr)) {
        const DiscreteModel dm = discretize(core::error_model(f.vehicle, v), f.lqr.period_s, d);
        expect_exact(dm, solve_at_speed(f.vehicle, f.lqr, v), f.lqr, v);
      }
    }
  }
}

TEST(RSchedule, AFileWithoutTheKeysGivesExactlyTheConstantRGains) {
  // The shipped file with its two schedule lines removed: every grid gain must be bit-identical to a direct
  // solve with the constant weight r, and differ from the scheduled table (so the schedule really is applied).
  const auto shipped = vehicle("lincoln_mkz");
  ASSERT_TRUE(shipped.lqr.r_scheduled());
  std::string text = test::read_text(test::vehicle_config("lincoln_mkz"));
  for (const char* key : {"r_speed_exponent", "r_reference_speed_mps"}) {
    const auto at = text.find(std::string("\n") + key + " =");
    ASSERT_NE(at, std::string::npos) << key;
    text.erase(at + 1, text.find('\n', at + 1) - at);
  }
  test::ScratchDir dir;
  test::write_text(dir / "constant.toml", text);
  const auto f = config::load_vehicle_file((dir / "constant.toml").string());
  EXPECT_FALSE(f.lqr.r_scheduled());
  EXPECT_EQ(f.lqr.r_at(40.0), f.lqr.r);
  const GainGrid constant = generate_gain_grid(f.vehicle, f.lqr);
  const GainGrid scheduled = generate_gain_grid(shipped.vehicle, shipped.lqr);
  ASSERT_EQ(constant.speeds_mps, scheduled.speeds_mps);
  for (std::size_t i = 0; i < constant.speeds_mps.size(); ++i) {
    const double v = constant.speeds_mps[i];
    const DareSolution direct =
        solve_dare(discretize(core::error_model(f.vehicle, v), f.lqr.period_s, f.lqr.discretization), f.lqr.q, 10.0);
    for (std::size_t j = 0; j < 4; ++j) EXPECT_EQ(constant.gains[i][j], direct.k(static_cast<int>(j))) << v;
  }
  // The scheduled table at 40 m/s is the direct solve with R = 10 (1 + (40/9)^6) (the shipped r, exponent and
  // reference speed, by hand), and its gains are not the constant-R ones.
  const double r40 = 10.0 * (1.0 + std::pow(40.0 / 9.0, 6.0));
  const DareSolution direct40 =
      solve_dare(discretize(core::error_model(f.vehicle, 40.0), f.lqr.period_s, f.lqr.discretization), f.lqr.q, r40);
  ASSERT_EQ(scheduled.speeds_mps.back(), 40.0);
  for (std::size_t j = 0; j < 4; ++j) {
    EXPECT_NEAR(scheduled.gains.back()[j], direct40.k(static_cast<int>(j)), 1e-12 * direct40.k.cwiseAbs().maxCoeff());
    EXPECT_GT(std::fabs(scheduled.gains.back()[j] - constant.gains.back()[j]),
              1e-3 * std::fabs(constant.gains.back()[j]));
  }
}

TEST(ApolloStyle, ConvergesToTheExactSolutionWhenAllowedTo) {
  // The plain recursion is a correct (slow) solver: with no cap and a tight tolerance it must agree with doubling.
  const auto f = vehicle("lincoln_mkz");
  const DiscreteModel dm = discretize(core::error_model(f.vehicle, 20.0), kT, Discretization::kTustin);
  const ApolloStyleResult slow = apollo_style_solve(dm, f.lqr.q, f.lqr.r, {1000000, 1e-13});
  ASSERT_TRUE(slow.converged);
  const DareSolution exact = solve_dare(dm, f.lqr.q, f.lqr.r);
  EXPECT_LE((slow.k - exact.k).cwiseAbs().maxCoeff() / exact.k.cwiseAbs().maxCoeff(), 1e-8);
}

TEST(ApolloStyle, StopsAtTheCap) {
  const auto f = vehicle("lincoln_mkz");
  const DiscreteModel dm = discretize(core::error_model(f.vehicle, 1.0), kT, Discretization::kTustin);
  const ApolloStyleResult capped = apollo_style_solve(dm, f.lqr.q, f.lqr.r, {7, 1e-300});
  EXPECT_FALSE(capped.converged);
  EXPECT_EQ(capped.iterations, 7);
}

}  // namespace
}  // namespace latctl::lqr
