# shellcheck shell=bash
# Sourced by checks after lib.sh. Owns one closed-loop HIL run as every check that needs one does it: `candump -l`
# of the bus, latctl-fw (SocketCAN, SCHED_FIFO) and `latctl plant` (the vehicle, in real time), started in a chosen
# order, the plant ending the scenario, then the firmware stopped with SIGTERM and candump with SIGINT, each of
# them required to exit 0. Evidence, in $HIL_OUT/NAME/: candump.log (candump -l), plant/{trace.csv,summary.json},
# fw.out (the firmware's start-up report and exit statistics), fw-stats.json, fw-tx.log (its own candump-form log
# of what it sent), fw-mem.txt (its VmRSS/VmHWM before the stop), run.env (scenario, order, seconds).
#
# Defaults (override in the environment, e.g. through hil-vm.sh --env):
#   HIL_FW_CONFIG   firmware/config/latctl-fw.toml        HIL_VEHICLE  the vehicle that config names (lincoln_mkz)
#   HIL_FW_PRIO=80  latctl-fw's SCHED_FIFO priority       HIL_PLANT_PRIO=70  the plant's (below the firmware: the
#                   sensors of a real car do not compete for the ECU's CPU, so the plant must not pre-empt it)

: "${HIL_FW_CONFIG:=$HIL_ROOT/firmware/config/latctl-fw.toml}"
: "${HIL_VEHICLE:=$HIL_ROOT/firmware/config/vehicles/lincoln_mkz.toml}"
: "${HIL_FW_PRIO:=80}"
: "${HIL_PLANT_PRIO:=70}"

# hil_fw_start NAME [LATCTL-FW OPTIONS...]: latctl-fw on the bus, evidence NAME.out, NAME-stats.json, NAME-tx.log;
# returns once its receive socket is registered (its filters are in the kernel: no frame sent after this is lost).
hil_fw_start() {
  local name="$1" fw before; shift
  fw="$(hil_bin latctl-fw)"
  before="$(hil_can_receivers)"
  hil_bg "$name" "$fw" --config "$HIL_FW_CONFIG" --bus "socketcan:$HIL_IFACE" --rt-priority "$HIL_FW_PRIO" \
    --stats-json "$HIL_OUT/$name-stats.json" --tx-log "$HIL_OUT/$name-tx.log" "$@"
  hil_wait_until 30 _hil_fw_up_or_gone "$name" $((before + 1)) ||
    hil_fail "latctl-fw ($name) registered no CAN receiver within 30 s: $(tail -5 "$HIL_OUT/$name.out")"
  hil_running "$name" || hil_fail "latctl-fw ($name) exited at start-up: $(tail -5 "$HIL_OUT/$name.out")"
}
_hil_fw_up_or_gone() { ! hil_running "$1" || _hil_receivers_at_least "$2"; }

# hil_fw_stop NAME: SIGTERM (what a harness or systemd sends); latctl-fw must release and exit 0 within 10 s. Its
# memory as the kernel accounts it just before (VmRSS resident now, VmHWM the peak, VmLck what mlockall pinned) goes
# to NAME-mem.txt: the firmware's footprint after a whole run.
hil_fw_stop() {
  local pid="${HIL_PIDS[$1]:-}"
  if [ -n "$pid" ] && [ -r "/proc/$pid/status" ]; then
    grep -E '^(VmPeak|VmSize|VmLck|VmHWM|VmRSS):' "/proc/$pid/status" >"$HIL_OUT/$1-mem.txt" || true
    hil_log "latctl-fw ($1) memory: $(tr -s ' \t' ' ' <"$HIL_OUT/$1-mem.txt" | tr '\n' ';')"
  fi
  hil_stop "$1" TERM 10
  [ "$HIL_STOP_RC" -eq 0 ] || hil_fail "latctl-fw ($1) exited $HIL_STOP_RC after SIGTERM: $(tail -5 "$HIL_OUT/$1.out")"
  [ -s "$HIL_OUT/$1-stats.json" ] || hil_fail "latctl-fw ($1) wrote no statistics"
  grep -q '"stop_reason": *"signal"' "$HIL_OUT/$1-stats.json" ||
    hil_fail "latctl-fw ($1) did not stop on the signal: $(cat "$HIL_OUT/$1-stats.json")"
}

# hil_plant_start NAME SCENARIO [LATCTL PLANT OPTIONS...]: the plant in the background, results in NAME/.
hil_plant_start() {
  local name="$1" scenario="$2" latctl; shift 2
  latctl="$(hil_bin latctl)"
  hil_bg "$name" "$latctl" plant --vehicle "$HIL_VEHICLE" --scenario "$scenario" --bus "socketcan:$HIL_IFACE" \
    --out "$HIL_OUT/$name" --rt-priority "$HIL_PLANT_PRIO" --mlock "$@"
}

# hil_plant_wait NAME SECONDS: the plant ends by itself at the end of its scenario. Exit 1 (the run did not complete:
# no controller, or stopped) still leaves its summary for the post part to judge and report; anything else, or no
# summary, fails here. The exit status is left in HIL_PLANT_RC.
HIL_PLANT_RC=0
hil_plant_wait() {
  hil_wait_exit "$1" "$2"
  HIL_PLANT_RC=$HIL_STOP_RC
  [ "$HIL_STOP_RC" -le 1 ] || hil_fail "latctl plant ($1) exited $HIL_STOP_RC: $(tail -5 "$HIL_OUT/$1.out")"
  [ -s "$HIL_OUT/$1/summary.json" ] && [ -s "$HIL_OUT/$1/trace.csv" ] || hil_fail "latctl plant ($1) wrote no results"
}

# hil_closed_loop DIR SCENARIO ORDER [LATCTL PLANT OPTIONS...]: one whole run into $HIL_OUT/DIR. ORDER is fw-first
# (the plant finds a controller already talking) or plant-first (the plant waits for the controller's first
# LATCTL_STATUS): the plant's start-up rule must make both give the same run. A check may define the functions
# hil_cl_during (called once both processes run) and hil_cl_after_plant (after the plant ended, before the firmware
# is stopped), e.g. to add traffic; HIL_CANDUMP_FILTER (candump's id:mask list) limits what candump.log records.
hil_closed_loop() {
  local dir="$1" scenario="$2" order="$3" saved_out="$HIL_OUT" t0 limit duration; shift 3
  duration="$(sed -n 's/^duration_s *= *\([0-9.]*\).*/\1/p' "$HIL_ROOT/tools/scenarios/$scenario.toml" | head -1)"
  [ -n "$duration" ] || hil_fail "cannot read duration_s of $HIL_ROOT/tools/scenarios/$scenario.toml"
  limit="$(awk -v d="$duration" 'BEGIN { printf "%d", d * 2 + 60 }')"   # TCG: start-up is slow, the run is not
  mkdir -p "$HIL_OUT/$dir"
  HIL_OUT="$HIL_OUT/$dir"
  cd "$HIL_OUT"
  t0="$EPOCHREALTIME"
  hil_candump_l_start candump "${HIL_CANDUMP_FILTER:-}"
  case "$order" in
    fw-first) hil_fw_start fw; sleep 0.5; hil_plant_start plant "$scenario" "$@" ;;
    plant-first) hil_plant_start plant "$scenario" "$@"; sleep 1; hil_fw_start fw ;;
    *) hil_fail "hil_closed_loop: ORDER must be fw-first or plant-first, not '$order'" ;;
  esac
  # Hooks a check may define: traffic during the run (started once both run), stopped before the firmware is.
  if declare -F hil_cl_during >/dev/null; then hil_cl_during; fi
  hil_plant_wait plant "$limit"
  if declare -F hil_cl_after_plant >/dev/null; then hil_cl_after_plant; fi
  hil_fw_stop fw
  hil_candump_l_stop candump
  printf 'scenario=%s\norder=%s\nplant_rc=%s\nseconds=%s\nin_vm=%s\n' "$scenario" "$order" "$HIL_PLANT_RC" \
    "$(awk -v a="$t0" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.1f", b - a }')" "$HIL_IN_VM" >run.env
  hil_log "$scenario ($order): $(grep '^plant ' plant.out)"
  hil_log "$scenario: $(grep 'stopped by' fw.out)"
  HIL_OUT="$saved_out"
  cd "$HIL_OUT"
}
