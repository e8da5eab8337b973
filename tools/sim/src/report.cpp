// summary.json and the run directory.
#include "latctl/sim/report.hpp"

#include <filesystem>
#include <stdexcept>

namespace latctl::sim {

config::JsonWriter summary_writer() {
  return config::JsonWriter(config::JsonWriter::Layout::kIndented, config::JsonWriter::Numbers::kTenDigits);
}

void write_metrics(config::JsonWriter& w, const Summary& s) {
  w.begin_object();
  w.key("max_abs_lateral_error_m").value(s.max_abs_lateral_error_m);
  w.key("rms_lateral_error_m").value(s.rms_lateral_error_m);
  w.key("steady_state_lateral_error_m").value(s.steady_state_lateral_error_m);
  w.key("steady_state_mean_lateral_error_m").value(s.steady_state_mean_lateral_error_m);
  w.key("settle_time_s").value(s.settle_time_s);
  w.key("overshoot_m").value(s.overshoot_m);
  w.key("final_abs_lateral_error_m").value(s.final_abs_lateral_error_m);
  w.key("max_abs_heading_error_rad").value(s.max_abs_heading_error_rad);
  w.key("max_lateral_accel_mps2").value(s.max_lateral_accel_mps2);
  w.key("max_lateral_jerk_mps3").value(s.max_lateral_jerk_mps3);
  w.key("max_swa_rate_deg_s").value(s.max_swa_rate_deg_s);
  w.key("limit_violations").value(s.limit_violations);
  w.key("angle_violations").value(s.angle_violations);
  w.key("rate_violations").value(s.rate_violations);
  w.key("command_jumps").value(s.command_jumps);
  w.key("max_command_step_deg").value(s.max_command_step_deg);
  w.key("active_fraction").value(s.active_fraction);
  w.key("mode_sequence").begin_array();
  for (core::Mode m : mode_sequence(s)) w.value(core::to_string(m));
  w.end_array();
  w.key("mode_transitions").begin_array();
  for (const ModeChange& m : s.mode_transitions) {
    w.begin_object().key("t_s").value(m.t_s).key("mode").value(core::to_string(m.mode)).end_object();
  }
  w.end_array();
  w.end_object();
}

std::string summary_json(const RunResult& r, const std::string& vehicle_name) {
  config::JsonWriter w = summary_writer();
  w.begin_object();
  w.key("scenario").value(r.scenario);
  w.key("controller").value(to_string(r.controller));
  w.key("vehicle").value(vehicle_name);
  w.key("seed").value(r.seed);
  w.key("stress").value(r.stress);
  w.key("samples").value(static_cast<std::uint64_t>(r.summary.samples));
  w.key("duration_s").value(r.summary.duration_s);
  w.key("metrics");
  write_metrics(w, r.summary);
  const RunStats& st = r.stats;
  w.key("stats").begin_object();
  w.key("cycles").value(st.cycles);
  w.key("bus_frames").value(st.bus_frames);
  w.key("vehicle_frames_sent").value(st.vehicle_tx.frames);
  w.key("vehicle_frames_saturated").value(st.vehicle_tx.saturated_frames);
  w.key("vehicle_encode_failures").value(st.vehicle_tx.encode_failures);
  w.key("controller_rx_frames").value(st.ecu_rx.frames);
  w.key("controller_rx_accepted").value(st.ecu_rx.accepted);
  w.key("controller_rx_rejected").value(st.ecu_rx.rejected);
  w.key("controller_rx_ignored").value(st.ecu_rx.ignored);
  w.key("controller_rx_backlog_cycles").value(st.ecu_rx.cycles_with_backlog);
  w.key("estimator_frames").value(st.estimator_frames);
  w.key("estimator_mean_nis").value(st.estimator_mean_nis);
  w.key("eps_commands_accepted").value(st.ecu_frames.commands);
  w.key("eps_commands_rejected")
      .value(st.ecu_frames.bad_checksum + st.ecu_frames.bad_length + st.ecu_frames.bad_values);
  w.key("eps_counter_errors").value(st.ecu_frames.counter_errors);
  if (r.controller == ControllerKind::kApollo) {
    w.key("apollo_riccati_solves").value(st.apollo.solves);
    w.key("apollo_riccati_unconverged").value(st.apollo.unconverged);
    w.key("apollo_riccati_max_iterations").value(st.apollo.max_iterations_used);
    w.key("apollo_model_failures").value(st.apollo.failed);
  }
  w.key("wall_time_s").value(st.wall_time_s);
  w.end_object();
  w.end_object();
  return w.str();
}

void write_run(const std::string& dir, const RunResult& r, const std::string& vehicle_name,
               config::StagedFiles& staged) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create directory: " + ec.message());
  write_trace_csv(dir + "/trace.csv", r.trace, staged);
  staged.stage_text(dir + "/summary.json", summary_json(r, vehicle_name));
}

}  // namespace latctl::sim
