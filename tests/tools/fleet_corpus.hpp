// Shared by the corpus-replay tests: a small hand-made corpus (tests/app/hand_trace.hpp) and the CLI around it.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "app/hand_trace.hpp"
#include "support/test_paths.hpp"

namespace latctl::fleettest {

namespace fs = std::filesystem;
namespace hf = latctl::apptest;
using latctl::test::run_command;

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void spit(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

inline fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("latctl_fleet_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

inline std::string latctl_bin() { return (latctl::test::bin_dir() / "latctl").string(); }
inline std::string fw_config() { return (latctl::test::source_dir() / "firmware/config/latctl-fw.toml").string(); }

// Every file of a directory, name -> contents.
inline std::map<std::string, std::string> files_of(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out[e.path().filename().string()] = slurp(e.path());
  return out;
}

// A small corpus: driving traces of different lengths, one with a bad checksum every 7th tick, one with the driver
// overriding, one missing file and one with a malformed line.
struct Corpus {
  fs::path dir;
  fs::path manifest;
  std::vector<std::string> good;  // ids that replay
  std::vector<std::string> bad;   // ids that fail
};

inline Corpus make_corpus(const std::string& name) {
  Corpus c;
  c.dir = temp_dir(name);
  fs::create_directories(c.dir / "traces");
  const auto trace = [&](const std::string& id, const hf::TraceOptions& o) {
    hf::write_driving_trace((c.dir / "traces" / (id + ".log")).string(), o);
  };
  hf::TraceOptions o;
  for (int ticks : {120, 300, 450, 200}) {
    o.ticks = ticks;
    trace("drive_" + std::to_string(ticks), o);
    c.good.push_back("drive_" + std::to_string(ticks));
  }
  o.ticks = 250;
  o.extra = [](int tick, std::string& lines, std::int64_t t) {
    if (tick % 7 == 3) {
      auto f = hf::vehicle_dynamics(0, 20.0, 0.0);
      f.data[0] ^= 0x5A;  // checksum broken
      lines += hf::candump_line(t + 1000, "can0", f);
    }
  };
  trace("bad_crc", o);
  c.good.push_back("bad_crc");
  o.extra = [](int tick, std::string& lines, std::int64_t t) {
    if (tick > 150) lines += hf::candump_line(t + 2000, "can0", hf::eps_status(0, 1, 0.0, 0.0, 4.0));
  };
  trace("override", o);
  c.good.push_back("override");
  spit(c.dir / "traces" / "malformed.log", slurp(c.dir / "traces" / "drive_120.log") + "(1.0) can0 12G#00\n");
  c.bad = {"missing", "malformed"};
  std::string m = "# a test corpus\nid,trace,config,tags\n";
  const std::string cfg = fs::relative(fw_config(), c.dir).string();
  for (const std::string& id :
       {std::string("drive_120"), std::string("missing"), std::string("drive_300"), std::string("bad_crc"),
        std::string("drive_450"), std::string("malformed"), std::string("override"), std::string("drive_200")}) {
    m += id + ",traces/" + id + ".log," + cfg + ",hand;" + (id.rfind("drive", 0) == 0 ? "clean" : "special") + "\n";
  }
  spit(c.manifest = c.dir / "corpus.csv", m);
  return c;
}

inline std::string run_fleet(const Corpus& c, const fs::path& out, const std::string& extra, int* rc) {
  const auto r = run_command(latctl_bin() + " replay --manifest " + c.manifest.string() + " --out-dir " + out.string() +
                             " " + extra);
  *rc = r.exit_code;
  return r.output;
}

}  // namespace latctl::fleettest
