#!/bin/bash
# hil-check: closed-loop HIL of offset_left_20mps and clothoid_r250_25mps: latctl-fw and latctl plant as separate processes on kernel vcan, both start orders, clean SIGTERM stop
# hil-bin: latctl-fw latctl
# hil-tools: candump
# hil-data: firmware/config tools/scenarios dbc
# hil-timeout: 300
# Owns the closed-loop runs (docs/hil.md, "What each check proves"). The bus part only runs them and requires each
# process to start, finish and stop cleanly; the post part (on the host) judges them against the SIL run of the same scenario and
# seed and against the firmware's own statistics. HIL_SCENARIOS (space-separated) replaces the two scenarios;
# runs alternate the start order, firmware first then plant first, so both start-up paths are exercised.
source "$HIL_LIB"
source "$(dirname "$HIL_LIB")/closed_loop.sh"
hil_require_iface
order=fw-first
for s in ${HIL_SCENARIOS:-offset_left_20mps clothoid_r250_25mps}; do
  [ -f "$HIL_ROOT/tools/scenarios/$s.toml" ] || hil_fail "no scenario $s (tools/scenarios/$s.toml)"
  hil_closed_loop "$s" "$s" "$order"
  if [ "$order" = fw-first ]; then order=plant-first; else order=fw-first; fi
done
