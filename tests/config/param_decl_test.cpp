// One declaration per parameter (firmware/params): the docs tables agree with the declarations and a stale one is
// caught; the rule messages name file, key, value and rule; the core's own check and the TOML reader apply the
// same declared rules; a malformed declaration does not compile (well_formed); params.json is what the build wrote.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "latctl/config/param_docs.hpp"
#include "latctl/config/param_reader.hpp"
#include "latctl/config/vehicle_file.hpp"
#include "latctl/core/controller_params.hpp"
#include "latctl/core/vehicle.hpp"
#include "latctl/params/controller.hpp"
#include "latctl/params/vehicle.hpp"
#include "support/test_paths.hpp"

namespace latctl::config {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

TEST(ParamDocs, EveryDocsTableAgreesWithItsDeclaration) {
  std::size_t blocks = 0;
  for (const char* doc : {"docs/controller.md", "docs/firmware.md", "docs/model.md"}) {
    const fs::path p = test::source_dir() / doc;
    const DocBlocks r = regenerate_doc_blocks(read(p), p.string());
    EXPECT_TRUE(r.first_stale.empty()) << doc << ": the table of [" << r.first_stale
                                       << "] differs from its declaration; run `latctl params --update-docs " << doc
                                       << "`";
    blocks += r.blocks;
  }
  EXPECT_EQ(blocks, declared_sections().size());  // every declared section has its table, once
}

TEST(ParamDocs, AChangedCellIsCaughtAndRegenerated) {
  const fs::path p = test::source_dir() / "docs" / "controller.md";
  const std::string text = read(p);
  const std::string row = "| `lane_filter_gain` | – | 0.3 |";
  ASSERT_NE(text.find(row), std::string::npos);
  std::string edited = text;
  edited.replace(edited.find(row), row.size(), "| `lane_filter_gain` | – | 0.35 |");
  const DocBlocks r = regenerate_doc_blocks(edited, "edited.md");
  EXPECT_EQ(r.first_stale, "controller");
  EXPECT_EQ(r.text, text);  // regenerating restores the declaration's table and nothing else
  // A row removed is caught too.
  std::string shorter = text;
  const std::size_t at = shorter.find("| `lane_filter_reset_m`");
  shorter.erase(at, shorter.find('\n', at) + 1 - at);
  EXPECT_EQ(regenerate_doc_blocks(shorter, "shorter.md").first_stale, "controller");
}

TEST(ParamDocs, BadMarkersAreErrorsNamingFileAndLine) {
  auto error_of = [](const std::string& text) {
    try {
      (void)regenerate_doc_blocks(text, "x.md");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(
      error_of("a\n<!-- BEGIN params:nosuch -->\n<!-- END params:nosuch -->\n").find("x.md:2: params block 'nosuch'"),
      std::string::npos);
  EXPECT_NE(error_of("<!-- BEGIN params:rx -->\n| no end |\n").find("has no '<!-- END params:rx -->'"),
            std::string::npos);
  EXPECT_NE(
      error_of("<!-- BEGIN params:rt -->\n<!-- END params:rt -->\n<!-- BEGIN params:rt -->\n<!-- END params:rt -->\n")
          .find("x.md:3: a second params block for [rt]"),
      std::string::npos);
}

TEST(ParamDocs, ParamsJsonIsWhatTheBuildWroteAndParses) {
  EXPECT_EQ(read(test::params_json()), params_json()) << test::params_json();
  const auto r = test::run_command(test::python() +
                                   " -c \"import json,sys; d=json.load(open(sys.argv[1])); "
                                   "print(d['sections']['controller']['max_lateral_jerk_mps3']['default'], "
                                   "d['sections']['rx']['lane_pair_window_s']['to_si'])\" " +
                                   test::params_json().string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "5 1000000000.0\n");  // the declared jerk limit; seconds held in nanoseconds
}

class ControllerRules : public ::testing::Test {
 protected:
  std::string error_of(const std::string& controller) {
    std::ofstream out(path_);
    out << read(test::vehicle_config("lincoln_mkz")) << "\n[controller]\n" << controller << "\n";
    out.close();
    try {
      (void)load_vehicle_file(path_.string());
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "accepted";
  }
  void TearDown() override { fs::remove(path_); }
  fs::path path_ = fs::temp_directory_path() / ("latctl_param_decl_" + std::to_string(::getpid()) + ".toml");
};

TEST_F(ControllerRules, MessagesNameFileKeyValueAndTheRuleWithTheOtherKeysValues) {
  const std::string f = path_.string();
  EXPECT_EQ(error_of("max_dt_s = 0.005"), f + ": controller.max_dt_s = 0.005: must be >= nominal_period_s = 0.01");
  EXPECT_EQ(error_of("lane_width_default_m = 7"),
            f + ": controller.lane_width_default_m = 7: must be in [lane_width_min_m, lane_width_max_m] = [2, 6]");
  EXPECT_EQ(error_of("engage_max_driver_torque_nm = 2.5"),
            f + ": controller.engage_max_driver_torque_nm = 2.5: must be in [0, driver_override_torque_nm) = [0, 2)");
  EXPECT_EQ(error_of("camera_latency_s = 0.35"),
            f + ": controller.camera_latency_s = 0.35: must be >= 0, with camera_latency_s + lane_max_age_s <= 0.6 "
                "(lane_max_age_s = 0.3)");
  EXPECT_EQ(error_of("lane_filter_gain = 1.5"), f + ": controller.lane_filter_gain = 1.5: must be in (0, 1]");
  EXPECT_EQ(error_of("lane_min_quality = 4"), f + ": controller.lane_min_quality = 4: must be an integer in 0..3");
  EXPECT_EQ(error_of("ramp_out_rate_deg_s = -3"), f + ": controller.ramp_out_rate_deg_s = -3: must be > 0");
}

TEST_F(ControllerRules, ADefaultBrokenByAnotherKeySaysSo) {
  // nominal_period_s moved above the default max_dt_s: the error is on max_dt_s, which the file does not set.
  EXPECT_EQ(error_of("nominal_period_s = 0.1"),
            path_.string() + ": controller.max_dt_s: the default 0.05 must be >= nominal_period_s = 0.1");
  EXPECT_EQ(error_of("lane_max_age_s = 0.55"),
            path_.string() +
                ": controller.camera_latency_s: the default 0.06 must be >= 0, with camera_latency_s + "
                "lane_max_age_s <= 0.6 (lane_max_age_s = 0.55)");
}

TEST_F(ControllerRules, TheCoreAndTheReaderRejectTheSameValueOfEveryKey) {
  // For each declared number key: a value just past each of its constant bounds, set once in the struct (the
  // core's check must name the key) and once in a file (the reader must name the key and refuse it).
  const params::Section keys = params::kController;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const params::ParamInfo& p = keys[i];
    for (const params::Bound* b : {&p.lo, &p.hi}) {
      if (b->cmp == params::Cmp::kNone || b->ref != nullptr) continue;
      const bool lower = b == &p.lo;
      const double step = p.kind == params::Kind::kInteger ? 1.0 : 1e-3;
      const bool strict = b->cmp == params::Cmp::kGt || b->cmp == params::Cmp::kLt;
      const double bad = strict ? b->constant : (lower ? b->constant - step : b->constant + step);
      if (p.kind == params::Kind::kInteger && bad < 0.0) continue;  // an unsigned field cannot even hold it
      core::ControllerParams c{};
      core::kControllerParamAccess[i].set(c, bad * p.to_si);
      const char* named = core::first_invalid_field(c);
      EXPECT_STREQ(named, p.key) << p.key << " = " << bad;
      const std::string msg = error_of(std::string(p.key) + " = " + number_text(bad, p.kind == params::Kind::kInteger));
      EXPECT_NE(msg.find("controller." + std::string(p.key)), std::string::npos) << msg;
    }
  }
  EXPECT_EQ(core::first_invalid_field(core::ControllerParams{}), nullptr);  // the defaults are valid
}

TEST(ControllerCheck, NamesTheKeyOfTheFirstBadField) {
  core::ControllerParams p{};
  p.integral_limit_rad = std::numeric_limits<double>::quiet_NaN();
  EXPECT_STREQ(core::first_invalid_field(p), "integral_limit_deg");  // the key, in degrees; the field holds radians
  p = {};
  p.camera_latency_s = 0.31;  // + lane_max_age_s 0.3 > 0.6
  EXPECT_STREQ(core::first_invalid_field(p), "camera_latency_s");
  p.camera_latency_s = 0.3;  // 0.3 + 0.3 == 0.6 is inside
  EXPECT_EQ(core::first_invalid_field(p), nullptr);
  p.lane_width_min_m = 3.7;  // above the default width 3.6 (and below the max): the default width is named
  EXPECT_STREQ(core::first_invalid_field(p), "lane_width_default_m");
}

// Malformed declarations are refused at compile time (static_assert(well_formed(...)) beside every table).
constexpr params::ParamInfo kDuplicate[] = {params::info<double>("a", "s", 1.0, 1.0, params::gt(0), params::none, ""),
                                            params::info<double>("a", "s", 1.0, 1.0, params::gt(0), params::none, "")};
constexpr params::ParamInfo kUnknownRef[] = {
    params::info<double>("a", "s", 1.0, 1.0, params::gt_key("b"), params::none, "")};
constexpr params::ParamInfo kRefOtherUnit[] = {
    params::info<double>("a_deg", "deg", params::kDeg, 1.0, params::gt(0), params::none, ""),
    params::info<double>("b_rad", "rad", 1.0, 2.0, params::gt_key("a_deg"), params::none, "")};
constexpr params::ParamInfo kOpenInteger[] = {
    params::info<std::uint8_t>("n", "-", 1.0, 1.0, params::ge(0), params::none, "")};
constexpr params::ParamInfo kIntegerTooWide[] = {
    params::info<std::uint8_t>("n", "-", 1.0, 1.0, params::ge(0), params::le(300), "")};
constexpr params::ParamInfo kBadDefault[] = {params::info<double>("a", "s", 1.0, 0.0, params::gt(0), params::none, "")};
constexpr params::ParamInfo kGood[] = {
    params::info<double>("a", "s", 1.0, 1.0, params::gt(0), params::none, ""),
    params::info<double>("b", "s", 1.0, 2.0, params::ge_key("a"), params::sum_le("a", 5.0), ""),
    params::info<std::uint8_t>("n", "-", 1.0, 1.0, params::ge(0), params::le(255), "")};
static_assert(!params::well_formed(kDuplicate));
static_assert(!params::well_formed(kUnknownRef));
static_assert(!params::well_formed(kRefOtherUnit));
static_assert(!params::well_formed(kOpenInteger));
static_assert(!params::well_formed(kIntegerTooWide));
static_assert(!params::well_formed(kBadDefault));
static_assert(params::well_formed(kGood));

TEST(ParamSpec, RequiredKeysHaveNoDefaultAndTheStructStartsAtZero) {
  const params::ParamInfo& mass = params::kVehicle[params::index_of(params::kVehicle, "mass_kg")];
  EXPECT_TRUE(mass.is_required());
  EXPECT_EQ(value_text(mass, mass.default_value), "(required)");
  EXPECT_EQ(core::VehicleParams{}.mass_kg, 0.0);  // not NaN: an unset vehicle is refused by configure(), not poisoned
  static_assert(params::struct_default<double>(params::required, 1.0) == 0.0);
  // The vehicle file's reader converts the declared degrees once.
  const auto v = load_vehicle_file(test::vehicle_config("lincoln_mkz").string()).vehicle;
  EXPECT_DOUBLE_EQ(v.max_swa_rad, 470.0 * params::kDeg);
  EXPECT_DOUBLE_EQ(v.max_swa_rate_rad_s, 490.0 * params::kDeg);
}

TEST(ParamSpec, SecondsHeldInNanosecondsAreARealKeyAndRound) {
  static_assert(params::info<std::int64_t>("w_s", "s", 1e9, 0.02, params::gt(0), params::le(1), "").kind ==
                params::Kind::kReal);
  static_assert(params::from_si<std::int64_t>(0.015 * 1e9) == 15'000'000);
  static_assert(params::from_si<int>(-0.6) == -1);
  static_assert(params::default_of<std::uint8_t>(params::kController, "lane_min_quality") == 2);
  EXPECT_EQ(params::index_of(params::kController, "no_such_key"), std::size(params::kController));
}

}  // namespace
}  // namespace latctl::config
