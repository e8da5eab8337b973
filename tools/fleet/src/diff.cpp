// The diff of two corpus replays.
#include "latctl/fleet/diff.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <span>
#include <vector>

#include "latctl/app/fw_report.hpp"
#include "latctl/config/toml_section.hpp"
#include "latctl/dbc/latctl_messages.hpp"
#include "latctl/fleet/fleet_replay.hpp"
#include "latctl/hal/candump.hpp"
#include "summary_reader.hpp"

namespace latctl::fleet {

namespace {

namespace fs = std::filesystem;
namespace msg = dbc::latctl_if;
using detail::TraceFiles;

struct Frame {
  hal::CanFrame f;
  std::string iface;
  std::size_t cycle = 0;  // index of its timestamp among the log's distinct timestamps
};

std::vector<Frame> read_log(const std::string& path) {
  std::vector<Frame> out;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw config::ConfigError(path + ": missing (the summary says ok)");
  try {
    hal::candump::LogReader r(path);
    hal::candump::LogRecord rec;
    std::size_t cycle = 0;
    while (r.next(rec)) {
      if (!out.empty() && rec.frame.timestamp_ns != out.back().f.timestamp_ns) ++cycle;
      out.push_back({rec.frame, rec.interface_name, cycle});
    }
  } catch (const hal::candump::CandumpError& e) {
    throw config::ConfigError(e.what());
  }
  return out;
}

bool same(const Frame& a, const Frame& b) {
  if (a.f.timestamp_ns != b.f.timestamp_ns || a.f.id != b.f.id || a.f.len != b.f.len || a.iface != b.iface ||
      a.f.extended != b.f.extended || a.f.remote != b.f.remote || a.f.error != b.f.error || a.f.fd != b.f.fd) {
    return false;
  }
  for (std::size_t i = 0; i < a.f.len; ++i) {
    if (a.f.data[i] != b.f.data[i]) return false;
  }
  return true;
}

std::optional<msg::SteeringCommand> command_of(const Frame& x) {
  if (x.f.extended || x.f.id != msg::SteeringCommand::kId) return std::nullopt;
  msg::SteeringCommand c;
  if (!msg::decode(std::span<const std::uint8_t>(x.f.data.data(), x.f.len), c).ok()) return std::nullopt;
  return c;
}

std::optional<msg::LatctlStatus> status_of(const Frame& x) {
  if (x.f.extended || x.f.id != msg::LatctlStatus::kId) return std::nullopt;
  msg::LatctlStatus s;
  if (!msg::decode(std::span<const std::uint8_t>(x.f.data.data(), x.f.len), s).ok()) return std::nullopt;
  return s;
}

const char* mode_name(msg::LatctlStatus::Mode m) {
  switch (m) {
    case msg::LatctlStatus::Mode::kOff: return "OFF";
    case msg::LatctlStatus::Mode::kStandby: return "STANDBY";
    case msg::LatctlStatus::Mode::kActive: return "ACTIVE";
    case msg::LatctlStatus::Mode::kRampOut: return "RAMP_OUT";
    case msg::LatctlStatus::Mode::kFault: return "FAULT";
  }
  return "?";
}

std::string seconds(std::int64_t ns) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%lld.%06lld", static_cast<long long>(ns / 1000000000),
                static_cast<long long>((ns % 1000000000) / 1000));
  return buf;
}

// The mode sequence as "MODE@t" at every change, t in s from the log's first frame.
std::vector<std::string> mode_sequence(const std::vector<Frame>& log) {
  std::vector<std::string> seq;
  std::optional<msg::LatctlStatus::Mode> last;
  const std::int64_t t0 = log.empty() ? 0 : log.front().f.timestamp_ns;
  for (const Frame& x : log) {
    const auto s = status_of(x);
    if (!s || (last && *last == s->mode)) continue;
    last = s->mode;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s@%.2f", mode_name(s->mode), static_cast<double>(x.f.timestamp_ns - t0) * 1e-9);
    seq.emplace_back(buf);
  }
  return seq;
}

std::string joined(const std::vector<std::string>& v, std::size_t max) {
  std::string s;
  for (std::size_t i = 0; i < v.size() && i < max; ++i) s += (i ? " " : "") + v[i];
  if (v.size() > max) s += " ... (" + std::to_string(v.size()) + " changes)";
  return s;
}

void write_list(config::JsonWriter& w, const std::vector<std::string>& v) {
  w.begin_array();
  for (const std::string& x : v) w.value(x);
  w.end_array();
}

struct TraceDiff {
  std::string id;
  std::string state = "same";  // same, differs, only_in_base, only_in_new, status_changed
  std::string detail;
  std::uint64_t base_frames = 0;
  std::uint64_t new_frames = 0;
  std::uint64_t differing_frames = 0;
  std::optional<std::size_t> first_frame;
  std::size_t first_cycle = 0;
  std::string first_t;
  std::uint64_t mode_differing_cycles = 0;
  std::uint64_t request_differing = 0;
  std::uint64_t fault_bits_differing = 0;
  std::uint64_t id_differing = 0;            // positions with another CAN id (or a frame on one side only)
  std::uint64_t other_frames_differing = 0;  // differing frames that are neither command nor status
  std::vector<std::string> base_modes;
  std::vector<std::string> new_modes;
  double max_angle_diff_deg = 0.0;
  std::string max_angle_t;
  std::vector<std::string> summary_keys;  // top-level keys of "replay" whose values differ
  bool regression = false;
};

// limit_active says the limiter clipped the command: it follows the angle, so a tolerance on the angle covers it.
std::uint16_t limit_active_mask() {
  for (unsigned b = 0; b < 16; ++b) {
    if (std::string(app::fault_bit_name(b)) == "limit_active") return static_cast<std::uint16_t>(1U << b);
  }
  return 0;
}

const std::set<std::string> kInputKeys = {"frames_in", "frames_accepted", "frames_rejected", "rejected_by_class"};

void compare_logs(const std::vector<Frame>& a, const std::vector<Frame>& b, TraceDiff& d) {
  d.base_frames = a.size();
  d.new_frames = b.size();
  const std::size_t n = std::max(a.size(), b.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (i >= a.size() || i >= b.size()) {
      ++d.differing_frames;
      ++d.id_differing;
      if (!d.first_frame) {
        d.first_frame = i;
        const Frame& x = i < a.size() ? a[i] : b[i];
        d.first_cycle = x.cycle;
        d.first_t = seconds(x.f.timestamp_ns);
      }
      continue;
    }
    const Frame& x = a[i];
    const Frame& y = b[i];
    if (same(x, y)) continue;
    ++d.differing_frames;
    if (!d.first_frame) {
      d.first_frame = i;
      d.first_cycle = x.cycle;
      d.first_t = seconds(x.f.timestamp_ns);
    }
    if (x.f.id != y.f.id || x.f.timestamp_ns != y.f.timestamp_ns) {
      ++d.id_differing;
      continue;
    }
    const auto cx = command_of(x);
    const auto cy = command_of(y);
    const auto sx = status_of(x);
    const auto sy = status_of(y);
    if (cx && cy) {
      // To 1e-6 deg: the wire step is 0.1 deg, and the decoded difference of two steps carries float noise.
      const double diff = std::round(std::fabs(cx->steer_angle_cmd_deg - cy->steer_angle_cmd_deg) * 1e6) / 1e6;
      if (diff > d.max_angle_diff_deg) {
        d.max_angle_diff_deg = diff;
        d.max_angle_t = seconds(x.f.timestamp_ns);
      }
      if (cx->steer_request != cy->steer_request) ++d.request_differing;
    } else if (sx && sy) {
      if (sx->mode != sy->mode) ++d.mode_differing_cycles;
      if (((sx->fault_bits ^ sy->fault_bits) & ~limit_active_mask()) != 0) ++d.fault_bits_differing;
    } else {
      ++d.other_frames_differing;
    }
  }
}

TraceDiff diff_trace(const std::string& id, const TraceFiles* base, const TraceFiles* next, const DiffOptions& o) {
  TraceDiff d;
  d.id = id;
  if (base == nullptr || next == nullptr) {
    d.state = base == nullptr ? "only_in_new" : "only_in_base";
    d.regression = true;
    return d;
  }
  const bool ok_a = detail::ok(*base);
  const bool ok_b = detail::ok(*next);
  if (!ok_a || !ok_b) {
    const std::string ea = ok_a ? "" : base->summary.value("error", "");
    const std::string eb = ok_b ? "" : next->summary.value("error", "");
    if (ok_a != ok_b || ea != eb) {
      d.state = "status_changed";
      d.detail = std::string("base ") + (ok_a ? "ok" : "failed: " + ea) + "; new " + (ok_b ? "ok" : "failed: " + eb);
      d.regression = true;
    }
    return d;
  }
  const std::vector<Frame> log_a = read_log((fs::path(base->dir) / log_name(id)).string());
  const std::vector<Frame> log_b = read_log((fs::path(next->dir) / log_name(id)).string());
  compare_logs(log_a, log_b, d);
  const nlohmann::json& ra = base->summary["replay"];
  const nlohmann::json& rb = next->summary["replay"];
  std::set<std::string> keys;
  for (auto it = ra.begin(); it != ra.end(); ++it) keys.insert(it.key());
  for (auto it = rb.begin(); it != rb.end(); ++it) keys.insert(it.key());
  for (const std::string& k : keys) {
    if (k == "input") continue;  // where the trace was read from, not what it did
    if (!ra.contains(k) || !rb.contains(k) || ra[k] != rb[k]) d.summary_keys.push_back(k);
  }
  if (d.differing_frames > 0 || !d.summary_keys.empty()) d.state = "differs";
  if (d.mode_differing_cycles > 0 || d.differing_frames > 0) {
    d.base_modes = mode_sequence(log_a);
    d.new_modes = mode_sequence(log_b);
  }
  if (!o.angle_tolerance_deg) {
    d.regression = d.state != "same";
  } else {
    bool inputs_changed = false;
    for (const std::string& k : d.summary_keys) inputs_changed = inputs_changed || kInputKeys.count(k) > 0;
    d.regression = d.base_frames != d.new_frames || d.id_differing > 0 || d.mode_differing_cycles > 0 ||
                   d.request_differing > 0 || d.fault_bits_differing > 0 || d.other_frames_differing > 0 ||
                   d.max_angle_diff_deg > *o.angle_tolerance_deg || inputs_changed;
  }
  return d;
}

std::string u(std::uint64_t v) { return std::to_string(v); }

std::string shortest(double v) {
  config::JsonWriter w = app::report_writer();
  w.value(v);
  return w.str();
}

std::string cell(std::string s) {
  for (char& c : s) {
    if (c == '|' || c == '\n' || c == '\r') c = ' ';
  }
  return s;
}

}  // namespace

DiffResult diff_runs(const std::string& base_dir, const std::string& new_dir, const DiffOptions& o) {
  if (o.angle_tolerance_deg && !(*o.angle_tolerance_deg >= 0.0 && std::isfinite(*o.angle_tolerance_deg))) {
    throw config::ConfigError("--angle-tolerance-deg: must be a finite number >= 0");
  }
  const auto base = detail::read_summaries({base_dir});
  const auto next = detail::read_summaries({new_dir});
  std::set<std::string> ids;
  for (const auto& [id, t] : base) ids.insert(id);
  for (const auto& [id, t] : next) ids.insert(id);
  DiffResult r;
  config::JsonWriter rows = app::report_writer();
  rows.begin_array();
  std::string md_rows;
  std::string md_details;
  for (const std::string& id : ids) {
    const auto a = base.find(id);
    const auto b = next.find(id);
    const TraceFiles* in_base = a == base.end() ? nullptr : &a->second;
    const TraceFiles* in_new = b == next.end() ? nullptr : &b->second;
    const TraceDiff d = diff_trace(id, in_base, in_new, o);
    ++r.traces;
    if (d.state != "same") ++r.differing;
    if (d.regression) ++r.regressions;
    if (d.state == "same") continue;
    rows.begin_object();
    rows.key("id").value(d.id);
    rows.key("state").value(d.state);
    rows.key("regression").value(d.regression);
    if (!d.detail.empty()) rows.key("detail").value(d.detail);
    if (d.state == "differs") {
      rows.key("base_frames").value(d.base_frames);
      rows.key("new_frames").value(d.new_frames);
      rows.key("differing_frames").value(d.differing_frames);
      if (d.first_frame) {
        rows.key("first_difference_frame").value(static_cast<std::uint64_t>(*d.first_frame));
        rows.key("first_difference_cycle").value(static_cast<std::uint64_t>(d.first_cycle));
        rows.key("first_difference_t_s").value(d.first_t);
      }
      rows.key("mode_differing_cycles").value(d.mode_differing_cycles);
      rows.key("base_mode_sequence");
      write_list(rows, d.base_modes);
      rows.key("new_mode_sequence");
      write_list(rows, d.new_modes);
      rows.key("max_angle_diff_deg").value(d.max_angle_diff_deg);
      rows.key("max_angle_diff_t_s").value(d.max_angle_t);
      rows.key("request_differing_frames").value(d.request_differing);
      rows.key("fault_bits_differing_frames").value(d.fault_bits_differing);
      rows.key("other_differing_frames").value(d.other_frames_differing + d.id_differing);
      rows.key("summary_keys_differing");
      write_list(rows, d.summary_keys);
    }
    rows.end_object();
    char angle[32];
    std::snprintf(angle, sizeof angle, "%.1f", d.max_angle_diff_deg);
    md_rows += "| " + cell(d.id) + " | " + d.state + (d.regression ? " (**regression**)" : " (within tolerance)") +
               " | " + (d.first_frame ? u(d.first_cycle) + " (t " + d.first_t + ")" : std::string("-")) + " | " +
               u(d.differing_frames) + " | " + u(d.mode_differing_cycles) + " | " + angle +
               (d.max_angle_t.empty() ? std::string() : " at " + d.max_angle_t) + " | " +
               cell(joined(d.summary_keys, 8)) + " |\n";
    if (!d.detail.empty()) md_details += "- `" + cell(d.id) + "`: " + cell(d.detail) + "\n";
    if (d.base_modes != d.new_modes) {
      md_details += "- `" + cell(d.id) + "` modes: base " + cell(joined(d.base_modes, 12)) + "; new " +
                    cell(joined(d.new_modes, 12)) + "\n";
    }
  }
  rows.end_array();
  config::JsonWriter root = app::report_writer();
  root.begin_object();
  root.key("base").value(base_dir);
  root.key("new").value(new_dir);
  root.key("angle_tolerance_deg").value(o.angle_tolerance_deg);  // null without a tolerance
  root.key("traces").value(static_cast<std::uint64_t>(r.traces));
  root.key("differing").value(static_cast<std::uint64_t>(r.differing));
  root.key("regressions").value(static_cast<std::uint64_t>(r.regressions));
  root.key("per_trace").raw(rows.str());
  root.end_object();
  r.json = root.str() + "\n";
  std::string md = "# Corpus replay diff\n\n`" + cell(base_dir) + "` against `" + cell(new_dir) + "`, " +
                   (o.angle_tolerance_deg ? "angle tolerance " + shortest(*o.angle_tolerance_deg) + " deg"
                                          : std::string("byte-identical required")) +
                   ": " + u(r.traces) + " traces, " + u(r.differing) + " differ, " + u(r.regressions) +
                   " beyond the tolerance.\n";
  if (r.differing > 0) {
    md +=
        "\n| id | state | first differing cycle | differing frames | mode-differing cycles | max angle diff, deg | "
        "summary keys |\n|---|---|---|---:|---:|---|---|\n" +
        md_rows;
    if (!md_details.empty()) md += "\n" + md_details;
  }
  r.markdown = md;
  return r;
}

}  // namespace latctl::fleet
