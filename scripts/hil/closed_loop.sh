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

# The firmware's LATCTL_STATUS fault bits that mean "an input did not arrive in time" when latctl-fw rejected no
# frame (the judge checks that): speed, yaw rate, EPS, LKA switch invalid, lane lost, time invalid (bits 0 1 2 3 7 8,
# firmware/core/include/latctl/core/outputs.hpp).
HIL_STALE_INPUT_MASK=$(( (1 << 0) | (1 << 1) | (1 << 2) | (1 << 3) | (1 << 7) | (1 << 8) ))

# hil_cl_stale_disengage RUN_DIR: prints "t_s mode bits" and returns 0 when latctl-fw left ACTIVE while the plant
# still ran with a stale-input bit set in that cycle's LATCTL_STATUS (read from its --tx-log with `latctl dbc
# decode`). Such a run measured the machine, not the controller: the vehicle's data reached the firmware later
# than its RX timeouts allow (50 ms for the 10 ms messages), and the firmware disengaged as it must; the plant,
# which never toggles the LKA switch, then drives on uncontrolled. Returns 1 otherwise (also with no evidence).
hil_cl_stale_disengage() {
  local d="$1" start wall first
  start="$(tr -d ' \n' <"$d/plant/summary.json" | sed -n 's/.*"start_unix_ns":\([0-9]*\).*/\1/p')"
  # The scenario's length, not the plant's wall time: once its last tick is sent the inputs go stale by design.
  wall="$(tr -d ' \n' <"$d/plant/summary.json" | sed -n 's/^{.*"duration_s":\([0-9.eE+-]*\),.*/\1/p')"
  [ -n "$start" ] && [ -n "$wall" ] && [ -s "$d/fw-tx.log" ] || return 1
  "$(hil_bin latctl)" dbc decode --dbc "$HIL_ROOT/dbc/latctl.dbc" --log "$d/fw-tx.log" \
    --signals LATCTL_STATUS.MODE LATCTL_STATUS.FAULT_BITS --csv "$d/fw-status.csv" >/dev/null 2>&1 || return 1
  # The first cycle that left ACTIVE while the plant ran (busybox awk: no math library, so the bits are tested below).
  first="$(awk -F, -v t0="$start" -v wall="$wall" '
    NR == 1 { next }
    $3 == "MODE" { t = $1; m = $4 + 0; next }
    $3 == "FAULT_BITS" && $1 == t {
      rel = t - t0 / 1e9
      if (prev == 2 && m != 2 && rel >= 0 && rel < wall) { printf "%.2f %d %d\n", rel, m, $4; exit }
      prev = m
    }' "$d/fw-status.csv")"
  [ -n "$first" ] || return 1
  set -- $first
  [ $(( $3 & HIL_STALE_INPUT_MASK )) -ne 0 ] || return 1
  echo "$first"
}

# hil_closed_loop DIR SCENARIO ORDER [LATCTL PLANT OPTIONS...]: one run as below, repeated up to HIL_CL_ATTEMPTS
# times in all (default 2) while the previous one ended in a stale-input disengage (hil_cl_stale_disengage): on the
# emulated (TCG) machine a burst of host activity can hold the vehicle's frames for more than 50 ms. Each such
# attempt is kept in DIR/void-N/ with void.txt (time, mode, fault bits); the post part requires each to show the
# firmware's correct reaction (stale inputs only, no frame rejected, limits kept, released) and judges the last
# attempt in DIR as usual, so an environment that keeps stalling still fails the check.
hil_closed_loop() {
  local dir="$1" n=1 max="${HIL_CL_ATTEMPTS:-2}" why f
  while true; do
    _hil_closed_loop_once "$@"
    [ "$n" -lt "$max" ] || break
    why="$(hil_cl_stale_disengage "$HIL_OUT/$dir")" || break
    mkdir -p "$HIL_OUT/$dir/void-$n"
    for f in "$HIL_OUT/$dir"/*; do
      case "$f" in */void-*) ;; *) mv "$f" "$HIL_OUT/$dir/void-$n/" ;; esac
    done
    echo "$why" >"$HIL_OUT/$dir/void-$n/void.txt"
    hil_log "$2: attempt $n void: latctl-fw left ACTIVE at t = ${why%% *} s on stale inputs (mode/fault bits ${why#* }); running it again"
    n=$((n + 1))
  done
}

# _hil_closed_loop_once DIR SCENARIO ORDER [LATCTL PLANT OPTIONS...]: one whole run into $HIL_OUT/DIR. ORDER is fw-first
# (the plant finds a controller already talking) or plant-first (the plant waits for the controller's first
# LATCTL_STATUS): the plant's start-up rule must make both give the same run. A check may define the functions
# hil_cl_during (called once both processes run) and hil_cl_after_plant (after the plant ended, before the firmware
# is stopped), e.g. to add traffic; HIL_CANDUMP_FILTER (candump's id:mask list) limits what candump.log records.
_hil_closed_loop_once() {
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

# hil_judge_closed_loop DIR [--header]: (post part, on the host) judge_closed_loop.py on each void attempt of the run
# in DIR (with --void), then on the run itself; the rows go to stdout and table.md. Returns 1 if any verdict failed.
hil_judge_closed_loop() {
  local d="$1" header="${2:-}" rc=0 a
  for a in "$d"/void-* "$d"; do
    [ -f "$a/run.env" ] || continue
    /usr/bin/python3 "$HIL_ROOT/scripts/hil/judge_closed_loop.py" "$a" --latctl "$(hil_bin latctl)" \
      --vehicle "$HIL_VEHICLE" --dbc "$HIL_ROOT/dbc/latctl.dbc" \
      ${HIL_MAX_MISSED_FRACTION:+--max-missed-fraction "$HIL_MAX_MISSED_FRACTION"} --json "$a/verdict.json" \
      $([ "$a" = "$d" ] || echo --void) $header | tee -a table.md || rc=1
    header=""
  done
  return "$rc"
}
