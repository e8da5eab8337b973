"""What the closed-loop judges (judge_closed_loop.py, judge_port_loop.py) share: reading a run's evidence, the HIL/SIL
factor, and how a verdict is written out (the JSON file, the markdown row, one line per failure)."""

import json
import sys


def load(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        sys.exit(f"judge: cannot read {path}: {e}")


def run_env(path):
    """KEY=VALUE lines of a run folder's run.env."""
    env = {}
    with open(path, encoding="utf-8") as f:
        for line in f:
            k, sep, v = line.strip().partition("=")
            if sep:
                env[k] = v
    return env


def ratio(hil, sil):
    """HIL over SIL; None when either is missing, inf for any error against an errorless SIL run."""
    if sil is None or hil is None:
        return None
    if sil == 0:
        return 0.0 if hil == 0 else float("inf")
    return hil / sil


def add_common_arguments(ap):
    """The options both judges take: the run folder, the host's latctl, the vehicle file, the HIL/SIL bar, the missed
    deadline bar, and where the verdict goes."""
    ap.add_argument("run_dir")
    ap.add_argument("--latctl", required=True)
    ap.add_argument("--vehicle", required=True)
    ap.add_argument("--max-factor", type=float, default=2.0)
    ap.add_argument("--max-missed-fraction", type=float, help="default 0.01, in the VM 0.05")
    ap.add_argument("--json", help="write the verdict here")
    ap.add_argument("--header", action="store_true", help="print the table header first")


def report(args, result, row_head, row):
    """The verdict: to --json, then (with --header) the table head, the row and one line per problem."""
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(result, f, indent=2)
            f.write("\n")
    if args.header:
        print(row_head)
    print(row(result))
    for p in result["problems"]:
        print(f"  FAIL {result['scenario']}: {p}")
