#!/usr/bin/python3
"""Instructions per controller step over the scenario suite (callgrind; architecture-neutral, load-independent).

Runs `latctl sim` of every scenario in tools/scenarios/ with latctl's own controller under
`valgrind --tool=callgrind`, collecting inside the firmware cycle (`app::FwCycle::step`), and takes the calls of
`latctl::core::Controller::step` from it with their inclusive instructions (the law, the limiter, the supervisor:
everything the controller does in one cycle; not the RX checks and TX encoding around it).
Prints a Markdown table per scenario and the median and the maximum over the suite.

    scripts/step_cost.py [--bin-dir build/bin] [--out out/step-cost]

Exit 0 with the table, 2 on a usage error or a missing tool (named), 1 when a run failed.
"""
import argparse
import os
import re
import shutil
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
STEP = "latctl::core::Controller::step"


def parse_callgrind(path):
    """Calls of Controller::step and their inclusive instructions, summed over every call site.

    Collection is on inside FwCycle::step (the caller), so each call of Controller::step is recorded as a call arc
    (cfn= / calls= / one cost line whose first number is the callee's inclusive Ir). Names are compressed: "(id)
    name" on first use, "(id)" after it, shared between fn= and cfn= lines.
    """
    names = {}
    calls = 0
    ir = 0
    state = 0  # 0: nothing pending, 1: cfn= is step, wait for calls=, 2: calls= seen, next line is the cost
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            m = re.match(r"(c?fn)=\((\d+)\)(?: (.*))?", line)
            if m:
                if m.group(3):
                    names[m.group(2)] = m.group(3).strip()
                state = 1 if m.group(1) == "cfn" and names.get(m.group(2), "").startswith(STEP + "(") else 0
                continue
            if state == 1 and line.startswith("calls="):
                calls += int(line[6:].split()[0])
                state = 2
                continue
            if state == 2:
                ir += int(line.split()[1])
                state = 0
    return ir, calls


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin-dir", default=os.path.join(ROOT, "build", "bin"))
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "step-cost"))
    args = ap.parse_args()
    latctl = os.path.join(args.bin_dir, "latctl")
    if not os.access(latctl, os.X_OK):
        print(f"step_cost.py: {latctl} does not exist (build the release preset)", file=sys.stderr)
        return 2
    if shutil.which("valgrind") is None:
        print("step_cost.py: valgrind is not installed (Debian package valgrind)", file=sys.stderr)
        return 2
    scen_dir = os.path.join(ROOT, "tools", "scenarios")
    scenarios = sorted(f[:-5] for f in os.listdir(scen_dir) if f.endswith(".toml"))
    os.makedirs(args.out, exist_ok=True)
    rows = []
    for s in scenarios:
        cg = os.path.join(args.out, f"callgrind.{s}.out")
        run = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={cg}",
                              "--collect-atstart=no", "--toggle-collect=latctl::app::FwCycle::step*",
                              latctl, "sim", "--scenario", s, "--controller", "lqr",
                              "--out", os.path.join(args.out, s)],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if run.returncode != 0:
            print(f"step_cost.py: {s}: latctl sim exited {run.returncode}:\n{run.stderr[-2000:]}", file=sys.stderr)
            return 1
        total, calls = parse_callgrind(cg)
        if not total or calls == 0:
            print(f"step_cost.py: {s}: no calls of {STEP} in {cg}", file=sys.stderr)
            return 1
        rows.append((s, calls, total, total / calls))
    print("| scenario | steps | instructions | per step |")
    print("|---|---:|---:|---:|")
    for s, calls, total, per in rows:
        print(f"| `{s}` | {calls} | {total} | {per:.0f} |")
    per = [r[3] for r in rows]
    print(f"\nper step over {len(rows)} scenarios: median {statistics.median(per):.0f}, "
          f"max {max(per):.0f} ({rows[per.index(max(per))][0]}), min {min(per):.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
