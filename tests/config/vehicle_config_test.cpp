// Every bad-configuration class of [vehicle] and [lqr]: each is a ConfigError whose message names the
// file, the section-qualified key and the offending value. The good file is built here so each case changes one
// thing.
#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "latctl/config/vehicle_file.hpp"
#include "support/test_paths.hpp"

namespace latctl::config {
namespace {

namespace fs = std::filesystem;

const std::vector<std::pair<std::string, std::string>> kVehicle{
    {"name", "\"test_car\""},
    {"mass_kg", "1500.0"},
    {"yaw_inertia_kgm2", "2500.0"},
    {"cg_to_front_axle_m", "1.2"},
    {"cg_to_rear_axle_m", "1.5"},
    {"cornering_stiffness_front_axle_n_per_rad", "150000.0"},
    {"cornering_stiffness_rear_axle_n_per_rad", "160000.0"},
    {"steering_ratio", "15.0"},
    {"max_steering_wheel_angle_deg", "450.0"},
    {"max_steering_wheel_rate_deg_s", "400.0"},
};
const std::vector<std::pair<std::string, std::string>> kLqr{
    {"period_s", "0.01"},          {"q", "[1.0, 2.0, 3.0, 4.0]"}, {"r", "10.0"},
    {"speed_min_mps", "1.0"},      {"speed_max_mps", "40.0"},     {"speed_step_mps", "0.5"},
    {"discretization", "\"zoh\""},
};
// Keys whose value must be a finite number > 0.
const std::vector<std::string> kPositiveVehicle{"mass_kg",
                                                "yaw_inertia_kgm2",
                                                "cg_to_front_axle_m",
                                                "cg_to_rear_axle_m",
                                                "cornering_stiffness_front_axle_n_per_rad",
                                                "cornering_stiffness_rear_axle_n_per_rad",
                                                "steering_ratio",
                                                "max_steering_wheel_angle_deg",
                                                "max_steering_wheel_rate_deg_s"};
const std::vector<std::string> kPositiveLqr{"period_s", "r", "speed_min_mps", "speed_max_mps", "speed_step_mps"};

// Overrides: "section.key" -> value text; an empty value removes the key. `extra` is appended verbatim.
std::string document(const std::map<std::string, std::string>& overrides, const std::string& extra = "") {
  std::string text;
  auto section = [&](const std::string& name, const auto& keys) {
    text += "[" + name + "]\n";
    for (const auto& [k, v] : keys) {
      const auto it = overrides.find(name + "." + k);
      if (it == overrides.end()) {
        text += k + " = " + v + "\n";
      } else if (!it->second.empty()) {
        text += k + " = " + it->second + "\n";
      }
    }
  };
  section("vehicle", kVehicle);
  section("lqr", kLqr);
  return text + extra;
}

class BadConfig : public ::testing::Test {
 protected:
  fs::path file = fs::temp_directory_path() / ("latctl-config-test-" + std::to_string(::getpid()) + ".toml");
  void TearDown() override { fs::remove(file); }

  // Loads `text`; expects a ConfigError naming the file and every fragment in `needles`.
  void expect_error(const std::string& text, const std::vector<std::string>& needles) {
    {
      std::ofstream f(file);
      f << text;
    }
    try {
      (void)load_vehicle_file(file.string());
      ADD_FAILURE() << "accepted:\n" << text;
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(file.string() + ":", 0), 0u) << what;
      for (const auto& n : needles) EXPECT_NE(what.find(n), std::string::npos) << "'" << n << "' in: " << what;
    }
  }
};

TEST_F(BadConfig, TheBaseDocumentIsValid) {
  {
    std::ofstream f(file);
    f << document({});
  }
  const VehicleFile v = load_vehicle_file(file.string());
  EXPECT_EQ(v.name, "test_car");
  EXPECT_EQ(v.lqr.q[3], 4.0);
  EXPECT_NEAR(v.vehicle.max_swa_rad, 450.0 * 3.14159265358979323846 / 180.0, 1e-12);
}

TEST_F(BadConfig, MissingKey) {
  for (const auto& [k, v] : kVehicle) expect_error(document({{"vehicle." + k, ""}}), {"vehicle." + k, "missing"});
  for (const auto& [k, v] : kLqr) expect_error(document({{"lqr." + k, ""}}), {"lqr." + k, "missing"});
}

TEST_F(BadConfig, MissingSection) {
  std::string only_vehicle = document({});
  only_vehicle = only_vehicle.substr(0, only_vehicle.find("[lqr]"));
  expect_error(only_vehicle, {"lqr.period_s", "missing", "[lqr]"});
}

TEST_F(BadConfig, WrongType) {
  for (const auto& k : kPositiveVehicle) {
    expect_error(document({{"vehicle." + k, "\"heavy\""}}), {"vehicle." + k, "\"heavy\"", "expected a number"});
  }
  for (const auto& k : kPositiveLqr) {
    expect_error(document({{"lqr." + k, "true"}}), {"lqr." + k, "true", "expected a number"});
  }
  expect_error(document({{"vehicle.name", "42"}}), {"vehicle.name", "42", "expected a string"});
  expect_error(document({{"lqr.q", "1.0"}}), {"lqr.q", "1", "array"});
  expect_error(document({{"lqr.q", "[1.0, \"x\", 1.0, 1.0]"}}), {"lqr.q", "element 1"});
  expect_error(document({{"lqr.discretization", "1"}}), {"lqr.discretization", "1", "expected a string"});
}

TEST_F(BadConfig, NonFiniteValue) {
  for (const auto& k : kPositiveVehicle) {
    for (const char* bad : {"nan", "inf", "-inf"}) {
      expect_error(document({{"vehicle." + k, bad}}), {"vehicle." + k, bad, "finite"});
    }
  }
  for (const auto& k : kPositiveLqr) expect_error(document({{"lqr." + k, "nan"}}), {"lqr." + k, "nan", "finite"});
  expect_error(document({{"lqr.q", "[1.0, 1.0, inf, 1.0]"}}), {"lqr.q", "inf", "element 2", "finite"});
}

TEST_F(BadConfig, NonPositivePhysicalValue) {
  for (const auto& k : kPositiveVehicle) {
    expect_error(document({{"vehicle." + k, "0.0"}}), {"vehicle." + k + " = 0", "must be in ["});
    expect_error(document({{"vehicle." + k, "-3.5"}}), {"vehicle." + k + " = -3.5", "must be in ["});
  }
  for (const auto& k : kPositiveLqr) {
    expect_error(document({{"lqr." + k, "-1.0"}}), {"lqr." + k + " = -1", "must be "});
  }
}

// The physical ranges of [vehicle] (a 100 kg quadricycle to a 60 t truck, as documented in vehicle.def), each key
// just outside either end and far outside, with the range in the message: what `latctl gaingen` cannot solve
// (mass 1e30, ...) never reaches a solver or a controller.
TEST_F(BadConfig, ImplausibleVehicleValues) {
  const std::vector<std::tuple<std::string, std::string, std::string, std::string>> ranges{
      {"mass_kg", "99", "60001", "[100, 60000]"},
      {"yaw_inertia_kgm2", "9.5", "2000001", "[10, 2e+06]"},
      {"cg_to_front_axle_m", "0.09", "10.5", "[0.1, 10]"},
      {"cg_to_rear_axle_m", "0.09", "10.5", "[0.1, 10]"},
      {"cornering_stiffness_front_axle_n_per_rad", "999", "5000001", "[1000, 5e+06]"},
      {"cornering_stiffness_rear_axle_n_per_rad", "999", "5000001", "[1000, 5e+06]"},
      {"steering_ratio", "0.99", "50.5", "[1, 50]"},
      {"max_steering_wheel_angle_deg", "0.5", "1801", "[1, 1800]"},
      {"max_steering_wheel_rate_deg_s", "0.5", "2001", "[1, 2000]"},
  };
  for (const auto& [k, low, high, range] : ranges) {
    expect_error(document({{"vehicle." + k, low}}), {"vehicle." + k + " = " + low, range});
    expect_error(document({{"vehicle." + k, high}}), {"vehicle." + k + " = " + high, range});
    expect_error(document({{"vehicle." + k, "1e30"}}), {"vehicle." + k + " = 1e+30", range});
  }
}

// [lqr] weights and period the solver can use: 1e-6..1e8, 0.1 ms..1 s, a grid up to 100 m/s.
TEST_F(BadConfig, ImplausibleLqrValues) {
  expect_error(document({{"lqr.r", "1e300"}}), {"lqr.r = 1e+300", "must be <= 100000000"});
  expect_error(document({{"lqr.r", "1e-7"}}), {"lqr.r = 1e-07", "must be >= 1e-06"});
  expect_error(document({{"lqr.q", "[1.0, 1e9, 1.0, 1.0]"}}), {"lqr.q", "[1e-06, 100000000]", "element 1"});
  expect_error(document({{"lqr.q", "[1.0, 1.0, 1e-7, 1.0]"}}), {"lqr.q", "element 2"});
  expect_error(document({{"lqr.period_s", "5.0"}}), {"lqr.period_s = 5", "must be <= 1"});
  expect_error(document({{"lqr.period_s", "1e-5"}}), {"lqr.period_s = 1e-05", "must be >= 0.0001"});
  expect_error(document({{"lqr.speed_max_mps", "300.0"}}), {"lqr.speed_max_mps = 300", "must be <= 100"});
}

TEST_F(BadConfig, MinNotBelowMax) {
  expect_error(document({{"lqr.speed_min_mps", "40.0"}}), {"lqr.speed_max_mps = 40", "speed_min_mps"});
  expect_error(document({{"lqr.speed_min_mps", "50.0"}}), {"lqr.speed_max_mps = 40", "speed_min_mps = 50"});
}

TEST_F(BadConfig, StepLargerThanTheRange) {
  expect_error(document({{"lqr.speed_step_mps", "45.0"}}), {"lqr.speed_step_mps = 45"});
}

TEST_F(BadConfig, WeightsNotPositive) {
  expect_error(document({{"lqr.q", "[1.0, 0.0, 1.0, 1.0]"}}), {"lqr.q = [ 1.0, 0.0, 1.0, 1.0 ]", "element 1"});
  expect_error(document({{"lqr.q", "[1.0, 1.0, 1.0, -2.0]"}}), {"lqr.q", "-2.0", "element 3"});
  expect_error(document({{"lqr.q", "[1.0, 1.0, 1.0]"}}), {"lqr.q", "expected 4 elements, got 3"});
  expect_error(document({{"lqr.r", "0"}}), {"lqr.r = 0", "must be >= 1e-06"});
  expect_error(document({{"lqr.r", "-10.0"}}), {"lqr.r = -10", "must be >= 1e-06"});
}

TEST_F(BadConfig, RSpeedScheduleValues) {
  const std::string sched = "10.0\nr_speed_exponent = ";
  expect_error(document({{"lqr.r", sched + "-1.0\nr_reference_speed_mps = 10.0"}}),
               {"lqr.r_speed_exponent = -1", ">= 0"});
  expect_error(document({{"lqr.r", sched + "nan\nr_reference_speed_mps = 10.0"}}),
               {"lqr.r_speed_exponent = nan", "finite"});
  expect_error(document({{"lqr.r", sched + "\"six\"\nr_reference_speed_mps = 10.0"}}),
               {"lqr.r_speed_exponent = \"six\"", "expected a number"});
  expect_error(document({{"lqr.r", sched + "6.0"}}), {"lqr.r_reference_speed_mps", "missing"});
  expect_error(document({{"lqr.r", sched + "6.0\nr_reference_speed_mps = 0.0"}}),
               {"lqr.r_reference_speed_mps = 0", "> 0"});
  expect_error(document({{"lqr.r", sched + "6.0\nr_reference_speed_mps = -9.0"}}),
               {"lqr.r_reference_speed_mps = -9", "> 0"});
  expect_error(document({{"lqr.r", sched + "0.0\nr_reference_speed_mps = -9.0"}}),
               {"lqr.r_reference_speed_mps = -9", "> 0"});
  expect_error(document({{"lqr.r", "10.0\nr_reference_speed_mps = 9.0"}}),
               {"lqr.r_reference_speed_mps = 9", "r_speed_exponent"});
  // Exponents above 12 are refused outright (300 would overflow R(v) to inf), and R(40 m/s) of the schedule must
  // stay a usable weight: 10 * (1 + (40 / 0.001)^6) = 4.1e28 > 1e8.
  expect_error(document({{"lqr.r", sched + "300.0\nr_reference_speed_mps = 9.0"}}),
               {"lqr.r_speed_exponent = 300", "must be <= 12"});
  expect_error(document({{"lqr.r", sched + "6.0\nr_reference_speed_mps = 0.001"}}),
               {"lqr.r_speed_exponent = 6", "makes R(speed_max_mps) = 4.096e+28", "more than 100000000"});
  expect_error(document({{"lqr.r", sched + "6.0\nr_reference_speed_mps = 9.0\nr_speed_exponent_x = 1.0"}}),
               {"lqr.r_speed_exponent_x = 1", "unknown key"});
}

TEST_F(BadConfig, RSpeedScheduleIsReadAndApplied) {
  const fs::path& p = file;
  {
    std::ofstream f(p);
    f << document({{"lqr.r", "10.0\nr_speed_exponent = 2.0\nr_reference_speed_mps = 20.0"}});
  }
  const auto f = load_vehicle_file(p.string());
  EXPECT_EQ(f.lqr.r_speed_exponent, 2.0);
  EXPECT_EQ(f.lqr.r_reference_speed_mps, 20.0);
  EXPECT_DOUBLE_EQ(f.lqr.r_at(40.0), 10.0 * (1.0 + 4.0));  // (40 / 20)^2 = 4
  EXPECT_DOUBLE_EQ(f.lqr.r_at(10.0), 10.0 * 1.25);
}

TEST_F(BadConfig, GridLargerThanTheTableCapacity) {
  // 1..40 m/s: step 39/1023 gives exactly 1024 entries (the capacity), 39/1024 gives 1025.
  const fs::path& p = file;
  {
    std::ofstream f(p);
    f << document({{"lqr.speed_step_mps", "0.03812316715542522"}});  // 39 / 1023
  }
  EXPECT_NO_THROW((void)load_vehicle_file(p.string()));
  expect_error(document({{"lqr.speed_step_mps", "0.0380859375"}}),  // 39 / 1024
               {"lqr.speed_step_mps = 0.0380859", "1025", "capacity 1024"});
  expect_error(document({{"lqr.speed_step_mps", "0.001"}}), {"lqr.speed_step_mps = 0.001", "39001", "capacity"});
}

TEST_F(BadConfig, UnknownDiscretization) {
  expect_error(document({{"lqr.discretization", "\"euler\""}}), {"lqr.discretization = \"euler\"", "zoh", "tustin"});
  expect_error(document({{"lqr.discretization", "\"ZOH\""}}), {"lqr.discretization = \"ZOH\""});
}

TEST_F(BadConfig, UnknownKey) {
  expect_error(document({{"vehicle.steering_ratio", "15.0\nsteering_ration = 16.0"}}),
               {"vehicle.steering_ration = 16", "unknown key"});
  expect_error(document({{"lqr.r", "10.0\nq_terminal = 5.0"}}), {"lqr.q_terminal = 5", "unknown key"});
  expect_error(document({}, "[tyres]\nmu = 1.0\n"), {"tyres", "unknown key", "[vehicle]"});
  // A bare key after [lqr] belongs to [lqr] in TOML: still an unknown key, named as such.
  expect_error(document({}, "top_level = 3\n[controller]\n"), {"lqr.top_level = 3", "unknown key"});
}

TEST_F(BadConfig, EmptyName) { expect_error(document({{"vehicle.name", "\"\""}}), {"vehicle.name = \"\"", "empty"}); }

TEST_F(BadConfig, SyntaxErrorNamesTheLine) {
  std::string text = document({});
  text.insert(text.find("mass_kg"), "this is not toml\n");
  expect_error(text, {":3:"});
}

TEST_F(BadConfig, ShippedVehicleFilesAreValid) {
  for (const char* name : {"lincoln_mkz", "rajamani_sedan"}) {
    const VehicleFile v = load_vehicle_file(test::vehicle_config(name).string());
    EXPECT_EQ(v.name, name);
  }
}

}  // namespace
}  // namespace latctl::config
