#!/bin/bash
# hil-check: wake-up latency of latctl-fw's loop (null bus) beside cyclictest's, same 10 ms period, SCHED_FIFO priority and run; and the CPU speed of this machine (latctl sim)
# hil-bin: latctl-fw latctl
# hil-tools: cyclictest
# hil-data: firmware/config tools/scenarios
# hil-timeout: 120
# hil-host-reference: yes
# Owns the loop-timing comparison (docs/hil.md, "Loop timing"): cyclictest measures the best wake-up latency a 100 Hz
# SCHED_FIFO thread gets on this machine; latctl-fw with the null bus (no kernel CAN needed, so the same run works on
# the host) runs its real loop beside it, started together, same period and priority, so both see the same machine
# at the same time. It measures, it does not judge (the post part checks completeness and reports the ratio). After
# that, `latctl sim` of one scenario (pure CPU work, the same on every machine) times this machine's speed: host
# over VM is the TCG slowdown factor.
source "$HIL_LIB"
fw="$(hil_bin latctl-fw)"
latctl="$(hil_bin latctl)"

period_us=10000                                  # the controller's 100 Hz
prio="${HIL_TIMING_PRIO:-80}"                    # SCHED_FIFO priority; latctl-fw gets the same
duration_s="${HIL_TIMING_DURATION_S:-20}"
hist_limit_us=20000                              # two periods; slower wake-ups land in the overflow count
case "$duration_s" in ''|*[!0-9]*|0) hil_fail "HIL_TIMING_DURATION_S='$duration_s' is not a positive whole number" ;; esac
loops=$((duration_s * 1000000 / period_us))
fw_duration_s=$((duration_s + 1))   # started first and stopping last: cyclictest's whole run is inside latctl-fw's

{
  echo "in_vm=$HIL_IN_VM"
  echo "cpus=$(nproc)"
  echo "kernel=$(uname -r)"
  echo "loadavg_before=$(cat /proc/loadavg)"
  echo "period_us=$period_us priority=$prio loops=$loops"
} >conditions.txt

# latctl-fw's loop as it runs on the car (mlockall, timer slack 1 ns from its config), on the null bus.
hil_bg fw "$fw" --config "$HIL_ROOT/firmware/config/latctl-fw.toml" --bus null --rt-priority "$prio" \
  --duration "$fw_duration_s" --stats-json "$HIL_OUT/fw-stats.json"
sleep 0.5
# -m mlockall, -p FIFO priority, -i period, -l exact sample count, -q summary only, -h 1 us histogram.
cyclictest -m -p "$prio" -i "$period_us" -l "$loops" -q -h "$hist_limit_us" --histfile=cyclictest.hist \
  >cyclictest.txt 2>cyclictest.err || hil_fail "cyclictest failed (SCHED_FIFO not permitted?): $(cat cyclictest.err)"
hil_wait_exit fw 30
[ "$HIL_STOP_RC" -eq 0 ] || hil_fail "latctl-fw exited $HIL_STOP_RC: $(tail -5 fw.out)"
echo "loadavg_after=$(cat /proc/loadavg)" >>conditions.txt
grep -q '^# Total:' cyclictest.hist || hil_fail "cyclictest wrote no histogram"
grep -q 'SCHED_FIFO priority' fw.out && ! grep -q 'SCHED_FIFO: NOT APPLIED' fw.out ||
  hil_fail "latctl-fw did not get SCHED_FIFO $prio: $(grep 'rt:' fw.out)"
hil_log "cyclictest wake-up latency (us):" $(sed -nE 's/^# (Min|Avg|Max) Latencies: 0*([0-9])/\1 \2/p' cyclictest.hist)
hil_log "$(grep 'wake-up latency' fw.out)"

# CPU speed: the same deterministic simulation everywhere; the fastest of three runs (least disturbed).
TIMEFORMAT='%R %U %S'
for i in 1 2 3; do
  rc=0
  { time "$latctl" sim --vehicle "$HIL_ROOT/firmware/config/vehicles/lincoln_mkz.toml" \
      --scenario offset_left_20mps --out "$HIL_OUT/cpu-sim" >/dev/null 2>cpu-sim.err; } 2>>cpu-times.txt || rc=$?
  [ "$rc" -le 1 ] || hil_fail "latctl sim failed ($rc): $(cat cpu-sim.err)"   # 1: the run broke a limit; timed all the same
done
# real user sys per run; user+sys is the CPU time (on a busy host wall time also counts the wait for a core).
awk '{ cpu = $2 + $3; if (NR == 1 || cpu < best) best = cpu; if (NR == 1 || $1 < wall) wall = $1 }
     END { printf "cpu_s=%.3f\nwall_s=%.3f\n", best, wall }' cpu-times.txt >cpu.txt
hil_log "latctl sim offset_left_20mps: $(tr '\n' ' ' <cpu.txt)"
