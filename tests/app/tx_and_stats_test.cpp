// The TX encoder's last-stage rules (decoded by hand), the latency histogram's accuracy, and the firmware
// configuration file's keys, defaults and path resolution.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "hand_frames.hpp"
#include "latctl/app/fw_config.hpp"
#include "latctl/app/latency_histogram.hpp"
#include "latctl/app/tx_encoder.hpp"
#include "support/test_paths.hpp"

namespace app = latctl::app;
namespace hf = latctl::apptest;
namespace fs = std::filesystem;

namespace {

latctl::core::Outputs command(double swa_deg, bool request) {
  latctl::core::Outputs o;
  o.swa_cmd_deg = swa_deg;
  o.steer_request = request;
  o.mode = request ? latctl::core::Mode::kActive : latctl::core::Mode::kStandby;
  return o;
}

TEST(TxEncoder, CommandsCarryAngleRequestAndASteppingCounter) {
  app::TxEncoder tx;
  latctl::hal::CanFrame f;
  for (int i = 0; i < 20; ++i) {
    tx.steering_command(command(-123.44, true), true, 5, f);
    const hf::Command c = hf::read_command(f);
    EXPECT_TRUE(c.crc_ok);
    EXPECT_EQ(c.counter, i % 16);
    EXPECT_TRUE(c.request);
    EXPECT_NEAR(c.angle_deg, -123.4, 1e-9);
    EXPECT_EQ(f.timestamp_ns, 5);
  }
  tx.steering_command(command(10.0, true), false, 0, f);  // the release
  EXPECT_FALSE(hf::read_command(f).request);
  EXPECT_NEAR(hf::read_command(f).angle_deg, 10.0, 1e-9);
}

TEST(TxEncoder, AnAngleTheFrameCannotCarryIsSentAsARelease) {
  app::TxEncoder tx;
  latctl::hal::CanFrame f;
  tx.steering_command(command(900.0, true), true, 0, f);  // beyond the DBC's +-800 deg
  hf::Command c = hf::read_command(f);
  EXPECT_TRUE(c.crc_ok);
  EXPECT_FALSE(c.request);
  EXPECT_NEAR(c.angle_deg, 800.0, 1e-9);
  EXPECT_EQ(tx.stats().command_saturations, 1U);
  tx.steering_command(command(std::numeric_limits<double>::quiet_NaN(), true), true, 0, f);
  c = hf::read_command(f);
  EXPECT_TRUE(c.crc_ok);
  EXPECT_FALSE(c.request);
  EXPECT_EQ(c.angle_deg, 0.0);
  EXPECT_EQ(c.counter, 1);
  EXPECT_EQ(tx.stats().command_encode_failures, 1U);
  // Without the request bit, a saturated angle is harmless and not counted as a violation.
  tx.steering_command(command(-900.0, false), true, 0, f);
  EXPECT_NEAR(hf::read_command(f).angle_deg, -800.0, 1e-9);
  EXPECT_EQ(tx.stats().command_saturations, 1U);
}

TEST(TxEncoder, StatusCarriesModeFaultsErrorsAndLoopHealth) {
  app::TxEncoder tx;
  latctl::hal::CanFrame f;
  latctl::core::Outputs o = command(0.0, true);
  o.mode = latctl::core::Mode::kRampOut;
  o.fault_bits = 0xA5C3;
  o.diag.e_d_m = -0.1234;
  o.diag.e_phi_rad = 0.0456;
  tx.status(o, {17, 95'000}, 0, f);
  hf::Status s = hf::read_status(f);
  EXPECT_EQ(f.id, 0x210U);
  EXPECT_EQ(f.len, 8);
  EXPECT_EQ(s.mode, 3U);
  EXPECT_EQ(s.fault_bits, 0xA5C3U);
  EXPECT_EQ(s.overruns, 17U);
  EXPECT_NEAR(s.lateral_error_m, -0.123, 1e-9);
  EXPECT_NEAR(s.heading_error_rad, 0.046, 1e-9);
  EXPECT_NEAR(s.wakeup_latency_us, 100.0, 1e-9);  // 95 us at 10 us resolution rounds to 100
  o.diag.e_d_m = 5.0;                             // beyond the 12-bit field: clamped and counted
  tx.status(o, {0, 0}, 0, f);
  EXPECT_NEAR(hf::read_status(f).lateral_error_m, 2.047, 1e-9);
  EXPECT_EQ(tx.stats().status_saturations, 1U);
  o.diag.e_phi_rad = std::numeric_limits<double>::infinity();  // not representable: both errors go out as 0
  tx.status(o, {0, 0}, 0, f);
  s = hf::read_status(f);
  EXPECT_EQ(s.mode, 3U);
  EXPECT_NEAR(s.heading_error_rad, 0.0, 1e-12);
  EXPECT_NEAR(s.lateral_error_m, 0.0, 1e-12);
  EXPECT_EQ(tx.stats().status_frames, 3U);
}

TEST(LatencyHistogram, BucketsHoldTheirValuesWithinOnePart128) {
  const std::int64_t values[] = {0,
                                 1,
                                 127,
                                 128,
                                 129,
                                 255,
                                 256,
                                 1000,
                                 54321,
                                 10'000'000,
                                 std::int64_t{1} << 40,
                                 std::numeric_limits<std::int64_t>::max()};
  for (const std::int64_t v : values) {
    const std::size_t b = app::LatencyHistogram::bucket_of(v);
    const std::int64_t upper = app::LatencyHistogram::bucket_upper(b);
    const std::int64_t lower = b == 0 ? 0 : app::LatencyHistogram::bucket_upper(b - 1) + 1;
    EXPECT_LE(lower, v);
    EXPECT_GE(upper, v);
    if (v < 128) {
      EXPECT_EQ(lower, upper);
    } else {
      EXPECT_LE(static_cast<double>(upper - lower + 1), static_cast<double>(lower) / 128.0 + 1e-9) << v;
    }
  }
}

TEST(LatencyHistogram, QuantilesOfAKnownSample) {
  app::LatencyHistogram h;
  EXPECT_EQ(h.quantile(0.5), 0);
  // 1 .. 100 000 ns: the exact q-quantile (ceil rank) is q * 100 000.
  for (std::int64_t v = 100'000; v >= 1; --v) h.record(v);
  EXPECT_EQ(h.count(), 100'000U);
  EXPECT_EQ(h.min(), 1);
  EXPECT_EQ(h.max(), 100'000);
  EXPECT_NEAR(h.mean(), 50'000.5, 1e-6);
  for (double q : {0.5, 0.9, 0.99, 0.999}) {
    const double exact = q * 100'000;
    EXPECT_GE(static_cast<double>(h.quantile(q)), exact) << q;
    EXPECT_LE(static_cast<double>(h.quantile(q)), exact * (1.0 + 1.0 / 128.0)) << q;
  }
  EXPECT_EQ(h.quantile(1.0), 100'000);
  h.record(-5);  // a negative duration cannot happen; it is counted as 0
  EXPECT_EQ(h.min(), 0);
  h.clear();
  EXPECT_EQ(h.count(), 0U);
}

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("latctl_app_cfg_" + std::to_string(::getpid())) / name;
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
  return p;
}

TEST(FwConfig, ShippedFileLoadsWithItsDocumentedValues) {
  const app::FwConfig c = app::load_fw_config((latctl::test::source_dir() / "firmware/config/latctl-fw.toml").string());
  EXPECT_EQ(c.vehicle.name, "lincoln_mkz");
  EXPECT_EQ(fs::path(c.vehicle_path),
            (latctl::test::source_dir() / "firmware/config/vehicles/lincoln_mkz.toml").lexically_normal());
  EXPECT_EQ(c.bus, "socketcan:vcan0");
  EXPECT_FALSE(c.gain_table_path.has_value());
  EXPECT_EQ(c.cycle.timeouts.vehicle_dynamics_periods, 5U);
  EXPECT_EQ(c.cycle.store.lane_pair_window_ns, 20'000'000);
  EXPECT_EQ(c.cycle.e2e.e2e_error_weight, 3U);
  EXPECT_EQ(c.cycle.e2e.e2e_threshold, 10U);
  EXPECT_EQ(c.rt.priority, 0);
  EXPECT_EQ(c.rt.cpu, -1);
  EXPECT_TRUE(c.rt.lock_memory);
  EXPECT_EQ(c.rt.timer_slack_ns, 1);
}

TEST(FwConfig, KeysOverrideDefaultsAndPathsAreRelativeToTheFile) {
  const std::string veh = latctl::test::vehicle_config("lincoln_mkz").string();
  write("vehicles/car.toml", [&] {
    std::ifstream in(veh);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }());
  const fs::path p = write("fw.toml",
                           "[firmware]\nvehicle = \"vehicles/car.toml\"\ngain_table = \"t.bin\"\n"
                           "[rx]\nlane_timeout_periods = 3\nlane_pair_window_s = 0.01\nmax_frames_per_cycle = 64\n"
                           "[rt]\npriority = 80\ncpu = 1\nlock_memory = false\ntimer_slack_ns = 0\n"
                           "[controller]\npreview_time_s = 0.2\n");
  const app::FwConfig c = app::load_fw_config(p.string());
  EXPECT_EQ(fs::path(c.vehicle_path), (p.parent_path() / "vehicles/car.toml").lexically_normal());
  ASSERT_TRUE(c.gain_table_path.has_value());
  EXPECT_EQ(fs::path(*c.gain_table_path), (p.parent_path() / "t.bin").lexically_normal());
  EXPECT_EQ(c.bus, "");
  EXPECT_EQ(c.cycle.timeouts.lane_periods, 3U);
  EXPECT_EQ(c.cycle.timeouts.eps_status_periods, 5U);
  EXPECT_EQ(c.cycle.store.lane_pair_window_ns, 10'000'000);
  EXPECT_EQ(c.cycle.max_rx_frames_per_cycle, 64U);
  EXPECT_EQ(c.rt.priority, 80);
  EXPECT_EQ(c.rt.cpu, 1);
  EXPECT_FALSE(c.rt.lock_memory);
  EXPECT_EQ(c.rt.timer_slack_ns, 0);
  EXPECT_DOUBLE_EQ(c.controller.preview_time_s, 0.2);
  EXPECT_EQ(c.controller_source, p.string());
  // A configured table that is missing stops start-up (no fallback to the built-in table, which would fit).
  try {
    (void)app::select_gain_table(c);
    FAIL() << "a missing gain_table was accepted";
  } catch (const latctl::config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("t.bin"), std::string::npos) << e.what();
  }
}

TEST(FwConfig, UnknownSectionsAndMissingFirmwareSectionAreErrors) {
  const std::string v = "vehicle = \"" + latctl::test::vehicle_config("lincoln_mkz").string() + "\"\n";
  EXPECT_THROW((void)app::load_fw_config(write("extra.toml", "[firmware]\n" + v + "[plant]\nx = 1\n").string()),
               latctl::config::ConfigError);
  EXPECT_THROW((void)app::load_fw_config(write("nofw.toml", "[rx]\n").string()), latctl::config::ConfigError);
  try {
    (void)app::load_fw_config(write("window.toml", "[firmware]\n" + v + "[rx]\nlane_pair_window_s = 2.0\n").string());
    FAIL() << "no error";
  } catch (const latctl::config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("lane_pair_window_s"), std::string::npos) << e.what();
  }
}

TEST(FwConfig, RxAndRtKeysAreCheckedByTheirDeclarations) {
  const std::string v = "[firmware]\nvehicle = \"" + latctl::test::vehicle_config("lincoln_mkz").string() + "\"\n";
  auto error_of = [&](const std::string& name, const std::string& body) {
    const fs::path p = write(name, v + body);
    try {
      (void)app::load_fw_config(p.string());
    } catch (const latctl::config::ConfigError& e) {
      return std::string(e.what()).substr(p.string().size());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(error_of("t0.toml", "[rx]\nlane_timeout_periods = 0\n"),
            ": rx.lane_timeout_periods = 0: must be an integer in 1..1000");
  EXPECT_EQ(error_of("t1.toml", "[rx]\ne2e_threshold = 100001\n"),
            ": rx.e2e_threshold = 100001: must be an integer in 1..100000");
  EXPECT_EQ(error_of("t2.toml", "[rx]\ne2e_error_weight = 1.5\n"), ": rx.e2e_error_weight = 1.5: expected an integer");
  EXPECT_EQ(error_of("t3.toml", "[rt]\ncpu = -2\n"), ": rt.cpu = -2: must be an integer in -1..4095");
  EXPECT_EQ(error_of("t4.toml", "[rt]\ntimer_slack_ns = 1000000001\n"),
            ": rt.timer_slack_ns = 1000000001: must be an integer in 0..1000000000");
  EXPECT_EQ(error_of("t5.toml", "[rt]\nlock_memory = 1\n"), ": rt.lock_memory = 1: expected true or false");
  EXPECT_EQ(error_of("t6.toml", "[rt]\npriorty = 5\n"), ": rt.priorty = 5: unknown key");
  // Seconds held in nanoseconds: rounded to the nearest; a window that rounds to 0 ns is refused, not kept as 0.
  EXPECT_EQ(app::load_fw_config(write("w.toml", v + "[rx]\nlane_pair_window_s = 0.0150000004\n").string())
                .cycle.store.lane_pair_window_ns,
            15'000'000);
  EXPECT_EQ(error_of("w0.toml", "[rx]\nlane_pair_window_s = 1e-10\n"),
            ": rx.lane_pair_window_s = 1e-10: must be in (0, 1]");
}

}  // namespace
