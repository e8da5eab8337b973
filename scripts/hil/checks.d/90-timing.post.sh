#!/bin/bash
# hil-check: cyclictest's histogram and latctl-fw's statistics are complete and give p50/p99/max wake-up latency side by side, with latctl-fw p99 / cyclictest p99 (goal <= 1.5, reported)
# hil-timeout: 30
# Owns turning the timing evidence into the stats files and the one ratio the timing goal is stated in
# (latctl-fw p99 / cyclictest p99 <= 1.5, docs/hil.md, "Loop timing"). The check fails only when the evidence is incomplete (a cycle missing from a count, SCHED_FIFO not applied); the 1.5x goal is
# measured and reported (timing-verdict.json, docs/hil.md), because on a shared or emulated machine it says as much
# about the machine as about the firmware.
source "$HIL_LIB"
py=/usr/bin/python3
stats="$HIL_ROOT/scripts/lib/cyclictest_stats.py"
"$py" "$stats" hist cyclictest.hist --json cyclictest-stats.json >/dev/null || hil_fail "cannot read cyclictest.hist"
"$py" "$stats" fw fw-stats.json --json fw-wakeup-stats.json >/dev/null || hil_fail "cannot read latctl-fw's fw-stats.json"
loops="$(sed -n 's/.*loops=\([0-9]*\).*/\1/p' conditions.txt)"
"$py" - cyclictest-stats.json fw-stats.json "$loops" cpu.txt conditions.txt <<'PY' || hil_fail "timing evidence incomplete"
import json, sys
ct, fw = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
loops = int(sys.argv[3])
cpu = dict(l.strip().split("=", 1) for l in open(sys.argv[4]) if "=" in l)
cond = dict(l.strip().split("=", 1) for l in open(sys.argv[5]) if l.startswith(("in_vm=", "cpus=", "kernel=")))
if ct["samples"] != loops:
    sys.exit(f"cyclictest counted {ct['samples']} wake-ups, expected {loops}")
period_s = fw["period_ns"] * 1e-9
served = fw["cycles"] + fw["missed_deadlines"]
if abs(served - fw["duration_s"] / period_s) > 2 or fw["wakeup_latency_ns"]["count"] != fw["cycles"]:
    sys.exit(f"latctl-fw: {fw['cycles']} cycles + {fw['missed_deadlines']} skipped in {fw['duration_s']} s, "
             f"{fw['wakeup_latency_ns']['count']} wake-ups recorded")
if not fw["rt"]["priority"]["ok"]:
    sys.exit(f"latctl-fw ran without SCHED_FIFO: {fw['rt']['priority']['message']}")
fw_p99 = fw["wakeup_latency_ns"]["p99"] / 1000.0
ratio = fw_p99 / ct["p99_us"] if ct["p99_us"] else None
verdict = {
    "in_vm": cond.get("in_vm") == "1", "cpus": cond.get("cpus"), "kernel": cond.get("kernel"),
    "cyclictest_us": {k: ct[k] for k in ("samples", "p50_us", "p99_us", "max_us")},
    "latctl_fw_us": {"samples": fw["wakeup_latency_ns"]["count"], "p50_us": fw["wakeup_latency_ns"]["p50"] / 1000.0,
                     "p99_us": fw_p99, "max_us": fw["wakeup_latency_ns"]["max"] / 1000.0},
    "latctl_fw_compute_us": {"p50_us": fw["compute_ns"]["p50"] / 1000.0, "p99_us": fw["compute_ns"]["p99"] / 1000.0},
    "latctl_fw_cycles": fw["cycles"], "latctl_fw_missed_deadlines": fw["missed_deadlines"],
    "p99_ratio": ratio, "goal_p99_ratio": 1.5, "goal_met": ratio is not None and ratio <= 1.5,
    "sim_cpu_s": float(cpu["cpu_s"]), "sim_wall_s": float(cpu["wall_s"]),
}
json.dump(verdict, open("timing-verdict.json", "w"), indent=2)
print(f"latctl-fw p99 / cyclictest p99 = {ratio:.2f} (goal <= 1.5: {'met' if verdict['goal_met'] else 'MISSED'}); "
      f"latctl-fw compute p50 {verdict['latctl_fw_compute_us']['p50_us']:.1f} us; latctl sim offset_left_20mps "
      f"{verdict['sim_cpu_s']:.3f} s CPU")
PY
"$py" "$stats" compare cyclictest=cyclictest-stats.json latctl-fw=fw-wakeup-stats.json --md timing.md
