// Trace replay on the trace's clock.
#include "latctl/app/replay.hpp"

#include <deque>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string_view>

#include "latctl/app/fw_report.hpp"
#include "latctl/app/latctl_rx.hpp"
#include "latctl/app/queue_bus.hpp"
#include "latctl/config/toml_section.hpp"
#include "latctl/hal/candump.hpp"

namespace latctl::app {

namespace cd = hal::candump;

namespace {

// A recorded frame of latctl's own command id: what the recorded controller sent. Replay recomputes it (and compares
// nothing against it), as a process replay feeds a process its inputs only. A live latctl-fw that receives this id
// from the bus, by contrast, sees another node sending it: the relay-malfunction fault of the RX checks.
bool is_own_command(const hal::CanFrame& f, const Port& port) noexcept {
  if (f.error || f.extended || f.bus != 0) return false;
  for (const std::uint32_t id : port.own_ids()) {
    if (id == f.id) return true;
  }
  return false;
}

}  // namespace

std::vector<std::string> replay_bus_interfaces(const FwConfig& cfg, const Port& port,
                                               const std::string& interface_filter) {
  const std::string name(port.port_name());
  if (cfg.interfaces.empty()) {
    if (port.bus_count > 1) {
      throw config::ConfigError(cfg.path + ": the port " + name +
                                " has several buses: [firmware] interfaces must name the log interface of each");
    }
    return {};
  }
  if (!interface_filter.empty()) {
    throw config::ConfigError(cfg.path + ": [firmware] interfaces names the log interface of each bus of the port " +
                              name + "; an interface filter ('" + interface_filter +
                              "') would drop the others: give one or the other");
  }
  return cfg.interfaces;
}

ReplaySummary run_replay(FwCycle& fw, const ReplayOptions& o) {
  const std::int64_t period_ns = fw.period_ns();
  if (period_ns <= 0) throw std::invalid_argument("replay period must be > 0");
  ReplaySummary s;
  s.input = o.in;
  cd::LogReader reader(o.in, cd::BadLinePolicy::kThrow);
  std::optional<cd::LogWriter> writer;
  if (!o.out.empty()) writer.emplace(o.out);
  const auto max_gap_ns = static_cast<std::int64_t>(o.max_gap_s * 1e9);

  const LoopReport loop{};  // a trace has no wake-ups: the loop fields stay 0
  QueueBus bus("replay");   // drained by FwCycle::run() as a socket is: the same RX limit and drop policy
  (void)bus.open();
  (void)bus.activate();
  const auto cycle = [&](std::int64_t now_ns) -> const TxFrames& {
    fw.run(bus, now_ns, loop, 0);
    return fw.tx_frames();
  };
  const auto emit = [&](std::int64_t tick_ns, const TxFrames& tx) {
    if (o.on_cycle) o.on_cycle(tick_ns, fw);
    if (!fw.transmits()) return;  // a receive-only port sends nothing
    if (fw.port().car_command()) {
      if (!tx.car_command_due) return;
      if (writer) writer->write(tx.car_command, o.tx_interface);
      ++s.frames_out;
      return;
    }
    if (writer) {
      writer->write(tx.steering_command, o.tx_interface);
      writer->write(tx.status, o.tx_interface);
      writer->write(tx.safety, o.tx_interface);
    }
    s.frames_out += 3;
  };

  cd::LogView rec;  // zero-copy: the interface name points into the reader's buffer
  const std::string_view filter = o.interface_filter;
  bool started = false;
  std::int64_t tick = 0;
  std::int64_t previous_ns = 0;
  while (reader.next(rec)) {
    ++s.frames_in;
    const std::int64_t t = rec.frame.timestamp_ns;
    if (!started) {
      started = true;
      s.first_ns = t;
      fw.start(t);
      tick = t;
    } else if (t < previous_ns) {
      ++s.frames_out_of_order;
    }
    if (t > previous_ns || s.frames_in == 1) previous_ns = t;
    if (t - tick > max_gap_ns) {
      throw std::runtime_error(reader.file_name() + ":" + std::to_string(rec.line) + ": the trace is silent for " +
                               std::to_string(static_cast<double>(t - tick) * 1e-9) +
                               " s before this frame (more than max_gap_s = " + std::to_string(o.max_gap_s) + ")");
    }
    // Every tick before this frame's time is a cycle that has seen everything up to it.
    while (t > tick) {
      emit(tick, cycle(tick));
      tick += period_ns;
    }
    if (!filter.empty() && rec.interface_name != filter) {
      ++s.frames_other_interface;
      continue;
    }
    hal::CanFrame frame = rec.frame;
    if (!o.bus_interfaces.empty()) {
      // A port on several buses: each interface of the log is one of its buses, any other is not the node's.
      std::size_t b = 0;
      while (b < o.bus_interfaces.size() && rec.interface_name != o.bus_interfaces[b]) ++b;
      if (b == o.bus_interfaces.size()) {
        ++s.frames_other_interface;
        continue;
      }
      frame.bus = static_cast<std::uint8_t>(b);
    }
    if (is_own_command(frame, fw.port())) {
      ++s.frames_own_command;
      continue;
    }
    bus.push(frame);
  }
  if (started) {
    emit(tick, cycle(tick));  // the cycle that consumes the last frames
    s.last_ns = previous_ns;
  }
  if (writer) writer->flush();
  const RxChecker& rx = fw.rx();
  s.frames_ignored = rx.frames_ignored() + s.frames_other_interface + s.frames_own_command;
  s.frames_rejected = rx.frames_rejected();
  s.frames_accepted = rx.total(RxResult::kAccepted);
  return s;
}

void write_replay_summary(config::JsonWriter& w, const ReplaySummary& s, const FwCycle& fw) {
  const std::int64_t period_ns = fw.period_ns();
  const CycleCounters& c = fw.counters();
  w.begin_object();
  w.key("input").value(s.input);
  w.key("cycles").value(c.cycles);
  w.key("frames_in").value(s.frames_in);
  w.key("frames_ignored").value(s.frames_ignored);
  w.key("frames_rejected").value(s.frames_rejected);
  w.key("frames_accepted").value(s.frames_accepted);
  w.key("frames_out").value(s.frames_out);
  w.key("frames_other_interface").value(s.frames_other_interface);
  w.key("frames_own_command").value(s.frames_own_command);
  w.key("frames_out_of_order").value(s.frames_out_of_order);
  w.key("frames_dropped_backlog").value(c.frames_dropped_backlog);
  w.key("cycles_with_backlog").value(c.cycles_with_backlog);
  w.key("trace_duration_s").value(static_cast<double>(s.last_ns - s.first_ns) / 1e9);
  w.key("rejected_by_class");
  write_rejections(w, fw.rx());
  w.key("time_in_mode_s");
  write_time_in_mode(w, c, period_ns);
  w.key("mode_transitions").value(c.mode_transitions);
  w.key("final_mode").value(core::to_string(fw.outputs().mode));
  w.key("faults_seen_cycles");
  write_faults_seen(w, c);
  w.key("port").value(fw.port().port_name());
  w.key("transmits").value(fw.transmits());
  w.key("rx_messages");
  write_per_message(w, fw.rx(), fw.port());
  w.key("lane_assembly").begin_object();
  w.key("left_pairs").value(fw.store().lane_stats(true).pairs);
  w.key("left_unpaired").value(fw.store().lane_stats(true).unpaired);
  w.key("right_pairs").value(fw.store().lane_stats(false).pairs);
  w.key("right_unpaired").value(fw.store().lane_stats(false).unpaired);
  w.end_object();
  const TxEncodeStats& tx = fw.tx_encoder().stats();
  w.key("tx").begin_object();
  w.key("command_encode_failures").value(tx.command_encode_failures);
  w.key("command_saturations").value(tx.command_saturations);
  w.key("status_saturations").value(tx.status_saturations);
  w.end_object();
  w.key("tx_guard");
  write_tx_guard(w, fw.port().car_command() ? fw.port_tx_guard().stats() : fw.tx_guard().stats());
  if (fw.port().car_command()) {
    const PortTxStats& p = fw.port_tx().stats();
    w.key("car_command").begin_object();
    w.key("message").value(fw.port().tx_message.message.name.data());
    w.key("kind").value(fw.port().tx == PortTxKind::kAngle ? "angle" : "torque");
    w.key("frames").value(p.frames);
    w.key("requesting").value(p.requesting);
    w.key("limited").value(p.limited);
    w.key("measured_limited").value(p.measured_limited);
    w.key("encode_failures").value(p.encode_failures);
    w.key("released_no_measured").value(p.release_no_measured);
    w.end_object();
  }
  w.end_object();
}

std::string replay_summary_json(const ReplaySummary& s, const FwCycle& fw) {
  config::JsonWriter w = report_writer();
  write_replay_summary(w, s, fw);
  return w.str();
}

}  // namespace latctl::app
