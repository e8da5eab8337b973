// Exit statistics of latctl-fw.
#include "fw_stats.hpp"

#include <cstdio>
#include <ostream>

#include "latctl/app/fw_report.hpp"

namespace latctl::app::fw {

namespace {

void write_distribution(config::JsonWriter& w, const LatencyHistogram& h) {
  w.begin_object();
  w.key("count").value(h.count());
  w.key("min").value(h.min());
  w.key("p50").value(h.quantile(0.5));
  w.key("p99").value(h.quantile(0.99));
  w.key("p99_9").value(h.quantile(0.999));
  w.key("max").value(h.max());
  w.key("mean").value(h.mean());
  w.end_object();
}

void write_rt(config::JsonWriter& w, const RtReport& r) {
  w.begin_object();
  w.key("requested").value(r.requested);
  w.key("ok").value(r.requested && r.status.ok);
  w.key("errno").value(r.status.err);
  w.key("message").value(r.status.message);
  w.end_object();
}

std::string us(std::int64_t ns) {
  char buf[32];
  (void)std::snprintf(buf, sizeof buf, "%.1f", static_cast<double>(ns) * 1e-3);
  return buf;
}

}  // namespace

void print_human(std::ostream& out, const RunStats& s, const FwCycle& fw) {
  out << "latctl-fw: stopped by " << s.stop_reason << " after " << s.cycles << " cycles in " << s.duration_s << " s; "
      << s.overruns << " overruns (" << s.missed_deadlines << " deadlines skipped)\n";
  out << "latctl-fw: wake-up latency us: median " << us(s.wakeup.quantile(0.5)) << ", p99 "
      << us(s.wakeup.quantile(0.99)) << ", max " << us(s.wakeup.max()) << "\n";
  out << "latctl-fw: compute time us: median " << us(s.compute.quantile(0.5)) << ", p99 "
      << us(s.compute.quantile(0.99)) << ", max " << us(s.compute.max()) << "\n";
  const RxChecker& rx = fw.rx();
  out << "latctl-fw: rx " << rx.frames_checked() << " frames: " << rx.total(RxResult::kAccepted) << " accepted, "
      << rx.frames_ignored() << " ignored, " << rx.frames_rejected() << " rejected; final mode "
      << core::to_string(fw.outputs().mode) << "\n";
}

std::string stats_json(const RunStats& s, const FwCycle& fw, const hal::CanBus& bus, const std::string& bus_spec,
                       const TxLog& txlog) {
  config::JsonWriter w = report_writer();
  w.begin_object();
  w.key("latctl_fw_stats").value(1);
  w.key("stop_reason").value(s.stop_reason);
  if (!s.stop_signal.empty()) w.key("stop_signal").value(s.stop_signal);
  w.key("cycles").value(s.cycles);
  w.key("overruns").value(s.overruns);
  w.key("missed_deadlines").value(s.missed_deadlines);
  w.key("duration_s").value(s.duration_s);
  w.key("period_ns").value(fw.period_ns());
  w.key("wakeup_latency_ns");
  write_distribution(w, s.wakeup);
  w.key("compute_ns");
  write_distribution(w, s.compute);
  w.key("rt").begin_object();
  w.key("priority");
  write_rt(w, s.priority);
  w.key("cpu");
  write_rt(w, s.cpu);
  w.key("mlockall");
  write_rt(w, s.mlock);
  w.key("timer_slack");
  write_rt(w, s.slack);
  w.end_object();
  w.key("service").begin_object();
  w.key("notify").value(s.service.notify);
  w.key("watchdog_timeout_ns").value(s.service.watchdog_timeout_ns);
  w.key("ping_interval_ns").value(s.service.ping_interval_ns);
  w.key("watchdog_pings").value(s.service.watchdog_pings);
  w.key("status_updates").value(s.service.status_updates);
  w.key("notify_failures").value(s.service.notify_failures);
  w.key("unhealthy_cycles").value(s.unhealthy_cycles);
  w.key("unhealthy_episodes").value(s.unhealthy_episodes);
  w.end_object();

  const RxChecker& rx = fw.rx();
  w.key("rx").begin_object();
  w.key("frames").value(rx.frames_checked());
  w.key("accepted").value(rx.total(RxResult::kAccepted));
  w.key("ignored").value(rx.frames_ignored());
  w.key("rejected").value(rx.frames_rejected());
  w.key("rejected_by_class");
  write_rejections(w, rx);
  w.key("cycles_with_backlog").value(fw.counters().cycles_with_backlog);
  w.key("frames_dropped_backlog").value(fw.counters().frames_dropped_backlog);
  w.key("frames_future_stamped").value(fw.counters().frames_future_stamped);
  w.end_object();

  const TxSendStats& ts = fw.tx_send_stats();
  w.key("tx").begin_object();
  w.key("sent").value(ts.sent);
  w.key("dropped").value(ts.dropped);
  w.key("not_active").value(ts.not_active);
  w.key("bus_fault").value(ts.bus_fault);
  w.key("invalid").value(ts.invalid);
  w.key("log_lines").value(txlog.lines());
  w.key("log_write_errors").value(txlog.write_errors());
  w.end_object();
  w.key("tx_guard");
  write_tx_guard(w, fw.port().car_command() ? fw.port_tx_guard().stats() : fw.tx_guard().stats());

  const hal::BusHealth& h = bus.health();
  w.key("bus").begin_object();
  w.key("spec").value(bus_spec);
  w.key("state").value(hal::to_string(h.state));
  w.key("rx_frames").value(h.counters.rx_frames);
  w.key("rx_dropped").value(h.counters.rx_dropped);
  w.key("tx_frames").value(h.counters.tx_frames);
  w.key("tx_dropped").value(h.counters.tx_dropped);
  w.key("tx_errors").value(h.counters.tx_errors);
  w.key("error_frames").value(h.counters.error_frames);
  w.key("reopens").value(h.counters.reopens);
  w.end_object();

  w.key("time_in_mode_s");
  write_time_in_mode(w, fw.counters(), 10'000'000);
  w.key("mode_transitions").value(fw.counters().mode_transitions);
  w.key("final_mode").value(core::to_string(fw.outputs().mode));
  w.key("faults_seen_cycles");
  write_faults_seen(w, fw.counters());
  w.end_object();
  return w.str();
}

}  // namespace latctl::app::fw
