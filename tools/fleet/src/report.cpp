// The merged report of corpus-replay folders.
#include "latctl/fleet/report.hpp"

#include <cstdio>
#include <map>
#include <optional>
#include <set>

#include "latctl/app/fw_report.hpp"
#include "latctl/config/toml_section.hpp"
#include "latctl/fleet/manifest.hpp"
#include "summary_reader.hpp"

namespace latctl::fleet {

namespace {

using detail::TraceFiles;

// The modes in the firmware's order (core::Mode); a name outside the list is kept, after them, in name order.
const std::vector<std::string> kModes = {"OFF", "STANDBY", "ACTIVE", "RAMP_OUT", "FAULT"};

struct Sums {
  std::size_t traces = 0;
  std::size_t ok = 0;
  std::size_t failed = 0;
  double duration_s = 0.0;
  std::uint64_t cycles = 0;
  std::uint64_t frames_in = 0;
  std::uint64_t frames_accepted = 0;
  std::uint64_t frames_rejected = 0;
  std::uint64_t frames_ignored = 0;
  std::uint64_t frames_out = 0;
  std::uint64_t frames_out_of_order = 0;
  std::uint64_t mode_transitions = 0;
  std::uint64_t command_saturations = 0;
  std::uint64_t command_encode_failures = 0;
  std::optional<std::uint64_t> guard_interventions;      // absent until a summary carries it
  std::map<std::string, std::uint64_t> guard_by_reason;  // replay.tx_guard.by_reason where present
  std::map<std::string, std::uint64_t> rejected_by_class;
  std::map<std::string, double> time_in_mode_s;
  std::map<std::string, std::uint64_t> fault_cycles;
  std::map<std::string, std::uint64_t> fault_traces;
  std::map<std::string, std::uint64_t> final_mode;
};

std::vector<std::string> object_keys(const TraceFiles& t, const std::vector<std::string>& path) {
  std::vector<std::string> keys;
  if (!detail::has(t, path)) return keys;
  const nlohmann::json* j = &t.summary["replay"];
  std::string name = "replay";
  for (const std::string& k : path) {
    j = &(*j)[k];
    name += "." + k;
  }
  const nlohmann::json& o = *j;
  if (!o.is_object()) throw config::ConfigError(t.summary_path + ": key \"" + name + "\": expected an object");
  for (auto it = o.begin(); it != o.end(); ++it) keys.push_back(it.key());
  return keys;  // nlohmann's object is a std::map: sorted
}

void add(Sums& s, const TraceFiles& t) {
  ++s.traces;
  if (!detail::ok(t)) {
    ++s.failed;
    return;
  }
  ++s.ok;
  s.duration_s += detail::number_at(t, {"trace_duration_s"});
  s.cycles += detail::count_at(t, {"cycles"});
  s.frames_in += detail::count_at(t, {"frames_in"});
  s.frames_accepted += detail::count_at(t, {"frames_accepted"});
  s.frames_rejected += detail::count_at(t, {"frames_rejected"});
  s.frames_ignored += detail::count_at(t, {"frames_ignored"});
  s.frames_out += detail::count_at(t, {"frames_out"});
  s.frames_out_of_order += detail::count_at(t, {"frames_out_of_order"});
  s.mode_transitions += detail::count_at(t, {"mode_transitions"});
  s.command_saturations += detail::count_at(t, {"tx", "command_saturations"});
  s.command_encode_failures += detail::count_at(t, {"tx", "command_encode_failures"});
  if (detail::has(t, {"tx_guard", "interventions"})) {
    s.guard_interventions = s.guard_interventions.value_or(0) + detail::count_at(t, {"tx_guard", "interventions"});
  }
  for (const std::string& k : object_keys(t, {"tx_guard", "by_reason"})) {
    s.guard_by_reason[k] += detail::count_at(t, {"tx_guard", "by_reason", k});
  }
  for (const std::string& k : object_keys(t, {"rejected_by_class"})) {
    s.rejected_by_class[k] += detail::count_at(t, {"rejected_by_class", k});
  }
  for (const std::string& k : object_keys(t, {"time_in_mode_s"})) {
    s.time_in_mode_s[k] += detail::number_at(t, {"time_in_mode_s", k});
  }
  for (const std::string& k : object_keys(t, {"faults_seen_cycles"})) {
    const std::uint64_t n = detail::count_at(t, {"faults_seen_cycles", k});
    s.fault_cycles[k] += n;
    if (n > 0) ++s.fault_traces[k];
  }
  if (detail::has(t, {"final_mode"})) {
    const nlohmann::json& m = t.summary["replay"]["final_mode"];
    if (!m.is_string()) throw config::ConfigError(t.summary_path + ": key \"replay.final_mode\": expected a string");
    ++s.final_mode[m.get<std::string>()];
  }
}

std::vector<std::string> modes_in(const std::map<std::string, double>& m) {
  std::vector<std::string> out = kModes;
  for (const auto& [k, v] : m) {
    bool known = false;
    for (const auto& x : kModes) known = known || x == k;
    if (!known) out.push_back(k);
  }
  return out;
}

template <typename V>
void write_map(config::JsonWriter& w, const std::map<std::string, V>& m) {
  w.begin_object();
  for (const auto& [k, v] : m) w.key(k).value(v);
  w.end_object();
}

void write_modes(config::JsonWriter& w, const std::map<std::string, double>& m) {
  w.begin_object();
  for (const std::string& k : modes_in(m)) {
    const auto it = m.find(k);
    w.key(k).value(it == m.end() ? 0.0 : it->second);
  }
  w.end_object();
}

// An optional count: null while no summary carried it.
void write_count(config::JsonWriter& w, const std::optional<std::uint64_t>& n) {
  if (n) {
    w.value(*n);
  } else {
    w.null();
  }
}

void write_sums(config::JsonWriter& w, const Sums& s) {
  w.begin_object();
  w.key("traces").value(static_cast<std::uint64_t>(s.traces));
  w.key("ok").value(static_cast<std::uint64_t>(s.ok));
  w.key("failed").value(static_cast<std::uint64_t>(s.failed));
  w.key("trace_duration_s").value(s.duration_s);
  w.key("driving_hours").value(s.duration_s / 3600.0);
  w.key("cycles").value(s.cycles);
  w.key("frames_in").value(s.frames_in);
  w.key("frames_accepted").value(s.frames_accepted);
  w.key("frames_rejected").value(s.frames_rejected);
  w.key("frames_ignored").value(s.frames_ignored);
  w.key("frames_out").value(s.frames_out);
  w.key("frames_out_of_order").value(s.frames_out_of_order);
  w.key("rejected_by_class");
  write_map(w, s.rejected_by_class);
  w.key("time_in_mode_s");
  write_modes(w, s.time_in_mode_s);
  w.key("mode_transitions").value(s.mode_transitions);
  w.key("final_mode");
  write_map(w, s.final_mode);
  w.key("faults_seen_cycles");
  write_map(w, s.fault_cycles);
  w.key("faults_seen_traces");
  write_map(w, s.fault_traces);
  w.key("limit_guard").begin_object();
  w.key("command_saturations").value(s.command_saturations);
  w.key("command_encode_failures").value(s.command_encode_failures);
  w.key("tx_guard_interventions");
  write_count(w, s.guard_interventions);
  w.key("tx_guard_by_reason");
  write_map(w, s.guard_by_reason);
  w.end_object();
  w.end_object();
}

std::string tags_of(const TraceFiles& t) {
  std::string s;
  if (t.summary.contains("tags") && t.summary["tags"].is_array()) {
    for (const auto& tag : t.summary["tags"]) {
      if (!tag.is_string()) throw config::ConfigError(t.summary_path + ": key \"tags\": expected strings");
      s += (s.empty() ? "" : ";") + tag.get<std::string>();
    }
  }
  return s;
}

std::string str_field(const TraceFiles& t, const char* key) {
  return t.summary.contains(key) && t.summary[key].is_string() ? t.summary[key].get<std::string>() : std::string();
}

// Markdown: a table cell cannot hold '|' or a newline.
std::string cell(std::string s) {
  for (char& c : s) {
    if (c == '|' || c == '\n' || c == '\r') c = ' ';
  }
  return s;
}

// Fixed decimals (Markdown only; the JSON has the exact values).
std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string u(std::uint64_t v) { return std::to_string(v); }

void check_against_manifest(const std::map<std::string, TraceFiles>& traces, const std::string& path) {
  const Manifest m = read_manifest(path);
  std::set<std::string> listed;
  std::vector<std::string> missing;
  std::vector<std::string> extra;
  for (const ManifestEntry& e : m.entries) {
    listed.insert(e.id);
    if (traces.count(e.id) == 0) missing.push_back(e.id);
  }
  for (const auto& [id, t] : traces) {
    if (listed.count(id) == 0) extra.push_back(t.summary_path);
  }
  if (missing.empty() && extra.empty()) return;
  const auto some = [](const std::vector<std::string>& v) {
    std::string s;
    for (std::size_t i = 0; i < v.size() && i < 10; ++i) s += (i ? ", " : "") + v[i];
    return s + (v.size() > 10 ? ", ..." : "");
  };
  std::string why = path + ": ";
  if (!missing.empty()) {
    why += std::to_string(missing.size()) + " traces have no summary in the folders (" + some(missing) + ")";
  }
  if (!missing.empty() && !extra.empty()) why += "; ";
  if (!extra.empty()) {
    why += std::to_string(extra.size()) + " summaries are of traces it does not list (" + some(extra) + ")";
  }
  throw config::ConfigError(why);
}

}  // namespace

Report build_report(const std::vector<std::string>& dirs, const std::string& manifest) {
  const std::map<std::string, TraceFiles> traces = detail::read_summaries(dirs);
  if (!manifest.empty()) check_against_manifest(traces, manifest);
  Sums total;
  std::map<std::string, Sums> by_tag;
  config::JsonWriter per_trace = app::report_writer();
  per_trace.begin_array();
  config::JsonWriter failures = app::report_writer();
  failures.begin_array();
  std::string md_traces;
  std::string md_failures;
  for (const auto& [id, t] : traces) {  // id order
    add(total, t);
    if (t.summary.contains("tags") && t.summary["tags"].is_array()) {
      for (const auto& tag : t.summary["tags"]) {
        if (tag.is_string()) add(by_tag[tag.get<std::string>()], t);
      }
    }
    Sums one;
    add(one, t);
    config::JsonWriter& row = per_trace;  // each row is the next element of the per_trace array
    row.begin_object();
    row.key("id").value(id);
    row.key("trace").value(str_field(t, "trace"));
    row.key("config").value(str_field(t, "config"));
    row.key("tags").value(tags_of(t));
    row.key("status").value(str_field(t, "status"));
    if (detail::ok(t)) {
      row.key("trace_duration_s").value(one.duration_s);
      row.key("cycles").value(one.cycles);
      row.key("frames_in").value(one.frames_in);
      row.key("frames_rejected").value(one.frames_rejected);
      row.key("rejected_by_class");
      write_map(row, one.rejected_by_class);
      row.key("time_in_mode_s");
      write_modes(row, one.time_in_mode_s);
      row.key("mode_transitions").value(one.mode_transitions);
      row.key("final_mode").value(one.final_mode.empty() ? std::string() : one.final_mode.begin()->first);
      row.key("faults_seen_cycles");
      write_map(row, one.fault_cycles);
      row.key("command_saturations").value(one.command_saturations);
      row.key("tx_guard_interventions");
      write_count(row, one.guard_interventions);
      const double active = one.time_in_mode_s.count("ACTIVE") ? one.time_in_mode_s.at("ACTIVE") : 0.0;
      std::string faults;
      for (const auto& [k, v] : one.fault_cycles) faults += (faults.empty() ? "" : ", ") + k + " " + u(v);
      md_traces += "| " + cell(id) + " | ok | " + fixed(one.duration_s, 2) + " | " + u(one.frames_in) + " | " +
                   u(one.frames_rejected) + " | " + fixed(active, 2) + " | " + u(one.mode_transitions) + " | " +
                   cell(one.final_mode.empty() ? "" : one.final_mode.begin()->first) + " | " +
                   u(one.command_saturations) + " | " +
                   (one.guard_interventions ? u(*one.guard_interventions) : "n/a") + " | " + cell(faults) + " |\n";
    } else {
      const std::string error = str_field(t, "error");
      row.key("error").value(error);
      failures.begin_object();
      failures.key("id").value(id);
      failures.key("trace").value(str_field(t, "trace"));
      failures.key("error").value(error);
      failures.end_object();
      md_failures += "- `" + cell(id) + "` (" + cell(str_field(t, "trace")) + "): " + cell(error) + "\n";
      md_traces += "| " + cell(id) + " | **failed** | | | | | | | | | |\n";
    }
    row.end_object();
  }
  per_trace.end_array();
  failures.end_array();
  config::JsonWriter root = app::report_writer();
  root.begin_object();
  root.key("report").value("latctl corpus replay");
  root.key("totals");
  write_sums(root, total);
  root.key("failures").raw(failures.str());
  root.key("by_tag").begin_object();
  for (const auto& [tag, s] : by_tag) {
    root.key(tag);
    write_sums(root, s);
  }
  root.end_object();
  root.key("per_trace").raw(per_trace.str());
  root.end_object();

  Report r;
  r.traces = total.traces;
  r.failed = total.failed;
  r.json = root.str() + "\n";

  std::string md = "# Corpus replay report\n\n";
  md += u(total.traces) + " traces: " + u(total.ok) + " replayed, " + u(total.failed) + " failed; " +
        fixed(total.duration_s / 3600.0, 3) + " h of driving (" + fixed(total.duration_s, 1) + " s), " +
        u(total.cycles) + " cycles.\n\n";
  md += "## Frames\n\n| in | accepted | rejected | ignored | out of order | sent |\n|---:|---:|---:|---:|---:|---:|\n";
  md += "| " + u(total.frames_in) + " | " + u(total.frames_accepted) + " | " + u(total.frames_rejected) + " | " +
        u(total.frames_ignored) + " | " + u(total.frames_out_of_order) + " | " + u(total.frames_out) + " |\n\n";
  md += "## Rejections by class\n\n";
  if (total.rejected_by_class.empty()) {
    md += "None.\n\n";
  } else {
    md += "| class | frames |\n|---|---:|\n";
    for (const auto& [k, v] : total.rejected_by_class) md += "| " + cell(k) + " | " + u(v) + " |\n";
    md += "\n";
  }
  md += "## Time in each mode\n\n| mode | s | share |\n|---|---:|---:|\n";
  double all_modes = 0.0;
  for (const auto& [k, v] : total.time_in_mode_s) all_modes += v;
  for (const std::string& k : modes_in(total.time_in_mode_s)) {
    const double v = total.time_in_mode_s.count(k) ? total.time_in_mode_s.at(k) : 0.0;
    md += "| " + cell(k) + " | " + fixed(v, 2) + " | " +
          (all_modes > 0.0 ? fixed(100.0 * v / all_modes, 1) + " %" : std::string("-")) + " |\n";
  }
  md += "\n" + u(total.mode_transitions) + " mode transitions. Final mode: ";
  std::string finals;
  for (const auto& [k, v] : total.final_mode) finals += (finals.empty() ? "" : ", ") + k + " " + u(v);
  md += (finals.empty() ? "-" : finals) + ".\n\n";
  md += "## Faults seen\n\n";
  if (total.fault_cycles.empty()) {
    md += "None.\n\n";
  } else {
    md += "| fault bit | cycles | traces |\n|---|---:|---:|\n";
    for (const auto& [k, v] : total.fault_cycles) {
      md += "| " + cell(k) + " | " + u(v) + " | " + u(total.fault_traces[k]) + " |\n";
    }
    md += "\n";
  }
  md += "## Limit guard\n\n| command saturations | encode failures | TX guard interventions |\n|---:|---:|---:|\n";
  md += "| " + u(total.command_saturations) + " | " + u(total.command_encode_failures) + " | " +
        (total.guard_interventions ? u(*total.guard_interventions) : std::string("n/a (no summary reports tx_guard)")) +
        " |\n\n";
  if (!total.guard_by_reason.empty()) {
    md += "| TX guard reason | frames replaced |\n|---|---:|\n";
    for (const auto& [k, v] : total.guard_by_reason) md += "| " + cell(k) + " | " + u(v) + " |\n";
    md += "\n";
  }
  md += "## Failures\n\n" + (md_failures.empty() ? std::string("None.\n") : md_failures) + "\n";
  md += "## By tag\n\n";
  if (by_tag.empty()) {
    md += "No tags.\n\n";
  } else {
    md += "| tag | traces | failed | h | rejected | ACTIVE s | transitions |\n|---|---:|---:|---:|---:|---:|---:|\n";
    for (const auto& [tag, s] : by_tag) {
      const double active = s.time_in_mode_s.count("ACTIVE") ? s.time_in_mode_s.at("ACTIVE") : 0.0;
      md += "| " + cell(tag) + " | " + u(s.traces) + " | " + u(s.failed) + " | " + fixed(s.duration_s / 3600.0, 3) +
            " | " + u(s.frames_rejected) + " | " + fixed(active, 2) + " | " + u(s.mode_transitions) + " |\n";
    }
    md += "\n";
  }
  md +=
      "## Per trace\n\n| id | status | s | frames | rejected | ACTIVE s | transitions | final | saturations | "
      "guard | faults (cycles) |\n|---|---|---:|---:|---:|---:|---:|---|---:|---:|---|\n";
  md += md_traces;
  r.markdown = md;
  return r;
}

}  // namespace latctl::fleet
