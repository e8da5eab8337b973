// Replay throughput on the real RAV4 trace (49,404 frames, 30 s): `latctl replay`'s engine (candump reader, RX
// checks, 3001 controller cycles, TX encoding, candump writer to /dev/null) against python-can's
// CanutilsLogReader merely parsing the same file, in the same run. Both rates are CPU-time rates (Google
// Benchmark's default; python-can's time.process_time), so machine load does not skew the ratio.
//   bench_app_replay [--log FILE] [google-benchmark flags]
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "latctl/app/fw_config.hpp"
#include "latctl/app/replay.hpp"
#include "support/python_can_reference.hpp"

namespace {

std::string g_log;

void BM_ReplayRav4(benchmark::State& state) {
  const latctl::app::FwConfig cfg = latctl::app::load_fw_config(LATCTL_BENCH_FW_CONFIG);
  latctl::app::ConfiguredCycle cc = latctl::app::build_cycle(cfg);
  latctl::app::ReplayOptions o;
  o.in = g_log;
  o.out = "/dev/null";
  latctl::app::ReplaySummary s;
  for (auto _ : state) {
    s = latctl::app::run_replay(*cc.cycle, o);
    benchmark::DoNotOptimize(s.frames_out);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * s.frames_in));
  state.counters["frames"] = static_cast<double>(s.frames_in);
  state.counters["cycles"] = static_cast<double>(cc.cycle->counters().cycles);
  state.counters["frames_out"] = static_cast<double>(s.frames_out);
}

void BM_PythonCanCanutilsLogReader(benchmark::State& state) {
  latctl::bench::time_python_can(state, LATCTL_BENCH_PYTHON, LATCTL_BENCH_PY_SCRIPT, g_log);
}

}  // namespace

BENCHMARK(BM_ReplayRav4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PythonCanCanutilsLogReader)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  g_log = latctl::bench::rav4_log(LATCTL_BENCH_CAN_DATA);
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--log") == 0 && i + 1 < argc) {
      g_log = argv[++i];
    } else {
      args.push_back(argv[i]);
    }
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  std::printf("log: %s\n", g_log.c_str());
  latctl::bench::RateReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const auto& ips = reporter.items_per_second;
  const auto fw = ips.find("BM_ReplayRav4");
  const auto py = ips.find("BM_PythonCanCanutilsLogReader/iterations:3/manual_time");
  if (fw != ips.end() && py != ips.end() && py->second > 0) {
    const double ratio = fw->second / py->second;
    std::printf(
        "replay %.3g frames/s, python-can CanutilsLogReader parse %.3g frames/s: ratio %.1fx (goal >= 50x: %s)\n",
        fw->second, py->second, ratio, ratio >= 50.0 ? "met" : "MISSED");
  }
  benchmark::Shutdown();
  return 0;
}
