#!/bin/bash
# hil-check: each closed-loop run: firmware kept 100 Hz, tracking within 2x the SIL run of the same scenario and seed, limit_violations = 0, release on SIGTERM
# hil-timeout: 120
# Owns the verdict on the runs 30-closed-loop.sh left (scripts/hil/judge_closed_loop.py says how each is judged).
source "$HIL_LIB"
source "$(dirname "$HIL_LIB")/closed_loop.sh"
rc=0 header=--header
for d in */; do
  d="${d%/}"
  [ -f "$d/run.env" ] || continue
  hil_judge_closed_loop "$d" $header || rc=1
  header=""
done
[ -f table.md ] || hil_fail "no closed-loop run folders in $HIL_OUT"
exit "$rc"
