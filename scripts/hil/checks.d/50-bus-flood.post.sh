#!/bin/bash
# hil-check: under the flood: firmware at 100 Hz, tracking within 2x SIL, limit_violations = 0 (judge_closed_loop.py), the firmware received exactly the plant's frames and the flood outnumbered them
# hil-timeout: 120
# Owns the flood verdict. The firmware's CAN_RAW_FILTER (the latctl.dbc RX set) means foreign ids never reach its
# socket: the proof is that its bus counters equal the frames the plant sent, with none dropped or ignored, while
# the link carried many times more.
source "$HIL_LIB"
source "$(dirname "$HIL_LIB")/closed_loop.sh"
scenario="${HIL_FLOOD_SCENARIO:-clothoid_r250_25mps}"
rc=0
hil_judge_closed_loop "$scenario" --header || rc=1
/usr/bin/python3 - "$scenario" <<'PY' || rc=1
import json, sys
d = sys.argv[1]
fw = json.load(open(f"{d}/fw-stats.json"))
plant = json.load(open(f"{d}/plant/summary.json"))["stats"]
env = dict(l.strip().split("=", 1) for l in open(f"{d}/run.env") if "=" in l)
flood = int(env["link_rx_packets_during_flood"])
sent = plant["vehicle_frames_sent"]
rx, bus = fw["rx"], fw["bus"]
problems = []
# The plant sent before and after the flood too; the firmware must have received every one of them and nothing else.
if bus["rx_frames"] != sent or rx["frames"] != sent:
    problems.append(f"latctl-fw received {bus['rx_frames']} frames (checked {rx['frames']}), the plant sent {sent}")
if rx["ignored"] or rx["rejected"] or bus["rx_dropped"]:
    problems.append(f"latctl-fw ignored {rx['ignored']}, rejected {rx['rejected']}, lost {bus['rx_dropped']} frames")
if flood < 10 * sent:
    problems.append(f"the link carried only {flood} frames during the flood, not >= 10x the plant's {sent}: no flood")
print(f"flood: the link carried {flood} frames; latctl-fw received exactly the plant's {sent} "
      f"({rx['accepted']} accepted, {rx['ignored']} ignored, {rx['rejected']} rejected, {bus['rx_dropped']} lost): "
      f"the kernel filter kept {flood - sent - fw['tx']['sent']} foreign frames from it")
for p in problems:
    print(f"  FAIL flood: {p}")
sys.exit(1 if problems else 0)
PY
exit "$rc"
