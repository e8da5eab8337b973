// One full firmware cycle, as latctl-fw runs it every 10 ms: drain this cycle's frames from the bus (the car's
// VEHICLE_DYNAMICS and EPS_STATUS every cycle, LKA_REQUEST and the four lane frames every 5th), RX checks, store,
// controller step (ACTIVE, Lincoln MKZ, built-in gains), encode and send both frames. The car's frames are queued
// before the clock starts; only FwCycle::run is timed.
//   bench_app_cycle [--cycles N] [google-benchmark flags]
// Prints Google Benchmark's mean, then N (default 10^6) individually timed cycles: median, p99, p99.99, max.
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <sstream>
#include <vector>

#include "app/scripted_car.hpp"
#include "latctl/app/fw_config.hpp"

namespace {

long now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec * 1000000000L + ts.tv_nsec;
}

class Rig {
 public:
  explicit Rig(int foreign_per_cycle) : foreign_(foreign_per_cycle) {
    const latctl::app::FwConfig cfg = latctl::app::load_fw_config(LATCTL_BENCH_FW_CONFIG);
    cc_ = latctl::app::build_cycle(cfg);
    endpoint_ = bus_.connect("fw");
    (void)endpoint_->open();
    (void)endpoint_->activate();
    car_ = std::make_unique<latctl::apptest::ScriptedCar>(bus_);
    car_->state.left_c0_m = 1.5;  // 0.3 m left of centre: the controller works
    car_->state.right_c0_m = -2.1;
    cc_.cycle->start(clock_.now_ns());
    for (int i = 0; i < 300; ++i) {  // into ACTIVE
      prepare();
      run();
      finish();
    }
  }
  void prepare() {
    car_->send_tick(tick_);
    for (int i = 0; i < foreign_; ++i) (void)car_->endpoint().send(latctl::apptest::base(0x3B0 + i, 8, 0));
    clock_.advance_ns(1'000'000);
  }
  void run() { cc_.cycle->run(*endpoint_, clock_.now_ns(), latctl::app::LoopReport{}, 0); }
  void finish() {
    car_->collect();
    car_->clear_received();
    clock_.advance_ns(9'000'000);
    ++tick_;
  }
  [[nodiscard]] bool active() const { return cc_.cycle->outputs().mode == latctl::core::Mode::kActive; }

 private:
  int foreign_;
  latctl::hal::ManualClock clock_{1'000'000'000};
  latctl::hal::MemoryBus bus_{"bench", clock_};
  std::unique_ptr<latctl::hal::MemoryEndpoint> endpoint_;
  std::unique_ptr<latctl::apptest::ScriptedCar> car_;
  latctl::app::ConfiguredCycle cc_;
  std::uint64_t tick_ = 0;
};

void cycle_bench(benchmark::State& state, int foreign) {
  Rig rig(foreign);
  std::int64_t active = 0;
  for (auto _ : state) {
    rig.prepare();
    const long t0 = now_ns();
    rig.run();
    const long t1 = now_ns();
    rig.finish();
    active += rig.active();
    state.SetIterationTime(static_cast<double>(t1 - t0) * 1e-9);
  }
  state.counters["active_fraction"] = static_cast<double>(active) / static_cast<double>(state.iterations());
}

void BM_FullCycle(benchmark::State& state) { cycle_bench(state, 0); }
void BM_FullCycleWith16ForeignFrames(benchmark::State& state) { cycle_bench(state, 16); }

struct Quantiles {
  long median, p99, p9999, max;
};
Quantiles quantiles(std::vector<long>& v) {
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))]; };
  return {at(0.5), at(0.99), at(0.9999), v.back()};
}

}  // namespace

BENCHMARK(BM_FullCycle)->UseManualTime()->Unit(benchmark::kNanosecond);
BENCHMARK(BM_FullCycleWith16ForeignFrames)->UseManualTime()->Unit(benchmark::kNanosecond);

int main(int argc, char** argv) {
  long cycles = 1'000'000;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--cycles") == 0 && i + 1 < argc) {
      cycles = std::atol(argv[++i]);
    } else {
      args.push_back(argv[i]);
    }
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (cycles <= 0) return 0;

  Rig rig(0);
  std::vector<long> t(static_cast<std::size_t>(cycles));
  std::vector<long> clock_pair(static_cast<std::size_t>(cycles));
  long active = 0;
  for (long i = 0; i < cycles; ++i) {
    rig.prepare();
    const long t0 = now_ns();
    rig.run();
    const long t1 = now_ns();
    rig.finish();
    t[static_cast<std::size_t>(i)] = t1 - t0;
    active += rig.active();
  }
  for (long i = 0; i < cycles; ++i) {
    const long t0 = now_ns();
    const long t1 = now_ns();
    clock_pair[static_cast<std::size_t>(i)] = t1 - t0;
  }
  const Quantiles q = quantiles(t);
  const Quantiles c = quantiles(clock_pair);
  std::printf("full cycle, %ld cycles (%.1f %% ACTIVE), ns incl. one clock pair:\n", cycles,
              100.0 * static_cast<double>(active) / static_cast<double>(cycles));
  std::printf("  median %ld  p99 %ld  p99.99 %ld  max %ld\n", q.median, q.p99, q.p9999, q.max);
  std::printf("clock pair alone: median %ld  p99 %ld  p99.99 %ld  max %ld\n", c.median, c.p99, c.p9999, c.max);
  return 0;
}
