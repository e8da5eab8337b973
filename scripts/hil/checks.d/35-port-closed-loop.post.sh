#!/bin/bash
# hil-check: the closed loop on the RAV4 torque port: tracking within 2x `latctl sim --port` of the same scenario and seed, every frame accepted on both sides, STEERING_LKA on the wire within Toyota's limits with its sums and counter, released on SIGTERM
# hil-timeout: 120
# Owns the verdict on the run 35-port-closed-loop.sh left (scripts/hil/judge_port_loop.py says how it is judged).
source "$HIL_LIB"
: "${HIL_PORT_SCENARIO:=offset_left_20mps}"
[ -f "$HIL_PORT_SCENARIO/run.env" ] || hil_fail "no run folder $HIL_PORT_SCENARIO in $HIL_OUT"
export LATCTL_DBC_PATH="${LATCTL_CAN_DATA:?}/opendbc"
/usr/bin/python3 "$HIL_ROOT/scripts/hil/judge_port_loop.py" "$HIL_PORT_SCENARIO" --latctl "$(hil_bin latctl)" \
  --vehicle "$HIL_ROOT/firmware/config/vehicles/toyota_rav4_2018.toml" \
  --port "$HIL_ROOT/firmware/config/ports/toyota_rav4_tssp.toml" \
  ${HIL_MAX_MISSED_FRACTION:+--max-missed-fraction "$HIL_MAX_MISSED_FRACTION"} \
  --json "$HIL_PORT_SCENARIO/verdict.json" --header | tee table.md
exit "${PIPESTATUS[0]}"
