// `latctl sim --can-log`: the run's bus as a candump trace. It must hold every frame the bus carried (the count in
// summary.json), both sides' ids, stamps on the simulated clock; and it must be a trace that `latctl replay` turns
// back into the controller's own frames of the run, line for line (the replay runs the same firmware cycle on the
// vehicle's frames alone, so any frame lost, reordered or mis-stamped by the recording shows up as a difference).
// The log is parsed here by hand, not with the HAL's reader.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "support/test_paths.hpp"

namespace fs = std::filesystem;
using latctl::test::run_command;

namespace {

struct Line {
  std::string stamp;  // "(s.us)"
  std::string iface;
  unsigned id = 0;
  std::string frame;  // ID#DATA
};

std::vector<Line> read_lines(const fs::path& p) {
  std::vector<Line> out;
  std::ifstream in(p);
  std::string text;
  while (std::getline(in, text)) {
    std::istringstream ss(text);
    Line l;
    ss >> l.stamp >> l.iface >> l.frame;
    l.id = static_cast<unsigned>(std::stoul(l.frame.substr(0, l.frame.find('#')), nullptr, 16));
    out.push_back(l);
  }
  return out;
}

double seconds(const Line& l) { return std::stod(l.stamp.substr(1, l.stamp.size() - 2)); }

std::string latctl_cli() { return latctl::test::program("latctl"); }

}  // namespace

TEST(SimCanLog, HoldsTheWholeBusAndReplaysToTheControllersOwnFrames) {
  const fs::path dir = fs::temp_directory_path() / ("latctl_sim_can_log_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string vehicle = latctl::test::vehicle_config("lincoln_mkz").string();
  const auto sim = run_command(latctl_cli() + " sim --vehicle " + vehicle + " --scenario offset_left_20mps --out " +
                               (dir / "run").string() + " --can-log " + (dir / "bus.log").string());
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  for (const auto& e : fs::directory_iterator(dir)) {  // no staged temporary (NAME.tmp.PID.N) left
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }
  const std::vector<Line> bus = read_lines(dir / "bus.log");

  // Every frame the bus carried ("bus_frames" in the run's summary), on the simulated clock, never going back.
  std::ifstream summary_in(dir / "run/summary.json");
  const std::string summary((std::istreambuf_iterator<char>(summary_in)), std::istreambuf_iterator<char>());
  const auto at = summary.find("\"bus_frames\": ");
  ASSERT_NE(at, std::string::npos) << summary;
  EXPECT_EQ(bus.size(), std::stoul(summary.substr(at + 14)));
  ASSERT_FALSE(bus.empty());
  EXPECT_EQ(seconds(bus.front()), 0.0);
  for (std::size_t i = 1; i < bus.size(); ++i) ASSERT_GE(seconds(bus[i]), seconds(bus[i - 1])) << bus[i].stamp;
  // The scenario lasts 15 s (tools/scenarios/offset_left_20mps.toml); the last cycle is at its end.
  EXPECT_NEAR(seconds(bus.back()), 15.0, 1e-9);

  // Both sides of docs/can-interface.md: the vehicle's seven messages and the controller's three.
  std::set<unsigned> ids;
  for (const Line& l : bus) ids.insert(l.id);
  EXPECT_EQ(ids, (std::set<unsigned>{0x100, 0x110, 0x120, 0x200, 0x210, 0x211, 0x766, 0x767, 0x768, 0x769}));

  const auto replay = run_command(latctl_cli() + " replay --config " +
                                  (latctl::test::source_dir() / "firmware/config/latctl-fw.toml").string() + " --in " +
                                  (dir / "bus.log").string() + " --out " + (dir / "replay.log").string() +
                                  " --summary " + (dir / "replay.json").string());
  ASSERT_EQ(replay.exit_code, 0) << replay.output;
  // The recorded controller's commands are the output replay recomputes, not an input: they are counted, and never
  // reach the RX checks as a relay malfunction (which would latch FAULT and change every frame after the first).
  std::ifstream replay_summary_in(dir / "replay.json");
  const std::string replay_summary((std::istreambuf_iterator<char>(replay_summary_in)),
                                   std::istreambuf_iterator<char>());
  const auto own = replay_summary.find("\"frames_own_command\": ");
  ASSERT_NE(own, std::string::npos) << replay_summary;
  EXPECT_EQ(std::stoul(replay_summary.substr(own + 22)), 1501U);
  std::vector<std::string> recorded, replayed;
  for (const Line& l : bus) {
    if (l.id == 0x200 || l.id == 0x210 || l.id == 0x211) recorded.push_back(l.stamp + " " + l.frame);
  }
  for (const Line& l : read_lines(dir / "replay.log")) replayed.push_back(l.stamp + " " + l.frame);
  // 100 Hz for 15 s plus the cycle at t = 0: 1501 cycles, one STEERING_COMMAND, LATCTL_STATUS and LATCTL_SAFETY
  // each.
  EXPECT_EQ(recorded.size(), 3U * 1501U);
  EXPECT_EQ(replayed, recorded);
  fs::remove_all(dir);
}

TEST(SimCanLog, IsForOneRunOnly) {
  const auto r = run_command(latctl_cli() + " sim --suite --out /tmp/latctl_never --can-log /tmp/latctl_never.log");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--can-log"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists("/tmp/latctl_never.log"));
}
