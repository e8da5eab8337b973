// Google Benchmark of Controller::step() in its main paths, measured side by side in one run with two references:
// the passive step (OFF: validation and lane tracking only) and, where the LQR library is built, the Apollo-style
// online Riccati solve that a table-less controller would run every cycle. Ratios are printed after the table.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>

#include "latctl/core/controller.hpp"
#include "step_inputs.hpp"
#ifdef LATCTL_BENCH_HAVE_LQR
#include "latctl/config/vehicle_file.hpp"
#include "latctl/lqr/apollo_style.hpp"
#include "latctl/lqr/lqr.hpp"
#endif

namespace {

using latctl::core::Controller;
using latctl::core::ControllerParams;
using latctl::core::GainTable;
using latctl::core::Outputs;
using latctl::core::VehicleParams;

VehicleParams mkz() {
  VehicleParams p;
  p.mass_kg = 2080.0;
  p.yaw_inertia_kgm2 = 4208.0;
  p.lf_m = 1.4224;
  p.lr_m = 1.4224;
  p.cf_axle_n_per_rad = 155494.663;
  p.cr_axle_n_per_rad = 155494.663;
  p.steering_ratio = 16.0;
  p.max_swa_rad = 470.0 * latctl::core::kRadPerDeg;
  p.max_swa_rate_rad_s = 490.0 * latctl::core::kRadPerDeg;
  return p;
}

const GainTable& table() {
  static GainTable t = [] {
    GainTable g;
    double speeds[391];
    latctl::core::GainRow rows[391];
    for (int i = 0; i < 391; ++i) {  // 1..40 m/s at 0.1 m/s, smooth made-up gains (cost does not depend on values)
      speeds[i] = 1.0 + 0.1 * i;
      rows[i] = {0.3 / (1.0 + 0.01 * i), 0.05, 1.0 + 0.002 * i, 0.05};
    }
    (void)g.assign(speeds, rows);
    g.set_identity({0, ControllerParams{}.nominal_period_s});  // solved for the loop's period (no vehicle file)
    return g;
  }();
  return t;
}

void run_steps(benchmark::State& state, bool request, bool lanes, bool kalman = true, double speed_noise_mps = 0.0) {
  static Controller ctl;
  ControllerParams params;
  params.estimator_kalman = kalman;
  if (ctl.configure(mkz(), params, table()) != latctl::core::ConfigureStatus::kOk) {
    state.SkipWithError("configure() refused the set-up");
    return;
  }
  latctl::bench::StepInputs inputs(lanes, speed_noise_mps);
  Outputs out;
  double swa = 0.0;
  for (int i = 0; i < 300; ++i) {  // warm up into ACTIVE
    latctl::core::Inputs in = inputs.next(swa);
    in.lka_request = request;
    ctl.step(in, out);
    if (out.steer_request) swa = out.swa_cmd_deg;
  }
  for (auto _ : state) {
    latctl::core::Inputs in = inputs.next(swa);
    in.lka_request = request;
    ctl.step(in, out);
    benchmark::DoNotOptimize(out);
    if (out.steer_request) swa = out.swa_cmd_deg;
  }
  state.counters["mode"] = static_cast<double>(out.mode);
}

void BM_StepActive(benchmark::State& state) { run_steps(state, true, true); }
// ACTIVE with 0.02 m/s rms of speed noise, about what the plant's wheel-speed signal carries.
void BM_StepActiveSpeedNoise(benchmark::State& state) { run_steps(state, true, true, true, 0.02); }
void BM_StepLaneLostHold(benchmark::State& state) { run_steps(state, true, false); }
void BM_StepPassive(benchmark::State& state) { run_steps(state, false, true); }
// The same three on dead reckoning and the lane filter (estimator_kalman = false), side by side.
void BM_StepActiveDeadReckoning(benchmark::State& state) { run_steps(state, true, true, false); }
void BM_StepLaneLostHoldDeadReckoning(benchmark::State& state) { run_steps(state, true, false, false); }
void BM_StepPassiveDeadReckoning(benchmark::State& state) { run_steps(state, false, true, false); }
BENCHMARK(BM_StepActive);
BENCHMARK(BM_StepActiveSpeedNoise);
BENCHMARK(BM_StepActiveDeadReckoning);
BENCHMARK(BM_StepLaneLostHoldDeadReckoning);
BENCHMARK(BM_StepPassiveDeadReckoning);
BENCHMARK(BM_StepLaneLostHold);
BENCHMARK(BM_StepPassive);

#ifdef LATCTL_BENCH_HAVE_LQR
void BM_ApolloOnlineSolve20mps(benchmark::State& state) {
  const auto file = latctl::config::load_vehicle_file(LATCTL_BENCH_VEHICLE);
  const auto dm = latctl::lqr::discretize(latctl::core::error_model(file.vehicle, 20.0), file.lqr.period_s,
                                          latctl::config::Discretization::kTustin);
  for (auto _ : state) {
    auto r = latctl::lqr::apollo_style_solve(dm, file.lqr.q, file.lqr.r);
    benchmark::DoNotOptimize(r.k);
  }
}
BENCHMARK(BM_ApolloOnlineSolve20mps);
#endif

// Keeps CPU time per iteration of every run so the ratios can be printed after the normal output.
class Recorder : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> ns;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type == Run::RT_Iteration && r.iterations > 0) {
        ns[r.benchmark_name()] = r.cpu_accumulated_time * 1e9 / static_cast<double>(r.iterations);
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  Recorder rec;
  benchmark::RunSpecifiedBenchmarks(&rec);
  benchmark::Shutdown();
  auto get = [&](const char* n) { return rec.ns.count(n) ? rec.ns[n] : 0.0; };
  const double active = get("BM_StepActive");
  std::printf("\nstep() ratios (CPU time, same run):\n");
  if (active > 0.0 && get("BM_StepPassive") > 0.0) {
    std::printf("  active / passive step          : %.2f\n", active / get("BM_StepPassive"));
  }
  if (active > 0.0 && get("BM_StepActiveSpeedNoise") > 0.0) {
    std::printf("  active with speed noise / active: %.2f\n", get("BM_StepActiveSpeedNoise") / active);
  }
  if (active > 0.0 && get("BM_StepActiveDeadReckoning") > 0.0) {
    std::printf("  active, estimator / dead reckoning: %.2f\n", active / get("BM_StepActiveDeadReckoning"));
  }
  if (active > 0.0 && get("BM_StepLaneLostHold") > 0.0) {
    std::printf("  lane-lost hold / active step   : %.2f\n", get("BM_StepLaneLostHold") / active);
  }
  if (active > 0.0 && get("BM_ApolloOnlineSolve20mps") > 0.0) {
    std::printf("  Apollo online solve / step()   : %.1f  (a table-less controller's Riccati alone)\n",
                get("BM_ApolloOnlineSolve20mps") / active);
  }
  if (active > 0.0) std::printf("  step() share of the 10 ms cycle: %.5f %%\n", active / 1e7 * 100.0);
  return 0;
}
