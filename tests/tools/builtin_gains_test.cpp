// The table CMake compiled into the firmware is the default vehicle's exact table: same grid, the same doubles
// as a fresh solve, the same input hash and period (also on the loaded table), loadable through GainTable's
// validation. And the input hash: which inputs move it, which do not.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>

#include "latctl/builtin_gains/builtin_gains.hpp"
#include "latctl/config/gain_identity.hpp"
#include "latctl/config/vehicle_file.hpp"
#include "latctl/lqr/lqr.hpp"

namespace latctl::lqr {
namespace {

TEST(BuiltinGains, IsTheDefaultVehiclesExactTable) {
  const auto f = config::load_vehicle_file(LATCTL_TEST_DEFAULT_VEHICLE);
  const GainGrid grid = generate_gain_grid(f.vehicle, f.lqr);
  auto table = std::make_unique<core::GainTable>();
  ASSERT_EQ(builtin_gains::load(*table), core::GainTable::Status::kOk);
  const auto& info = builtin_gains::info();
  EXPECT_STREQ(info.vehicle_name, f.name.c_str());
  EXPECT_STREQ(info.discretization, config::to_string(f.lqr.discretization));
  EXPECT_EQ(info.period_s, f.lqr.period_s);
  EXPECT_EQ(info.r, f.lqr.r);
  EXPECT_EQ(info.q, f.lqr.q);
  EXPECT_EQ(info.input_hash, config::gain_input_hash(f));
  EXPECT_EQ(table->identity().input_hash, config::gain_input_hash(f));
  EXPECT_EQ(table->identity().period_s, f.lqr.period_s);
  EXPECT_STREQ(info.source_file, "lincoln_mkz.toml");
  ASSERT_EQ(info.entries, grid.speeds_mps.size());
  ASSERT_EQ(table->size(), grid.speeds_mps.size());
  for (std::size_t i = 0; i < table->size(); ++i) {
    EXPECT_EQ(table->speed(i), grid.speeds_mps[i]) << i;
    EXPECT_EQ(table->row(i), grid.gains[i]) << i;  // bit-exact through %.17g text
  }
}

TEST(InputHash, ChangesWithEveryVehicleAndLqrInput) {
  using config::gain_input_hash;
  const auto f = config::load_vehicle_file(LATCTL_TEST_DEFAULT_VEHICLE);
  const auto base = gain_input_hash(f.vehicle, f.lqr);
  // Every [vehicle] number, those that do not enter K too (the table is judged with them).
  for (double core::VehicleParams::*field :
       {&core::VehicleParams::mass_kg, &core::VehicleParams::yaw_inertia_kgm2, &core::VehicleParams::lf_m,
        &core::VehicleParams::lr_m, &core::VehicleParams::cf_axle_n_per_rad, &core::VehicleParams::cr_axle_n_per_rad,
        &core::VehicleParams::steering_ratio, &core::VehicleParams::max_swa_rad,
        &core::VehicleParams::max_swa_rate_rad_s}) {
    auto v = f.vehicle;
    v.*field *= 1.0 + 1e-15;  // one ulp or so: the text is exact
    EXPECT_NE(gain_input_hash(v, f.lqr), base);
  }
  for (double config::LqrSettings::*field :
       {&config::LqrSettings::period_s, &config::LqrSettings::r, &config::LqrSettings::speed_min_mps,
        &config::LqrSettings::speed_max_mps, &config::LqrSettings::speed_step_mps}) {
    auto s = f.lqr;
    s.*field *= 1.0 + 1e-15;
    EXPECT_NE(gain_input_hash(f.vehicle, s), base);
  }
  // The name is a label: two files with the same numbers share a table.
  auto renamed = f;
  renamed.name = "another_name";
  EXPECT_EQ(gain_input_hash(renamed), base);
  const auto& input_hash = [](const core::VehicleParams& v, const config::LqrSettings& s) {
    return gain_input_hash(v, s);
  };
  auto s = f.lqr;
  s.q[3] *= 2.0;
  EXPECT_NE(input_hash(f.vehicle, s), base);
  s = f.lqr;
  s.discretization = config::Discretization::kTustin;
  EXPECT_NE(input_hash(f.vehicle, s), base);
  // The R schedule changes the table, so each of its keys changes the hash; switching it off too.
  ASSERT_TRUE(f.lqr.r_scheduled());
  s = f.lqr;
  s.r_speed_exponent += 0.5;
  EXPECT_NE(input_hash(f.vehicle, s), base);
  s = f.lqr;
  s.r_reference_speed_mps += 1.0;
  EXPECT_NE(input_hash(f.vehicle, s), base);
  s = f.lqr;
  s.r_speed_exponent = 0.0;
  EXPECT_NE(input_hash(f.vehicle, s), base);
}

}  // namespace
}  // namespace latctl::lqr
