// bench_gain_table: what the offline table buys, measured side by side in one run.
//  1. Full table generation (every grid speed of the default vehicle, exact doubling DARE with checks) vs the same
//     grid solved by a SciPy loop (scipy_gain_grid.py, timed inside Python so interpreter start-up is excluded):
//     the same problem on both sides (the vehicle's R(v) schedule, discretisation, period and Q), and the ratio is
//     reported only after every K of the SciPy loop agrees with the table's to 1e-9 (max|dK|/max|K|).
//  2. Per-cycle cost: GainTable::lookup vs an Apollo-style online solve at the same speed (Tustin discretisation of
//     the model at that speed + Riccati recursion from P0 = Q, 150 iterations max, eps 0.01 on max |P_next - P|).
//  3. The Apollo-style K's relative error vs the exact Tustin DARE at 1, 2, 5, 10, 20, 30 m/s.
// Ratios and the error table are printed after the Google Benchmark output.
#include <benchmark/benchmark.h>

#include <unistd.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "latctl/config/vehicle_file.hpp"
#include "latctl/lqr/apollo_style.hpp"
#include "latctl/lqr/lqr.hpp"

namespace {

using namespace latctl;

constexpr std::array<double, 6> kSpeeds{1.0, 2.0, 5.0, 10.0, 20.0, 30.0};
// Timing runs 0.05 m/s above each speed: half-way between grid nodes, so the lookup takes its interpolating path
// (exactly 1 m/s would be the clamp at the grid's first entry, which costs almost nothing).
constexpr double kTimingOffset_mps = 0.05;

const config::VehicleFile& vehicle() {
  static const config::VehicleFile f = config::load_vehicle_file(LATCTL_BENCH_VEHICLE);
  return f;
}

config::LqrSettings tustin() {
  config::LqrSettings s = vehicle().lqr;
  s.discretization = config::Discretization::kTustin;
  return s;
}

core::GainTable& table() {
  static const auto t = [] {
    auto p = std::make_unique<core::GainTable>();
    lqr::fill_table(lqr::generate_gain_grid(vehicle().vehicle, vehicle().lqr), *p);
    return p;
  }();
  return *t;
}

void BM_GenerateGainGrid(benchmark::State& state) {
  std::size_t n = 0;
  for (auto _ : state) {
    const lqr::GainGrid g = lqr::generate_gain_grid(vehicle().vehicle, vehicle().lqr);
    n = g.speeds_mps.size();
    benchmark::DoNotOptimize(g.gains.data());
  }
  state.counters["entries"] = static_cast<double>(n);
}
BENCHMARK(BM_GenerateGainGrid)->Unit(benchmark::kMillisecond)->MinTime(1.0);

void BM_TableLookup(benchmark::State& state) {
  const double v = kSpeeds[static_cast<std::size_t>(state.range(0))] + kTimingOffset_mps;
  const core::GainTable& t = table();
  double speed = v;
  for (auto _ : state) {
    benchmark::DoNotOptimize(speed);  // the speed is a fresh input every cycle
    core::Gain k = t.lookup(speed);
    benchmark::DoNotOptimize(k);
  }
}
BENCHMARK(BM_TableLookup)->DenseRange(0, kSpeeds.size() - 1)->Unit(benchmark::kNanosecond);

void BM_ApolloOnlineSolve(benchmark::State& state) {
  const double v = kSpeeds[static_cast<std::size_t>(state.range(0))] + kTimingOffset_mps;
  const config::LqrSettings s = tustin();
  double speed = v;
  int iterations = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(speed);
    // What Apollo's controller does each cycle: rebuild the speed-dependent model, discretise, iterate.
    const lqr::DiscreteModel dm =
        lqr::discretize(core::error_model(vehicle().vehicle, speed), s.period_s, s.discretization);
    const lqr::ApolloStyleResult r = lqr::apollo_style_solve(dm, s.q, s.r);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.k);
  }
  state.counters["iterations"] = iterations;
}
BENCHMARK(BM_ApolloOnlineSolve)->DenseRange(0, kSpeeds.size() - 1)->Unit(benchmark::kNanosecond);

// Keeps each run's per-iteration CPU time so main() can print ratios after the normal console output. CPU time,
// not wall time: the development machine is shared, and CPU time is what each side actually cost.
class RecordingReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> ns;  // run name without "/min_time:..." -> CPU time per iteration, ns
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) {
      if (r.run_type == Run::RT_Iteration && r.iterations > 0) {
        std::string name = r.benchmark_name();
        if (const auto cut = name.find("/min_time:"); cut != std::string::npos) name.erase(cut);
        ns[name] = r.cpu_accumulated_time * 1e9 / static_cast<double>(r.iterations);
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

// The SciPy loop over the grid of the default vehicle, the same problem the table solves (its R(v) schedule,
// discretisation, period, Q): median and minimum CPU seconds per full grid, and its K at every grid speed.
struct ScipyGrid {
  bool ok = false;
  std::string error;
  double median_s = 0.0;
  double min_s = 0.0;
  std::vector<std::array<double, 5>> k;  // speed, k0..k3
};

ScipyGrid scipy_grid() {
  ScipyGrid out;
  const config::LqrSettings& s = vehicle().lqr;
  std::ostringstream in;
  in.precision(17);
  in << config::to_string(s.discretization) << ' ' << s.period_s << ' ' << s.r << ' ' << s.r_speed_exponent << ' '
     << s.r_reference_speed_mps;
  for (double q : s.q) in << ' ' << q;
  in << '\n';
  for (double v : lqr::grid_speeds(s)) {
    const core::ErrorModel m = core::error_model(vehicle().vehicle, v);
    in << v;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) in << ' ' << m.a(i, j);
    for (int i = 0; i < 4; ++i) in << ' ' << m.b1(i);
    in << '\n';
  }
  const std::string base = "/tmp/latctl-bench-gain-grid-" + std::to_string(::getpid());
  const std::string cases = base + ".txt", k_path = base + ".k.txt";
  if (FILE* f = std::fopen(cases.c_str(), "w")) {
    std::fputs(in.str().c_str(), f);
    std::fclose(f);
  } else {
    out.error = "cannot write " + cases;
    return out;
  }
  // One BLAS thread: the C++ side is single-threaded, and idle BLAS threads spinning would add CPU time.
  const std::string cmd = std::string("OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 ") + LATCTL_BENCH_PYTHON + " " +
                          LATCTL_BENCH_SCIPY_SCRIPT + " " + cases + " 5 " + k_path;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[512] = {};
  const bool got = p && std::fgets(buf, sizeof buf, p) != nullptr;
  const int rc = p ? pclose(p) : -1;
  std::remove(cases.c_str());
  if (!got || rc != 0 ||
      std::sscanf(buf, "scipy_grid_cpu_seconds min=%lf median=%lf", &out.min_s, &out.median_s) != 2) {
    out.error = cmd + " failed";
    std::remove(k_path.c_str());
    return out;
  }
  if (FILE* f = std::fopen(k_path.c_str(), "r")) {
    std::array<double, 5> row{};
    while (std::fscanf(f, "%lf %lf %lf %lf %lf", &row[0], &row[1], &row[2], &row[3], &row[4]) == 5)
      out.k.push_back(row);
    std::fclose(f);
  }
  std::remove(k_path.c_str());
  out.ok = true;
  return out;
}

// Worst max|dK| / max|K| over the grid between the table's K and SciPy's (a different count is a failure: 1).
double worst_k_difference(const lqr::GainGrid& g, const ScipyGrid& py, double* at_speed) {
  if (py.k.size() != g.speeds_mps.size()) return 1.0;
  double worst = 0.0;
  for (std::size_t i = 0; i < py.k.size(); ++i) {
    double d = 0.0, m = 0.0;
    for (int j = 0; j < 4; ++j) {
      d = std::max(d, std::fabs(g.gains[i][j] - py.k[i][static_cast<std::size_t>(j) + 1]));
      m = std::max(m, std::fabs(g.gains[i][j]));
    }
    if (std::fabs(py.k[i][0] - g.speeds_mps[i]) > 1e-12) return 1.0;
    if (d / m > worst) {
      worst = d / m;
      *at_speed = g.speeds_mps[i];
    }
  }
  return worst;
}

void print_apollo_error_table() {
  const config::LqrSettings s = tustin();
  std::printf("\nApollo-style online solve (Tustin, P0 = Q, 150 iterations max, eps 0.01) vs exact Tustin DARE:\n");
  std::printf(
      "| speed m/s | iterations | converged | rel. error ||dK||inf/||K||inf | K_apollo/K_exact (k_ed, k_ed_dot, "
      "k_ephi, k_ephi_dot) |\n");
  std::printf("|---|---|---|---|---|\n");
  for (double v : kSpeeds) {
    const lqr::DiscreteModel dm =
        lqr::discretize(core::error_model(vehicle().vehicle, v), s.period_s, s.discretization);
    const lqr::ApolloStyleResult a = lqr::apollo_style_solve(dm, s.q, s.r);
    const lqr::DareSolution e = lqr::solve_dare(dm, s.q, s.r);
    const double rel = (a.k - e.k).cwiseAbs().maxCoeff() / e.k.cwiseAbs().maxCoeff();
    std::printf("| %g | %d | %s | %.3g | %.3f, %.3f, %.3f, %.3f |\n", v, a.iterations, a.converged ? "yes" : "no", rel,
                a.k(0) / e.k(0), a.k(1) / e.k(1), a.k(2) / e.k(2), a.k(3) / e.k(3));
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  (void)table();  // build the lookup table outside the timed region
  RecordingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();

  std::printf("\n== ratios (same run, same machine) ==\n");
  int status = 0;
  if (reporter.ns.count("BM_GenerateGainGrid")) {
    const double cpp_s = reporter.ns["BM_GenerateGainGrid"] * 1e-9;
    const ScipyGrid py = scipy_grid();
    const lqr::GainGrid g = lqr::generate_gain_grid(vehicle().vehicle, vehicle().lqr);
    double at = 0.0;
    const double worst = py.ok ? worst_k_difference(g, py, &at) : 1.0;
    // The ratio means something only if both sides solved the same problem: every K must agree first.
    constexpr double kAgree = 1e-9;
    if (!py.ok) {
      std::printf("table generation: SciPy side FAILED to run (%s)\n", py.error.c_str());
      status = 1;
    } else if (!(worst <= kAgree)) {
      std::printf(
          "table generation: NO RATIO: the SciPy K differs from the table's by %.3g (max|dK|/max|K|) at %g m/s"
          " (%zu vs %zu speeds), more than %g\n",
          worst, at, py.k.size(), g.speeds_mps.size(), kAgree);
      status = 1;
    } else {
      std::printf(
          "table generation, %zu speeds (%s, R(v) schedule: r %g, exponent %g, v_ref %g m/s), CPU time: C++"
          " %.3f ms, SciPy loop %.1f ms median (%.1f min) -> SciPy/C++ = %.0fx; K agree to %.2g"
          " (max|dK|/max|K|, worst at %g m/s)\n",
          g.speeds_mps.size(), config::to_string(vehicle().lqr.discretization), vehicle().lqr.r,
          vehicle().lqr.r_speed_exponent, vehicle().lqr.r_reference_speed_mps, cpp_s * 1e3, py.median_s * 1e3,
          py.min_s * 1e3, py.median_s / cpp_s, worst, at);
    }
  }
  for (std::size_t i = 0; i < kSpeeds.size(); ++i) {
    const std::string lookup = "BM_TableLookup/" + std::to_string(i);
    const std::string apollo = "BM_ApolloOnlineSolve/" + std::to_string(i);
    if (reporter.ns.count(lookup) && reporter.ns.count(apollo)) {
      std::printf(
          "per cycle at %5.2f m/s, CPU time: table lookup %.1f ns, Apollo-style online solve %.0f ns -> %.0fx\n",
          kSpeeds[i] + kTimingOffset_mps, reporter.ns[lookup], reporter.ns[apollo],
          reporter.ns[apollo] / reporter.ns[lookup]);
    }
  }
  print_apollo_error_table();
  return status;
}
