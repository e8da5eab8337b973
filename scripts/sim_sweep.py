#!/usr/bin/python3
"""Parameter sweeps behind the numbers in docs/sim.md, reproducible with one command each.

  sim_sweep.py baselines   Stanley as published (gain k, yaw-rate damping, steering-delay damping; soft speed 1 m/s),
                           pure-pursuit look-ahead (L_min, k), and Apollo's defaults against the variants that
                           show what each default does: max |e| per tracking scenario, ranked by their sum
  sim_sweep.py lqr         the lqr controller with one cause changed at a time (camera latency, EPS delay, inner
                           loop, preview, return path, R): what makes it miss the targets

Each variant is a copy of the vehicle file with a few keys changed (written to --work), run through
`latctl sim --suite` on the tracking scenarios. Needs a built `latctl` (--latctl, default build/bin/latctl).
"""
import argparse
import json
import os
import re
import subprocess
import sys

TRACKING = ["offset_left_20mps", "offset_right_20mps", "arc_r500_25mps", "clothoid_r250_25mps", "s_curve_30mps",
            "speed_sweep_5_35mps", "dlc_iso3888_20mps"]


def run_suite(latctl, vehicle, out, controllers, extra_args=()):
    cmd = [latctl, "sim", "--suite", "--vehicle", vehicle, "--out", out, "--controllers", controllers,
           "--scenarios", ",".join(TRACKING), *extra_args]
    p = subprocess.run(cmd, capture_output=True, text=True)
    path = os.path.join(out, "suite.json")
    if not os.path.isfile(path):
        raise SystemExit(f"{' '.join(cmd)} failed ({p.returncode}):\n{p.stderr}")
    with open(path) as f:
        return json.load(f)["results"]


def cells(results):
    out = []
    for r in results:
        m = r["metrics"]
        text = f"{m['max_abs_lateral_error_m']:.3f}"
        if r["scenario"].startswith("offset"):
            st = m["settle_time_s"]
            text += f" (settle {'-' if st is None else f'{st:.1f}'}, os {m['overshoot_m'] or 0.0:.3f})"
        if m.get("steady_state_lateral_error_m") is not None:
            text += f" (ss {m['steady_state_lateral_error_m']:.3f})"
        out.append(text)
    return out


def header():
    return "| variant | " + " | ".join(TRACKING) + " | sum max\\|e\\| |\n|---|" + "---:|" * (len(TRACKING) + 1)


def row(name, results):
    total = sum(r["metrics"]["max_abs_lateral_error_m"] for r in results)
    return f"| {name} | " + " | ".join(cells(results)) + f" | {total:.2f} |"


def variant_file(base_text, work, name, replace=(), append=""):
    text = base_text
    for pattern, repl in replace:
        new, n = re.subn(pattern, repl, text, flags=re.M)
        if n != 1:
            raise SystemExit(f"variant {name}: pattern {pattern!r} matched {n} times in the vehicle file")
        text = new
    path = os.path.join(work, f"{name}.toml")
    with open(path, "w") as f:
        f.write(text + "\n" + append)
    return path


def total(results):
    return sum(r["metrics"]["max_abs_lateral_error_m"] for r in results)


MAX_OVERSHOOT_M = 0.1  # a damped answer to the 0.5 m offsets (lqr's own target is 0.05 m)


def damped(results):
    return all((r["metrics"].get("overshoot_m") or 0.0) <= MAX_OVERSHOOT_M and r["metrics"]["settle_time_s"] is not None
               for r in results if r["scenario"].startswith("offset"))


def chosen(rows):
    """The tuning rule: the smallest sum of max |e| over the tracking scenarios among the variants that settle both
    offsets with at most MAX_OVERSHOOT_M of overshoot."""
    ok = [t for t in rows if damped(t[2])]
    if not ok:
        return "no variant settles both offsets within the overshoot bound"
    best = min(ok, key=lambda t: t[0])
    return f"{best[1]} (sum {best[0]:.3f} m, offsets settled with overshoot <= {MAX_OVERSHOOT_M} m)"


def sweep_baselines(a, base_text):
    vehicle = variant_file(base_text, a.work, "base")
    print("Stanley (k in 1/s, k_yaw in s, k_steer; soft speed 1 m/s; curvature feedforward on), best 12:\n")
    rows = []
    for k in (0.5, 1.0, 2.0, 3.0, 5.0):
        for kyaw in (0.0, 0.05, 0.1, 0.2, 0.4):
            for ksteer in (0.0, 0.5, 1.0, 2.0):
                name = f"k = {k}, k_yaw = {kyaw}, k_steer = {ksteer}"
                res = run_suite(a.latctl, vehicle, os.path.join(a.work, f"stanley_{k}_{kyaw}_{ksteer}"), "stanley",
                                ["--stanley-k", str(k), "--stanley-yaw-damping", str(kyaw),
                                 "--stanley-steer-damping", str(ksteer)])
                rows.append((total(res), name, res))
    rows.sort(key=lambda t: t[0])
    print(header())
    for _, name, res in rows[:12]:
        print(row(name, res), flush=True)
    print(f"\n({len(rows)} combinations; worst sum {rows[-1][0]:.2f} m: {rows[-1][1]})")
    print(f"\nchosen: {chosen(rows)}")
    print("\nApollo: its defaults (Q = diag(0.05, 0, 1, 0) scheduled on speed, R = 1, look-ahead 1.4224 m) and the "
          "variants that show what each default does:\n")
    print(header())
    for name, args in (("defaults", []), ("look-ahead off", ["--apollo-lookahead", "0"]),
                       ("gain scheduler off", ["--apollo-no-gain-scheduler"]), ("R = 10", ["--apollo-r", "10"]),
                       ("R = 100", ["--apollo-r", "100"])):
        res = run_suite(a.latctl, vehicle, os.path.join(a.work, f"apollo_{len(name)}_{name[:4]}"), "apollo", args)
        print(row(name, res), flush=True)
    print("\nPure pursuit (L_d = max(L_min, k v)):\n")
    print(header())
    pp = []
    for lmin in (3.0, 5.0):
        for kv in (0.5, 0.6, 0.75, 0.9, 1.0, 1.25, 1.5):
            res = run_suite(a.latctl, vehicle, os.path.join(a.work, f"pp_{lmin}_{kv}"), "pure_pursuit",
                            ["--pp-lookahead-min", str(lmin), "--pp-lookahead-gain", str(kv)])
            print(row(f"L_min {lmin} m, k {kv} s", res), flush=True)
            pp.append((total(res), f"L_min {lmin} m, k {kv} s", res))
    print(f"\nchosen: {chosen(pp)}")


def sweep_lqr(a, base_text):
    r_line = r"^r = .*$"
    variants = [
        ("as shipped", (), ""),
        ("camera latency 0 (plant)", (), "[plant.camera]\nlatency_s = 0.0\n"),
        ("EPS transport delay 0 (plant)", (), "[plant.steering]\ntransport_delay_s = 0.0\n"),
        ("no inner angle loop", (), "[controller]\nangle_loop_kp = 0.0\nangle_loop_ki_per_s = 0.0\n"),
        ("preview 0 s", (), "[controller]\npreview_time_s = 0.0\n"),
        ("preview 0.3 s", (), "[controller]\npreview_time_s = 0.3\n"),
        ("no return path", (), "[controller]\nreturn_path_enabled = false\n"),
    ]
    for r in (10.0, 100.0, 500.0, 2000.0, 5000.0, 20000.0):
        variants.append((f"constant R = {r:g}", ((r_line, f"r = {r}"),), ""))
    variants.append(("R = 2000, camera latency 0", ((r_line, "r = 2000.0"),), "[plant.camera]\nlatency_s = 0.0\n"))
    print(header())
    for i, (name, repl, append) in enumerate(variants):
        if "[controller]" in append and "[controller]" in base_text:
            print(f"| {name} | (skipped: the vehicle file already has a [controller] section) |")
            continue
        vehicle = variant_file(base_text, a.work, f"lqr_{i}", repl, append)
        res = run_suite(a.latctl, vehicle, os.path.join(a.work, f"lqr_{i}"), "lqr")
        print(row(name, res), flush=True)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=["baselines", "lqr"])
    ap.add_argument("--vehicle", default="firmware/config/vehicles/lincoln_mkz.toml")
    ap.add_argument("--latctl", default="build/bin/latctl")
    ap.add_argument("--work", default="out/sweep")
    a = ap.parse_args(argv)
    os.makedirs(a.work, exist_ok=True)
    with open(a.vehicle) as f:
        base_text = f.read()
    (sweep_baselines if a.what == "baselines" else sweep_lqr)(a, base_text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
