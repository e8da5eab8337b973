// summary.json of a HIL run: `latctl sim`'s layout (same top-level keys, the shared "metrics" writer) plus what only
// a real-time run has: the plant's own timing and what it saw of the controller on the bus.
#include "latctl/hil/realtime_plant.hpp"
#include "latctl/sim/report.hpp"

namespace latctl::hil {

namespace {

void write_distribution(config::JsonWriter& w, const char* name, const TimeDistribution& d) {
  w.key(name).begin_object();
  w.key("count").value(d.count);
  w.key("p50_us").value(d.p50_us);
  w.key("p99_us").value(d.p99_us);
  w.key("max_us").value(d.max_us);
  w.end_object();
}

}  // namespace

std::string hil_summary_json(const RealtimePlantResult& r, const std::string& vehicle_name) {
  const sim::RunResult& run = r.run;
  const RealtimePlantStats& st = r.stats;
  config::JsonWriter w = sim::summary_writer();
  w.begin_object();
  w.key("scenario").value(run.scenario);
  w.key("controller").value(sim::to_string(run.controller));
  w.key("vehicle").value(vehicle_name);
  w.key("seed").value(run.seed);
  w.key("stress").value(run.stress);
  w.key("samples").value(static_cast<std::uint64_t>(run.summary.samples));
  w.key("duration_s").value(run.summary.duration_s);
  w.key("setup").value("hil");
  w.key("bus").value(r.bus_spec);
  w.key("metrics");
  sim::write_metrics(w, run.summary);
  w.key("stats").begin_object();
  w.key("controller_missing").value(r.controller_missing);
  w.key("stopped_early").value(st.stopped_early);
  // Scenario time 0 on the clock candump stamps with (CLOCK_REALTIME, integer ns: a double in %.10g would lose the
  // sub-second part): trace t + this = the candump -l time of the same instant.
  w.key("start_unix_ns").value(static_cast<std::uint64_t>(st.start_realtime_ns));
  w.key("controller_wait_s").value(st.controller_wait_s);
  w.key("controller_seen_before_start").value(st.controller_seen_before_start);
  w.key("frames_discarded_at_start").value(st.frames_discarded_at_start);
  w.key("cycles").value(st.ticks);
  w.key("wakes").value(st.wakes);
  w.key("late_ticks").value(st.late_ticks);
  w.key("missed_deadlines").value(st.missed_deadlines);
  write_distribution(w, "wake_latency", st.wake_latency);
  write_distribution(w, "tick_compute", st.tick_compute);
  write_distribution(w, "send_lateness", st.send_lateness);
  w.key("vehicle_frames_sent").value(st.frames_sent);
  w.key("vehicle_frames_saturated").value(st.frames_encoded.saturated_frames);
  w.key("vehicle_encode_failures").value(st.frames_encoded.encode_failures);
  w.key("vehicle_frames_send_dropped").value(st.frames_send_dropped);
  w.key("vehicle_frames_send_failed").value(st.frames_send_failed);
  w.key("eps_commands_accepted").value(st.controller_frames.commands);
  w.key("eps_commands_rejected")
      .value(st.controller_frames.bad_checksum + st.controller_frames.bad_length + st.controller_frames.bad_values);
  w.key("eps_counter_errors").value(st.controller_frames.counter_errors);
  w.key("status_frames_accepted").value(st.controller_frames.statuses);
  w.key("other_frames_ignored").value(st.controller_frames.ignored);
  w.key("commands_applied").value(st.commands_applied);
  w.key("commands_applied_late").value(st.commands_applied_late);
  w.key("first_command_s").value(st.first_command_s);
  w.key("max_command_gap_ms").value(st.max_command_gap_ms);
  w.key("wall_time_s").value(st.wall_time_s);
  w.end_object();
  w.end_object();
  return w.str();
}

}  // namespace latctl::hil
