// latctl-fw: start-up, the 100 Hz loop, the release on a signal.
#include "fw_run.hpp"

#include <csignal>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <vector>

#include "fw_stats.hpp"
#include "latctl/app/latctl_rx.hpp"
#include "latctl/hal/bus_factory.hpp"
#include "latctl/hal/clock.hpp"
#include "latctl/hal/periodic_timer.hpp"
#include "tx_log.hpp"

namespace latctl::app::fw {

namespace {

// NOLINTNEXTLINE(cppcoreguidelines-avoid-non-const-global-variables): a signal handler can only set a global
volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_stop_signal(int) { g_stop = 1; }

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  (void)::sigaction(SIGINT, &sa, nullptr);
  (void)::sigaction(SIGTERM, &sa, nullptr);
}

// CLOCK_REALTIME - CLOCK_MONOTONIC, read as close together as the clocks allow.
std::int64_t realtime_minus_monotonic() noexcept {
  const std::int64_t m1 = hal::monotonic_now_ns();
  const std::int64_t r = hal::realtime_now_ns();
  const std::int64_t m2 = hal::monotonic_now_ns();
  return r - (m1 + (m2 - m1) / 2);
}

std::vector<hal::socketcan::RxId> rx_ids() {
  std::vector<hal::socketcan::RxId> ids;
  for (const RxSpec& s : latctl_rx_table()) ids.push_back({s.desc->id, s.desc->extended});
  return ids;
}

void report_rt(std::ostream& err, const char* what, const RtReport& r) {
  if (!r.requested) return;
  err << "latctl-fw: rt: " << what << ": " << (r.status.ok ? "" : "NOT APPLIED, continuing without: ")
      << r.status.message << "\n";
}

}  // namespace

int run(const RunOptions& o, std::ostream& out, std::ostream& err) {
  FwConfig cfg;
  ConfiguredCycle cc;
  hal::BusSpec spec;
  hal::MonotonicClock clock;
  hal::MemoryBusRegistry memory(clock);
  std::unique_ptr<hal::CanBus> bus;
  TxLog txlog;
  auto stats = std::make_unique<RunStats>();

  // ---- Start-up: everything is validated before the loop starts; any problem is exit code 2. ----
  try {
    if (!(o.duration_s >= 0.0) || o.duration_s > 1e9) {
      throw std::runtime_error("--duration must be a number of seconds >= 0 (0: until SIGINT/SIGTERM)");
    }
    cfg = load_fw_config(o.config_path);
    if (o.rt_priority) cfg.rt.priority = *o.rt_priority;
    if (o.cpu) cfg.rt.cpu = *o.cpu;
    if (o.lock_memory) cfg.rt.lock_memory = *o.lock_memory;
    if (o.timer_slack_ns) cfg.rt.timer_slack_ns = *o.timer_slack_ns;
    if (cfg.rt.priority < 0 || cfg.rt.priority > 99) {
      throw std::runtime_error("--rt-priority " + std::to_string(cfg.rt.priority) + ": must be 0 (off) or 1..99");
    }
    if (cfg.rt.cpu < -1) throw std::runtime_error("--cpu " + std::to_string(cfg.rt.cpu) + ": must be >= 0 (or -1: off)");
    if (cfg.rt.timer_slack_ns < 0) throw std::runtime_error("--timer-slack-ns must be >= 0");
    const std::string bus_text = o.bus.empty() ? cfg.bus : o.bus;
    if (bus_text.empty()) throw std::runtime_error("no bus: give --bus SPEC or [firmware] bus = \"SPEC\" in " + cfg.path);
    spec = hal::parse_bus_spec(bus_text);
    cc = build_cycle(cfg);  // refuses a gain table that is not this vehicle's, or not for this period
    hal::BusContext context;
    context.rx_ids = rx_ids();
    context.memory = &memory;
    bus = hal::make_bus(spec, context);
    if (!bus->open()) {
      throw std::runtime_error("bus '" + spec.text + "' cannot be opened: " + bus->status_message() + " (" +
                               hal::to_string(bus->health().state) + ")");
    }
    if (!o.tx_log.empty()) txlog.open(o.tx_log, spec.kind == hal::BusSpec::Kind::kSocketCan ? spec.target : "latctl");
  } catch (const std::exception& e) {
    err << "latctl-fw: " << e.what() << "\n";
    return 2;
  }
  FwCycle& fwc = *cc.cycle;
  const std::int64_t period_ns = fwc.period_ns();  // checked against the gain table's by build_cycle()
  err << "latctl-fw: config " << cfg.path << "; vehicle '" << cfg.vehicle.name << "' (" << cfg.vehicle_path
      << "); [controller] from " << cfg.controller_source << "\n"
      << "latctl-fw: " << cc.gains.description << "\n"
      << "latctl-fw: bus " << spec.text << "; " << 1e9 / static_cast<double>(period_ns) << " Hz; "
      << (o.duration_s > 0 ? "for " + std::to_string(o.duration_s) + " s" : std::string("until SIGINT/SIGTERM"))
      << "\n";

  // ---- Real-time set-up: each step optional, each reported, none fatal. Memory is locked last, once
  // everything the loop touches exists. ----
  install_stop_handlers();
  if (cfg.rt.cpu >= 0) stats->cpu = {true, hal::set_cpu_affinity(cfg.rt.cpu)};
  if (cfg.rt.priority > 0) stats->priority = {true, hal::set_fifo_priority(cfg.rt.priority)};
  if (cfg.rt.timer_slack_ns > 0) stats->slack = {true, hal::set_timer_slack(cfg.rt.timer_slack_ns)};
  if (cfg.rt.lock_memory) stats->mlock = {true, hal::lock_memory()};
  report_rt(err, "cpu affinity", stats->cpu);
  report_rt(err, "SCHED_FIFO", stats->priority);
  report_rt(err, "timer slack", stats->slack);
  report_rt(err, "mlockall", stats->mlock);
  err.flush();

  // ---- The loop. ----
  (void)bus->activate();
  const bool realtime_stamps = bus->timestamp_clock() == hal::TimestampClock::kRealtime;
  hal::PeriodicTimer timer(period_ns);
  const std::int64_t start_ns = hal::monotonic_now_ns();
  const std::int64_t end_ns = o.duration_s > 0 ? start_ns + static_cast<std::int64_t>(o.duration_s * 1e9)
                                               : std::numeric_limits<std::int64_t>::max();
  fwc.start(start_ns);
  timer.start(start_ns + period_ns);
  stats->stop_reason = "duration";
  while (true) {
    if (g_stop != 0) {
      stats->stop_reason = "signal";
      break;
    }
    const hal::Wake w = timer.wait();
    if (g_stop != 0) {
      stats->stop_reason = "signal";
      break;
    }
    if (w.deadline_ns > end_ns) break;
    const std::int64_t rt_offset = realtime_minus_monotonic();
    fwc.run(*bus, w.wake_ns, LoopReport{timer.overruns(), timer.max_latency_ns()}, realtime_stamps ? rt_offset : 0);
    if (txlog.is_open()) {
      txlog.record(fwc.tx_frames().steering_command, fwc.tx_frames().steering_command.timestamp_ns + rt_offset);
      txlog.record(fwc.tx_frames().status, fwc.tx_frames().status.timestamp_ns + rt_offset);
      txlog.flush();
    }
    stats->wakeup.record(w.latency_ns);
    stats->compute.record(hal::monotonic_now_ns() - w.wake_ns);
  }

  // ---- Release: one last command with the request bit off, then leave the bus. ----
  const std::int64_t now = hal::monotonic_now_ns();
  fwc.send_release(*bus, now);
  if (txlog.is_open()) {
    txlog.record(fwc.tx_frames().steering_command, now + realtime_minus_monotonic());
    txlog.close();
  }
  bus->deactivate();
  stats->cycles = fwc.counters().cycles;
  stats->overruns = timer.overruns();
  stats->missed_deadlines = timer.missed_deadlines();
  stats->duration_s = static_cast<double>(now - start_ns) / 1e9;

  print_human(out, *stats, fwc);
  const std::string json = stats_json(*stats, fwc, *bus, spec.text, txlog);
  out << json << "\n";
  out.flush();
  bus->close();
  if (!o.stats_json.empty()) {
    std::ofstream f(o.stats_json);
    f << json << "\n";
    if (!f) {
      err << "latctl-fw: " << o.stats_json << ": cannot write the statistics\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace latctl::app::fw
