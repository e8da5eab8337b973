// 10^6 controller steps, each timed on CLOCK_MONOTONIC: median, p99, p99.99 and max in ns (goal: median <= 1 us,
// p99.99 <= 5 us). Measured in the same run beside it: the clock pair alone, and a reference workload of fixed,
// data-independent cost (a chain of dependent square roots, tuned to about the step's median), whose tail shows
// what the machine itself (preemption, interrupts, the other core's load) adds to any ~1 us piece of work.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <vector>

#include "latctl/core/controller.hpp"
#include "step_inputs.hpp"

namespace {

long now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec * 1000000000L + ts.tv_nsec;
}

// Fixed cost: n dependent sqrt/add steps; the result is returned so nothing is optimised away.
[[gnu::noinline]] double reference_work(double x, int n) {
  for (int i = 0; i < n; ++i) x = std::sqrt(x + 1.0);
  return x;
}

struct Stats {
  long median, p99, p9999, max;
};

Stats stats(std::vector<long>& v) {
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))]; };
  return {at(0.5), at(0.99), at(0.9999), v.back()};
}

}  // namespace

int main(int argc, char** argv) {
  const long n = argc > 1 ? std::atol(argv[1]) : 1000000;
  latctl::core::VehicleParams p;
  p.mass_kg = 2080.0;
  p.yaw_inertia_kgm2 = 4208.0;
  p.lf_m = 1.4224;
  p.lr_m = 1.4224;
  p.cf_axle_n_per_rad = 155494.663;
  p.cr_axle_n_per_rad = 155494.663;
  p.steering_ratio = 16.0;
  p.max_swa_rad = 470.0 * latctl::core::kRadPerDeg;
  p.max_swa_rate_rad_s = 490.0 * latctl::core::kRadPerDeg;
  static latctl::core::GainTable table;
  double speeds[391];
  latctl::core::GainRow rows[391];
  for (int i = 0; i < 391; ++i) {
    speeds[i] = 1.0 + 0.1 * i;
    rows[i] = {0.3 / (1.0 + 0.01 * i), 0.05, 1.0 + 0.002 * i, 0.05};
  }
  if (table.assign(speeds, rows) != latctl::core::GainTable::Status::kOk) return 2;
  table.set_identity({0, latctl::core::ControllerParams{}.nominal_period_s});
  static latctl::core::Controller ctl;
  if (ctl.configure(p, latctl::core::ControllerParams{}, table) != latctl::core::ConfigureStatus::kOk) return 2;

  latctl::bench::StepInputs inputs;
  latctl::core::Outputs out;
  double swa = 0.0;
  std::vector<long> step_ns(static_cast<std::size_t>(n));
  std::vector<long> clock_ns(static_cast<std::size_t>(n));
  long active = 0;
  for (long i = 0; i < 1000; ++i) {  // warm-up into ACTIVE
    ctl.step(inputs.next(swa), out);
    if (out.steer_request) swa = out.swa_cmd_deg;
  }
  for (long i = 0; i < n; ++i) {
    const latctl::core::Inputs& in = inputs.next(swa);
    const long t0 = now_ns();
    ctl.step(in, out);
    const long t1 = now_ns();
    step_ns[static_cast<std::size_t>(i)] = t1 - t0;
    if (out.steer_request) swa = out.swa_cmd_deg;
    active += out.mode == latctl::core::Mode::kActive;
  }
  for (long i = 0; i < n; ++i) {
    const long t0 = now_ns();
    const long t1 = now_ns();
    clock_ns[static_cast<std::size_t>(i)] = t1 - t0;
  }
  const Stats s = stats(step_ns);
  const Stats c = stats(clock_ns);
  // Reference workload with about the step's median cost.
  int work = 50;
  for (int round = 0; round < 20; ++round) {
    std::vector<long> probe(2001);
    double sink = 1.0;
    for (auto& x : probe) {
      const long t0 = now_ns();
      sink = reference_work(sink, work);
      x = now_ns() - t0;
    }
    const long med = stats(probe).median;
    if (med > 0) work = std::max(1, static_cast<int>(work * static_cast<double>(s.median) / static_cast<double>(med)));
  }
  std::vector<long> ref_ns(static_cast<std::size_t>(n));
  double sink = 1.0;
  for (long i = 0; i < n; ++i) {
    const long t0 = now_ns();
    sink = reference_work(sink, work);
    ref_ns[static_cast<std::size_t>(i)] = now_ns() - t0;
  }
  const Stats r = stats(ref_ns);
  std::printf("controller step, %ld steps (%.1f %% ACTIVE), ns incl. one clock pair:\n", n, 100.0 * active / n);
  std::printf("  median %ld  p99 %ld  p99.99 %ld  max %ld\n", s.median, s.p99, s.p9999, s.max);
  std::printf("clock pair alone: median %ld  p99 %ld  p99.99 %ld  max %ld\n", c.median, c.p99, c.p9999, c.max);
  std::printf("reference work (%d sqrt, fixed cost): median %ld  p99 %ld  p99.99 %ld  max %ld   [sink %g]\n", work,
              r.median, r.p99, r.p9999, r.max, sink);
  std::printf("tail ratio p99.99/median: step %.1f, reference %.1f\n",
              static_cast<double>(s.p9999) / static_cast<double>(s.median),
              static_cast<double>(r.p9999) / static_cast<double>(r.median));
  std::printf("goal: median <= 1000 ns: %s, p99.99 <= 5000 ns: %s\n", s.median <= 1000 ? "met" : "MISSED",
              s.p9999 <= 5000 ? "met" : "MISSED");
  return 0;
}
