#!/bin/bash
# hil-check: can-utils interop: canplayer plays a HIL candump -l trace into a fresh latctl-fw; candump -l records what it sends; canplayer plays the firmware's own candump-form log back onto the bus
# hil-bin: latctl-fw latctl
# hil-tools: candump canplayer
# hil-data: firmware/config tools/scenarios
# hil-timeout: 240
# Owns the can-utils interoperability check (docs/hil.md, "What each check proves"). The bus part records and
# plays; the post part compares with `latctl replay` of the same trace and reads every file with the project's reader.
#   1. rec/: a short closed loop (offset_left_20mps, HIL_INTEROP_DURATION_S, default 8 s), candump -l of the bus;
#   2. vehicle.log: that trace without the firmware's own frames (0x200, 0x210, 0x211): what a car would send;
#   3. play/: a fresh latctl-fw on the bus while `canplayer` plays vehicle.log in real time; candump -l records
#      everything (the played frames as the firmware received them, and its answers); its --tx-log is the
#      project's candump writer's view of the same answers;
#   4. back.log: `canplayer` plays that --tx-log file (the project's writer) back onto the bus, candump records
#      it: can-utils must read every line the project wrote.
source "$HIL_LIB"
source "$(dirname "$HIL_LIB")/closed_loop.sh"
hil_require_iface
duration="${HIL_INTEROP_DURATION_S:-8}"

hil_closed_loop rec offset_left_20mps fw-first --duration "$duration"

# The vehicle's frames only (field 3 is ID#DATA).
awk '{ split($3, f, "#"); if (f[1] != "200" && f[1] != "210" && f[1] != "211") print }' rec/candump.log >vehicle.log
n_vehicle="$(wc -l <vehicle.log)"
[ "$n_vehicle" -gt 100 ] || hil_fail "only $n_vehicle vehicle frames in rec/candump.log"

mkdir -p play
HIL_OUT="$HIL_OUT/play"
cd "$HIL_OUT"
hil_candump_l_start candump
hil_fw_start fw
# canplayer keeps the trace's own timing; vcan0=vcan0 names the assignment the trace needs (it was recorded here).
canplayer -I ../vehicle.log "$HIL_IFACE=$HIL_IFACE" 2>canplayer.err || hil_fail "canplayer failed: $(cat canplayer.err)"
sleep 0.3   # the firmware's answer to the last frames
hil_fw_stop fw
hil_candump_l_stop candump
HIL_OUT="$(dirname "$HIL_OUT")"
cd "$HIL_OUT"
played="$(awk '{ split($3, f, "#"); if (f[1] != "200" && f[1] != "210" && f[1] != "211") n++ } END { print n + 0 }' play/candump.log)"
[ "$played" -eq "$n_vehicle" ] || hil_fail "candump saw $played of the $n_vehicle frames canplayer played"
hil_log "canplayer played $n_vehicle frames into a fresh latctl-fw: $(grep 'stopped by' play/fw.out)"

# The project's writer, read by can-utils: every line of the firmware's --tx-log must go out unchanged.
# -t: ignore the stamps, -g 2: 2 ms between frames; candump gets a 4 MiB socket buffer (-r) and reports drops (-d):
# under TCG the guest can stall for 100 ms, and a frame lost by the receiver is not a line can-utils failed to read.
tx_iface="$(awk 'NR == 1 { print $2 }' play/fw-tx.log)"
hil_candump_start back -r 4194304 -d
canplayer -t -g 2 -I play/fw-tx.log "$HIL_IFACE=$tx_iface" 2>canplayer-back.err ||
  hil_fail "canplayer could not play latctl-fw's --tx-log: $(cat canplayer-back.err)"
n_tx="$(wc -l <play/fw-tx.log)"
sleep 0.5
hil_candump_stop back
awk '{ print $3 }' play/fw-tx.log >tx.frames
awk '/^\(/ { print $3 }' back.log >back.frames
drops="$(grep -h 'DROPCOUNT' back.log || true)"
cmp -s tx.frames back.frames ||
  hil_fail "canplayer sent $(wc -l <back.frames) frames for latctl-fw's $n_tx --tx-log lines, or other ones" \
    "(diff tx.frames back.frames)${drops:+; the candump socket dropped frames: $drops}"
# And the firmware's own log agrees with what candump saw it send during the playback.
awk '{ split($3, f, "#"); if (f[1] == "200" || f[1] == "210" || f[1] == "211") print $3 }' play/candump.log >play-fw.frames
cmp -s tx.frames play-fw.frames || hil_fail "latctl-fw's --tx-log differs from what candump recorded it sending (diff tx.frames play-fw.frames)"
hil_log "canplayer replayed all $n_tx lines of latctl-fw's --tx-log; they equal what candump saw the firmware send"
