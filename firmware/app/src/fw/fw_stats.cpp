// Exit statistics of latctl-fw.
#include "fw_stats.hpp"

#include <cstdio>
#include <ostream>

#include "latctl/app/fw_report.hpp"

namespace latctl::app::fw {

namespace {

JsonObject distribution(const LatencyHistogram& h) {
  JsonObject o;
  o.add("count", h.count());
  o.add("min", h.min());
  o.add("p50", h.quantile(0.5));
  o.add("p99", h.quantile(0.99));
  o.add("p99_9", h.quantile(0.999));
  o.add("max", h.max());
  o.add("mean", h.mean());
  return o;
}

JsonObject rt_json(const RtReport& r) {
  JsonObject o;
  o.add("requested", r.requested);
  o.add("ok", r.requested && r.status.ok);
  o.add("errno", r.status.err);
  o.add("message", r.status.message);
  return o;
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
  JsonObject o;
  o.add("latctl_fw_stats", 1);
  o.add("stop_reason", s.stop_reason);
  if (!s.stop_signal.empty()) o.add("stop_signal", s.stop_signal);
  o.add("cycles", s.cycles);
  o.add("overruns", s.overruns);
  o.add("missed_deadlines", s.missed_deadlines);
  o.add("duration_s", s.duration_s);
  o.add("period_ns", fw.period_ns());
  o.add("wakeup_latency_ns", distribution(s.wakeup));
  o.add("compute_ns", distribution(s.compute));
  JsonObject rt;
  rt.add("priority", rt_json(s.priority));
  rt.add("cpu", rt_json(s.cpu));
  rt.add("mlockall", rt_json(s.mlock));
  rt.add("timer_slack", rt_json(s.slack));
  o.add("rt", rt);
  JsonObject sv;
  sv.add("notify", s.service.notify);
  sv.add("watchdog_timeout_ns", s.service.watchdog_timeout_ns);
  sv.add("ping_interval_ns", s.service.ping_interval_ns);
  sv.add("watchdog_pings", s.service.watchdog_pings);
  sv.add("status_updates", s.service.status_updates);
  sv.add("notify_failures", s.service.notify_failures);
  sv.add("unhealthy_cycles", s.unhealthy_cycles);
  sv.add("unhealthy_episodes", s.unhealthy_episodes);
  o.add("service", sv);

  const RxChecker& rx = fw.rx();
  JsonObject rxo;
  rxo.add("frames", rx.frames_checked());
  rxo.add("accepted", rx.total(RxResult::kAccepted));
  rxo.add("ignored", rx.frames_ignored());
  rxo.add("rejected", rx.frames_rejected());
  rxo.add("rejected_by_class", rejections_json(rx));
  rxo.add("cycles_with_backlog", fw.counters().cycles_with_backlog);
  rxo.add("frames_dropped_backlog", fw.counters().frames_dropped_backlog);
  rxo.add("frames_future_stamped", fw.counters().frames_future_stamped);
  o.add("rx", rxo);

  const TxSendStats& ts = fw.tx_send_stats();
  JsonObject txo;
  txo.add("sent", ts.sent);
  txo.add("dropped", ts.dropped);
  txo.add("not_active", ts.not_active);
  txo.add("bus_fault", ts.bus_fault);
  txo.add("invalid", ts.invalid);
  txo.add("log_lines", txlog.lines());
  txo.add("log_write_errors", txlog.write_errors());
  o.add("tx", txo);
  o.add("tx_guard", tx_guard_json(fw.tx_guard().stats()));

  const hal::BusHealth& h = bus.health();
  JsonObject b;
  b.add("spec", bus_spec);
  b.add("state", hal::to_string(h.state));
  b.add("rx_frames", h.counters.rx_frames);
  b.add("rx_dropped", h.counters.rx_dropped);
  b.add("tx_frames", h.counters.tx_frames);
  b.add("tx_dropped", h.counters.tx_dropped);
  b.add("tx_errors", h.counters.tx_errors);
  b.add("error_frames", h.counters.error_frames);
  b.add("reopens", h.counters.reopens);
  o.add("bus", b);

  o.add("time_in_mode_s", time_in_mode_json(fw.counters(), 10'000'000));
  o.add("mode_transitions", fw.counters().mode_transitions);
  o.add("final_mode", core::to_string(fw.outputs().mode));
  o.add("faults_seen_cycles", faults_seen_json(fw.counters()));
  return o.str();
}

}  // namespace latctl::app::fw
