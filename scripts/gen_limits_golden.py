#!/usr/bin/python3
"""The golden table of the speed-dependent steering limits: vehicle, limit set, speed -> steering-wheel angle bound
and rate bound, from the published formulas, for every shipped vehicle and every limit set the project uses.

  gen_limits_golden.py [--params build/share/latctl/params.json] --out tests/data/steering_limits_golden.csv
  gen_limits_golden.py [--params ...] --check tests/data/steering_limits_golden.csv   # exit 1 when stale

Four implementations of the limits are tested against the table (docs/controller.md, "Steering limits and the
golden table"): core::steering_limits (the firmware), the simulator's independent limit audit (sim::LimitModel),
the property test's closed form, and the HIL command audit (scripts/hil/command_audit.py). This script shares no
code with any of them and does not use their closed forms: it builds the linear single-track model from the
vehicle file and derives each bound from it.

  - ISO 11270 lateral acceleration: in steady cornering a_y = v^2 kappa <= a_max, so kappa <= a_max / v^2. The
    front-wheel angle a curve needs is found by solving the model's steady state (lateral force and yaw moment
    balance, v_y and delta unknown) at that curvature; times the steering ratio, the steering-wheel angle.
  - ISO 11270 lateral jerk, quasi-steady: d(a_y)/dt = v^2 d(kappa)/dt <= j_max, so the steering-wheel rate is the
    same steady-state steer per curvature times j_max / v^2.
  - Lateral jerk, direct: the front axle's force follows the wheel at once, so a_y responds to the steer before any
    yaw or sideslip builds: a_y = dv_y/dt + v r has a direct feedthrough D = d(a_y)/d(delta) at zero state, read
    off the model, and a steer rate delta_dot gives a jerk D delta_dot <= j_max.
  - The actuator caps of [vehicle] (max_steering_wheel_angle_deg, max_steering_wheel_rate_deg_s) bound both.
  - What the firmware promises besides (docs/controller.md): below 0.1 m/s, and for a negative or non-finite
    speed, the actuator caps alone; the steer per curvature is taken as at least 0 (an oversteering vehicle
    beyond its critical speed would need a negative one).

Limit sets: the declared defaults of max_lateral_accel_mps2 / max_lateral_jerk_mps3 (params.json, the file the
build writes from the parameter declarations) or a vehicle file's own [controller] values, and the relaxed
[limits] of every stress scenario in tools/scenarios. Speeds: a fixed spread from standstill past the controller's
range, plus 1 % either side of every speed where the binding term changes (found by bisection here).

Columns (units in the names): vehicle_file, vehicle, max_lateral_accel_mps2, max_lateral_jerk_mps3, speed_mps,
angle_limit_deg, rate_limit_deg_s, angle_bound_by (actuator | iso_accel), rate_bound_by (actuator | iso_jerk_steady
| direct_jerk). Numbers are written as Python's repr (shortest text that reads back to the same double).
"""

import argparse
import csv
import glob
import io
import json
import math
import os
import sys
import tomllib

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LOW_SPEED_MPS = 0.1  # below this the firmware applies the actuator caps alone
FIXED_SPEEDS_MPS = [-1.0, 0.0, 0.05, 0.0999, 0.1, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 7.5, 10.0, 12.5, 15.0, 17.5, 20.0,
                    25.0, 30.0, 35.0, 40.0, 45.0, 60.0]
HEADER = ["vehicle_file", "vehicle", "max_lateral_accel_mps2", "max_lateral_jerk_mps3", "speed_mps",
          "angle_limit_deg", "rate_limit_deg_s", "angle_bound_by", "rate_bound_by"]


class GoldenError(Exception):
    pass


class SingleTrack:
    """Linear single-track model: states v_y (m/s), r (rad/s); input delta (front wheel, rad); per-axle stiffness."""

    def __init__(self, v):
        self.m = float(v["mass_kg"])
        self.lf = float(v["cg_to_front_axle_m"])
        self.lr = float(v["cg_to_rear_axle_m"])
        self.cf = float(v["cornering_stiffness_front_axle_n_per_rad"])
        self.cr = float(v["cornering_stiffness_rear_axle_n_per_rad"])

    def forces(self, speed, vy, r, delta):
        """Axle lateral forces from the slip angles (small angles, linear tyres)."""
        alpha_f = delta - (vy + self.lf * r) / speed
        alpha_r = -(vy - self.lr * r) / speed
        return self.cf * alpha_f, self.cr * alpha_r

    def steer_per_curvature(self, speed):
        """Front-wheel angle per unit path curvature in steady cornering: solve for (v_y, delta) with r = v kappa,
        kappa = 1 (the model is linear): m v r = Fyf + Fyr (no lateral acceleration of v_y), lf Fyf - lr Fyr = 0."""
        r = speed * 1.0
        # Residuals are affine in (v_y, delta): build the 2x2 system from evaluations at unit steps.
        def residual(vy, delta):
            fyf, fyr = self.forces(speed, vy, r, delta)
            return np.array([fyf + fyr - self.m * speed * r, self.lf * fyf - self.lr * fyr])
        r0 = residual(0.0, 0.0)
        a = np.column_stack([residual(1.0, 0.0) - r0, residual(0.0, 1.0) - r0])
        vy, delta = np.linalg.solve(a, -r0)
        # Self-check against the understeer-gradient form delta/kappa = L + Kv v^2 (a typo in either shows here).
        wheelbase = self.lf + self.lr
        kv = self.m / wheelbase * (self.lr / self.cf - self.lf / self.cr)
        closed = wheelbase + kv * speed * speed
        if not math.isclose(delta, closed, rel_tol=1e-9, abs_tol=1e-12):
            raise GoldenError(f"steady state {delta!r} disagrees with L + Kv v^2 = {closed!r} at {speed} m/s")
        return max(0.0, float(delta))

    def direct_accel_per_steer(self, speed):
        """D = d(a_y)/d(delta) at zero state: a_y = dv_y/dt + v r, dv_y/dt = (Fyf + Fyr)/m - v r."""
        fyf, fyr = self.forces(speed, 0.0, 0.0, 1.0)
        return (fyf + fyr) / self.m


def limits(vehicle, a_max, j_max, speed):
    """(angle_deg, rate_deg_s, angle_bound_by, rate_bound_by) at one speed."""
    v = vehicle["vehicle"]
    ratio = float(v["steering_ratio"])
    act_angle = float(v["max_steering_wheel_angle_deg"])
    act_rate = float(v["max_steering_wheel_rate_deg_s"])
    if not (math.isfinite(speed) and speed >= LOW_SPEED_MPS):
        return act_angle, act_rate, "actuator", "actuator"
    model = SingleTrack(v)
    per_curvature_deg = math.degrees(ratio * model.steer_per_curvature(speed))
    iso_angle = per_curvature_deg * a_max / speed**2
    iso_rate = per_curvature_deg * j_max / speed**2
    direct_rate = math.degrees(ratio * j_max / model.direct_accel_per_steer(speed))
    angle, angle_by = min((act_angle, "actuator"), (iso_angle, "iso_accel"))
    rate, rate_by = min((act_rate, "actuator"), (iso_rate, "iso_jerk_steady"), (direct_rate, "direct_jerk"))
    return angle, rate, angle_by, rate_by


def crossovers(vehicle, a_max, j_max):
    """Speeds in [0.1, 100] m/s where the binding term of the angle or the rate bound changes (bisection)."""
    out = []
    grid = np.geomspace(LOW_SPEED_MPS, 100.0, 400)
    for which in (2, 3):
        for lo, hi in zip(grid[:-1], grid[1:]):
            if limits(vehicle, a_max, j_max, lo)[which] == limits(vehicle, a_max, j_max, hi)[which]:
                continue
            for _ in range(80):
                mid = 0.5 * (lo + hi)
                if limits(vehicle, a_max, j_max, mid)[which] == limits(vehicle, a_max, j_max, lo)[which]:
                    lo = mid
                else:
                    hi = mid
            out.append(0.5 * (lo + hi))
    return out


def load_toml(path):
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise GoldenError(f"{path}: {e}") from None


def declared_defaults(params_path):
    try:
        with open(params_path, encoding="utf-8") as f:
            controller = json.load(f)["sections"]["controller"]
        return (float(controller["max_lateral_accel_mps2"]["default"]),
                float(controller["max_lateral_jerk_mps3"]["default"]))
    except (OSError, ValueError, KeyError) as e:
        raise GoldenError(f"{params_path}: cannot read the declared limits ({e}); build first "
                          "(cmake --build build writes share/latctl/params.json)") from None


def table(params_path):
    a_default, j_default = declared_defaults(params_path)
    relaxed = []
    for path in sorted(glob.glob(os.path.join(ROOT, "tools", "scenarios", "*.toml"))):
        lim = load_toml(path).get("limits")
        if lim:
            relaxed.append((float(lim["max_lateral_accel_mps2"]), float(lim["max_lateral_jerk_mps3"])))
    rows = []
    for path in sorted(glob.glob(os.path.join(ROOT, "firmware", "config", "vehicles", "*.toml"))):
        vehicle = load_toml(path)
        own = vehicle.get("controller", {})
        sets = [(float(own.get("max_lateral_accel_mps2", a_default)), float(own.get("max_lateral_jerk_mps3", j_default)))]
        sets += [s for s in relaxed if s not in sets]
        for a_max, j_max in sets:
            speeds = set(FIXED_SPEEDS_MPS)
            for c in crossovers(vehicle, a_max, j_max):
                speeds.update((round(c * 0.99, 4), round(c * 1.01, 4)))
            for speed in sorted(speeds):
                angle, rate, angle_by, rate_by = limits(vehicle, a_max, j_max, speed)
                rows.append([os.path.relpath(path, ROOT), vehicle["vehicle"]["name"], repr(a_max), repr(j_max),
                             repr(speed), repr(angle), repr(rate), angle_by, rate_by])
    text = io.StringIO()
    w = csv.writer(text, lineterminator="\n")
    w.writerow(HEADER)
    w.writerows(rows)
    return text.getvalue()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--params", default=os.path.join(ROOT, "build", "share", "latctl", "params.json"))
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--out", help="write the table here (temporary file, then rename)")
    g.add_argument("--check", help="exit 1 unless this file holds exactly the table this script produces")
    a = ap.parse_args()
    try:
        text = table(a.params)
    except GoldenError as e:
        print(f"gen_limits_golden: error: {e}", file=sys.stderr)
        return 2
    if a.check:
        try:
            with open(a.check, encoding="utf-8") as f:
                current = f.read()
        except OSError as e:
            print(f"gen_limits_golden: error: {e}", file=sys.stderr)
            return 2
        if current != text:
            print(f"gen_limits_golden: {a.check} is stale: regenerate it with scripts/gen_limits_golden.py --out "
                  f"{a.check}", file=sys.stderr)
            return 1
        return 0
    tmp = a.out + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
