// Port files: the port file of latctl's own matrix equals the built-in port and replays byte for byte as the
// built-in; port files are checked against their DBC with errors that name the file, the key and the DBC item.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "hand_trace.hpp"
#include "latctl/app/fw_config.hpp"
#include "latctl/app/port_file.hpp"
#include "latctl/app/replay.hpp"
#include "latctl/config/toml_section.hpp"
#include "port_test_support.hpp"
#include "support/scratch.hpp"
#include "support/test_paths.hpp"

namespace app = latctl::app;
namespace hf = latctl::apptest;
namespace fs = std::filesystem;
using latctl::test::read_text;
using latctl::test::write_text;

namespace {

using hf::config_dir;

void expect_same_signal(const latctl::dbc::SignalDesc& a, const latctl::dbc::SignalDesc& b, const std::string& what) {
  EXPECT_EQ(a.layout.start_bit, b.layout.start_bit) << what;
  EXPECT_EQ(a.layout.length, b.layout.length) << what;
  EXPECT_EQ(a.layout.order, b.layout.order) << what;
  EXPECT_EQ(a.layout.is_signed, b.layout.is_signed) << what;
  EXPECT_EQ(a.factor, b.factor) << what;
  EXPECT_EQ(a.offset, b.offset) << what;
  EXPECT_EQ(a.minimum, b.minimum) << what;
  EXPECT_EQ(a.maximum, b.maximum) << what;
}

TEST(PortFile, TheLatctlPortFileIsTheBuiltInPort) {
  const app::LoadedPort loaded = app::load_port_file((config_dir() / "ports/latctl.toml").string());
  const app::Port& f = loaded.port;
  const app::Port b = app::latctl_port();
  EXPECT_EQ(f.port_name(), "latctl");
  ASSERT_EQ(f.message_count, b.message_count);
  EXPECT_EQ(f.message_count, 7U);  // dbc/latctl.dbc: 3 vehicle messages and the 4 lane frames LATCTL receives
  for (std::size_t i = 0; i < b.message_count; ++i) {
    const app::PortMessage& bm = b.messages[i];
    const app::PortMessage* fm = hf::find_message(f, bm.desc.id);
    ASSERT_NE(fm, nullptr) << bm.name.data();
    EXPECT_EQ(std::string(fm->name.data()), std::string(bm.name.data()));
    EXPECT_EQ(fm->desc.length, bm.desc.length);
    EXPECT_EQ(fm->desc.cycle_time_ms, bm.desc.cycle_time_ms);
    EXPECT_EQ(fm->desc.e2e.profile, bm.desc.e2e.profile) << bm.name.data();
    EXPECT_EQ(fm->desc.e2e.checksum_byte, bm.desc.e2e.checksum_byte);
    EXPECT_EQ(fm->desc.e2e.counter.start_bit, bm.desc.e2e.counter.start_bit);
    EXPECT_EQ(fm->desc.e2e.counter.length, bm.desc.e2e.counter.length);
    EXPECT_EQ(fm->group, bm.group) << bm.name.data();
    EXPECT_EQ(fm->lane, bm.lane);
    EXPECT_EQ(fm->timeout_periods, 0U);  // every timeout from [rx], as the built-in
    ASSERT_EQ(fm->desc.signals.size(), bm.desc.signals.size());
    for (std::size_t s = 0; s < bm.desc.signals.size(); ++s) {
      expect_same_signal(fm->desc.signals[s], bm.desc.signals[s], std::string(bm.name.data()));
    }
  }
  // latctl.dbc facts, written here: VEHICLE_DYNAMICS 0x100 every 10 ms, LKA_REQUEST 0x120 every 50 ms.
  EXPECT_EQ(hf::find_message(f, 0x100)->desc.cycle_time_ms, 10U);
  EXPECT_EQ(hf::find_message(f, 0x120)->desc.cycle_time_ms, 50U);
  for (std::size_t k = 0; k < app::kPortInputCount; ++k) {
    const auto in = static_cast<app::PortInput>(k);
    const app::PortScalar& fs_ = f.input(in);
    const app::PortScalar& bs = b.input(in);
    ASSERT_EQ(fs_.count, bs.count) << app::to_string(in);
    EXPECT_EQ(fs_.scale, bs.scale) << app::to_string(in);
    EXPECT_EQ(fs_.offset, bs.offset);
    for (std::size_t t = 0; t < bs.count; ++t) {
      EXPECT_EQ(f.messages[fs_.terms[t].message].desc.id, b.messages[bs.terms[t].message].desc.id);
      expect_same_signal(fs_.terms[t].signal, bs.terms[t].signal, app::to_string(in));
      EXPECT_EQ(fs_.terms[t].weight, bs.terms[t].weight);
    }
  }
  // EPS_STATE: 1 READY, 3 ACTIVE, 2 FAULT (latctl.dbc's VAL_); LKA_SWITCH 1 = on.
  EXPECT_TRUE(f.eps_ready.contains(1.0) && f.eps_active.contains(3.0) && f.eps_fault.contains(2.0));
  EXPECT_FALSE(f.eps_ready.contains(0.0) || f.eps_active.contains(0.0) || f.eps_fault.contains(0.0));
  EXPECT_TRUE(f.engage_on.contains(1.0));
  EXPECT_FALSE(f.engage_on.contains(0.0));
  EXPECT_EQ(f.tx, app::PortTxKind::kLatctlAngle);
  ASSERT_EQ(f.own_tx_count, 1U);
  EXPECT_EQ(f.own_tx_ids[0], 0x200U);  // STEERING_COMMAND
}

std::string replay_bytes(const fs::path& config, const fs::path& trace, const fs::path& out) {
  const app::FwConfig cfg = app::load_fw_config(config.string());
  app::ConfiguredCycle cc = app::build_cycle(cfg);
  app::ReplayOptions o;
  o.in = trace.string();
  o.out = out.string();
  (void)app::run_replay(*cc.cycle, o);
  return read_text(out);
}

TEST(PortFile, ReplayWithTheLatctlPortFileIsByteIdenticalToTheBuiltIn) {
  const fs::path dir = hf::port_temp_dir("latctl");
  hf::write_driving_trace((dir / "in.log").string());
  const std::string vehicle = (config_dir() / "vehicles/lincoln_mkz.toml").string();
  write_text(dir / "builtin.toml", "[firmware]\nvehicle = \"" + vehicle + "\"\n");
  write_text(dir / "file.toml", "[firmware]\nvehicle = \"" + vehicle + "\"\nport = \"" +
                                    (config_dir() / "ports/latctl.toml").string() + "\"\n");
  const std::string a = replay_bytes(dir / "builtin.toml", dir / "in.log", dir / "a.log");
  const std::string b = replay_bytes(dir / "file.toml", dir / "in.log", dir / "b.log");
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, b);
  // The trace engages: LATCTL_STATUS (0x210) reports ACTIVE (mode 2, its low nibble) in the last cycle.
  const std::size_t last_status = b.rfind(" 210#");
  ASSERT_NE(last_status, std::string::npos);
  EXPECT_EQ(b[last_status + 6], '2') << b.substr(last_status, 24);
}

// A port file on latctl.dbc with one line changed: every error names the port file, the key and the DBC item.
struct BadPort {
  const char* name;
  std::string text;
  std::vector<std::string> expect;  // substrings of the error
};

std::string base_port(const std::string& rx_extra = "", const std::string& speed_extra = "unit = \"m/s\"\n") {
  const std::string dbc = (latctl::test::source_dir() / "dbc/latctl.dbc").string();
  return "[port]\nname = \"t\"\ndbc = \"" + dbc +
         "\"\n"
         "[rx.VEHICLE_DYNAMICS]\nchecksum = \"latctl_crc8\"\nchecksum_signal = \"CHECKSUM\"\ncounter = \"COUNTER\"\n" +
         rx_extra +
         "[rx.EPS_STATUS]\nchecksum = \"latctl_crc8\"\nchecksum_signal = \"CHECKSUM\"\ncounter = \"COUNTER\"\n"
         "[rx.LKA_REQUEST]\nchecksum = \"latctl_crc8\"\nchecksum_signal = \"CHECKSUM\"\ncounter = \"COUNTER\"\n"
         "[inputs.speed_mps]\nsignals = [\"VEHICLE_DYNAMICS.VEHICLE_SPEED\"]\n" +
         speed_extra +
         "[inputs.yaw_rate_rad_s]\nsignals = [\"VEHICLE_DYNAMICS.YAW_RATE\"]\nunit = \"rad/s\"\n"
         "[inputs.swa_deg]\nsignals = [\"EPS_STATUS.STEER_ANGLE\"]\nunit = \"deg\"\n"
         "[inputs.eps_state]\nsignal = \"EPS_STATUS.EPS_STATE\"\nready = [1]\n"
         "[inputs.engage]\nsignal = \"LKA_REQUEST.LKA_SWITCH\"\non = [1]\n";
}

// base_port() sending latctl.dbc's STEERING_COMMAND as a car port's angle command (transmit = "angle"), with
// `tx_extra` in [tx] and `limits` as [tx.limits].
const char* const kAngleLimits =
    "max_angle_deg = 500.0\nrate_speeds_mps = [0.0, 30.0]\nrate_up_deg_per_frame = [0.5, 0.2]\n"
    "rate_down_deg_per_frame = [0.5, 0.3]\n";
std::string angle_port(const std::string& tx_extra = "", const std::string& limits = kAngleLimits,
                       const std::string& kind = "angle") {
  std::string s = base_port();
  s.insert(s.find("dbc = "), "transmit = \"" + kind + "\"\n");
  return s +
         "[tx]\nmessage = \"STEERING_COMMAND\"\nchecksum = \"latctl_crc8\"\nchecksum_signal = \"CHECKSUM\"\n"
         "counter = \"COUNTER\"\nrequest = [\"STEER_REQUEST\"]\ncommand = \"STEER_ANGLE_CMD\"\n" +
         tx_extra + "[tx.limits]\n" + limits;
}

TEST(PortFile, AnAnglePortOnLatctlsCommandLoads) {
  const fs::path dir = hf::port_temp_dir("angle");
  write_text(dir / "p.toml", angle_port());
  const app::LoadedPort p = app::load_port_file((dir / "p.toml").string());
  ASSERT_EQ(p.port.tx, app::PortTxKind::kAngle);
  const app::PortTx& tx = p.port.tx_message;
  EXPECT_EQ(tx.message.desc.id, 0x200U);
  EXPECT_EQ(tx.period_ms, 10U);  // the DBC's GenMsgCycleTime
  EXPECT_EQ(tx.rate_points, 2U);
  EXPECT_DOUBLE_EQ(tx.rate_down_deg[1], 0.3);
  ASSERT_EQ(p.port.own_ids().size(), 1U);
  EXPECT_EQ(p.port.own_ids()[0], 0x200U);
  const auto r =
      latctl::test::run_command(latctl::test::program("latctl") + " port check " + (dir / "p.toml").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* line :
       {"port t (transmits STEERING_COMMAND (angle))", "tx STEERING_COMMAND,0x200,4,10 ms,latctl_crc8,0,4",
        "tx limits: |angle| <= 500 deg; per frame at 0 m/s up 0.5 down 0.5, 30 m/s up 0.2 down 0.3"}) {
    EXPECT_NE(r.output.find(line), std::string::npos) << line << "\n" << r.output;
  }
}

TEST(PortFile, AGoodMinimalPortLoads) {
  const fs::path dir = hf::port_temp_dir("good");
  write_text(dir / "p.toml", base_port());
  const app::LoadedPort p = app::load_port_file((dir / "p.toml").string());
  EXPECT_EQ(p.port.message_count, 3U);  // no lanes named: no lane frames
  EXPECT_FALSE(p.port.has_lanes);
  EXPECT_EQ(p.port.tx, app::PortTxKind::kNone);
  EXPECT_EQ(p.port.input(app::PortInput::kDriverTorque).count, 0U);  // not mapped: stays invalid
}

TEST(PortFile, EveryMistakeNamesTheFileTheKeyAndTheDbcItem) {
  const std::string dbc = (latctl::test::source_dir() / "dbc/latctl.dbc").string();
  auto replace = [](std::string s, const std::string& from, const std::string& to) {
    const auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to);
  };
  const std::vector<BadPort> cases = {
      {"no_message",
       replace(base_port(), "[rx.LKA_REQUEST]", "[rx.LKA_REQUESTS]"),
       {"rx.LKA_REQUESTS", "no message LKA_REQUESTS", "latctl.dbc"}},
      {"no_signal",
       replace(base_port(), "VEHICLE_DYNAMICS.YAW_RATE", "VEHICLE_DYNAMICS.YAWRATE"),
       {"inputs.yaw_rate_rad_s.signals", "no signal YAWRATE in message VEHICLE_DYNAMICS"}},
      {"unit_clash",
       base_port("", "unit = \"km/h\"\n"),
       {"inputs.speed_mps.unit", "'km/h'", "VEHICLE_DYNAMICS.VEHICLE_SPEED in 'm/s'"}},
      {"unknown_unit", base_port("", "unit = \"furlong/fortnight\"\n"), {"inputs.speed_mps.unit", "m/s, km/h, mph"}},
      {"unknown_key", base_port("colour = \"red\"\n"), {"rx.VEHICLE_DYNAMICS", "colour"}},
      {"bad_bus", base_port("bus = \"body\"\n"), {"rx.VEHICLE_DYNAMICS.bus", "'body'", "can"}},
      {"checksum_clash",
       replace(base_port(),
               "[rx.EPS_STATUS]\nchecksum = \"latctl_crc8\"\nchecksum_signal = \"CHECKSUM\"\ncounter = \"COUNTER\"\n",
               "[rx.EPS_STATUS]\nchecksum = \"none\"\n"),
       {"rx.EPS_STATUS.checksum", "declares E2E protection for EPS_STATUS"}},
      {"toyota_not_last_byte",
       replace(base_port(), "[rx.EPS_STATUS]\nchecksum = \"latctl_crc8\"", "[rx.EPS_STATUS]\nchecksum = \"toyota\""),
       {"rx.EPS_STATUS.checksum_signal", "CHECKSUM is byte 0 of EPS_STATUS", "last byte (7)"}},
      {"counter_not_4_bits",
       replace(base_port(), "counter = \"COUNTER\"\n[rx.EPS_STATUS]", "counter = \"CHECKSUM\"\n[rx.EPS_STATUS]"),
       {"rx.VEHICLE_DYNAMICS.counter", "latctl_crc8 does not fit VEHICLE_DYNAMICS"}},
      {"unused_message", base_port() + "[rx.LKA_LEFT_LANE_A]\n", {"rx.LKA_LEFT_LANE_A", "no input reads this message"}},
      {"missing_input",
       replace(base_port(), "[inputs.engage]\nsignal = \"LKA_REQUEST.LKA_SWITCH\"\non = [1]\n", ""),
       {"[inputs]", "missing [inputs.engage]"}},
      {"scaled_enum",
       replace(base_port(), "signal = \"EPS_STATUS.EPS_STATE\"", "signal = \"EPS_STATUS.STEER_ANGLE\""),
       {"inputs.eps_state.signal", "unscaled integer"}},
      {"raw_needs_scale",
       base_port() + "[inputs.driver_torque_nm]\nsignals = [\"EPS_STATUS.DRIVER_TORQUE\"]\nunit = \"raw\"\n",
       {"inputs.driver_torque_nm.scale", "raw-unit input needs its scale"}},
      {"no_period",
       replace(
           replace(replace(base_port(), "[rx.LKA_REQUEST]", "[rx.LATCTL_STATUS]"), "LKA_REQUEST.LKA_SWITCH",
                   "LATCTL_STATUS.MODE"),
           "[rx.LATCTL_STATUS]\nchecksum = \"latctl_crc8\"\nchecksum_signal = \"CHECKSUM\"\ncounter = \"COUNTER\"\n",
           "[rx.LATCTL_STATUS]\nperiod_ms = 0\n"),
       {"rx.LATCTL_STATUS.period_ms", "1..10000"}},
      {"missing_dbc",
       replace(base_port(), dbc, "nowhere.dbc"),
       {"[port] dbc = \"nowhere.dbc\"", "not found", "LATCTL_DBC_PATH"}},
      {"timeout_zero", base_port("timeout_periods = 0\n"), {"rx.VEHICLE_DYNAMICS.timeout_periods", "1..1000"}},
      {"renamed_yaw_key",
       replace(base_port(), "[inputs.yaw_rate_rad_s]", "[inputs.yaw_rate_rps]"),
       {"inputs.yaw_rate_rps", "renamed yaw_rate_rad_s"}},
      {"tx_missing", replace(base_port(), "dbc = ", "transmit = \"torque\"\ndbc = "), {"[tx]", "missing"}},
      {"tx_not_sent", base_port() + "[tx]\nmessage = \"STEERING_COMMAND\"\n", {"[tx]", "transmit is not"}},
      {"tx_no_message",
       replace(angle_port(), "message = \"STEERING_COMMAND\"", "message = \"STEERING\""),
       {"tx.message", "no message STEERING", "latctl.dbc"}},
      {"tx_request_not_a_bit",
       replace(angle_port(), "request = [\"STEER_REQUEST\"]", "request = [\"STEER_ANGLE_CMD\"]"),
       {"tx.request", "STEER_ANGLE_CMD of STEERING_COMMAND is not a 1-bit"}},
      {"tx_no_signal",
       replace(angle_port(), "command = \"STEER_ANGLE_CMD\"", "command = \"ANGLE\""),
       {"tx.command", "no signal ANGLE in message STEERING_COMMAND"}},
      {"tx_torque_scaled",
       angle_port("", "max = 100\nrate_up_per_frame = 5\nrate_down_per_frame = 5\n", "torque"),
       {"tx.command", "not a signed unscaled integer"}},
      {"tx_rate_below_quantum",
       angle_port("",
                  "max_angle_deg = 500.0\nrate_speeds_mps = [0.0]\nrate_up_deg_per_frame = [0.05]\n"
                  "rate_down_deg_per_frame = [0.5]\n"),
       {"tx.limits.rate_up_deg_per_frame", "at least one quantum of STEER_ANGLE_CMD"}},
      {"tx_rate_lengths",
       angle_port("",
                  "max_angle_deg = 500.0\nrate_speeds_mps = [0.0, 10.0]\nrate_up_deg_per_frame = [0.5]\n"
                  "rate_down_deg_per_frame = [0.5]\n"),
       {"tx.limits.rate_up_deg_per_frame", "same number of values"}},
      {"tx_speeds_fall",
       angle_port("",
                  "max_angle_deg = 500.0\nrate_speeds_mps = [10.0, 0.0]\nrate_up_deg_per_frame = [0.5, 0.5]\n"
                  "rate_down_deg_per_frame = [0.5, 0.5]\n"),
       {"tx.limits.rate_speeds_mps", "must increase"}},
      {"tx_angle_beyond_dbc",
       angle_port("",
                  "max_angle_deg = 900.0\nrate_speeds_mps = [0.0]\nrate_up_deg_per_frame = [0.5]\n"
                  "rate_down_deg_per_frame = [0.5]\n"),
       {"tx.limits.max_angle_deg", "beyond the range of STEER_ANGLE_CMD"}},
      {"tx_no_limit", angle_port("", "rate_speeds_mps = [0.0]\n"), {"tx.limits", "max_angle_deg"}},
      {"tx_period", angle_port("period_ms = 0\n"), {"tx.period_ms", "1..1000"}},
      {"tx_constant_range", angle_port("set = { COUNTER = 99 }\n"), {"tx.set", "COUNTER = 99", "outside its range"}},
      {"tx_constant_signal", angle_port("set = { NOPE = 1 }\n"), {"tx.set", "no signal NOPE"}},
      {"tx_no_checksum",
       replace(angle_port(),
               "[tx]\nmessage = \"STEERING_COMMAND\"\nchecksum = \"latctl_crc8\"\nchecksum_signal = "
               "\"CHECKSUM\"\ncounter = \"COUNTER\"\n",
               "[tx]\nmessage = \"STEERING_COMMAND\"\nchecksum = \"none\"\n"),
       {"tx.checksum", "declares E2E protection for STEERING_COMMAND"}},
      {"tx_unknown_key", angle_port("colour = \"red\"\n"), {"tx", "colour"}},
      {"tx_bus_not_first",
       replace(angle_port("bus = \"camera\"\n"), "dbc = ", "buses = [\"can\", \"camera\"]\ndbc = "),
       {"tx.bus", "first of [port] buses"}},
      {"lane_clash",
       replace(base_port() + "[rx.LKA_LEFT_LANE_A]\n", "dbc = ", "lanes = \"can\"\ndbc = "),
       {"[port] lanes", "LKA_LEFT_LANE_A", "clashes"}},
  };
  const fs::path dir = hf::port_temp_dir("bad");
  for (const BadPort& c : cases) {
    const fs::path file = dir / (std::string(c.name) + ".toml");
    write_text(file, c.text);
    try {
      (void)app::load_port_file(file.string());
      ADD_FAILURE() << c.name << ": loaded";
    } catch (const latctl::config::ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(file.string()), std::string::npos) << c.name << ": " << what;
      for (const std::string& s : c.expect) EXPECT_NE(what.find(s), std::string::npos) << c.name << ": " << what;
    }
  }
}

TEST(PortFile, PortCheckPrintsTheResolvedMappingOrTheError) {
  const auto ok = latctl::test::run_command(latctl::test::program("latctl") + " port check " +
                                            (config_dir() / "ports/latctl.toml").string() + " 2>&1");
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  // latctl.dbc: VEHICLE_DYNAMICS 0x100, 8 bytes, 10 ms, CRC-8 in byte 0, 4-bit counter; the lane frames 50 ms.
  for (const char* line :
       {"port latctl (transmits latctl's STEERING_COMMAND)", "VEHICLE_DYNAMICS,can,0x100,8,10,latctl_crc8,0,4,[rx],-",
        "LKA_LEFT_LANE_A,can,0x766,8,50,none,-,0,[rx],mobileye",
        "speed_mps = 1 * (1 * VEHICLE_DYNAMICS.VEHICLE_SPEED) + 0",
        "eps_state = EPS_STATUS.EPS_STATE ready [1] active [3] fault [2]", "engage = LKA_REQUEST.LKA_SWITCH on [1]"}) {
    EXPECT_NE(ok.output.find(line), std::string::npos) << line << "\n" << ok.output;
  }
  const fs::path dir = hf::port_temp_dir("check");
  write_text(dir / "bad.toml", base_port("bus = \"body\"\n"));
  const auto bad = latctl::test::run_command(latctl::test::program("latctl") + " port check " +
                                             (dir / "bad.toml").string() + " 2>&1");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find((dir / "bad.toml").string() + ": rx.VEHICLE_DYNAMICS.bus"), std::string::npos)
      << bad.output;
}

}  // namespace
