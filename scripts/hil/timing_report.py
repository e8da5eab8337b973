#!/usr/bin/python3
"""Host and VM loop timing side by side (docs/hil.md, "Loop timing"), from the timing check's timing-verdict.json files.

  timing_report.py [--host DIR] --vm DIR [--md OUT] [--json OUT]

Owns the one table docs/hil.md quotes: per machine, cyclictest's and latctl-fw's wake-up latency (p50, p99, max,
microseconds) measured in the same run, latctl-fw p99 / cyclictest p99 (goal <= 1.5), and the TCG slowdown factor:
the CPU time of the same `latctl sim` run in the VM over the host's, and the same for latctl-fw's compute time per
cycle (both are the same work on both machines, so their ratio is the emulation's cost, not the firmware's).
"""

import argparse
import json
import os
import sys


def load(d):
    p = os.path.join(d, "timing-verdict.json")
    try:
        with open(p, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        sys.exit(f"timing_report: {p}: {e}")


def g(v):
    return "n/a" if v is None else (f"{v:.0f}" if v >= 100 else f"{v:.1f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--host")
    ap.add_argument("--vm", required=True)
    ap.add_argument("--md")
    ap.add_argument("--json")
    a = ap.parse_args()
    runs = [("host", load(a.host))] if a.host else []
    runs.append(("vm", load(a.vm)))
    lines = ["| machine | cyclictest p50 / p99 / max (us) | latctl-fw p50 / p99 / max (us) | latctl-fw p99 / "
             "cyclictest p99 (goal <= 1.5) | latctl-fw compute p50 (us) | latctl sim CPU (s) |",
             "|---|---|---|---:|---:|---:|"]
    for name, v in runs:
        c, f = v["cyclictest_us"], v["latctl_fw_us"]
        r = v["p99_ratio"]
        lines.append(f"| {name} | {g(c['p50_us'])} / {g(c['p99_us'])} / {g(c['max_us'])} | {g(f['p50_us'])} / "
                     f"{g(f['p99_us'])} / {g(f['max_us'])} | {'n/a' if r is None else f'{r:.2f}'} "
                     f"({'met' if v['goal_met'] else 'missed'}) | {g(v['latctl_fw_compute_us']['p50_us'])} | "
                     f"{v['sim_cpu_s']:.3f} |")
    out = {"runs": dict(runs)}
    if a.host:
        h, m = runs[0][1], runs[1][1]
        out["tcg_slowdown_sim_cpu"] = m["sim_cpu_s"] / h["sim_cpu_s"] if h["sim_cpu_s"] > 0 else None
        hc, mc = h["latctl_fw_compute_us"]["p50_us"], m["latctl_fw_compute_us"]["p50_us"]
        out["tcg_slowdown_fw_compute_p50"] = mc / hc if hc > 0 else None
        out["vm_over_host_cyclictest_p99"] = (m["cyclictest_us"]["p99_us"] / h["cyclictest_us"]["p99_us"]
                                              if h["cyclictest_us"]["p99_us"] else None)
        lines.append("")
        lines.append(f"TCG slowdown (VM / host, same work): latctl sim {g(out['tcg_slowdown_sim_cpu'])}x CPU time, "
                     f"latctl-fw cycle compute p50 {g(out['tcg_slowdown_fw_compute_p50'])}x; cyclictest p99 VM / host "
                     f"{g(out['vm_over_host_cyclictest_p99'])}x")
    text = "\n".join(lines) + "\n"
    sys.stdout.write(text)
    if a.md:
        with open(a.md, "w", encoding="utf-8") as f:
            f.write(text)
    if a.json:
        with open(a.json, "w", encoding="utf-8") as f:
            json.dump(out, f, indent=2)
            f.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
