// latctl replay: determinism, the real RAV4 trace (only foreign ids: runs clean, never leaves OFF/STANDBY), a
// hand-made driving trace that engages, rejection counting, and input errors. Outputs are decoded by hand.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hand_trace.hpp"
#include "latctl/app/fw_config.hpp"
#include "latctl/app/replay.hpp"
#include "latctl/hal/candump.hpp"
#include "support/scratch.hpp"
#include "support/test_paths.hpp"

namespace app = latctl::app;
namespace hf = latctl::apptest;
namespace fs = std::filesystem;
using latctl::test::read_text;
using latctl::test::run_command;
using latctl::test::write_text;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path d = latctl::test::process_scratch_dir("latctl_app_replay") / name;
  fs::create_directories(d);
  return d;
}

fs::path fw_config() { return latctl::test::source_dir() / "firmware/config/latctl-fw.toml"; }

// Frames of an output log, read with the HAL's reader (the writer side is the code under test).
std::vector<latctl::hal::CanFrame> read_log(const fs::path& p) {
  latctl::hal::candump::LogReader r(p);
  std::vector<latctl::hal::CanFrame> frames;
  latctl::hal::candump::LogRecord rec;
  while (r.next(rec)) frames.push_back(rec.frame);
  return frames;
}

app::ReplaySummary replay(const fs::path& in, const fs::path& out, std::string* json = nullptr) {
  const app::FwConfig cfg = app::load_fw_config(fw_config().string());
  app::ConfiguredCycle cc = app::build_cycle(cfg);
  app::ReplayOptions o;
  o.in = in.string();
  o.out = out.string();
  const app::ReplaySummary s = app::run_replay(*cc.cycle, o);
  if (json) *json = app::replay_summary_json(s, *cc.cycle);
  return s;
}

TEST(Replay, Rav4TraceRunsCleanStaysOffAndIsByteIdenticalTwice) {
  const auto data = latctl::test::can_data_dir();
  if (!data) GTEST_SKIP() << latctl::test::can_data_missing_message();
  const fs::path trace = *data / "comma2k19_rav4/toyota_rav4_comma2k19.log";
  const fs::path dir = temp_dir("rav4");
  std::string json;
  const app::ReplaySummary a = replay(trace, dir / "a.log", &json);
  const app::ReplaySummary b = replay(trace, dir / "b.log");
  const std::string out_a = read_text(dir / "a.log");
  EXPECT_FALSE(out_a.empty());
  EXPECT_EQ(out_a, read_text(dir / "b.log"));

  // SOURCES.md: 49,404 frames, none of them on the controller's receive ids.
  EXPECT_EQ(a.frames_in, 49404U);
  EXPECT_EQ(a.frames_ignored, 49404U);
  EXPECT_EQ(a.frames_rejected, 0U);
  EXPECT_EQ(a.frames_accepted, 0U);
  // First frame 1533226487.584930 (SOURCES.md), last 1533226517.579594 (the log's last line, also its latest
  // time): 29.994664 s. Ticks at +0, +10 ms, ... up to the first tick at or after the last frame, +30.000 s:
  // 3001 cycles, 3 frames each (STEERING_COMMAND, LATCTL_STATUS, LATCTL_SAFETY).
  EXPECT_EQ(a.first_ns, 1533226487584930000LL);
  EXPECT_EQ(a.last_ns - a.first_ns, 29994664000LL);
  const std::uint64_t cycles = 3001;
  EXPECT_EQ(a.frames_out, 3 * cycles);
  EXPECT_EQ(b.frames_out, a.frames_out);

  const auto frames = read_log(dir / "a.log");
  ASSERT_EQ(frames.size(), 3 * cycles);
  std::uint8_t counter = 0;
  for (std::size_t i = 0; i < frames.size(); i += 3) {
    ASSERT_EQ(frames[i].id, 0x200U);
    ASSERT_EQ(frames[i + 1].id, 0x210U);
    ASSERT_EQ(frames[i + 2].id, 0x211U);
    // LATCTL_SAFETY: no intervention of the TX guard (all 8 bytes 0: count 0, reason NONE, not replaced).
    for (std::size_t b = 0; b < 8; ++b) EXPECT_EQ(frames[i + 2].data[b], 0U) << "cycle " << i / 3;
    const hf::Command c = hf::read_command(frames[i]);
    EXPECT_TRUE(c.crc_ok);
    EXPECT_FALSE(c.request);
    EXPECT_EQ(c.counter, counter);
    counter = static_cast<std::uint8_t>((counter + 1) % 16);
    const unsigned mode = hf::read_status(frames[i + 1]).mode;
    EXPECT_TRUE(mode == 0 || mode == 1) << "cycle " << i / 3 << " mode " << mode;  // OFF or STANDBY only
    // On the trace's clock: cycle k at first frame + k * 10 ms.
    EXPECT_EQ(frames[i].timestamp_ns, a.first_ns + static_cast<std::int64_t>(i / 3) * 10'000'000);
  }
  for (const char* key : {"\"cycles\": 3001", "\"frames_in\": 49404", "\"frames_ignored\": 49404",
                          "\"frames_rejected\": 0", "\"frames_out\": 9003", "\"ACTIVE\": 0", "\"RAMP_OUT\": 0",
                          "\"FAULT\": 0", "\"time_in_mode_s\"", "\"faults_seen_cycles\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
  }
}

TEST(Replay, CommandLineWritesTheSameBytesAndTheSummary) {
  const fs::path dir = temp_dir("cli");
  hf::write_driving_trace((dir / "in.log").string());
  const app::ReplaySummary s = replay(dir / "in.log", dir / "lib.log");
  const std::string cmd = latctl::test::program("latctl") + " replay --config " + fw_config().string() + " --in " +
                          (dir / "in.log").string() + " --out " + (dir / "cli.log").string() + " --summary " +
                          (dir / "s.json").string();
  const auto r = run_command(cmd);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_text(dir / "cli.log"), read_text(dir / "lib.log"));
  const std::string json = read_text(dir / "s.json");
  EXPECT_NE(json.find("\"frames_out\": " + std::to_string(s.frames_out)), std::string::npos) << json;
  EXPECT_NE(json.find("\"cycles\": "), std::string::npos);
}

TEST(Replay, ADrivingTraceEngagesAndSteersTowardsTheCentre) {
  const fs::path dir = temp_dir("drive");
  hf::TraceOptions o;
  int corrupted = 0;
  // Every 50th tick one extra VEHICLE_DYNAMICS frame with a broken CRC, and one truncated EPS frame.
  o.extra = [&](int k, std::string& lines, std::int64_t t) {
    if (k % 50 == 25) {
      latctl::hal::CanFrame bad = hf::vehicle_dynamics(0, 20.0, 0.0);
      bad.data[0] ^= 0x5A;
      lines += hf::candump_line(t, "can0", bad);
      latctl::hal::CanFrame shortf = hf::eps_status(0, 1, 0.0, 0.0, 0.0);
      shortf.len = 6;
      lines += hf::candump_line(t, "can0", shortf);
      corrupted += 2;
    }
    lines += hf::candump_line(t, "can1", hf::base(0x3BC, 8, t));  // foreign traffic
  };
  hf::write_driving_trace((dir / "in.log").string(), o);
  std::string json;
  const app::ReplaySummary s = replay(dir / "in.log", dir / "out.log", &json);
  EXPECT_EQ(s.frames_rejected, static_cast<std::uint64_t>(corrupted));
  EXPECT_EQ(s.frames_ignored, 300U);
  EXPECT_NE(json.find("\"bad_checksum\": 6"), std::string::npos) << json;
  EXPECT_NE(json.find("\"truncated\": 6"), std::string::npos) << json;

  const auto frames = read_log(dir / "out.log");
  bool engaged = false;
  double last_active = 0.0;
  for (std::size_t i = 0; i + 2 < frames.size(); i += 3) {
    const hf::Command c = hf::read_command(frames[i]);
    const hf::Status st = hf::read_status(frames[i + 1]);
    EXPECT_EQ(frames[i + 2].id, 0x211U);
    EXPECT_TRUE(c.crc_ok);
    EXPECT_EQ(c.request, st.mode == 2 || st.mode == 3);  // request only in ACTIVE / RAMP_OUT
    if (st.mode == 2) {
      engaged = true;
      last_active = c.angle_deg;
      EXPECT_NEAR(st.lateral_error_m, 0.3, 0.006);  // left of centre, from the lane geometry
    }
  }
  EXPECT_TRUE(engaged);
  EXPECT_LT(last_active, 0.0);  // steering right, towards the centre
  EXPECT_NE(json.find("\"ACTIVE\": "), std::string::npos);
  // Every command the controller made went out as it was: the TX guard judged each and replaced none.
  EXPECT_NE(json.find("\"tx_guard\": {\"frames\": " + std::to_string(frames.size() / 3) + ", \"interventions\": 0,"),
            std::string::npos)
      << json;
}

// Replay applies the firmware's per-cycle RX limit (it drains the trace through the same FwCycle::run): 1000
// foreign frames in each of 5 cycle windows, 256 checked per cycle (the default limit), the 744 oldest dropped.
TEST(Replay, AFloodMeetsTheSamePerCycleLimitAsTheFirmware) {
  const fs::path dir = temp_dir("flood");
  {
    std::ofstream f(dir / "in.log");
    for (int k = 0; k < 5; ++k) {
      const std::int64_t t = 1'000'000'000LL + k * 10'000'000LL + 5'000'000LL;
      for (int j = 0; j < 1000; ++j) f << hf::candump_line(t, "can0", hf::base(0x7F0, 8, t));
    }
  }
  std::string json;
  const app::ReplaySummary s = replay(dir / "in.log", dir / "out.log", &json);
  EXPECT_EQ(s.frames_in, 5000U);
  EXPECT_EQ(s.frames_ignored, 5U * 256U);
  EXPECT_NE(json.find("\"frames_dropped_backlog\": 3720"), std::string::npos) << json;
  EXPECT_NE(json.find("\"cycles_with_backlog\": 5"), std::string::npos) << json;
}

// An output that is the input (by inode: also through a symbolic link) is refused before anything is opened for
// writing, and the input keeps every byte; so are a non-finite --max-gap and an empty --tx-interface.
TEST(Replay, AnOutputThatIsTheInputIsRefusedAndTheInputKept) {
  const fs::path dir = temp_dir("same");
  const fs::path in = dir / "in.log";
  {
    std::ofstream f(in);
    f << "(1.000000) can0 7F0#00\n(1.010000) can0 7F0#01\n";
  }
  const std::string before = read_text(in);
  const fs::path link = dir / "link.log";
  fs::create_symlink(in, link);
  const std::string base =
      latctl::test::program("latctl") + " replay --config " + fw_config().string() + " --in " + in.string();
  for (const std::string& args : {" --out " + in.string(), " --out " + link.string(),
                                  " --out " + (dir / "o.log").string() + " --summary " + in.string()}) {
    const auto r = run_command(base + args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
    EXPECT_NE(r.output.find("is the same file as --in " + in.string()), std::string::npos) << r.output;
    EXPECT_EQ(read_text(in), before) << args;
  }
  const auto nan_gap = run_command(base + " --out " + (dir / "o.log").string() + " --max-gap nan");
  EXPECT_EQ(nan_gap.exit_code, 2) << nan_gap.output;
  EXPECT_NE(nan_gap.output.find("--max-gap"), std::string::npos) << nan_gap.output;
  const auto empty_if = run_command(base + " --out " + (dir / "o.log").string() + " --tx-interface ''");
  EXPECT_EQ(empty_if.exit_code, 2) << empty_if.output;
  EXPECT_NE(empty_if.output.find("--tx-interface \"\""), std::string::npos) << empty_if.output;
}

TEST(Replay, BadInputIsAnErrorNamingTheLine) {
  const fs::path dir = temp_dir("bad");
  {
    std::ofstream f(dir / "bad.log");
    f << "(1.000000) can0 100#00\n(1.010000) can0 10G#00\n";
  }
  const std::string base = latctl::test::program("latctl") + " replay --config " + fw_config().string() + " --out " +
                           (dir / "o.log").string() + " --in ";
  auto r = run_command(base + (dir / "bad.log").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("bad.log:2"), std::string::npos) << r.output;
  {
    std::ofstream f(dir / "gap.log");
    f << "(1.000000) can0 100#00\n(100000.000000) can0 100#00\n";
  }
  r = run_command(base + (dir / "gap.log").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("gap.log:2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("max_gap_s"), std::string::npos) << r.output;
  r = run_command(base + (dir / "missing.log").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("missing.log"), std::string::npos) << r.output;
}

// `latctl replay` runs the firmware's gain selection: a table that is not the vehicle file's stops it before any
// output is written, with both hashes and the gaingen command.
TEST(Replay, AGainTableThatIsNotTheVehiclesIsRefused) {
  const fs::path dir = temp_dir("gains");
  const std::string latctl = latctl::test::program("latctl");
  const fs::path rajamani = dir / "rajamani.bin";
  ASSERT_EQ(run_command(latctl + " gaingen --vehicle " + latctl::test::vehicle_config("rajamani_sedan").string() +
                        " --table " + rajamani.string())
                .exit_code,
            0);
  const std::string mkz = fs::path(latctl::test::vehicle_config("lincoln_mkz")).lexically_normal().string();
  const fs::path cfg = dir / "fw.toml";
  std::ofstream(cfg) << "[firmware]\nvehicle = \"" << mkz << "\"\ngain_table = \"" << rajamani.string() << "\"\n";
  hf::TraceOptions o;
  o.ticks = 50;
  hf::write_driving_trace((dir / "in.log").string(), o);
  const auto r = run_command(latctl + " replay --config " + cfg.string() + " --in " + (dir / "in.log").string() +
                             " --out " + (dir / "out.log").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  for (const std::string& part : {rajamani.string(), mkz, std::string("input hash 0x"), std::string("does not match"),
                                  "latctl gaingen --vehicle " + mkz + " --table " + rajamani.string()}) {
    EXPECT_NE(r.output.find(part), std::string::npos) << "'" << part << "' in: " << r.output;
  }
  EXPECT_FALSE(fs::exists(dir / "out.log"));
}

}  // namespace
