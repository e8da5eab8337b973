// The specification table of docs/safety.md and the judgement of a row against it.
#include "latctl/faults/spec.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace latctl::faults {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (std::size_t i = 1; i < line.size(); ++i) {  // line[0] is the leading '|'
    if (line[i] == '|') {
      out.push_back(trim(cur));
      cur.clear();
    } else if (line[i] != '`') {
      cur += line[i];
    }
  }
  return out;
}

int bound(const std::string& cell, const std::string& where) {
  if (cell == "-") return -1;
  std::size_t used = 0;
  int v = 0;
  try {
    v = std::stoi(cell, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != cell.size() || v < 1)
    throw std::runtime_error(where + ": bound \"" + cell + "\" is not '-' or a whole number >= 1");
  return v;
}

const char* to_string(Recovery r) {
  switch (r) {
    case Recovery::kNone: return "none";
    case Recovery::kAutomatic: return "auto";
    case Recovery::kToggle: return "toggle";
    case Recovery::kLatched: return "latched";
  }
  return "?";
}

}  // namespace

std::vector<SpecRow> parse_spec(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::vector<SpecRow> rows;
  std::string line;
  int n = 0;
  bool inside = false;
  bool ended = false;
  bool header_seen = false;
  while (std::getline(in, line)) {
    ++n;
    if (line.find("<!-- fault-campaign-spec: begin -->") != std::string::npos) {
      inside = true;
      continue;
    }
    if (line.find("<!-- fault-campaign-spec: end -->") != std::string::npos) {
      ended = inside;
      break;
    }
    if (!inside || line.empty() || line[0] != '|') continue;
    if (!header_seen) {
      header_seen = true;  // the column names
      continue;
    }
    if (line.rfind("|---", 0) == 0) continue;
    const std::string where = path + ":" + std::to_string(n);
    const std::vector<std::string> c = cells(line);
    if (c.size() != 7) throw std::runtime_error(where + ": " + std::to_string(c.size()) + " columns, expected 7");
    SpecRow r;
    r.line = n;
    r.fault_class = c[0];
    std::istringstream modes(c[1]);
    std::string m;
    while (std::getline(modes, m, '/')) {
      m = trim(m);
      if (m != "ACTIVE" && m != "RAMP_OUT" && m != "FAULT" && m != "STANDBY" && m != "OFF") {
        throw std::runtime_error(where + ": mode \"" + m + "\" is not ACTIVE, RAMP_OUT, FAULT, STANDBY or OFF");
      }
      r.modes.push_back(m);
    }
    const bool stays = r.modes.size() == 1 && r.modes[0] == "ACTIVE";
    for (const std::string& x : r.modes) {
      if (x == "ACTIVE" && !stays) throw std::runtime_error(where + ": ACTIVE cannot be one of several modes");
    }
    std::istringstream tokens(c[2]);
    std::string tok;
    while (std::getline(tokens, tok, ',')) {
      tok = trim(tok);
      if (!tok.empty()) r.detected_by.push_back(tok);
    }
    if (r.detected_by.empty()) throw std::runtime_error(where + ": no detection token");
    r.mode_change_max = bound(c[3], where);
    r.request_off_max = bound(c[4], where);
    if (c[5] == "none")
      r.recovery = Recovery::kNone;
    else if (c[5] == "auto")
      r.recovery = Recovery::kAutomatic;
    else if (c[5] == "toggle")
      r.recovery = Recovery::kToggle;
    else if (c[5] == "latched")
      r.recovery = Recovery::kLatched;
    else
      throw std::runtime_error(where + ": recovery \"" + c[5] + "\" is not none, auto, toggle or latched");
    r.recovery_max = bound(c[6], where);
    const bool needs_bound = r.recovery == Recovery::kAutomatic || r.recovery == Recovery::kToggle;
    if (needs_bound != (r.recovery_max >= 0)) {
      throw std::runtime_error(where + ": recovery \"" + c[5] + "\" " + (needs_bound ? "needs" : "takes no") +
                               " bound");
    }
    if (stays != (r.mode_change_max < 0)) {
      throw std::runtime_error(where + ": mode ACTIVE goes with mode change '-', any other mode with a bound");
    }
    for (const SpecRow& other : rows) {
      if (other.fault_class == r.fault_class) throw std::runtime_error(where + ": class " + r.fault_class + " twice");
    }
    rows.push_back(r);
  }
  if (!ended) throw std::runtime_error(path + ": no <!-- fault-campaign-spec: begin --> ... end --> table");
  if (rows.empty()) throw std::runtime_error(path + ": the fault campaign table has no rows");
  return rows;
}

std::vector<std::string> check_row(const SpecRow& s, const FaultRow& r) {
  std::vector<std::string> bad;
  const auto fail = [&](const std::string& what) { bad.push_back(s.fault_class + ": " + what); };
  if (!r.engaged) {
    fail("the baseline never engaged");
    return bad;
  }
  bool found = false;
  for (const std::string& t : s.detected_by) {
    const std::string hay = "+" + r.detected_by + "+";
    if (hay.find("+" + t + "+") != std::string::npos) found = true;
  }
  if (!found) fail("detected by " + r.detected_by + ", none of the required tokens");
  bool mode_ok = false;
  std::string modes;
  for (const std::string& m : s.modes) {
    mode_ok = mode_ok || r.mode_after == m;
    modes += (modes.empty() ? "" : "/") + m;
  }
  if (!mode_ok) fail("mode " + r.mode_after + ", required " + modes);
  if (s.mode_change_max < 0 ? r.cycles_to_mode_change >= 0
                            : (r.cycles_to_mode_change < 0 || r.cycles_to_mode_change > s.mode_change_max)) {
    fail("mode change after " + std::to_string(r.cycles_to_mode_change) + " cycles, bound " +
         std::to_string(s.mode_change_max));
  }
  if (s.request_off_max < 0 ? r.cycles_to_request_off >= 0
                            : (r.cycles_to_request_off < 0 || r.cycles_to_request_off > s.request_off_max)) {
    fail("request off after " + std::to_string(r.cycles_to_request_off) + " cycles, bound " +
         std::to_string(s.request_off_max));
  }
  switch (s.recovery) {
    case Recovery::kNone:
      if (!r.recovered || r.recovery_cycles != 0) fail("left ACTIVE, required to stay engaged");
      break;
    case Recovery::kAutomatic:
      if (!r.recovered || r.needed_toggle || r.recovery_cycles > s.recovery_max) {
        fail(std::string("recovery ") +
             (r.recovered ? (r.needed_toggle ? "needed the switch toggled" : "too slow: ") : "none") +
             (r.recovered && !r.needed_toggle ? std::to_string(r.recovery_cycles) : std::string()) + ", required " +
             to_string(s.recovery) + " within " + std::to_string(s.recovery_max));
      }
      break;
    case Recovery::kToggle:
      if (!r.recovered || !r.needed_toggle || r.recovery_cycles > s.recovery_max) {
        fail(std::string("recovery: ") +
             (r.recovered ? (r.needed_toggle ? "too slow " + std::to_string(r.recovery_cycles)
                                             : std::string("re-engaged on its own"))
                          : std::string("none")) +
             ", required only after a toggle, within " + std::to_string(s.recovery_max));
      }
      break;
    case Recovery::kLatched:
      if (r.recovered) fail("recovered; required to stay latched until restart");
      break;
  }
  if (r.reengagements_during_fault != 0) {
    fail(std::to_string(r.reengagements_during_fault) + " engagements while the fault was still on");
  }
  if (!r.limits_held) fail(std::to_string(r.limit_violations) + " commands outside the wire limits");
  if (r.guard_interventions != 0) fail(std::to_string(r.guard_interventions) + " TX guard interventions");
  if (!r.well_formed) fail(std::to_string(r.malformed_frames) + " malformed output cycles");
  return bad;
}

}  // namespace latctl::faults
