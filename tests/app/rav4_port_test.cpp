// The Toyota RAV4 port on the real comma2k19 recording: every mapped frame accepted, the inputs equal to the
// recording's truth and to a decode written here by hand, STANDBY without lanes, ACTIVE with a camera bus merged, and
// latctl-fw driving both buses of the port.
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

struct LogFrame {
  std::int64_t t_ns = 0;
  std::string iface;
  std::uint32_t id = 0;
  std::vector<std::uint8_t> data;
};

std::vector<LogFrame> read_candump_by_hand(const fs::path& p) {
  std::vector<LogFrame> out;
  std::ifstream in(p);
  std::string line;
  while (std::getline(in, line)) {
    // "(1533226487.584930) can0 024#0201FA0000000046"
    const auto close = line.find(')');
    const auto sp = line.find(' ', close + 2);
    const auto hash = line.find('#');
    LogFrame f;
    const std::string ts = line.substr(1, close - 1);
    const auto dot = ts.find('.');
    f.t_ns = std::stoll(ts.substr(0, dot)) * 1'000'000'000LL + std::stoll(ts.substr(dot + 1)) * 1000LL;
    f.iface = line.substr(close + 2, sp - close - 2);
    f.id = static_cast<std::uint32_t>(std::stoul(line.substr(sp + 1, hash - sp - 1), nullptr, 16));
    for (std::size_t i = hash + 1; i + 1 < line.size(); i += 2) {
      f.data.push_back(static_cast<std::uint8_t>(std::stoul(line.substr(i, 2), nullptr, 16)));
    }
    out.push_back(std::move(f));
  }
  return out;
}

struct Truth {
  double t = 0.0;
  double speed_mps = 0.0;
  double swa_deg = 0.0;
};

std::vector<Truth> read_truth(const fs::path& p) {
  std::vector<Truth> out;
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);  // t,speed_mps,steering_angle_deg,wheel_speed_fl_mps,...
  EXPECT_EQ(line.rfind("t,speed_mps,steering_angle_deg,", 0), 0U) << line;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string a, b, c;
    std::getline(ss, a, ',');
    std::getline(ss, b, ',');
    std::getline(ss, c, ',');
    out.push_back({std::stod(a), std::stod(b), std::stod(c)});
  }
  return out;
}

// The index of the last frame stamped at or before t_ns, -1 when none.
long last_at_or_before(const std::vector<std::int64_t>& times, std::int64_t t_ns) {
  return static_cast<long>(std::upper_bound(times.begin(), times.end(), t_ns) - times.begin()) - 1;
}

struct Rav4Run {
  app::ReplaySummary summary;
  std::string json;
  std::vector<std::pair<std::int64_t, latctl::core::Inputs>> inputs;
  std::vector<latctl::core::Mode> modes;
  std::uint64_t tx_sent = 0;
};

// Big-endian (Motorola) 16-bit signed value at bytes b, b+1: how STEER_TORQUE_CMD (15|16@0-) and STEER_TORQUE_EPS
// (47|16@0-) sit in their frames.
int be16(const std::vector<std::uint8_t>& d, std::size_t b) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>((d[b] << 8) | d[b + 1]));
}

// STEERING_LKA frames judged by hand against Toyota's checksum and openpilot's / panda's torque limits (1500 max,
// +15 / -25 per frame, within 350 of STEER_TORQUE_EPS x 0.73 unless coming down at the down rate), with the mode of
// the cycle each was sent in.
void check_steering_lka(const std::vector<LogFrame>& out, const std::vector<LogFrame>& recording, const Rav4Run& r) {
  std::vector<std::int64_t> eps_t;
  std::vector<double> eps_torque;
  for (const LogFrame& f : recording) {
    if (f.iface == "can0" && f.id == 0x260) {
      eps_t.push_back(f.t_ns);
      eps_torque.push_back(be16(f.data, 5) * 0.73);
    }
  }
  ASSERT_EQ(out.size(), r.modes.size());
  int last = 0;
  std::size_t requesting = 0;
  std::size_t at_limit = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const LogFrame& f = out[i];
    ASSERT_EQ(f.id, 0x2E4U);
    ASSERT_EQ(f.data.size(), 5U);
    unsigned sum = 0x02 + 0xE4 + 5;
    for (std::size_t b = 0; b < 4; ++b) sum += f.data[b];
    EXPECT_EQ(f.data[4], sum & 0xFFU) << "checksum, frame " << i;
    EXPECT_EQ((f.data[0] >> 1) & 0x3FU, i % 64) << "counter, frame " << i;
    EXPECT_EQ(f.data[0] >> 7, 1U) << "SET_ME_1";
    const bool request = (f.data[0] & 1U) != 0;
    const int t = be16(f.data, 1);
    const latctl::core::Mode mode = r.modes[i];
    if (!request) {
      EXPECT_EQ(t, 0) << "torque without the request, frame " << i;
    } else {
      ++requesting;
      EXPECT_TRUE(mode == latctl::core::Mode::kActive || mode == latctl::core::Mode::kRampOut) << i;
      EXPECT_LE(std::abs(t), 1500);
      if (last >= 0) {
        EXPECT_LE(t, last + 15) << i;
        EXPECT_GE(t, std::max(last - 25, -15)) << i;
      } else {
        EXPECT_GE(t, last - 15) << i;
        EXPECT_LE(t, std::min(last + 25, 15)) << i;
      }
      const long k = last_at_or_before(eps_t, f.t_ns);
      ASSERT_GE(k, 0);
      const double m = eps_torque[static_cast<std::size_t>(k)];
      const bool inside = t <= std::max(m + 350, 350.0) && t >= std::min(m - 350, -350.0);
      const bool coming_down = (t > 0 && t <= last - 25) || (t < 0 && t >= last + 25);
      EXPECT_TRUE(inside || coming_down) << "frame " << i << ": " << t << " against a measured " << m;
      if (std::abs(t) >= 340) ++at_limit;
    }
    last = t;
  }
  // Engaged for most of the drive; open loop (the recorded wheel does not answer), so the torque reaches the limits.
  EXPECT_GT(requesting, 1000U);
  EXPECT_GT(at_limit, 0U);
}

class Rav4Port : public ::testing::Test {
 protected:
  void SetUp() override {
    data_ = latctl::test::can_data_dir();
    if (!data_) GTEST_SKIP() << latctl::test::can_data_missing_message();
    // opendbc's matrix is in the shared data, not in the repository: found through LATCTL_DBC_PATH.
    ASSERT_EQ(::setenv("LATCTL_DBC_PATH", (*data_ / "opendbc").c_str(), 1), 0);
    trace_ = *data_ / "comma2k19_rav4/toyota_rav4_comma2k19.log";
  }

  Rav4Run run(const fs::path& trace, const fs::path& out = {}) const {
    app::FwConfig cfg = app::load_fw_config((config_dir() / "toyota_rav4_tssp.toml").string());
    // The build's own table of the vehicle (the shipped configuration names it relative to a release build).
    cfg.gain_table_path = (latctl::test::bin_dir() / "../share/latctl/toyota_rav4_2018.gains.bin").string();
    app::ConfiguredCycle cc = app::build_cycle(cfg);
    Rav4Run r;
    app::ReplayOptions o;
    o.in = trace.string();
    o.out = out.string();
    o.bus_interfaces = cfg.interfaces;
    o.on_cycle = [&r](std::int64_t tick, const app::FwCycle& fw) {
      r.inputs.emplace_back(tick, fw.inputs());
      r.modes.push_back(fw.outputs().mode);
    };
    r.summary = app::run_replay(*cc.cycle, o);
    r.json = app::replay_summary_json(r.summary, *cc.cycle);
    r.tx_sent = cc.cycle->tx_send_stats().sent;
    return r;
  }

  std::optional<fs::path> data_;
  fs::path trace_;
};

TEST_F(Rav4Port, TheTss2PortChecksAgainstTheNodsuMatrix) {
  const app::LoadedPort p = app::load_port_file((config_dir() / "ports/toyota_tss2.toml").string());
  EXPECT_EQ(p.port.port_name(), "toyota_tss2");
  EXPECT_EQ(fs::path(p.dbc_path).filename(), "toyota_nodsu_pt_generated.dbc");
  // SOURCES.md / opendbc: EPS_STATUS 0x262 is 8 bytes on this matrix (5 on TNGA-K), Toyota's sum in byte 7;
  // LTA_STATE 15|5@0+.
  const app::PortMessage* eps = hf::find_message(p.port, 0x262);
  ASSERT_NE(eps, nullptr);
  EXPECT_EQ(eps->desc.length, 8U);
  EXPECT_EQ(eps->desc.e2e.profile, latctl::dbc::E2EProfile::kToyotaSum);
  EXPECT_EQ(eps->desc.e2e.checksum_byte, 7U);
  const app::PortScalar& state = p.port.input(app::PortInput::kEpsState);
  ASSERT_EQ(state.count, 1U);
  EXPECT_EQ(state.terms[0].signal.layout.start_bit, 15U);
  EXPECT_EQ(state.terms[0].signal.layout.length, 5U);
  EXPECT_EQ(p.port.bus_count, 2U);
  EXPECT_TRUE(p.port.has_lanes);
  // STEERING_LTA 0x191 (opendbc): 8 bytes, Toyota's sum in byte 7, a 6-bit counter, STEER_ANGLE_CMD 0.0573 deg.
  EXPECT_EQ(p.port.tx, app::PortTxKind::kAngle);
  const app::PortTx& tx = p.port.tx_message;
  EXPECT_EQ(tx.message.desc.id, 0x191U);
  EXPECT_EQ(tx.message.desc.length, 8U);
  EXPECT_EQ(tx.message.desc.e2e.checksum_byte, 7U);
  EXPECT_EQ(tx.message.desc.e2e.counter.length, 6U);
  EXPECT_EQ(tx.period_ms, 20U);
  EXPECT_EQ(tx.request_count, 2U);
  EXPECT_DOUBLE_EQ(tx.message.signals[tx.command].factor, 0.0573);
  EXPECT_DOUBLE_EQ(tx.max_angle_deg, 94.9461);
  ASSERT_EQ(p.port.own_ids().size(), 1U);
  EXPECT_EQ(p.port.own_ids()[0], 0x191U);
  // km/h -> m/s and the mean of four: each wheel weighs 1/4, the scale is 1/3.6.
  const app::PortScalar& v = p.port.input(app::PortInput::kSpeed);
  ASSERT_EQ(v.count, 4U);
  EXPECT_DOUBLE_EQ(v.scale, 1.0 / 3.6);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(v.terms[i].weight, 0.25);
}

TEST_F(Rav4Port, EveryMappedFrameIsAcceptedAndTheInputsAreTheRecordingsTruth) {
  const std::vector<LogFrame> log = read_candump_by_hand(trace_);
  ASSERT_EQ(log.size(), 49404U);  // SOURCES.md
  const Rav4Run r = run(trace_);

  // Per message on can0: accepted = every frame of its id in the log, none rejected.
  const std::map<std::string, std::uint32_t> mapped = {{"KINEMATICS", 0x024},   {"STEER_ANGLE_SENSOR", 0x025},
                                                       {"WHEEL_SPEEDS", 0x0AA}, {"STEER_TORQUE_SENSOR", 0x260},
                                                       {"EPS_STATUS", 0x262},   {"PCM_CRUISE", 0x1D2}};
  std::uint64_t mapped_frames = 0;
  for (const auto& [name, id] : mapped) {
    std::uint64_t n = 0;
    for (const LogFrame& f : log) n += f.iface == "can0" && f.id == id ? 1 : 0;
    EXPECT_GT(n, 700U) << name;
    mapped_frames += n;
    char key[160];
    std::snprintf(key, sizeof key,
                  "\"pt:0x%03X\": {\"name\": \"%s\", \"bus\": \"pt\", \"accepted\": %llu, \"rejected\": 0", id,
                  name.c_str(), static_cast<unsigned long long>(n));
    EXPECT_NE(r.json.find(key), std::string::npos) << key << "\n" << r.json;
  }
  // SOURCES.md: 2,487 + 2,487 + 2,487 + 1,500 + 750 + 945 frames.
  EXPECT_EQ(mapped_frames, 10656U);
  EXPECT_EQ(r.summary.frames_accepted, mapped_frames);
  EXPECT_EQ(r.summary.frames_rejected, 0U);
  EXPECT_EQ(r.summary.frames_other_interface, 22500U);  // can1, the radar bus: not one of the port's buses

  // The inputs per cycle against the truth CSV (SOURCES.md: the angle from the latest 0x025 frame, the speed the
  // mean of the latest 0x0AA frame's wheels, both at or before t + 10 us) and against a decode written here.
  std::vector<std::int64_t> t25, taa, t24;
  std::vector<const LogFrame*> kin;
  for (const LogFrame& f : log) {
    if (f.iface != "can0") continue;
    if (f.id == 0x025) t25.push_back(f.t_ns);
    if (f.id == 0x0AA) taa.push_back(f.t_ns);
    if (f.id == 0x024) {
      t24.push_back(f.t_ns);
      kin.push_back(&f);
    }
  }
  const std::vector<Truth> truth = read_truth(*data_ / "comma2k19_rav4/toyota_rav4_comma2k19_truth.csv");
  ASSERT_EQ(truth.size(), 2487U);
  std::map<long, double> swa_by_frame, speed_by_frame;
  for (const Truth& t : truth) {
    const auto t_ns = static_cast<std::int64_t>(std::llround(t.t * 1e6)) * 1000 + 10'000;
    swa_by_frame[last_at_or_before(t25, t_ns)] = t.swa_deg;
    speed_by_frame[last_at_or_before(taa, t_ns)] = t.speed_mps;
  }
  std::size_t checked_swa = 0, checked_speed = 0, checked_yaw = 0;
  constexpr double kPi = 3.14159265358979323846;
  for (const auto& [tick, in] : r.inputs) {
    if (in.eps_health == latctl::core::Health::kFresh) {
      const auto it = swa_by_frame.find(last_at_or_before(t25, tick));
      if (it != swa_by_frame.end()) {
        EXPECT_EQ(in.swa_meas_deg, it->second) << "tick " << tick;  // exactly
        ++checked_swa;
      }
    }
    if (in.speed_health == latctl::core::Health::kFresh) {
      const auto it = speed_by_frame.find(last_at_or_before(taa, tick));
      if (it != speed_by_frame.end()) {
        EXPECT_NEAR(in.speed_mps, it->second, 1e-9) << "tick " << tick;
        ++checked_speed;
      }
    }
    if (in.yaw_rate_health == latctl::core::Health::kFresh) {
      // KINEMATICS.YAW_RATE 1|10@0+ (0.244, -125) deg/s: Motorola, MSB at bit 1 of byte 0, so bits 1..0 of byte 0
      // then byte 1.
      const long k = last_at_or_before(t24, tick);
      ASSERT_GE(k, 0);
      const std::vector<std::uint8_t>& d = kin[static_cast<std::size_t>(k)]->data;
      const unsigned raw = ((d[0] & 0x03U) << 8U) | d[1];
      const double yaw_deg_s = raw * 0.244 - 125.0;
      EXPECT_NEAR(in.yaw_rate_rad_s, yaw_deg_s * kPi / 180.0, 1e-12) << "tick " << tick;
      ++checked_yaw;
    }
  }
  // 3001 cycles; all but the first (before any frame) and the odd cycle that falls between truth rows.
  EXPECT_GT(checked_swa, 2990U);
  EXPECT_GT(checked_speed, 2990U);
  EXPECT_GT(checked_yaw, 2990U);

  // No lane source on the car's bus: OFF until the cruise control engages at 9.02 s, then STANDBY; never ACTIVE;
  // STEERING_LKA goes out every cycle, released.
  std::size_t standby = 0;
  for (const latctl::core::Mode m : r.modes) {
    EXPECT_TRUE(m == latctl::core::Mode::kOff || m == latctl::core::Mode::kStandby) << latctl::core::to_string(m);
    standby += m == latctl::core::Mode::kStandby ? 1 : 0;
  }
  EXPECT_GT(standby, 2000U);  // 9.02 s .. 30 s
  EXPECT_EQ(r.summary.frames_out, r.modes.size());
  EXPECT_EQ(r.tx_sent, r.modes.size());
}

TEST_F(Rav4Port, TheCommandLineRunsTheShippedConfiguration) {
  const fs::path dir = hf::port_temp_dir("rav4cli");
  const std::string cmd = "LATCTL_DBC_PATH=" + (*data_ / "opendbc").string() + " " + latctl::test::program("latctl") +
                          " replay --config " + (config_dir() / "toyota_rav4_tssp.toml").string() + " --gain-table " +
                          (latctl::test::bin_dir() / "../share/latctl/toyota_rav4_2018.gains.bin").string() + " --in " +
                          trace_.string() + " --out " + (dir / "out.log").string() + " --summary " +
                          (dir / "s.json").string() + " --inputs-csv " + (dir / "in.csv").string();
  const auto r = latctl::test::run_command(cmd);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string json = read_text(dir / "s.json");
  for (const char* key :
       {"\"port\": \"toyota_rav4_tssp\"", "\"transmits\": true", "\"frames_rejected\": 0", "\"frames_accepted\": 10656",
        "\"frames_out\": 3001", "\"ACTIVE\": 0", "\"final_mode\": \"STANDBY\"", "\"message\": \"STEERING_LKA\"",
        "\"requesting\": 0", "\"interventions\": 0"}) {
    EXPECT_NE(json.find(key), std::string::npos) << key << "\n" << json;
  }
  // No lane source on the powertrain bus: STANDBY, one STEERING_LKA per cycle, none with the request bit or torque.
  const std::vector<LogFrame> out = read_candump_by_hand(dir / "out.log");
  ASSERT_EQ(out.size(), 3001U);
  for (const LogFrame& f : out) {
    ASSERT_EQ(f.id, 0x2E4U);
    ASSERT_EQ(f.data.size(), 5U);
    EXPECT_EQ(f.data[0] & 0x01U, 0U);      // STEER_REQUEST
    EXPECT_EQ(f.data[1] | f.data[2], 0U);  // STEER_TORQUE_CMD
  }
  // One header and one row per cycle (3001, see the Replay tests), the columns the inputs CSV documents.
  std::ifstream csv(dir / "in.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(
      line.rfind("t_s,speed_mps,yaw_rate_rad_s,swa_rad,swa_rate_rad_s,driver_torque_nm,eps_state,engage_request,", 0),
      0U);
  std::size_t rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 3001U);
}

// A firmware configuration for the RAV4 port with absolute paths, so that it may live in a test folder.
fs::path write_rav4_config(const fs::path& dir, const std::string& interfaces) {
  const fs::path cfg = dir / "rav4.toml";
  write_text(cfg,
             "[firmware]\nvehicle = \"" + (config_dir() / "vehicles/toyota_rav4_2018.toml").string() +
                 "\"\ngain_table = \"" +
                 (latctl::test::bin_dir() / "../share/latctl/toyota_rav4_2018.gains.bin").lexically_normal().string() +
                 "\"\nport = \"" + (config_dir() / "ports/toyota_rav4_tssp.toml").string() + "\"\n" + interfaces);
  return cfg;
}

TEST_F(Rav4Port, EveryBusOfThePortNeedsItsInterface) {
  const fs::path dir = hf::port_temp_dir("rav4ifs");
  // One of the two buses named: refused at load, naming the bus left without an interface.
  const fs::path one = write_rav4_config(dir, "interfaces = { pt = \"can0\" }\n");
  try {
    (void)app::load_fw_config(one.string());
    ADD_FAILURE() << "loaded";
  } catch (const latctl::config::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(one.string() + ": firmware.interfaces"), std::string::npos) << what;
    EXPECT_NE(what.find("no interface for the port's bus 'camera'"), std::string::npos) << what;
  }
  // None named: the configuration loads (latctl-fw refuses a two-bus port anyway), a replay refuses it.
  const fs::path none = write_rav4_config(dir, "");
  const app::FwConfig cfg = app::load_fw_config(none.string());
  const app::Port& port = *cfg.port;
  EXPECT_THROW((void)app::replay_bus_interfaces(cfg, port, ""), latctl::config::ConfigError);
  // Both named, and an interface filter besides: one or the other.
  const app::FwConfig both = app::load_fw_config(write_rav4_config(dir,
                                                                   "interfaces = { pt = \"can0\", camera = "
                                                                   "\"can2\" }\n")
                                                     .string());
  EXPECT_EQ(app::replay_bus_interfaces(both, *both.port, ""), (std::vector<std::string>{"can0", "can2"}));
  try {
    (void)app::replay_bus_interfaces(both, *both.port, "can0");
    ADD_FAILURE() << "a filter beside the interfaces was taken";
  } catch (const latctl::config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("interface filter ('can0')"), std::string::npos) << e.what();
  }
}

TEST_F(Rav4Port, AManifestReplayFeedsEachInterfaceToItsBus) {
  // The corpus replay takes the interfaces from the configuration exactly as the single replay does: the same
  // 10,656 accepted frames, can1 skipped as not one of the port's buses; a manifest interface beside them fails
  // that trace with the reason.
  const fs::path dir = hf::port_temp_dir("rav4fleet");
  const fs::path cfg = write_rav4_config(dir, "interfaces = { pt = \"can0\", camera = \"can2\" }\n");
  write_text(dir / "m.csv", "id,trace,config,interface\nbuses," + trace_.string() + "," + cfg.string() +
                                ",\nfiltered," + trace_.string() + "," + cfg.string() + ",can0\n");
  fs::remove_all(dir / "out");
  const auto r = latctl::test::run_command("LATCTL_DBC_PATH=" + (*data_ / "opendbc").string() + " " +
                                           latctl::test::program("latctl") + " replay --manifest " +
                                           (dir / "m.csv").string() + " --out-dir " + (dir / "out").string() + " 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.output;  // one of the two traces failed
  const std::string ok = read_text(dir / "out/buses.summary.json");
  for (const char* key : {"\"status\": \"ok\"", "\"frames_accepted\": 10656", "\"frames_rejected\": 0",
                          "\"frames_other_interface\": 22500"}) {
    EXPECT_NE(ok.find(key), std::string::npos) << key << "\n" << ok;
  }
  const std::string failed = read_text(dir / "out/filtered.summary.json");
  EXPECT_NE(failed.find("\"status\": \"failed\""), std::string::npos) << failed;
  EXPECT_NE(failed.find("interface filter ('can0')"), std::string::npos) << failed;
}

// The recording's frames stamped in [from_ns, to_ns) plus a camera bus (can2) with Mobileye-layout lane frames at
// 20 Hz from from_ns: a straight lane, the car 0.2 m right of its centre (lines at +1.9 / -1.5 m, ISO; the
// camera's convention is y right), all in time order.
void write_with_camera_bus(const std::vector<LogFrame>& log, const fs::path& path, std::int64_t from_ns,
                           std::int64_t to_ns) {
  std::vector<std::pair<std::int64_t, std::string>> lines;
  for (const LogFrame& f : log) {
    if (f.t_ns < from_ns || f.t_ns >= to_ns) continue;
    std::string l;
    char head[64];
    std::snprintf(head, sizeof head, "(%lld.%06lld) %s %03X#", static_cast<long long>(f.t_ns / 1'000'000'000),
                  static_cast<long long>((f.t_ns % 1'000'000'000) / 1000), f.iface.c_str(), f.id);
    l = head;
    for (const std::uint8_t b : f.data) {
      char hx[3];
      std::snprintf(hx, sizeof hx, "%02X", b);
      l += hx;
    }
    lines.emplace_back(f.t_ns, l + "\n");
  }
  for (std::int64_t t = from_ns; t < to_ns; t += 50'000'000) {
    std::string l = hf::candump_line(t, "can2", hf::lane_a(0x766, 3, -1.9, 0.0, 0.0));
    l += hf::candump_line(t, "can2", hf::lane_b(0x767, 0.0, 60.0, true));
    l += hf::candump_line(t, "can2", hf::lane_a(0x768, 3, 1.5, 0.0, 0.0));
    l += hf::candump_line(t, "can2", hf::lane_b(0x769, 0.0, 60.0, true));
    lines.emplace_back(t, l);
  }
  std::stable_sort(lines.begin(), lines.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::ofstream out(path, std::ios::binary);
  for (const auto& [t, l] : lines) out << l;
}

TEST_F(Rav4Port, WithACameraBusMergedTheControllerEngages) {
  // The recording plus a camera bus (write_with_camera_bus).
  const std::vector<LogFrame> log = read_candump_by_hand(trace_);
  const fs::path dir = hf::port_temp_dir("rav4cam");
  write_with_camera_bus(log, dir / "merged.log", log.front().t_ns + 1'000'000, log.back().t_ns);
  const Rav4Run r = run(dir / "merged.log", dir / "out.log");
  EXPECT_EQ(r.summary.frames_rejected, 0U);
  std::size_t active = 0;
  for (const latctl::core::Mode m : r.modes) active += m == latctl::core::Mode::kActive ? 1 : 0;
  EXPECT_GT(active, 1000U) << r.json;  // engaged for most of the 21 s after the cruise control came on
  for (const auto& [tick, in] : r.inputs) {
    if (in.left_lane.health == latctl::core::Health::kFresh) {
      EXPECT_NEAR(in.left_lane.c0_m, 1.9, 0.004);  // ISO 8855: left positive (0.0039 m resolution)
      EXPECT_NEAR(in.right_lane.c0_m, -1.5, 0.004);
    }
  }
  ASSERT_EQ(r.summary.frames_out, r.modes.size());  // STEERING_LKA at 100 Hz, one per cycle
  check_steering_lka(read_candump_by_hand(dir / "out.log"), log, r);
}

// latctl-fw itself on the port's two buses: 3 s of the recording after the cruise control came on, with the camera
// bus, played back in real time as two candump buses (the powertrain's can0 and the camera's can2). It engages and
// sends STEERING_LKA on the powertrain bus, each frame Toyota's sum, counter and torque rules by hand.
TEST_F(Rav4Port, LatctlFwDrivesBothBusesOfThePort) {
  const std::vector<LogFrame> log = read_candump_by_hand(trace_);
  const fs::path dir = hf::port_temp_dir("rav4fw");
  const std::int64_t from = log.front().t_ns + 10'000'000'000;
  // Both playbacks start at their own first frame: let the camera's coincide with the powertrain's.
  std::int64_t first_pt = 0;
  for (const LogFrame& f : log) {
    if (f.iface == "can0" && f.t_ns >= from) {
      first_pt = f.t_ns;
      break;
    }
  }
  write_with_camera_bus(log, dir / "seg.log", first_pt, first_pt + 3'000'000'000);
  const fs::path cfg = write_rav4_config(dir, "");
  const std::string seg = (dir / "seg.log").string();
  const std::string fw = "LATCTL_DBC_PATH=" + (*data_ / "opendbc").string() + " " + latctl::test::program("latctl-fw") +
                         " --config " + cfg.string() + " --no-mlock --duration 2.5";
  // A two-bus port needs a spec per bus, by name.
  auto r = latctl::test::run_command(fw + " --bus null");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("NAME=SPEC"), std::string::npos) << r.output;
  r = latctl::test::run_command(fw + " --bus pt=null --bus radar=null");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("'radar' is not a bus"), std::string::npos) << r.output;
  r = latctl::test::run_command(fw + " --bus pt=null");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no bus spec for the port's bus 'camera'"), std::string::npos) << r.output;

  // The same in the configuration: [firmware] buses, one spec per bus of the port, not beside bus.
  const fs::path one = write_rav4_config(hf::port_temp_dir("rav4fw_one"), "buses = { pt = \"null\" }\n");
  r = latctl::test::run_command(latctl::test::program("latctl-fw") + " --config " + one.string() + " --duration 0.1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no spec for the port's bus 'camera'"), std::string::npos) << r.output;
  const fs::path both = write_rav4_config(hf::port_temp_dir("rav4fw_both"),
                                          "bus = \"null\"\nbuses = { pt = \"null\", camera = \"null\" }\n");
  r = latctl::test::run_command(latctl::test::program("latctl-fw") + " --config " + both.string() + " --duration 0.1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("not both"), std::string::npos) << r.output;

  r = latctl::test::run_command(fw + " --bus 'pt=candump:" + seg + ",interface=can0' --bus 'camera=candump:" + seg +
                                ",interface=can2' --tx-log " + (dir / "tx.log").string() + " --stats-json " +
                                (dir / "stats.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string json = read_text(dir / "stats.json");
  for (const char* key : {"\"rejected\": 0", "\"final_mode\": \"ACTIVE\"", "\"interventions\": 0"})
    EXPECT_NE(json.find(key), std::string::npos) << key << "\n" << json;
  const std::vector<LogFrame> tx = read_candump_by_hand(dir / "tx.log");
  ASSERT_GT(tx.size(), 200U);  // 100 Hz for 2.5 s, and the release
  int last = 0;
  std::size_t requesting = 0;
  for (std::size_t i = 0; i < tx.size(); ++i) {
    const LogFrame& f = tx[i];
    ASSERT_EQ(f.id, 0x2E4U);
    ASSERT_EQ(f.data.size(), 5U);
    unsigned sum = 0x02 + 0xE4 + 5;
    for (std::size_t b = 0; b < 4; ++b) sum += f.data[b];
    EXPECT_EQ(f.data[4], sum & 0xFFU) << i;
    EXPECT_EQ((f.data[0] >> 1) & 0x3FU, i % 64) << i;
    const int t = be16(f.data, 1);
    if ((f.data[0] & 1U) == 0) {
      EXPECT_EQ(t, 0) << i;
    } else {
      ++requesting;
      EXPECT_LE(std::abs(t), 1500);
      EXPECT_LE(std::abs(t) - std::abs(last), 15) << i;  // growth at most 15 per frame
      EXPECT_LE(std::abs(t - last), 25) << i;
    }
    last = t;
  }
  EXPECT_GT(requesting, 150U);
  EXPECT_EQ(tx.back().data[0] & 1U, 0U);  // the release
}

}  // namespace
