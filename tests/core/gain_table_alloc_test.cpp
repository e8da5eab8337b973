// The per-cycle and start-up paths of the gain table allocate nothing: counted by the allocation counter linked into
// this test binary (tests/support/alloc_counter.cpp) (EIGEN_NO_MALLOC only covers Eigen; this covers everything).
#include <gtest/gtest.h>

#include <cstdlib>
#include <vector>

#include "latctl/core/gain_check.hpp"
#include "latctl/core/gain_table.hpp"
#include "latctl/core/gain_table_blob.hpp"

#include "support/alloc_counter.hpp"

namespace {
long allocations_so_far() { return static_cast<long>(latctl::test::allocation_count()); }
}  // namespace

namespace latctl::core {
namespace {

TEST(GainTableAllocations, DecodeAndTenThousandLookupsAllocateNothing) {
  static GainTable table;  // static: 40 KB is not for the test's stack
  std::vector<double> speeds;
  std::vector<GainRow> rows;
  for (int i = 0; i < 100; ++i) {
    speeds.push_back(1.0 + 0.4 * i);
    rows.push_back({0.3 - 0.001 * i, 0.002 * i, 1.0 + 0.02 * i, 0.001 * i});
  }
  std::vector<std::byte> blob(gain_blob_size(speeds.size()));
  ASSERT_TRUE(encode_gain_table(speeds, rows, GainTableIdentity{7, 0.01}, blob).ok());

  const long before = allocations_so_far();
  const BlobResult r = decode_gain_table(blob, table);
  double sink = 0.0;
  for (int i = 0; i < 10000; ++i) sink += table.lookup(0.5 + 0.0045 * i)(2);
  const long after = allocations_so_far();
  ASSERT_TRUE(r.ok());
  EXPECT_GT(sink, 0.0);
  EXPECT_EQ(after - before, 0);
}

TEST(GainTableAllocations, TheStartUpGainCheckAllocatesNothing) {
  // 100 entries of one stable K (the DARE gain of the MKZ at 20 m/s, tests/core/gain_check_test.cpp) over
  // 15..34.8 m/s: 199 discretisations and eigenvalue problems, all fixed-size.
  static GainTable table;
  std::vector<double> speeds;
  std::vector<GainRow> rows;
  for (int i = 0; i < 100; ++i) {
    speeds.push_back(15.0 + 0.2 * i);
    rows.push_back({0.27631745381435824, 0.18521218416372603, 2.2777845704188495, 0.18262235153036416});
  }
  ASSERT_EQ(table.assign(speeds, rows), GainTable::Status::kOk);
  VehicleParams v;
  v.mass_kg = 2080.0;
  v.yaw_inertia_kgm2 = 4208.0;
  v.lf_m = 1.4224;
  v.lr_m = 1.4224;
  v.cf_axle_n_per_rad = 155494.663;
  v.cr_axle_n_per_rad = 155494.663;
  v.steering_ratio = 16.0;
  v.max_swa_rad = 8.2;
  v.max_swa_rate_rad_s = 8.5;
  const long before = allocations_so_far();
  const GainCheckResult r = check_gain_table(table, v, 0.01, 15.0, 34.8);
  const long after = allocations_so_far();
  EXPECT_TRUE(r.ok()) << to_string(r.status) << " at " << r.speed_mps;
  EXPECT_EQ(r.points_checked, 199u);
  EXPECT_EQ(after - before, 0);
}

}  // namespace
}  // namespace latctl::core
