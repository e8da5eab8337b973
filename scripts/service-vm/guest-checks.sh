#!/bin/bash
# The service checks, run inside the service VM by latctl-vm-test.service (root, systemd as PID 1, booted from the
# cached Debian image; scripts/service-vm.sh delivers this file, the package and a scenario on /dev/vdb). Each check
# writes one "PASS|FAIL <name>: <detail>" line to checks.txt; evidence goes beside it; everything under $OUT is
# written back to the host as a tar stream on /dev/vdc. The host decodes the candump log of the SIGTERM check
# (release_check.py) itself: the guest has no Python.
#
# Markers on the console (the host times the run with them): LATCTL-SVC-BOOTED <token> uptime=S (systemd reached
# the end of start-up), LATCTL-SVC-CHECK <token> <name> <PASS|FAIL> uptime=S, LATCTL-SVC-END <token> rc=N.
# rc 0: every check passed, 1: a check failed, >= 90: the guest could not run the checks.
set -u
IN=/run/latctl-vm
OUT=$IN/out
mkdir -p "$OUT"
# shellcheck source=/dev/null
. "$IN/vm.conf"   # VM_TOKEN, VM_DEB (file name of the package in $IN), VM_SCENARIO (the plant's scenario)
failures=0
exec > >(tee -a "$OUT/guest.log") 2>&1

uptime_s() { local u; read -r u _ </proc/uptime; echo "$u"; }
# Seconds from uptime T0 to now, as "S.CC" (bash has no floating point; /proc/uptime has two decimals).
elapsed() { local a b; a="$(uptime_s)"; a="${a/./}"; b="${1/./}"; a=$((10#$a - 10#$b)); printf '%d.%02d' $((a / 100)) $((a % 100)); }
marker() { echo "LATCTL-SVC-$1 $VM_TOKEN ${2:+$2 }uptime=$(uptime_s)" >/dev/console; }
log() { echo "svc-test: $*"; }
result() {  # result PASS|FAIL NAME DETAIL
  echo "$1 $2: $3" >>"$OUT/checks.txt"
  log "$1 $2: $3"
  marker CHECK "$2 $1"
  [ "$1" = PASS ] || { failures=$((failures + 1)); dump_unit; }
}
finish() {
  local rc="$1"
  [ "$rc" -ne 0 ] || [ "$failures" -eq 0 ] || rc=1
  journalctl -b --no-pager -o short-monotonic >"$OUT/journal.txt" 2>&1
  systemd-analyze time >"$OUT/systemd-analyze-time.txt" 2>&1
  systemd-analyze blame >"$OUT/systemd-analyze-blame.txt" 2>&1
  tar -c -f /dev/vdc -C "$OUT" . || { log "writing the results to /dev/vdc failed"; [ "$rc" -ne 0 ] || rc=94; }
  sync
  marker END "rc=$rc"
  systemctl poweroff --force --force
  exit "$rc"
}

prop() { systemctl show -P "$1" latctl-fw.service; }
# After a failed check: the unit's state and last log lines on the console, where the host keeps them even when the
# results disk never comes back.
dump_unit() {
  echo "---- latctl-fw.service: $(prop ActiveState)/$(prop SubState) Result=$(prop Result) NRestarts=$(prop NRestarts) MainPID=$(main_pid)"
  journalctl -u latctl-fw.service --no-pager -o short-monotonic -n 40 | sed 's/^/  | /'
}
# wait_until SECONDS CMD...: polls every 0.2 s; 0 once CMD succeeds, 1 after SECONDS of wall time (each poll of
# systemctl itself takes a good part of a second under TCG).
wait_until() {
  local until=$((SECONDS + $1)); shift
  while ! "$@" >/dev/null 2>&1; do
    [ "$SECONDS" -lt "$until" ] || return 1
    sleep 0.2
  done
}
# The checks start the service more often than StartLimitBurst=5 allows within 60 s; before each start by hand the
# rate counter is cleared, as an operator would (the automatic restarts under test are not affected).
manual() { systemctl reset-failed latctl-fw.service; systemctl "$1" latctl-fw.service; }
is_running() { [ "$(prop ActiveState)" = active ] && [ "$(prop SubState)" = running ]; }
main_pid() { prop MainPID; }
# kill SIGNAL PID, only for a real process: "kill -KILL 0" would kill this script's own process group.
signal_main() { [ -n "$2" ] && [ "$2" -gt 1 ] && kill "-$1" "$2"; }
new_main_pid() { local p; p="$(main_pid)"; [ "$p" != 0 ] && [ "$p" != "$1" ] && is_running; }
status_has() { [[ "$(prop StatusText)" == *"$1"* ]]; }
journal_since() { journalctl --no-pager -o cat --since "@$1" "${@:2}"; }
# A /proc/PID/status field.
# One snapshot per call, taken by cat. Bash's read builtin, on a seekable file, reads ahead and seeks back to the
# end of the line it took, so each line of a `while read` loop is a fresh read at an offset. /proc/PID/status is
# regenerated at every read: a field before the offset that changed length meanwhile (VmRSS, the context-switch
# counts) shifts the text under it and the next line comes out cut. CapEff once read as missing that way.
status_field() {
  local snap k v
  snap="$(cat "/proc/$1/status")" || return 1
  while read -r k v; do [ "$k" = "$2:" ] && { echo "$v"; return 0; }; done <<<"$snap"
  return 1
}
latctl_fw_pids() {  # every latctl-fw process, by its executable's name
  local d c
  for d in /proc/[0-9]*; do
    read -r c 2>/dev/null <"$d/comm" || continue
    [ "$c" = latctl-fw ] && echo "${d#/proc/}"
  done
}

marker STARTED
# The end of start-up: every unit of the boot transaction has started (running, or degraded if one failed).
state="$(systemctl is-system-running --wait 2>&1)"
marker BOOTED "state=$state"
log "system state after boot: $state"
systemctl --failed --no-legend >"$OUT/failed-units-at-boot.txt" 2>&1

# ---- 1. Install. The postinst creates the user and enables the service; its start is held back here with
# Debian's policy-rc.d (the way image builds hold services back) so that the configuration can first be fitted to
# this emulator: under TCG on a busy host the guest misses 100 Hz deadlines for reasons of its own, so [watchdog]
# max_missed_deadlines is raised to 1000 (never reached: at most 100 deadlines pass in 1 s). The deadline rule is
# tested on the host (tests/app/fw_service_test.cpp); the stall and bus-fault paths of the watchdog are tested here.
printf '#!/bin/sh\nexit 101\n' >/usr/sbin/policy-rc.d
chmod 755 /usr/sbin/policy-rc.d
if dpkg -i "$IN/$VM_DEB" >"$OUT/dpkg-install.txt" 2>&1; then
  if [ "$(systemctl is-enabled latctl-fw.service 2>&1)" = enabled ] && getent passwd latctl >/dev/null &&
    [ "$(prop ActiveState)" = inactive ]; then
    result PASS install "dpkg -i $VM_DEB: exit 0; user latctl created, latctl-fw.service enabled (start held back by policy-rc.d)"
  else
    result FAIL install "dpkg -i exit 0, but: is-enabled '$(systemctl is-enabled latctl-fw.service 2>&1)', user '$(getent passwd latctl)', state $(prop ActiveState)"
  fi
else
  result FAIL install "dpkg -i $VM_DEB failed: $(tail -n 5 "$OUT/dpkg-install.txt" | tr '\n' ' ')"
  finish 1
fi
rm -f /usr/sbin/policy-rc.d
sed -i 's/^max_missed_deadlines = 10 /max_missed_deadlines = 1000 /' /etc/latctl/latctl-fw.toml
grep -q '^max_missed_deadlines = 1000 ' /etc/latctl/latctl-fw.toml || { result FAIL install "no max_missed_deadlines line to edit"; finish 1; }
systemctl start latctl-fw.service
# Type=notify: "active (running)" only after READY=1 (NotifyAccess=main: from the main PID); the STATUS= text too
# comes only from the firmware's notifications.
if wait_until 60 is_running && [ "$(prop Type)" = notify ] && wait_until 10 status_has "mode OFF"; then
  result PASS ready "Type=notify service active (running) after READY=1 from main PID $(main_pid); StatusText '$(prop StatusText)'"
else
  result FAIL ready "$(prop ActiveState)/$(prop SubState), Type $(prop Type), StatusText '$(prop StatusText)', Result $(prop Result)"
  dump_unit
  finish 1
fi
journalctl -u latctl-fw.service --no-pager -o cat >"$OUT/journal-first-start.txt"

# ---- 2. Its own user, exactly CAP_SYS_NICE and CAP_IPC_LOCK, the hardening in force, the RT set-up applied. ----
pid="$(main_pid)"
uid_want="$(getent passwd latctl | cut -d: -f3)"
cap_want="$(printf '%016x' $(((1 << 23) | (1 << 14))))"   # CAP_SYS_NICE = 23, CAP_IPC_LOCK = 14 (linux/capability.h)
cat "/proc/$pid/status" >"$OUT/proc-status.txt"
read -r -a uids <<<"$(status_field "$pid" Uid)"
read -r -a gids <<<"$(status_field "$pid" Gid)"
gid_want="$(getent group latctl | cut -d: -f3)"
problems=()
[ -n "$uid_want" ] && [ "$uid_want" != 0 ] || problems+=("no system user latctl ($uid_want)")
[ "${uids[*]}" = "$uid_want $uid_want $uid_want $uid_want" ] || problems+=("Uid ${uids[*]} (latctl is $uid_want)")
[ "${gids[*]}" = "$gid_want $gid_want $gid_want $gid_want" ] || problems+=("Gid ${gids[*]} (latctl is $gid_want)")
for f in CapEff CapPrm CapAmb CapBnd; do
  v="$(status_field "$pid" "$f")"
  [ "$v" = "$cap_want" ] || problems+=("$f $v (want $cap_want)")
done
[ "$(status_field "$pid" CapInh)" = "$cap_want" ] || [ "$(status_field "$pid" CapInh)" = 0000000000000000 ] ||
  problems+=("CapInh $(status_field "$pid" CapInh)")
[ "$(status_field "$pid" NoNewPrivs)" = 1 ] || problems+=("NoNewPrivs $(status_field "$pid" NoNewPrivs)")
[ "$(status_field "$pid" Seccomp)" = 2 ] || problems+=("Seccomp $(status_field "$pid" Seccomp) (2 = filter)")
if [ ${#problems[@]} -eq 0 ]; then
  result PASS user-and-capabilities "PID $pid runs as latctl ($uid_want:$gid_want), CapEff=CapPrm=CapBnd=CapAmb=$cap_want (CAP_SYS_NICE|CAP_IPC_LOCK), NoNewPrivs 1, seccomp filter"
else
  result FAIL user-and-capabilities "${problems[*]}"
fi
# /proc/PID/stat: field 40 rt_priority, 41 policy (1 = SCHED_FIFO); after the comm field, which may hold spaces.
rt_of() { local s; s="$(cat "/proc/$1/stat")"; s="${s##*) }"; read -r -a st <<<"$s"; echo "${st[37]} ${st[38]}"; }
read -r prio policy <<<"$(rt_of "$pid")"
locked="$(status_field "$pid" VmLck)"
cpus="$(status_field "$pid" Cpus_allowed_list)"
if [ "$prio" = 80 ] && [ "$policy" = 1 ] && [ "${locked%% *}" -gt 0 ] && [ "$cpus" = 1 ]; then
  result PASS rt-setup "SCHED_FIFO priority $prio, VmLck $locked, loop pinned to CPU $cpus ([rt] of /etc/latctl/latctl-fw.toml)"
else
  result FAIL rt-setup "rt_priority $prio policy $policy VmLck '$locked' Cpus_allowed_list '$cpus' (want 80, 1, > 0, 1)"
fi

# ---- 3. The exposure of the installed unit, and verify on the installed files. ----
systemd-analyze security latctl-fw.service >"$OUT/security.txt" 2>&1
exposure="$(grep -o 'Overall exposure level for latctl-fw.service: .*' "$OUT/security.txt")"
SYSTEMD_LOG_TARGET=console systemd-analyze verify --man=no latctl-fw.service latctl-can@can0.service >"$OUT/verify.txt" 2>&1
verify_rc=$?
if [[ "$exposure" =~ :\ ([0-9.]+)\ (OK|SAFE|PERFECT) ]] && [ "$verify_rc" -eq 0 ] && [ ! -s "$OUT/verify.txt" ]; then
  result PASS security "$exposure; systemd-analyze verify clean"
else
  result FAIL security "'$exposure'; verify rc $verify_rc: $(head -c 300 "$OUT/verify.txt")"
fi

# ---- 4. The CAN bring-up ran before the firmware, and left can0 up. ----
if [ "$(systemctl show -P ActiveState latctl-can@can0.service)" = active ] &&
  ip -details link show dev can0 | grep -q "state UNKNOWN\|state UP" &&
  bringup="$(journalctl -u latctl-can@can0.service --no-pager -o cat | grep "^latctl-can-up: can0")" &&
  [[ "$bringup" == *"virtual CAN link: up"* ]]; then
  result PASS can-bring-up "latctl-can@can0.service active, can0 up: '$bringup'"
else
  result FAIL can-bring-up "$(systemctl status latctl-can@can0.service --no-pager 2>&1 | head -n 12 | tr '\n' ' ')"
fi

# ---- 5. SIGKILL: systemd restarts it (Restart=on-failure). ----
pid="$(main_pid)" n0="$(prop NRestarts)" t0="$(uptime_s)"
signal_main KILL "$pid"
if wait_until 30 new_main_pid "$pid"; then
  result PASS restart-on-sigkill "PID $pid killed; PID $(main_pid) running $(elapsed "$t0") s later; NRestarts $n0 -> $(prop NRestarts)"
else
  result FAIL restart-on-sigkill "no new main PID 30 s after SIGKILL of $pid: $(prop ActiveState)/$(prop SubState), NRestarts $(prop NRestarts)"
fi

# ---- 6. SIGSTOP: the loop stalls, no more WATCHDOG=1, the watchdog fires, systemd restarts it. ----
pid="$(main_pid)" n0="$(prop NRestarts)" t0="$(date +%s.%N)" u0="$(uptime_s)"
signal_main STOP "$pid"
if wait_until 30 new_main_pid "$pid" &&
  journal_since "$t0" -u latctl-fw.service | grep -q "Watchdog timeout"; then
  result PASS watchdog-on-stall "SIGSTOP to $pid: '$(journal_since "$t0" -u latctl-fw.service | grep -m1 "Watchdog timeout")'; PID $(main_pid) running $(elapsed "$u0") s after the stall; NRestarts $n0 -> $(prop NRestarts)"
else
  result FAIL watchdog-on-stall "after SIGSTOP of $pid: $(prop ActiveState)/$(prop SubState) PID $(main_pid); journal: $(journal_since "$t0" -u latctl-fw.service | tail -n 5 | tr '\n' ' ')"
  kill -CONT "$pid" 2>/dev/null
fi

# ---- 7. The bus fails for longer than [watchdog] bus_fault_s (5 s): unhealthy, the watchdog fires. ----
pid="$(main_pid)" t0="$(date +%s.%N)"
ip link set dev can0 down
if wait_until 30 status_has "UNHEALTHY" && unhealthy="$(prop StatusText)" && wait_until 30 new_main_pid "$pid" &&
  journal_since "$t0" -u latctl-fw.service | grep -q "Watchdog timeout"; then
  ip link set dev can0 up
  result PASS watchdog-on-bus-fault "can0 down: StatusText '$unhealthy', then the watchdog fired and PID $(main_pid) replaced $pid"
else
  ip link set dev can0 up
  result FAIL watchdog-on-bus-fault "can0 down: StatusText '$(prop StatusText)', PID $(main_pid) (was $pid); journal: $(journal_since "$t0" -u latctl-fw.service | tail -n 4 | tr '\n' ' ')"
fi
wait_until 30 is_running

# ---- 8. SIGTERM while steering: the last STEERING_COMMAND has the request bit off (decoded on the host). ----
manual restart
wait_until 30 is_running
candump -L can0 >"$OUT/sigterm-candump.log" 2>"$OUT/sigterm-candump.err" &
candump_pid=$!
latctl plant --vehicle /etc/latctl/vehicles/lincoln_mkz.toml --scenario "$IN/$VM_SCENARIO.toml" --bus socketcan:can0 \
  --duration 0 --wait-controller 10 --out "$OUT/plant" >"$OUT/plant.txt" 2>&1 &
plant_pid=$!
if wait_until 60 status_has "mode ACTIVE"; then
  active_status="$(prop StatusText)"
  sleep 1
  pid="$(main_pid)" t0="$(date +%s.%N)"
  systemd-analyze log-level debug
  systemctl stop latctl-fw.service
  systemd-analyze log-level info
  sleep 0.3
  kill -INT "$candump_pid"; wait "$candump_pid"
  kill -TERM "$plant_pid" 2>/dev/null; wait "$plant_pid" 2>/dev/null
  stopping="$(journal_since "$t0" -u latctl-fw.service | grep -m1 "notification message from PID $pid (STOPPING=1")"
  code="$(prop ExecMainStatus)" result_prop="$(prop Result)"
  if [ -n "$stopping" ] && [ "$code" = 0 ] && [ "$result_prop" = success ] && [ "$(prop NRestarts)" = 0 ]; then
    result PASS sigterm "while '$active_status': stopped, exit 0, no restart; '$stopping'; bus log sigterm-candump.log (decoded by the host)"
  else
    result FAIL sigterm "after systemctl stop: exit $code, Result $result_prop, NRestarts $(prop NRestarts), STOPPING line '$stopping'"
  fi
  journal_since "$t0" -u latctl-fw.service >"$OUT/journal-sigterm.txt"
else
  result FAIL sigterm "the plant did not get the controller to ACTIVE within 60 s: StatusText '$(prop StatusText)'; plant: $(tail -n 3 "$OUT/plant.txt" | tr '\n' ' ')"
  kill -INT "$candump_pid" 2>/dev/null; kill -TERM "$plant_pid" 2>/dev/null
  wait "$candump_pid" "$plant_pid" 2>/dev/null   # not a bare wait: the tee of this script's output is a child too
fi

# ---- 9. The configuration in /etc/latctl is the one used; a broken one keeps the service from starting. ----
cp /etc/latctl/latctl-fw.toml "$OUT/latctl-fw.toml.orig"
sed -i 's/^priority = 80 /priority = 41 /' /etc/latctl/latctl-fw.toml
manual restart
if wait_until 30 is_running && read -r prio policy <<<"$(rt_of "$(main_pid)")" && [ "$prio" = 41 ] && [ "$policy" = 1 ]; then
  result PASS config-used "[rt] priority = 41 in /etc/latctl/latctl-fw.toml: the restarted firmware runs SCHED_FIFO $prio"
else
  result FAIL config-used "after priority = 41: running=$(is_running && echo yes || echo no), rt_priority '$prio' policy '$policy'"
fi
sed -i 's/^priority = 41 /priority = 500 /' /etc/latctl/latctl-fw.toml
t0="$(date +%s.%N)"
systemctl reset-failed latctl-fw.service
systemctl restart latctl-fw.service >"$OUT/broken-restart.txt" 2>&1
restart_rc=$?
sleep 3   # long enough for RestartSec=500ms to bring it back, were it restarted
line="$(journal_since "$t0" -u latctl-fw.service | grep -m1 "rt.priority")"
if [ "$restart_rc" -ne 0 ] && [ "$(prop ActiveState)" = failed ] && [ "$(prop ExecMainStatus)" = 2 ] &&
  [ "$(prop NRestarts)" = 0 ] && [[ "$line" == *"/etc/latctl/latctl-fw.toml"*"500"* ]]; then
  result PASS broken-config "priority = 500: systemctl restart exit $restart_rc, failed with exit 2 and no restart; journal: '$line'"
else
  result FAIL broken-config "restart rc $restart_rc, $(prop ActiveState), exit $(prop ExecMainStatus), NRestarts $(prop NRestarts), journal line '$line'"
fi
cp "$OUT/latctl-fw.toml.orig" /etc/latctl/latctl-fw.toml
manual start
wait_until 30 is_running

# ---- 10. Upgrade in place (the same package again): a local edit of a conffile survives, the service restarts. ----
echo "# edited on this board" >>/etc/latctl/latctl-fw.toml
pid="$(main_pid)"
if dpkg -i "$IN/$VM_DEB" >"$OUT/dpkg-reinstall.txt" 2>&1 && wait_until 30 new_main_pid "$pid" &&
  [ "$(tail -n 1 /etc/latctl/latctl-fw.toml)" = "# edited on this board" ]; then
  result PASS reinstall "dpkg -i again: the edited /etc/latctl/latctl-fw.toml kept, PID $pid replaced by $(main_pid)"
else
  result FAIL reinstall "dpkg -i again: rc/log $(tail -n 3 "$OUT/dpkg-reinstall.txt" | tr '\n' ' '), PID $(main_pid) (was $pid), last line '$(tail -n 1 /etc/latctl/latctl-fw.toml)'"
fi

# ---- 11. dpkg -r leaves no process; purge removes the configuration. ----
if dpkg -r latctl >"$OUT/dpkg-remove.txt" 2>&1 && sleep 0.5 && [ -z "$(latctl_fw_pids)" ] &&
  [ ! -e /usr/bin/latctl-fw ] && [ -f /etc/latctl/latctl-fw.toml ]; then
  result PASS remove "dpkg -r: no latctl-fw process, /usr/bin/latctl-fw gone, conffiles kept until purge"
else
  result FAIL remove "dpkg -r: processes '$(latctl_fw_pids | tr '\n' ' ')'; $(tail -n 3 "$OUT/dpkg-remove.txt" | tr '\n' ' ')"
fi
if dpkg --purge latctl >"$OUT/dpkg-purge.txt" 2>&1 && [ ! -e /etc/latctl ]; then
  result PASS purge "dpkg --purge: /etc/latctl removed"
else
  result FAIL purge "dpkg --purge: $(tail -n 3 "$OUT/dpkg-purge.txt" | tr '\n' ' '); /etc/latctl: $(ls /etc/latctl 2>&1 | tr '\n' ' ')"
fi

finish 0
