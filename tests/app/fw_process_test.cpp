// latctl-fw as a process: start-up problems exit 2 naming the problem; a short run on the null bus exits 0 with
// the statistics; SIGTERM while steering (a hand-made trace played in real time through the candump bus) ends
// with one command whose request bit is off, seen in the --tx-log and decoded by hand.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "hand_trace.hpp"
#include "support/scratch.hpp"
#include "support/test_paths.hpp"

extern char** environ;

namespace fs = std::filesystem;
namespace hf = latctl::apptest;
using latctl::test::run_command;

namespace {

fs::path dir() {
  static const fs::path d = latctl::test::process_scratch_dir("latctl_app_fw");
  return d;
}

std::string fw_bin() { return latctl::test::program("latctl-fw"); }
std::string vehicle(const char* name) { return latctl::test::vehicle_config(name).string(); }

// A firmware file in the temp folder; `body` follows a [firmware] header naming the vehicle.
fs::path config(const std::string& name, const std::string& firmware_keys, const std::string& rest = "") {
  const fs::path p = dir() / (name + ".toml");
  std::ofstream(p) << "[firmware]\n" << firmware_keys << "\n" << rest;
  return p;
}

latctl::test::CommandResult fw(const fs::path& cfg, const std::string& args) {
  return run_command(fw_bin() + " --config " + cfg.string() + " " + args);
}

void expect_startup_error(const latctl::test::CommandResult& r, const std::vector<std::string>& mentions) {
  EXPECT_EQ(r.exit_code, 2) << r.output;
  for (const auto& m : mentions) EXPECT_NE(r.output.find(m), std::string::npos) << "'" << m << "' in: " << r.output;
}

struct Line {
  std::uint32_t id = 0;
  latctl::hal::CanFrame frame;
};
// candump -l lines "(s.us) iface ID#HEX", parsed by hand.
std::vector<Line> tx_lines(const fs::path& p) {
  std::vector<Line> out;
  std::istringstream in(latctl::test::read_text(p));
  std::string ts, iface, frame;
  while (in >> ts >> iface >> frame) {
    const auto hash = frame.find('#');
    Line l;
    l.id = static_cast<std::uint32_t>(std::stoul(frame.substr(0, hash), nullptr, 16));
    l.frame.id = l.id;
    const std::string hex = frame.substr(hash + 1);
    l.frame.len = static_cast<std::uint8_t>(hex.size() / 2);
    for (std::size_t i = 0; i < l.frame.len; ++i) {
      l.frame.data[i] = static_cast<std::uint8_t>(std::stoul(hex.substr(2 * i, 2), nullptr, 16));
    }
    out.push_back(l);
  }
  return out;
}

TEST(FwStartup, ProblemsExitTwoNamingThem) {
  const std::string v = "vehicle = \"" + vehicle("lincoln_mkz") + "\"";
  expect_startup_error(run_command(fw_bin() + " --bus null"), {"--config"});
  expect_startup_error(fw(dir() / "absent.toml", "--bus null"), {"absent.toml"});
  expect_startup_error(fw(config("unknown_key", v + "\nspeed = 3"), "--bus null"), {"unknown_key.toml", "speed"});
  expect_startup_error(fw(config("no_vehicle", "vehicle = \"nowhere.toml\""), "--bus null"), {"nowhere.toml"});
  expect_startup_error(fw(config("no_bus", v), ""), {"no bus"});
  expect_startup_error(fw(config("bad_bus", v), "--bus foo:bar"), {"foo:bar", "unknown kind"});
  // This host's kernel has no CAN: the SocketCAN bus cannot open, and start-up says so.
  expect_startup_error(fw(config("no_can", v), "--bus socketcan:vcan0"), {"socketcan:vcan0", "cannot be opened"});
  expect_startup_error(fw(config("bad_rx", v, "[rx]\nlane_timeout_periods = 0\n"), "--bus null"),
                       {"bad_rx.toml", "rx.lane_timeout_periods", "0"});
  expect_startup_error(fw(config("bad_rt", v, "[rt]\npriority = 120\n"), "--bus null"), {"rt.priority", "120"});
  expect_startup_error(fw(config("bad_ctrl", v, "[controller]\npreview_time_s = -1.0\n"), "--bus null"),
                       {"bad_ctrl.toml", "preview_time_s"});
  expect_startup_error(fw(config("ok", v), "--bus null --rt-priority 150"), {"--rt-priority 150"});
  expect_startup_error(fw(config("ok", v), "--bus null --duration -1"), {"--duration"});
  // --duration, when given, is a positive number of seconds (omitting it is how the firmware runs until a signal).
  expect_startup_error(fw(config("ok", v), "--bus null --duration 0"), {"--duration 0", "omit it"});
  expect_startup_error(fw(config("ok", v), "--bus null --duration nan"), {"--duration nan"});
  // The timer slack is at most the loop period (10 ms); an integer beyond int64 is refused as typed, not saturated.
  expect_startup_error(fw(config("ok", v), "--bus null --duration 0.05 --timer-slack-ns 99999999999999999999"),
                       {"--timer-slack-ns '99999999999999999999'"});
  expect_startup_error(fw(config("ok", v), "--bus null --duration 0.05 --timer-slack-ns 10000001"),
                       {"timer slack 10000001 ns", "0..10000000"});
  expect_startup_error(fw(config("ok", v), "--bus null --duration 0.05 --timer-slack-ns -1"), {"timer slack -1 ns"});
  expect_startup_error(fw(config("ok", v), "--bus null --duration 0.05 --timer-slack-ns 12abc"), {"'12abc'"});
  expect_startup_error(fw(config("big_slack", v, "[rt]\ntimer_slack_ns = 20000000\n"), "--bus null --duration 0.05"),
                       {"timer slack 20000000 ns", "big_slack.toml"});
  expect_startup_error(fw(config("ok", v), "--bus null --bogus"), {"--bogus"});
  // The built-in table belongs to the Lincoln MKZ; another vehicle needs its own table.
  expect_startup_error(fw(config("other_vehicle", "vehicle = \"" + vehicle("rajamani_sedan") + "\""), "--bus null"),
                       {"lincoln_mkz", "rajamani_sedan", "gain_table"});
}

TEST(FwStartup, ControllerSectionInBothFilesIsAmbiguous) {
  const fs::path veh = latctl::test::vehicle_copy(dir() / "vehicle_with_controller.toml", "lincoln_mkz", {},
                                                  "\n[controller]\npreview_time_s = 0.2\n");
  expect_startup_error(
      fw(config("both", "vehicle = \"" + veh.string() + "\"", "[controller]\npreview_time_s = 0.1\n"), "--bus null"),
      {"[controller]", "vehicle_with_controller.toml"});
}

// A table that is not the vehicle's, or that does not load, stops latctl-fw with exit 2 and a message naming both
// hashes, both files and the gaingen command; there is no fallback to other gains.
TEST(FwStartup, AGainTableThatIsNotTheVehiclesStopsStartUp) {
  const std::string latctl = latctl::test::program("latctl");
  const fs::path rajamani_table = dir() / "rajamani.bin";
  ASSERT_EQ(
      run_command(latctl + " gaingen --vehicle " + vehicle("rajamani_sedan") + " --table " + rajamani_table.string())
          .exit_code,
      0);
  const std::string mkz = fs::path(vehicle("lincoln_mkz")).lexically_normal().string();
  const auto wrong =
      fw(config("wrong_gains", "vehicle = \"" + mkz + "\"\ngain_table = \"" + rajamani_table.string() + "\""),
         "--bus null --duration 0.05 --no-mlock");
  expect_startup_error(wrong, {"rajamani.bin", mkz, "input hash 0x", "does not match",
                               "latctl gaingen --vehicle " + mkz + " --table " + rajamani_table.string()});
  // Named like the built-in table's vehicle, but heavier and with another steering ratio.
  const fs::path heavy = latctl::test::vehicle_copy(dir() / "heavy_mkz.toml", "lincoln_mkz",
                                                    {{"mass_kg", "3500.0"}, {"steering_ratio", "9.0"}});
  expect_startup_error(
      fw(config("heavy", "vehicle = \"" + heavy.string() + "\""), "--bus null --duration 0.05"),
      {"built-in gain table", "lincoln_mkz.toml", heavy.string(), "input hash 0x",
       "latctl gaingen --vehicle " + heavy.string() + " --table " + (dir() / "heavy_mkz.gains.bin").string()});
  // Missing and corrupt files: no fallback, although the built-in table would fit the MKZ.
  const fs::path blob = dir() / "garbage.bin";
  std::ofstream(blob) << "this is not a gain table, and longer than any table header";
  expect_startup_error(fw(config("garbage_gains", "vehicle = \"" + mkz + "\"\ngain_table = \"" + blob.string() + "\""),
                          "--bus null --duration 0.05 --no-mlock"),
                       {"garbage.bin", "bad magic"});
  expect_startup_error(fw(config("absent_gains", "vehicle = \"" + mkz + "\"\ngain_table = \"none.bin\""),
                          "--bus null --duration 0.05 --no-mlock"),
                       {"none.bin", "cannot open"});
  // A matching table runs.
  const fs::path mkz_table = dir() / "mkz.bin";
  ASSERT_EQ(run_command(latctl + " gaingen --vehicle " + mkz + " --table " + mkz_table.string()).exit_code, 0);
  const auto ok = fw(config("right_gains", "vehicle = \"" + mkz + "\"\ngain_table = \"" + mkz_table.string() + "\""),
                     "--bus null --duration 0.05 --no-mlock");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("gain table " + mkz_table.string()), std::string::npos) << ok.output;
}

// CRC-32 (zlib's polynomial, reflected), bit by bit: the gain table's checksum, written here from its definition.
std::uint32_t crc32_by_hand(const std::string& bytes) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (const char ch : bytes) {
    c ^= static_cast<unsigned char>(ch);
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0xEDB88320u : c >> 1;
  }
  return c ^ 0xFFFFFFFFu;
}

// A copy of a table file (docs/gain-table.md: n at byte 12, speeds from 32, rows from 32 + 8n, CRC at 32 + 40n)
// with its speeds or gains changed and the CRC made right again: header, input hash and period are the original's,
// so only the check of the contents can refuse it.
fs::path crafted(const fs::path& table, const std::string& name, double speed_shift,
                 const std::function<void(std::size_t, double*)>& row_edit) {
  std::string b = latctl::test::read_text(table);
  std::uint32_t n = 0;
  std::memcpy(&n, b.data() + 12, 4);
  for (std::size_t i = 0; i < n; ++i) {
    double v = 0.0;
    std::memcpy(&v, b.data() + 32 + 8 * i, 8);
    v += speed_shift;
    std::memcpy(b.data() + 32 + 8 * i, &v, 8);
    double row[4];
    std::memcpy(row, b.data() + 32 + 8 * n + 32 * i, 32);
    if (row_edit) row_edit(i, row);
    std::memcpy(b.data() + 32 + 8 * n + 32 * i, row, 32);
  }
  const std::uint32_t crc = crc32_by_hand(b.substr(0, 32 + 40 * n));
  std::memcpy(b.data() + 32 + 40 * n, &crc, 4);
  const fs::path out = dir() / (name + ".bin");
  std::ofstream(out, std::ios::binary) << b;
  return out;
}

// Every front end that runs the controller on a table: latctl-fw, replay, sim and the HIL plant (which checks the
// table the controller under test runs with). Each must exit 2 with every fragment of `mentions`.
void expect_every_front_end_refuses(const std::string& vehicle_path, const fs::path& table, const std::string& name,
                                    const std::vector<std::string>& mentions) {
  const std::string latctl = latctl::test::program("latctl");
  const fs::path cfg = config(name, "vehicle = \"" + vehicle_path + "\"\ngain_table = \"" + table.string() + "\"");
  SCOPED_TRACE(name);
  expect_startup_error(fw(cfg, "--bus null --duration 0.05 --no-mlock"), mentions);
  const fs::path empty = dir() / "empty.log";
  std::ofstream(empty).flush();
  expect_startup_error(run_command(latctl + " replay --config " + cfg.string() + " --in " + empty.string() + " --out " +
                                   (dir() / (name + ".out.log")).string()),
                       mentions);
  expect_startup_error(run_command(latctl + " sim --vehicle " + vehicle_path + " --scenario offset_left_20mps" +
                                   " --gain-table " + table.string() + " --out " + (dir() / (name + ".sim")).string()),
                       mentions);
  expect_startup_error(
      run_command(latctl + " plant --vehicle " + vehicle_path + " --scenario offset_left_20mps" +
                  " --bus null --gain-table " + table.string() + " --out " + (dir() / (name + ".plant")).string()),
      mentions);
}

TEST(FwStartup, GainsWithARightChecksumAndHashButWrongContentsStopEveryFrontEnd) {
  const std::string latctl = latctl::test::program("latctl");
  const std::string mkz = fs::path(vehicle("lincoln_mkz")).lexically_normal().string();
  const fs::path good = dir() / "mkz_for_crafting.bin";
  ASSERT_EQ(run_command(latctl + " gaingen --vehicle " + mkz + " --table " + good.string()).exit_code, 0);
  // The unchanged copy runs (the crafting itself keeps a table valid).
  const fs::path same = crafted(good, "same", 0.0, nullptr);
  EXPECT_EQ(latctl::test::read_text(same), latctl::test::read_text(good));
  // The shipped grid is 1..40 m/s in steps of 0.1; entry 200 is 21 m/s.
  expect_every_front_end_refuses(mkz,
                                 crafted(good, "zero", 0.0,
                                         [](std::size_t, double* k) {
                                           for (int j = 0; j < 4; ++j) k[j] = 0.0;
                                         }),
                                 "zero", {"zero.bin", "gains refused", "at 1 m/s", "wrong sign", "k_ed = 0"});
  expect_every_front_end_refuses(mkz,
                                 crafted(good, "negated", 0.0,
                                         [](std::size_t, double* k) {
                                           for (int j = 0; j < 4; ++j) k[j] = -k[j];
                                         }),
                                 "negated", {"negated.bin", "at 1 m/s", "wrong sign", "k_ed = -"});
  expect_every_front_end_refuses(mkz,
                                 crafted(good, "x100", 0.0,
                                         [](std::size_t, double* k) {
                                           for (int j = 0; j < 4; ++j) k[j] *= 100.0;
                                         }),
                                 "x100", {"x100.bin", "not stable", "spectral radius"});
  expect_every_front_end_refuses(mkz,
                                 crafted(good, "one_9e5", 0.0,
                                         [](std::size_t i, double* k) {
                                           if (i == 200) k[0] = 9e5;
                                         }),
                                 "one_9e5", {"one_9e5.bin", "at 21 m/s", "above its bound", "k_ed = 900000"});
  expect_every_front_end_refuses(mkz, crafted(good, "shifted", 30.0, nullptr), "shifted",
                                 {"shifted.bin", "grid starts at 31 m/s", "engage_speed_min_mps = 4"});
}

TEST(FwStartup, VehicleFilesTheGeneratorCannotSolveStopEveryFrontEnd) {
  const std::string latctl = latctl::test::program("latctl");
  const std::string base = latctl::test::read_text(vehicle("lincoln_mkz"));
  const struct {
    const char* name;
    std::string from, to, mention;
  } cases[] = {
      {"mass_1e30", "mass_kg = 2080.0", "mass_kg = 1e30", "vehicle.mass_kg = 1e+30: must be in [100, 60000]"},
      {"r_1e300", "r = 10.0 ", "r = 1e300 ", "lqr.r = 1e+300: must be <= 100000000"},
      {"exponent_300", "r_speed_exponent = 6.0", "r_speed_exponent = 300.0", "lqr.r_speed_exponent = 300"},
      {"inertia_1e300", "yaw_inertia_kgm2 = 4208.0", "yaw_inertia_kgm2 = 1e300", "vehicle.yaw_inertia_kgm2"},
      {"ratio_tiny", "steering_ratio = 16.0", "steering_ratio = 1e-9", "vehicle.steering_ratio = 1e-09"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    std::string text = base;
    const auto at = text.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    text.replace(at, c.from.size(), c.to);
    const fs::path v = dir() / (std::string(c.name) + ".toml");
    std::ofstream(v) << text;
    // The generator refuses it, and so does every front end (no fallback to the built-in table).
    const fs::path table = dir() / (std::string(c.name) + ".gains.bin");
    expect_startup_error(run_command(latctl + " gaingen --vehicle " + v.string() + " --table " + table.string()),
                         {v.string(), c.mention});
    EXPECT_FALSE(fs::exists(table));
    const fs::path cfg = config(std::string(c.name) + ".fw", "vehicle = \"" + v.string() + "\"");
    expect_startup_error(fw(cfg, "--bus null --duration 0.05 --no-mlock"), {v.string(), c.mention});
    const fs::path empty = dir() / "empty.log";
    std::ofstream(empty).flush();
    expect_startup_error(run_command(latctl + " replay --config " + cfg.string() + " --in " + empty.string() +
                                     " --out " + (dir() / (std::string(c.name) + ".out.log")).string()),
                         {v.string(), c.mention});
    expect_startup_error(run_command(latctl + " sim --vehicle " + v.string() + " --scenario offset_left_20mps --out " +
                                     (dir() / (std::string(c.name) + ".sim")).string()),
                         {v.string(), c.mention});
    expect_startup_error(
        run_command(latctl + " plant --vehicle " + v.string() + " --scenario offset_left_20mps --bus null --out " +
                    (dir() / (std::string(c.name) + ".plant")).string()),
        {v.string(), c.mention});
  }
}

TEST(FwRun, ShortRunOnTheNullBusReportsAndReleases) {
  const fs::path cfg = config("null_run", "vehicle = \"" + vehicle("lincoln_mkz") + "\"");
  const fs::path txlog = dir() / "null_tx.log";
  const fs::path stats = dir() / "null_stats.json";
  const auto r =
      fw(cfg, "--bus null --duration 0.2 --no-mlock --tx-log " + txlog.string() + " --stats-json " + stats.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string json = latctl::test::read_text(stats);
  for (const char* key : {"\"cycles\": ", "\"overruns\": ", "\"wakeup_latency_ns\": {", "\"compute_ns\": {",
                          "\"p50\": ", "\"p99\": ", "\"max\": ", "\"stop_reason\": \"duration\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
  }
  EXPECT_NE(r.output.find(json.substr(0, json.size() - 1)), std::string::npos) << "the same JSON line on stdout";
  const auto lines = tx_lines(txlog);
  std::size_t commands = 0, statuses = 0, safety = 0;
  for (const Line& l : lines) (l.id == 0x200 ? commands : l.id == 0x210 ? statuses : safety) += 1;
  ASSERT_GE(statuses, 1U);
  EXPECT_EQ(commands, statuses + 1);  // one per cycle, plus the release
  EXPECT_EQ(safety, statuses);        // LATCTL_SAFETY with every status
  const std::size_t cycles_at = json.find("\"cycles\": ");
  EXPECT_EQ(std::stoul(json.substr(cycles_at + 10)), statuses);
  ASSERT_EQ(lines.back().id, 0x200U);
  const hf::Command last = hf::read_command(lines.back().frame);
  EXPECT_TRUE(last.crc_ok);
  EXPECT_FALSE(last.request);
}

// Spawns latctl-fw with stdout/stderr into a file; returns the pid.
// blocked: signals the child starts with blocked (they stay pending until it unblocks them).
pid_t spawn(const std::vector<std::string>& args, const fs::path& output, const std::vector<int>& blocked = {}) {
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t set;
  sigemptyset(&set);
  for (const int b : blocked) sigaddset(&set, b);
  posix_spawnattr_setsigmask(&attr, &set);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, output.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  return rc == 0 ? pid : -1;
}

// Waits for the child at most `limit`; kills it (and returns -1) if it does not exit.
int wait_exit(pid_t pid, std::chrono::seconds limit) {
  const auto until = std::chrono::steady_clock::now() + limit;
  int status = 0;
  while (std::chrono::steady_clock::now() < until) {
    if (::waitpid(pid, &status, WNOHANG) == pid)
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return -1;
}

TEST(FwRun, SigtermWhileSteeringSendsOneReleaseAndExitsZero) {
  const fs::path trace = dir() / "drive.log";
  hf::TraceOptions o;
  o.ticks = 6000;  // 60 s of driving: far longer than the test waits
  hf::write_driving_trace(trace.string(), o);
  // SIGTERM, and two signals whose default action killed the firmware with the request still set.
  for (const auto& [sig, name] :
       {std::pair{SIGTERM, "SIGTERM"}, std::pair{SIGHUP, "SIGHUP"}, std::pair{SIGUSR1, "SIGUSR1"}}) {
    SCOPED_TRACE(name);
    const fs::path cfg = config("sigterm", "vehicle = \"" + vehicle("lincoln_mkz") + "\"");
    const fs::path txlog = dir() / (std::string(name) + "_tx.log");
    const fs::path output = dir() / (std::string(name) + "_out.txt");
    std::vector<std::string> args = latctl::test::program_argv("latctl-fw");
    args.insert(args.end(), {"--config", cfg.string(), "--bus", "candump:" + trace.string(), "--no-mlock", "--tx-log",
                             txlog.string()});
    const pid_t pid = spawn(args, output);
    ASSERT_GT(pid, 0);
    // Wait (bounded) until the firmware steers: a command with the request bit set.
    bool steering = false;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (!steering && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      for (const Line& l : tx_lines(txlog)) {
        if (l.id == 0x200 && hf::read_command(l.frame).request) steering = true;
      }
    }
    ::kill(pid, sig);
    const int code = wait_exit(pid, std::chrono::seconds(30));
    ASSERT_TRUE(steering) << latctl::test::read_text(output);
    EXPECT_EQ(code, 0) << latctl::test::read_text(output);
    EXPECT_NE(latctl::test::read_text(output).find("\"stop_reason\": \"signal\""), std::string::npos)
        << latctl::test::read_text(output);
    EXPECT_NE(latctl::test::read_text(output).find(std::string("\"stop_signal\": \"") + name + "\""),
              std::string::npos);

    std::vector<hf::Command> commands;
    for (const Line& l : tx_lines(txlog)) {
      if (l.id == 0x200) commands.push_back(hf::read_command(l.frame));
    }
    ASSERT_GE(commands.size(), 2U);
    const hf::Command& release = commands.back();
    const hf::Command& before = commands[commands.size() - 2];
    EXPECT_TRUE(release.crc_ok);
    EXPECT_FALSE(release.request);
    EXPECT_EQ(release.counter, (before.counter + 1) % 16);
    EXPECT_TRUE(before.request) << "the firmware was still steering when the signal came";
    EXPECT_NEAR(release.angle_deg, before.angle_deg, 1e-9);  // released where it was, not snapped to 0
  }
}

// A stop signal that arrives during start-up: the child starts with the signal blocked and it is sent at once, so
// it is pending before main() runs (deterministic, no timing). The firmware must still start, release and write
// its statistics, for every terminating signal.
TEST(FwRun, EveryTerminatingSignalDuringStartUpEndsInTheReleaseAndTheStatistics) {
  const fs::path cfg = config("early_signal", "vehicle = \"" + vehicle("lincoln_mkz") + "\"");
  for (const auto& [sig, name] :
       {std::pair{SIGHUP, "SIGHUP"}, std::pair{SIGUSR1, "SIGUSR1"}, std::pair{SIGUSR2, "SIGUSR2"},
        std::pair{SIGQUIT, "SIGQUIT"}, std::pair{SIGPIPE, "SIGPIPE"}, std::pair{SIGALRM, "SIGALRM"},
        std::pair{SIGINT, "SIGINT"}, std::pair{SIGTERM, "SIGTERM"}, std::pair{SIGXCPU, "SIGXCPU"}}) {
    SCOPED_TRACE(name);
    const fs::path txlog = dir() / (std::string("early_") + name + "_tx.log");
    const fs::path output = dir() / (std::string("early_") + name + "_out.txt");
    const fs::path stats = dir() / (std::string("early_") + name + "_stats.json");
    std::vector<std::string> args = latctl::test::program_argv("latctl-fw");
    args.insert(args.end(), {"--config", cfg.string(), "--bus", "null", "--duration", "60", "--no-mlock", "--tx-log",
                             txlog.string(), "--stats-json", stats.string()});
    const pid_t pid = spawn(args, output, {sig});
    ASSERT_GT(pid, 0);
    ASSERT_EQ(::kill(pid, sig), 0);
    const int code = wait_exit(pid, std::chrono::seconds(30));
    EXPECT_EQ(code, 0) << latctl::test::read_text(output);
    EXPECT_NE(latctl::test::read_text(stats).find(std::string("\"stop_signal\": \"") + name + "\""), std::string::npos)
        << latctl::test::read_text(output);
    const auto lines = tx_lines(txlog);
    ASSERT_FALSE(lines.empty());
    EXPECT_EQ(lines.back().id, 0x200U);
    EXPECT_FALSE(hf::read_command(lines.back().frame).request);
    EXPECT_TRUE(hf::read_command(lines.back().frame).crc_ok);
  }
}

}  // namespace
