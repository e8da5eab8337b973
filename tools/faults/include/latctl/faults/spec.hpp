// The fault campaign's specification: the machine-readable table of docs/safety.md ("The fault campaign"), one row
// per fault class with the required reaction, its bounds in cycles and the recovery rule, and the judgement of a
// campaign row against it. The table sits between the lines `<!-- fault-campaign-spec: begin -->` and
// `<!-- fault-campaign-spec: end -->`; columns: class | mode (or modes, `/`-separated) | detected by | mode change <= |
// request off <= | recovery | recovery <=. A bound of `-` means "must not happen" (mode change, request off) or "not
// applicable".
#pragma once

#include <string>
#include <vector>

#include "latctl/faults/campaign.hpp"

namespace latctl::faults {

enum class Recovery : std::uint8_t {
  kNone,       // never leaves ACTIVE (the fault is absorbed), so nothing to recover from
  kAutomatic,  // engages again on its own once the fault is gone, within the bound (cycles after the fault's end)
  kToggle,     // must NOT engage again on its own; does after the switch went off and on, within the bound (cycles
               // from the first switch-on frame)
  kLatched,    // engages again neither on its own nor after a toggle (until restart)
};

struct SpecRow {
  std::string fault_class;
  // The first mode other than ACTIVE (any one of these), or ACTIVE alone for "stays engaged".
  std::vector<std::string> modes;
  std::vector<std::string> detected_by;  // any one of these tokens must be in the row's detected_by
  int mode_change_max = -1;              // cycles; -1: the mode must not change
  int request_off_max = -1;              // cycles; -1: the request bit must stay on
  Recovery recovery = Recovery::kNone;
  int recovery_max = -1;  // cycles; -1 for none and latched
  int line = 0;           // in the document
};

// Throws std::runtime_error naming file:line and the bad cell.
[[nodiscard]] std::vector<SpecRow> parse_spec(const std::string& path);

// What in `row` breaks `spec` (empty: the row meets it). Every row must also have engaged, held the wire limits
// with no guard intervention and sent only well-formed frames.
[[nodiscard]] std::vector<std::string> check_row(const SpecRow& spec, const FaultRow& row);

}  // namespace latctl::faults
