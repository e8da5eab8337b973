// GainTable: what assign() accepts and rejects (and that a rejection keeps the old table), and what lookup()
// returns. Expected values are closed forms: the Hermite/Bessel scheme reproduces every quadratic exactly, and
// clamping returns the stored end rows.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "latctl/core/gain_table.hpp"

namespace latctl::core {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// A quadratic per column, different in each, evaluated independently of the table.
GainRow quad(double v) { return {0.3 - 0.01 * v + 0.002 * v * v, 0.05 * v, 1.0 + 0.1 * v - 0.003 * v * v, -0.2}; }

struct Fixture : ::testing::Test {
  std::unique_ptr<GainTable> table = std::make_unique<GainTable>();
  std::vector<double> speeds{1.0, 1.5, 2.5, 3.0, 4.75, 7.0, 10.0};  // deliberately non-uniform
  std::vector<GainRow> rows;
  void SetUp() override {
    for (double v : speeds) rows.push_back(quad(v));
    ASSERT_EQ(table->assign(speeds, rows), GainTable::Status::kOk);
  }
  // The table must still be the fixture's after a rejected assign.
  void expect_unchanged() const {
    ASSERT_EQ(table->size(), speeds.size());
    for (std::size_t i = 0; i < speeds.size(); ++i) {
      EXPECT_EQ(table->speed(i), speeds[i]);
      EXPECT_EQ(table->row(i), rows[i]);
    }
  }
};

using GainTableAssign = Fixture;
using GainTableLookup = Fixture;

// The identity belongs to the entries it was given with: a new table has none until it is set, and a rejected
// assign keeps the old entries with their identity.
TEST_F(GainTableAssign, ANewTableClearsTheIdentityARejectedOneKeepsIt) {
  table->set_identity({0xABCDull, 0.01});
  std::vector<double> s{1.0};
  std::vector<GainRow> g{quad(1.0)};
  EXPECT_EQ(table->assign(s, g), GainTable::Status::kEmpty);
  EXPECT_EQ(table->identity().input_hash, 0xABCDull);
  EXPECT_EQ(table->identity().period_s, 0.01);
  ASSERT_EQ(table->assign(speeds, rows), GainTable::Status::kOk);
  EXPECT_EQ(table->identity().input_hash, 0u);
  EXPECT_EQ(table->identity().period_s, 0.0);
}

TEST_F(GainTableAssign, RejectsSizeMismatch) {
  std::vector<double> s{1.0, 2.0, 3.0};
  std::vector<GainRow> g{quad(1.0), quad(2.0)};
  EXPECT_EQ(table->assign(s, g), GainTable::Status::kSizeMismatch);
  expect_unchanged();
}

TEST_F(GainTableAssign, RejectsFewerThanTwoEntries) {
  std::vector<double> s{1.0};
  std::vector<GainRow> g{quad(1.0)};
  EXPECT_EQ(table->assign(s, g), GainTable::Status::kEmpty);
  EXPECT_EQ(table->assign({}, {}), GainTable::Status::kEmpty);
  expect_unchanged();
}

TEST_F(GainTableAssign, RejectsMoreThanCapacity) {
  std::vector<double> s(kGainTableCapacity + 1);
  std::vector<GainRow> g(kGainTableCapacity + 1, quad(1.0));
  for (std::size_t i = 0; i < s.size(); ++i) s[i] = 0.01 * static_cast<double>(i);
  EXPECT_EQ(table->assign(s, g), GainTable::Status::kTooMany);
  expect_unchanged();
}

TEST_F(GainTableAssign, AcceptsExactlyCapacity) {
  std::vector<double> s(kGainTableCapacity);
  std::vector<GainRow> g(kGainTableCapacity);
  for (std::size_t i = 0; i < s.size(); ++i) {
    s[i] = 0.01 * static_cast<double>(i);
    g[i] = quad(s[i]);
  }
  EXPECT_EQ(table->assign(s, g), GainTable::Status::kOk);
  EXPECT_EQ(table->size(), kGainTableCapacity);
}

TEST_F(GainTableAssign, RejectsNonFiniteSpeedOrGain) {
  for (double bad : {kNan, kInf, -kInf}) {
    auto s = speeds;
    s[3] = bad;
    EXPECT_EQ(table->assign(s, rows), GainTable::Status::kNonFinite) << bad;
    for (std::size_t c = 0; c < 4; ++c) {
      auto g = rows;
      g[5][c] = bad;
      EXPECT_EQ(table->assign(speeds, g), GainTable::Status::kNonFinite) << bad << " column " << c;
    }
  }
  expect_unchanged();
}

TEST_F(GainTableAssign, RejectsNonIncreasingSpeeds) {
  auto equal = speeds;
  equal[4] = equal[3];
  EXPECT_EQ(table->assign(equal, rows), GainTable::Status::kNotMonotonic);
  auto swapped = speeds;
  std::swap(swapped[1], swapped[2]);
  EXPECT_EQ(table->assign(swapped, rows), GainTable::Status::kNotMonotonic);
  auto too_close = speeds;
  too_close[4] = too_close[3] + 0.5e-6;
  EXPECT_EQ(table->assign(too_close, rows), GainTable::Status::kNotMonotonic);
  expect_unchanged();
}

TEST_F(GainTableAssign, RejectsImplausibleValues) {
  auto negative = speeds;
  negative[0] = -0.5;
  EXPECT_EQ(table->assign(negative, rows), GainTable::Status::kOutOfRange);
  auto fast = speeds;
  fast.back() = 1000.5;
  EXPECT_EQ(table->assign(fast, rows), GainTable::Status::kOutOfRange);
  auto huge = rows;
  huge[2][1] = -1.5e6;
  EXPECT_EQ(table->assign(speeds, huge), GainTable::Status::kOutOfRange);
  expect_unchanged();
}

TEST_F(GainTableAssign, StatusesHaveDistinctMessages) {
  using S = GainTable::Status;
  const S all[] = {S::kOk, S::kEmpty, S::kTooMany, S::kSizeMismatch, S::kNotMonotonic, S::kNonFinite, S::kOutOfRange};
  for (S a : all) {
    for (S b : all) {
      if (a != b) {
        EXPECT_STRNE(to_string(a), to_string(b));
      }
    }
  }
}

TEST_F(GainTableLookup, ReturnsStoredRowsAtGridSpeeds) {
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    const Gain k = table->lookup(speeds[i]);
    for (int c = 0; c < 4; ++c) EXPECT_DOUBLE_EQ(k(c), rows[i][static_cast<std::size_t>(c)]) << speeds[i];
  }
}

TEST_F(GainTableLookup, ReproducesQuadraticsExactlyOnANonUniformGrid) {
  for (double v = 1.0; v <= 10.0; v += 0.0137) {
    const Gain k = table->lookup(v);
    const GainRow e = quad(v);
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(k(c), e[static_cast<std::size_t>(c)], 1e-12) << "v=" << v << " c=" << c;
  }
}

TEST_F(GainTableLookup, ClampsOutsideTheGrid) {
  for (double v : {0.0, 0.999, -3.0, -kInf}) {
    const Gain k = table->lookup(v);
    for (int c = 0; c < 4; ++c) EXPECT_EQ(k(c), rows.front()[static_cast<std::size_t>(c)]) << v;
  }
  for (double v : {10.0, 10.001, 250.0, kInf}) {
    const Gain k = table->lookup(v);
    for (int c = 0; c < 4; ++c) EXPECT_EQ(k(c), rows.back()[static_cast<std::size_t>(c)]) << v;
  }
}

TEST_F(GainTableLookup, NaNSpeedGivesTheLowestSpeedEntry) {
  const Gain k = table->lookup(kNan);
  for (int c = 0; c < 4; ++c) EXPECT_EQ(k(c), rows.front()[static_cast<std::size_t>(c)]);
}

TEST(GainTableEmpty, LookupWithoutATableIsZeroAndSafe) {
  auto t = std::make_unique<GainTable>();
  EXPECT_FALSE(t->valid());
  for (double v : {0.0, 5.0, kNan}) EXPECT_EQ(t->lookup(v), Gain::Zero());
}

TEST_F(GainTableLookup, TwoEntriesInterpolateLinearly) {
  const std::vector<double> s{2.0, 6.0};
  const std::vector<GainRow> g{{1.0, 2.0, 3.0, 4.0}, {3.0, -2.0, 3.0, 8.0}};
  ASSERT_EQ(table->assign(s, g), GainTable::Status::kOk);
  const Gain k = table->lookup(3.0);  // a quarter of the way
  EXPECT_NEAR(k(0), 1.5, 1e-15);
  EXPECT_NEAR(k(1), 1.0, 1e-15);
  EXPECT_NEAR(k(2), 3.0, 1e-15);
  EXPECT_NEAR(k(3), 5.0, 1e-15);
}

TEST_F(GainTableLookup, ThreeEntriesReproduceTheirParabola) {
  const std::vector<double> s{1.0, 2.0, 4.0};
  const std::vector<GainRow> g{quad(1.0), quad(2.0), quad(4.0)};
  ASSERT_EQ(table->assign(s, g), GainTable::Status::kOk);
  for (double v : {1.2, 1.9, 2.5, 3.99}) {
    const GainRow e = quad(v);
    const Gain k = table->lookup(v);
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(k(c), e[static_cast<std::size_t>(c)], 1e-12) << v;
  }
}

TEST_F(GainTableLookup, IsContinuousAcrossNodesForNonSmoothData) {
  // A kink (|v - 3|) is not a quadratic: the interpolant differs from it, but must not jump at any node.
  std::vector<double> s{1.0, 2.0, 3.0, 4.0, 5.0};
  std::vector<GainRow> g;
  for (double v : s) g.push_back({std::fabs(v - 3.0), 0.0, 0.0, 0.0});
  ASSERT_EQ(table->assign(s, g), GainTable::Status::kOk);
  for (double node : {2.0, 3.0, 4.0}) {
    EXPECT_NEAR(table->lookup(node - 1e-9)(0), table->lookup(node + 1e-9)(0), 1e-8) << node;
  }
}

}  // namespace
}  // namespace latctl::core
