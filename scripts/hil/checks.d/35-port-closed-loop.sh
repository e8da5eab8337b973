#!/bin/bash
# hil-check: closed-loop HIL on a car's matrix: latctl-fw on the RAV4 torque port (STEERING_LKA, Toyota's checksums) and latctl plant --port as that car, the powertrain bus on vcan0 and the camera bus on vcan1; clean SIGTERM stop
# hil-bin: latctl-fw latctl
# hil-tools: candump
# hil-data: firmware/config tools/scenarios build/share/latctl
# hil-can-data: opendbc/toyota_tnga_k_pt_generated.dbc
# hil-timeout: 200
# Owns the closed loop on a car port (docs/hil.md, "What each check proves"). The bus part runs latctl-fw with
# firmware/config/toyota_rav4_tssp.toml and `latctl plant --port` with the same port file, each given both buses by
# name, and requires each process to start, finish and stop cleanly; the post part (judge_port_loop.py, on the host)
# judges the run against `latctl sim --port` of the same scenario and seed, the firmware's statistics and the
# STEERING_LKA frames on the wire. HIL_PORT_SCENARIO replaces the scenario (default offset_left_20mps);
# HIL_CAMERA_IFACE the camera bus (default vcan1, made here when it does not exist).
source "$HIL_LIB"
hil_require_iface
: "${HIL_PORT_SCENARIO:=offset_left_20mps}"
: "${HIL_CAMERA_IFACE:=vcan1}"
: "${HIL_FW_PRIO:=80}"
: "${HIL_PLANT_PRIO:=70}"
[ -n "${LATCTL_CAN_DATA:-}" ] || hil_fail "LATCTL_CAN_DATA is not set (hil-vm.sh sets it for checks that declare hil-can-data)"
export LATCTL_DBC_PATH="$LATCTL_CAN_DATA/opendbc"
if ! ip link show dev "$HIL_CAMERA_IFACE" >/dev/null 2>&1; then
  ip link add dev "$HIL_CAMERA_IFACE" type vcan || hil_fail "cannot make the camera bus $HIL_CAMERA_IFACE"
fi
ip link set up "$HIL_CAMERA_IFACE" || hil_fail "cannot bring $HIL_CAMERA_IFACE up"
config="$HIL_ROOT/firmware/config/toyota_rav4_tssp.toml"
port="$HIL_ROOT/firmware/config/ports/toyota_rav4_tssp.toml"
vehicle="$HIL_ROOT/firmware/config/vehicles/toyota_rav4_2018.toml"
scenario_file="$HIL_ROOT/tools/scenarios/$HIL_PORT_SCENARIO.toml"
[ -f "$scenario_file" ] || hil_fail "no scenario $HIL_PORT_SCENARIO ($scenario_file)"
duration="$(sed -n 's/^duration_s *= *\([0-9.]*\).*/\1/p' "$scenario_file" | head -1)"
[ -n "$duration" ] || hil_fail "cannot read duration_s of $scenario_file"
limit="$(awk -v d="$duration" 'BEGIN { printf "%d", d * 2 + 60 }')"
_hil_port_fw_up() { ! hil_running fw || _hil_receivers_at_least "$1"; }
buses=(--bus "pt=socketcan:$HIL_IFACE" --bus "camera=socketcan:$HIL_CAMERA_IFACE")

dir="$HIL_PORT_SCENARIO"
mkdir -p "$HIL_OUT/$dir/candump.d"
HIL_OUT="$HIL_OUT/$dir"
cd "$HIL_OUT"
t0="$EPOCHREALTIME"
before="$(hil_can_receivers)"
(cd candump.d && exec candump -l "$HIL_IFACE" "$HIL_CAMERA_IFACE") 2>candump.err &
HIL_PIDS["candump"]=$!
hil_wait_receivers $((before + 1))
before="$(hil_can_receivers)"
hil_bg fw "$(hil_bin latctl-fw)" --config "$config" "${buses[@]}" --rt-priority "$HIL_FW_PRIO" \
  --stats-json "$HIL_OUT/fw-stats.json" --tx-log "$HIL_OUT/fw-tx.log"
hil_wait_until 30 _hil_port_fw_up "$((before + 1))" ||
  hil_fail "latctl-fw registered no CAN receiver within 30 s: $(tail -5 fw.out)"
hil_running fw || hil_fail "latctl-fw exited at start-up: $(tail -5 fw.out)"
sleep 0.5
hil_bg plant "$(hil_bin latctl)" plant --vehicle "$vehicle" --port "$port" "${buses[@]}" \
  --scenario "$HIL_PORT_SCENARIO" --out "$HIL_OUT/plant" --rt-priority "$HIL_PLANT_PRIO" --mlock
hil_wait_exit plant "$limit"
plant_rc=$HIL_STOP_RC
[ "$plant_rc" -le 1 ] || hil_fail "latctl plant exited $plant_rc: $(tail -5 plant.out)"
[ -s plant/summary.json ] && [ -s plant/trace.csv ] || hil_fail "latctl plant wrote no results: $(tail -5 plant.out)"
hil_stop fw TERM 10
[ "$HIL_STOP_RC" -eq 0 ] || hil_fail "latctl-fw exited $HIL_STOP_RC after SIGTERM: $(tail -5 fw.out)"
grep -q '"stop_reason": *"signal"' fw-stats.json || hil_fail "latctl-fw did not stop on the signal: $(cat fw-stats.json)"
hil_stop candump INT
[ "$HIL_STOP_RC" -eq 0 ] || hil_fail "candump -l exited with $HIL_STOP_RC: $(cat candump.err)"
logs=(candump.d/candump-*.log)
[ ${#logs[@]} -eq 1 ] && [ -f "${logs[0]}" ] || hil_fail "candump -l left ${#logs[@]} log files: ${logs[*]}"
mv "${logs[0]}" candump.log
rmdir candump.d
printf 'scenario=%s\nplant_rc=%s\nseconds=%s\nin_vm=%s\npt=%s\ncamera=%s\n' "$HIL_PORT_SCENARIO" "$plant_rc" \
  "$(awk -v a="$t0" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.1f", b - a }')" "${HIL_IN_VM:-0}" "$HIL_IFACE" \
  "$HIL_CAMERA_IFACE" >run.env
hil_log "$HIL_PORT_SCENARIO on the port: $(grep '^plant ' plant.out)"
hil_log "$(grep 'stopped by' fw.out)"
