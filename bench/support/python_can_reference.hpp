// What the candump and replay benchmarks share: the RAV4 log's location, python-can's CanutilsLogReader timed on
// it as the reference side (bench/hal/python_canutils_parse.py), and a reporter that keeps each benchmark's
// items/s so that main() can print ratios measured in the same run. Header-only, benchmarks only.
#pragma once

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

namespace latctl::bench {

// $LATCTL_CAN_DATA's RAV4 log, else the one under `fallback_dir` (the build's default data folder).
inline std::string rav4_log(const char* fallback_dir) {
  const char* env = std::getenv("LATCTL_CAN_DATA");
  const std::string dir = env != nullptr && *env != '\0' ? env : fallback_dir;
  return dir + "/comma2k19_rav4/toyota_rav4_comma2k19.log";
}

// One benchmark iteration per python run; python-can reports the CPU time it spent iterating its reader, which is
// the (manual) iteration time. The C++ rates are CPU-time rates too (Google Benchmark's default), so the ratio
// compares work, not machine load.
inline void time_python_can(benchmark::State& state, const std::string& python, const std::string& script,
                            const std::string& log) {
  const std::string cmd = python + " " + script + " '" + log + "' 1";
  double frames = 0;
  for (auto _ : state) {
    FILE* pipe = ::popen(cmd.c_str(), "r");
    if (pipe == nullptr) {
      state.SkipWithError("cannot start python");
      return;
    }
    char buf[512] = {};
    const std::size_t n = std::fread(buf, 1, sizeof(buf) - 1, pipe);
    if (::pclose(pipe) != 0 || n == 0) {
      state.SkipWithError("python-can reference failed (is python3-can installed?)");
      return;
    }
    const std::string out(buf, n);
    const auto num = [&](const char* key) {
      const std::size_t k = out.find(key);
      return k == std::string::npos ? -1.0 : std::strtod(out.c_str() + k + std::strlen(key), nullptr);
    };
    frames = num("\"frames\": ");
    const double seconds = num("\"seconds\": ");
    if (frames <= 0 || seconds <= 0) {
      state.SkipWithError(("unexpected python output: " + out).c_str());
      return;
    }
    state.SetIterationTime(seconds);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(static_cast<double>(state.iterations()) * frames));
  state.counters["frames"] = frames;
}

// Keeps items/s per benchmark name so main() can print the ratios measured in this run.
class RateReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> items_per_second;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      const auto it = r.counters.find("items_per_second");
      if (it != r.counters.end() && r.run_type == Run::RT_Iteration) {
        items_per_second[r.benchmark_name()] = it->second.value;
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace latctl::bench
