// latctl-fw: start-up, the 100 Hz loop, the release on a signal.
#include "fw_run.hpp"

#include <charconv>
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
#include "latctl/app/port_bus_options.hpp"
#include "latctl/app/port_file.hpp"
#include "latctl/config/file_checks.hpp"
#include "latctl/config/printable.hpp"
#include "latctl/config/staged_files.hpp"
#include "latctl/hal/bus_factory.hpp"
#include "latctl/hal/clock.hpp"
#include "latctl/hal/multi_bus.hpp"
#include "latctl/hal/periodic_timer.hpp"
#include "latctl/hal/service_notify.hpp"
#include "latctl/version.hpp"
#include "tx_log.hpp"

namespace latctl::app::fw {

namespace {

// NOLINTNEXTLINE(cppcoreguidelines-avoid-non-const-global-variables): a signal handler can only set a global
volatile std::sig_atomic_t g_stop = 0;  // the signal that asked for the stop (0: none)
extern "C" void on_stop_signal(int signo) { g_stop = signo; }

// Every signal whose default action terminates the process without a core dump: each would otherwise kill the
// firmware with the last STEERING_COMMAND still requesting. (SIGPIPE too: a closed stdout pipe must not cost the
// release.) SIGKILL and SIGSTOP cannot be caught; the core-dumping faults (SIGSEGV, SIGBUS, ...) are not stops.
constexpr int kStopSignals[] = {SIGINT,  SIGTERM,   SIGHUP,  SIGQUIT, SIGUSR1, SIGUSR2, SIGPIPE,
                                SIGALRM, SIGVTALRM, SIGPROF, SIGXCPU, SIGXFSZ, SIGIO,   SIGPWR};

const char* signal_name(int s) noexcept {
  switch (s) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    case SIGQUIT: return "SIGQUIT";
    case SIGUSR1: return "SIGUSR1";
    case SIGUSR2: return "SIGUSR2";
    case SIGPIPE: return "SIGPIPE";
    case SIGALRM: return "SIGALRM";
    case SIGVTALRM: return "SIGVTALRM";
    case SIGPROF: return "SIGPROF";
    case SIGXCPU: return "SIGXCPU";
    case SIGXFSZ: return "SIGXFSZ";
    case SIGIO: return "SIGIO";
    case SIGPWR: return "SIGPWR";
    default: break;
  }
  return "signal";
}

// CLOCK_REALTIME - CLOCK_MONOTONIC, read as close together as the clocks allow.
std::int64_t realtime_minus_monotonic() noexcept {
  const std::int64_t m1 = hal::monotonic_now_ns();
  const std::int64_t r = hal::realtime_now_ns();
  const std::int64_t m2 = hal::monotonic_now_ns();
  return r - (m1 + (m2 - m1) / 2);
}

// The receive filter of one of the port's buses: the ids of its messages there.
std::vector<hal::socketcan::RxId> rx_ids(const Port& port, std::uint8_t bus) {
  std::vector<hal::socketcan::RxId> ids;
  for (std::size_t i = 0; i < port.message_count; ++i) {
    if (port.messages[i].bus == bus) ids.push_back({port.messages[i].desc.id, port.messages[i].desc.extended});
  }
  return ids;
}

// The spec of each of the port's buses: --bus (one SPEC, or NAME=SPEC per bus) over [firmware] bus / buses.
std::vector<std::string> bus_specs(const std::vector<std::string>& cli, const FwConfig& cfg, const Port& port) {
  const std::string name(port.port_name());
  std::vector<std::string> out(port.bus_count);
  if (!cli.empty()) {
    out = port_bus_options(cli, port, "--bus");
  } else if (!cfg.buses.empty()) {
    out = cfg.buses;
  } else if (!cfg.bus.empty() && port.bus_count == 1) {
    out[0] = cfg.bus;
  } else if (!cfg.bus.empty()) {
    throw std::runtime_error(cfg.path + ": [firmware] bus names one bus, but the port '" + name + "' has " +
                             std::to_string(port.bus_count) + ": give [firmware] buses = { BUS = \"SPEC\", ... }");
  }
  for (std::size_t b = 0; b < out.size(); ++b) {
    if (out[b].empty()) {
      throw std::runtime_error(port.bus_count == 1
                                   ? "no bus: give --bus SPEC or [firmware] bus = \"SPEC\" in " + cfg.path
                                   : "no bus spec for the port's bus '" + std::string(port.bus_names[b].data()) +
                                         "': give --bus " + port.bus_names[b].data() + "=SPEC or [firmware] buses in " +
                                         cfg.path);
    }
  }
  return out;
}

void report_rt(std::ostream& err, const char* what, const RtReport& r) {
  if (!r.requested) return;
  err << "latctl-fw: rt: " << what << ": " << (r.status.ok ? "" : "NOT APPLIED, continuing without: ")
      << r.status.message << "\n";
}

}  // namespace

void install_stop_handlers() noexcept {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigset_t set;
  sigemptyset(&set);
  for (const int s : kStopSignals) {
    (void)::sigaction(s, &sa, nullptr);
    sigaddset(&set, s);
  }
  // Handlers first, then unblock: a stop signal that arrived while the parent had them blocked (or during exec)
  // is delivered to the handler now, never to the default action.
  (void)::sigprocmask(SIG_UNBLOCK, &set, nullptr);
}

int run(const RunOptions& o, std::ostream& out, std::ostream& err) {
  install_stop_handlers();  // before anything else: a signal during start-up also ends in the release
  FwConfig cfg;
  ConfiguredCycle cc;
  hal::BusSpec spec;
  hal::MonotonicClock clock;
  hal::MemoryBusRegistry memory(clock);
  std::unique_ptr<hal::CanBus> bus;
  TxLog txlog;
  auto stats = std::make_unique<RunStats>();
  auto health = std::make_unique<LoopHealth>();
  hal::ServiceNotifier notifier;  // NOTIFY_SOCKET, WATCHDOG_USEC: read once, here
  std::unique_ptr<ServiceLink> service;

  // ---- Start-up: everything is validated before the loop starts; any problem is exit code 2. ----
  try {
    if (o.duration_given && (!(o.duration_s > 0.0) || o.duration_s > 1e9)) {
      char text[32];
      (void)std::snprintf(text, sizeof text, "%g", o.duration_s);
      throw std::runtime_error(std::string("--duration ") + text +
                               ": must be a number of seconds in (0, 1e9]; omit it to run until SIGINT/SIGTERM");
    }
    config::refuse_directory("--config", o.config_path);
    cfg = load_fw_config(o.config_path);
    {
      // The outputs must not be any file the firmware reads (--tx-log is opened here, truncating).
      std::vector<config::NamedPath> inputs{{"--config", cfg.path}, {"[firmware] vehicle", cfg.vehicle_path}};
      if (cfg.gain_table_path) inputs.push_back({"[firmware] gain_table", *cfg.gain_table_path});
      config::refuse_same_files(inputs, {{"--tx-log", o.tx_log}, {"--stats-json", o.stats_json}});
    }
    if (o.rt_priority) cfg.rt.priority = *o.rt_priority;
    if (o.cpu) cfg.rt.cpu = *o.cpu;
    if (o.lock_memory) cfg.rt.lock_memory = *o.lock_memory;
    if (cfg.rt.priority < 0 || cfg.rt.priority > 99) {
      throw std::runtime_error("--rt-priority " + std::to_string(cfg.rt.priority) + ": must be 0 (off) or 1..99");
    }
    if (cfg.rt.cpu < -1)
      throw std::runtime_error("--cpu " + std::to_string(cfg.rt.cpu) + ": must be >= 0 (or -1: off)");
    if (o.timer_slack_text) {
      // Read here, not by the option parser, which saturates an out-of-range integer at INT64_MAX.
      const std::string& t = *o.timer_slack_text;
      std::int64_t v = 0;
      const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
      if (t.empty() || ec != std::errc{} || end != t.data() + t.size()) {
        throw std::runtime_error("--timer-slack-ns '" + t + "': not an integer number of nanoseconds");
      }
      cfg.rt.timer_slack_ns = v;
    }
    // A slack beyond the period would let every wake-up drift past the next deadline (and keep a stop signal
    // waiting as long): at most one period, 0 meaning the kernel's default of 50 us.
    {
      const std::int64_t period = std::llround(cfg.controller.nominal_period_s * 1e9);
      if (cfg.rt.timer_slack_ns < 0 || cfg.rt.timer_slack_ns > period) {
        throw std::runtime_error("timer slack " + std::to_string(cfg.rt.timer_slack_ns) +
                                 " ns (--timer-slack-ns or [rt] timer_slack_ns in " + cfg.path + "): must be in 0.." +
                                 std::to_string(period) + " ns, at most the loop period");
      }
    }
    cc = build_cycle(cfg);  // refuses a gain table that is not this vehicle's, or not for this period
    const Port& port = cc.cycle->port();
    if (!cc.cycle->transmits()) {
      throw std::runtime_error(cfg.path + ": port '" + std::string(port.port_name()) +
                               "' is receive-only (it maps no steering command): latctl replay runs it, latctl-fw "
                               "cannot steer with it");
    }
    const std::vector<std::string> texts = bus_specs(o.bus, cfg, port);
    std::vector<std::unique_ptr<hal::CanBus>> members;
    for (std::size_t b = 0; b < texts.size(); ++b) {
      const hal::BusSpec s = hal::parse_bus_spec(texts[b]);
      if (b == 0) spec = s;
      hal::BusContext context;
      context.rx_ids = rx_ids(port, static_cast<std::uint8_t>(b));
      context.memory = &memory;
      members.push_back(hal::make_bus(s, context));
    }
    if (members.size() == 1) {
      bus = std::move(members.front());
    } else {
      std::string joined;
      for (std::size_t b = 0; b < texts.size(); ++b) {
        if (b > 0) joined.push_back(' ');
        joined.append(port.bus_names[b].data()).append("=").append(texts[b]);
      }
      spec.text = joined;
      bus = std::make_unique<hal::MultiBus>(joined, std::move(members));
    }
    if (!bus->open()) {
      throw std::runtime_error("bus '" + spec.text + "' cannot be opened: " + bus->status_message() + " (" +
                               hal::to_string(bus->health().state) + ")");
    }
    if (!o.tx_log.empty()) txlog.open(o.tx_log, spec.kind == hal::BusSpec::Kind::kSocketCan ? spec.target : "latctl");
    if (!health->configure(cfg.watchdog)) throw std::runtime_error(cfg.path + ": [watchdog] values out of range");
    // Before the real-time set-up, so that the notification thread keeps the default policy and CPU set.
    service = std::make_unique<ServiceLink>(notifier, cfg.watchdog);
    std::string why;
    if (!service->start(why)) throw std::runtime_error("cannot start the service notification thread: " + why);
  } catch (const std::exception& e) {
    err << "latctl-fw: " << config::printable(e.what(), true) << "\n";  // file text: control characters escaped
    return 2;
  }
  FwCycle& fwc = *cc.cycle;
  const std::int64_t period_ns = fwc.period_ns();  // checked against the gain table's by build_cycle()
  err << "latctl-fw: " << version::kText << "\n"
      << "latctl-fw: config " << cfg.path << "; vehicle '" << cfg.vehicle.name << "' (" << cfg.vehicle_path
      << "); [controller] from " << cfg.controller_source << "\n"
      << "latctl-fw: " << cc.gains.description << "\n"
      << "latctl-fw: bus " << spec.text << "; " << 1e9 / static_cast<double>(period_ns) << " Hz; "
      << (o.duration_given ? "for " + std::to_string(o.duration_s) + " s" : std::string("until SIGINT/SIGTERM"))
      << "\n";
  if (notifier.enabled()) {
    err << "latctl-fw: service manager: notifications on";
    if (notifier.watchdog_timeout_ns() > 0) {
      err << "; watchdog " << notifier.watchdog_timeout_ns() / 1'000'000 << " ms, fed while at most "
          << cfg.watchdog.max_missed_deadlines << " deadlines are missed in " << cfg.watchdog.window_s
          << " s and no bus fault lasts more than " << cfg.watchdog.bus_fault_s << " s";
    } else {
      err << "; no watchdog requested";
    }
    err << "\n";
  }

  // ---- Real-time set-up: each step optional, each reported, none fatal. Memory is locked last, once
  // everything the loop touches exists. ----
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
  const std::int64_t end_ns = o.duration_given ? start_ns + static_cast<std::int64_t>(o.duration_s * 1e9)
                                               : std::numeric_limits<std::int64_t>::max();
  fwc.start(start_ns);
  timer.start(start_ns + period_ns);
  stats->stop_reason = "duration";
  const auto service_state = [&] {
    return ServiceState{core::to_string(fwc.outputs().mode), hal::to_string(bus->health().state), health->reasons(),
                        health->bus_fault_ns()};
  };
  // Start-up is complete, the bus is open and transmitting: READY=1.
  service->ready(service_state());
  while (true) {
    if (g_stop != 0) break;
    const hal::Wake w = timer.wait(&g_stop);
    if (g_stop != 0 || w.stopped) break;
    if (w.deadline_ns > end_ns) break;
    const std::int64_t rt_offset = realtime_minus_monotonic();
    fwc.run(*bus, w.wake_ns, LoopReport{timer.overruns(), timer.max_latency_ns()}, realtime_stamps ? rt_offset : 0);
    health->update(w.wake_ns, w.missed, bus->health().can_transmit());
    service->publish(service_state());
    if (txlog.is_open()) {
      const TxFrames& tx = fwc.tx_frames();
      if (fwc.port().car_command()) {
        if (tx.car_command_due) txlog.record(tx.car_command, tx.car_command.timestamp_ns + rt_offset);
      } else {
        txlog.record(tx.steering_command, tx.steering_command.timestamp_ns + rt_offset);
        txlog.record(tx.status, tx.status.timestamp_ns + rt_offset);
        txlog.record(tx.safety, tx.safety.timestamp_ns + rt_offset);
      }
      txlog.flush();
    }
    stats->wakeup.record(w.latency_ns);
    stats->compute.record(hal::monotonic_now_ns() - w.wake_ns);
  }

  if (g_stop != 0) {
    stats->stop_reason = "signal";
    stats->stop_signal = signal_name(g_stop);
  }

  // ---- Release: one last command with the request bit off, then leave the bus. ----
  const std::int64_t now = hal::monotonic_now_ns();
  fwc.send_release(*bus, now);
  if (txlog.is_open()) {
    txlog.record(fwc.port().car_command() ? fwc.tx_frames().car_command : fwc.tx_frames().steering_command,
                 now + realtime_minus_monotonic());
    txlog.close();
  }
  service->stopping(stats->stop_reason == "signal" ? "stopping on a signal; release frame sent"
                                                   : "stopping after --duration; release frame sent");
  if (service->stuck()) {
    err << "latctl-fw: service manager: the notification socket does not take messages; exiting without STOPPING=1\n";
    (void)service.release();  // deliberately kept: its stuck thread still uses it until the process exits
  }
  bus->deactivate();
  stats->cycles = fwc.counters().cycles;
  stats->overruns = timer.overruns();
  stats->missed_deadlines = timer.missed_deadlines();
  stats->duration_s = static_cast<double>(now - start_ns) / 1e9;
  if (service) stats->service = service->report();
  stats->unhealthy_cycles = health->unhealthy_cycles();
  stats->unhealthy_episodes = health->unhealthy_episodes();

  print_human(out, *stats, fwc);
  const std::string json = stats_json(*stats, fwc, *bus, spec.text, txlog);
  out << json << "\n";
  out.flush();
  bus->close();
  if (!o.stats_json.empty()) {
    // A whole document: staged and renamed, so a write that fails (disk full, killed) leaves no half a JSON.
    try {
      config::write_file_atomically(o.stats_json, json + "\n", false, "--stats-json");
    } catch (const std::exception& e) {
      err << "latctl-fw: " << e.what() << ": cannot write the statistics\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace latctl::app::fw
