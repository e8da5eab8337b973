#!/bin/bash
# hil-check: bus flood: cangen sends random foreign frames at full rate during a closed-loop HIL run of clothoid_r250_25mps; the firmware keeps its rate, never sees them, and tracking holds
# hil-bin: latctl-fw latctl
# hil-tools: candump cangen ip
# hil-data: firmware/config tools/scenarios dbc
# hil-timeout: 240
# Owns the bus-flood check (docs/hil.md, "What each check proves"). Two cangen processes at full rate (-g 0,
# ENOBUFS ignored) from the moment the firmware and the plant both run until the plant ends: random 29-bit ids
# with random length and data, and the 11-bit id 0x111 (next to EPS_STATUS 0x110: an exact kernel filter must not
# let it through) with random data.
# Foreign means an id the controller does not read: random 11-bit ids would include the controller's own inputs,
# which is spoofing, not foreign traffic (rejected by CRC, or for the CRC-less lane frames accepted as garbage).
# candump.log records only the latctl.dbc ids (candump filters, 29-bit excluded), so the flood does not fill the VM's
# memory; the link counters before and after count the flood. The post part judges the run like 30-closed-loop
# and checks that the firmware received exactly the plant's frames.
source "$HIL_LIB"
source "$(dirname "$HIL_LIB")/closed_loop.sh"
hil_require_iface
scenario="${HIL_FLOOD_SCENARIO:-clothoid_r250_25mps}"
ids="100 110 120 200 210 766 767 768 769"
HIL_CANDUMP_FILTER="$(for i in $ids; do printf '%s:800007FF,' "$i"; done)"
HIL_CANDUMP_FILTER="${HIL_CANDUMP_FILTER%,}"

link_packets() {  # RX packets of the link: on vcan every frame sent is also received once
  ip -s link show dev "$HIL_IFACE" | awk '/RX:/ { getline; print $2; exit }'
}
hil_cl_during() {
  link_packets >"$HIL_OUT/flood-rx-before.txt"
  hil_bg cangen-eff cangen "$HIL_IFACE" -e -g 0 -I r -L r -D r -i
  hil_bg cangen-111 cangen "$HIL_IFACE" -g 0 -I 111 -L r -D r -i
}
hil_cl_after_plant() {
  hil_stop cangen-eff INT
  hil_stop cangen-111 INT
  link_packets >"$HIL_OUT/flood-rx-after.txt"
}
hil_closed_loop "$scenario" "$scenario" fw-first
d="$HIL_OUT/$scenario"
flood=$(( $(cat "$d/flood-rx-after.txt") - $(cat "$d/flood-rx-before.txt") ))
echo "link_rx_packets_during_flood=$flood" >>"$d/run.env"
hil_log "vcan0 carried $flood frames while cangen ran (plant and firmware frames included)"
