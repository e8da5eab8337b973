#!/usr/bin/python3
"""The HIL command audit's limits (scripts/hil/command_audit.py, bounds_deg) against the golden table.

  command_audit_golden.py GOLDEN.csv PARAMS.json

For every row: the audit's own reading of the vehicle file (vehicle_limits), with the row's limit set, and its
bounds at the row's speed; a bound more than 1e-9 relative off the table is printed. Exit 0 when every row agrees,
1 otherwise, 2 when a file cannot be read.
"""

import csv
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "scripts", "hil"))
import command_audit  # noqa: E402


def agree(actual, expected):
    return abs(actual - expected) <= 1e-9 * abs(expected)


def main():
    golden, params = sys.argv[1], sys.argv[2]
    try:
        with open(golden, encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
        limits = {}
        bad = 0
        for r in rows:
            if r["vehicle_file"] not in limits:
                limits[r["vehicle_file"]] = command_audit.vehicle_limits(os.path.join(ROOT, r["vehicle_file"]), params)
            p = dict(limits[r["vehicle_file"]])
            p["a_max"] = float(r["max_lateral_accel_mps2"])
            p["j_max"] = float(r["max_lateral_jerk_mps3"])
            speed = float(r["speed_mps"])
            angle, rate = command_audit.bounds_deg(p, speed)
            for name, got, want in (("angle", angle, float(r["angle_limit_deg"])),
                                    ("rate", rate, float(r["rate_limit_deg_s"]))):
                if not agree(got, want):
                    bad += 1
                    print(f"{r['vehicle']} a_max {r['max_lateral_accel_mps2']} j_max {r['max_lateral_jerk_mps3']} "
                          f"at {speed} m/s ({r['angle_bound_by']}, {r['rate_bound_by']}): {name} {got!r}, golden "
                          f"{want!r} ({100 * (got / want - 1):+.1f} %)")
    except (OSError, KeyError, ValueError, command_audit.AuditError) as e:
        print(f"command_audit_golden: error: {e}", file=sys.stderr)
        return 2
    print(f"{len(rows)} rows, {bad} bounds disagree")
    return 0 if bad == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
