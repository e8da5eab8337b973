// candump parse throughput on the real RAV4 log (49,404 lines): latctl's line parser (file already in memory; with
// its fast path, and the general parser alone), the LogReader from the file (LogRecord copies, zero-copy LogView)
// and through a pipe (the stream path), and python-can's CanutilsLogReader (Debian python3-can) on the same file
// in the same run. Prints the lines/s ratios at the end. Measures only; asserts nothing.
//   bench_hal_candump [--log FILE] [google-benchmark flags]
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "latctl/hal/candump.hpp"
#include "support/python_can_reference.hpp"

namespace cd = latctl::hal::candump;

namespace {

std::string g_log;

std::vector<std::string_view> split_lines(const std::string& text) {
  std::vector<std::string_view> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t nl = text.find('\n', start);
    if (nl == std::string::npos) nl = text.size();
    lines.emplace_back(text.data() + start, nl - start);
    start = nl + 1;
  }
  return lines;
}

void BM_ParseLineInMemory(benchmark::State& state) {
  std::ifstream in(g_log, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const auto lines = split_lines(text);
  std::size_t frames = 0;
  for (auto _ : state) {
    frames = 0;
    for (std::string_view l : lines) {
      cd::ParsedLine p;
      if (cd::parse_line(l, p).ok() && p.kind == cd::LineKind::kFrame) ++frames;
    }
    benchmark::DoNotOptimize(frames);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * lines.size()));
  state.counters["frames"] = static_cast<double>(frames);
}

void BM_LogReaderFromFile(benchmark::State& state) {
  std::size_t frames = 0;
  for (auto _ : state) {
    cd::LogReader reader(g_log);
    cd::LogRecord r;
    frames = 0;
    while (reader.next(r)) ++frames;
    benchmark::DoNotOptimize(frames);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * frames));
  state.counters["frames"] = static_cast<double>(frames);
}

// The general parser alone (what every line cost before the fast path), for the breakdown in docs/hal.md.
void BM_ParseLineGeneralInMemory(benchmark::State& state) {
  std::ifstream in(g_log, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const auto lines = split_lines(text);
  std::size_t frames = 0;
  for (auto _ : state) {
    frames = 0;
    for (std::string_view l : lines) {
      cd::ParsedLine p;
      if (cd::detail::parse_line_general(l, p).ok() && p.kind == cd::LineKind::kFrame) ++frames;
    }
    benchmark::DoNotOptimize(frames);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * lines.size()));
  state.counters["frames"] = static_cast<double>(frames);
}

// The zero-copy view API on the mapped file: what `latctl replay` reads with.
void BM_LogReaderViewsFromFile(benchmark::State& state) {
  std::size_t frames = 0;
  for (auto _ : state) {
    cd::LogReader reader(g_log);
    cd::LogView v;
    frames = 0;
    while (reader.next(v)) ++frames;
    benchmark::DoNotOptimize(frames);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * frames));
  state.counters["frames"] = static_cast<double>(frames);
}

// The stream path (pipes, stdin): the same file through a FIFO-like non-mappable descriptor, /dev/stdin of a
// `cat` child, so the chunked read() path is what is measured.
void BM_LogReaderViewsFromPipe(benchmark::State& state) {
  std::size_t frames = 0;
  for (auto _ : state) {
    FILE* pipe = ::popen(("cat '" + g_log + "'").c_str(), "r");
    if (pipe == nullptr) {
      state.SkipWithError("cannot start cat");
      return;
    }
    cd::LogReader reader("/dev/fd/" + std::to_string(::fileno(pipe)));
    cd::LogView v;
    frames = 0;
    while (reader.next(v)) ++frames;
    ::pclose(pipe);
    benchmark::DoNotOptimize(frames);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * frames));
  state.counters["frames"] = static_cast<double>(frames);
}

void BM_PythonCanCanutilsLogReader(benchmark::State& state) {
  latctl::bench::time_python_can(state, LATCTL_BENCH_PYTHON, LATCTL_BENCH_PY_SCRIPT, g_log);
}

}  // namespace

BENCHMARK(BM_ParseLineInMemory)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LogReaderFromFile)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ParseLineGeneralInMemory)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LogReaderViewsFromFile)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LogReaderViewsFromPipe)->Unit(benchmark::kMillisecond);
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
  const auto py = ips.find("BM_PythonCanCanutilsLogReader/iterations:3/manual_time");
  if (py != ips.end() && py->second > 0) {
    for (const auto& [name, rate] : ips) {
      if (name == py->first) continue;
      std::printf("ratio %s / python-can CanutilsLogReader: %.1fx (%.3g vs %.3g lines per CPU second)\n", name.c_str(),
                  rate / py->second, rate, py->second);
    }
  }
  benchmark::Shutdown();
  return 0;
}
