#!/usr/bin/python3
"""Independent audit of latctl-fw's STEERING_COMMAND stream against the ISO 11270 limits, on the firmware's own
cycle times: a closed-loop HIL run must show limit_violations = 0 (docs/hil.md, "Closed loop").

  command_audit.py --tx-log FW-TX.log --bus-log BUS.log --vehicle F.toml [--params PARAMS.json] [--json OUT]

Why not the plant's trace: the plant samples the command on its own 10 ms grid, and on a machine whose timing
jitters (a TCG VM) one plant tick can hold two firmware cycles' commands and the next none. The row-to-row audit
then sees a double step in 10 ms where the firmware moved one step per its own cycle. The controller rate-limits
over the time between its cycles (dt = its wake-up times, capped at max_dt_s), so this audit does the same with
the wake-up times latctl-fw logged for each frame (--tx-log, candump -l form).

Shares no code with the firmware or tools/sim: frames are read with python-can, the signals extracted by hand from
dbc/latctl.dbc's layout, the limits written out again from docs/controller.md:
  angle(v) = min(max_swa, ratio (a_max / v^2) (L + Kv v^2)),
  rate(v)  = min(max_rate, ratio (j_max / v^2) (L + Kv v^2), ratio m j_max / Cf),
  Kv = lr m / (Cf L) - lf m / (Cr L) (per-axle stiffness), actuator limits alone below 0.1 m/s; the third rate term
  is the front axle's direct jerk (a_y answers the wheel at once with Cf / m per radian).
Its bounds are tested against the golden table (tests/data/steering_limits_golden.csv). a_max, j_max and max_dt_s
are the vehicle file's [controller] values, else the declared defaults read from params.json (the file the build
writes from the parameter declarations: build/share/latctl/params.json, or share/latctl/params.json beside an
installed bin/).
The speed is the one the firmware had: the last VEHICLE_DYNAMICS on the bus at or before the cycle's wake-up.
Tolerances: half a 0.1 deg step on the angle (rounding to the wire), one step on a difference of two rounded values.
"""


import argparse
import bisect
import json
import os
import sys
import tomllib

import can

STEP_DEG = 0.1
SLACK = 1e-6


class AuditError(Exception):
    pass


DEFAULT_PARAMS = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                              "build", "share", "latctl", "params.json")


def params_beside(binary):
    """params.json of the build or installation a binary belongs to (BIN/../share/latctl/params.json)."""
    return os.path.join(os.path.dirname(os.path.abspath(binary)), os.pardir, "share", "latctl", "params.json")


def declared_controller(params_path):
    """The declared [controller] keys (params.json, written by `latctl params --json` at build time)."""
    try:
        with open(params_path, encoding="utf-8") as f:
            return json.load(f)["sections"]["controller"]
    except (OSError, ValueError, KeyError) as e:
        raise AuditError(f"{params_path}: cannot read the parameter declarations ({e}); the build writes it") from None


def vehicle_limits(path, params_path=DEFAULT_PARAMS):
    with open(path, "rb") as f:
        cfg = tomllib.load(f)
    v, c = cfg.get("vehicle", {}), cfg.get("controller", {})
    declared = declared_controller(params_path)

    def controller(key):
        if key in c:
            return float(c[key])
        try:
            return float(declared[key]["default"])
        except (KeyError, TypeError, ValueError):
            raise AuditError(f"{params_path}: [controller] {key} is not declared") from None

    try:
        return {
            "m": float(v["mass_kg"]), "lf": float(v["cg_to_front_axle_m"]), "lr": float(v["cg_to_rear_axle_m"]),
            "cf": float(v["cornering_stiffness_front_axle_n_per_rad"]),
            "cr": float(v["cornering_stiffness_rear_axle_n_per_rad"]),
            "ratio": float(v["steering_ratio"]), "max_swa": float(v["max_steering_wheel_angle_deg"]),
            "max_rate": float(v["max_steering_wheel_rate_deg_s"]),
            "a_max": controller("max_lateral_accel_mps2"), "j_max": controller("max_lateral_jerk_mps3"),
            "max_dt": controller("max_dt_s"),
        }
    except KeyError as e:
        raise AuditError(f"{path}: [vehicle] has no {e}") from None


def bounds_deg(p, speed):
    if not speed >= 0.1:
        return p["max_swa"], p["max_rate"]
    wheelbase = p["lf"] + p["lr"]
    kv = p["lr"] * p["m"] / (p["cf"] * wheelbase) - p["lf"] * p["m"] / (p["cr"] * wheelbase)
    rad2deg = 180.0 / 3.141592653589793
    per_curv_deg = max(0.0, p["ratio"] * (wheelbase + kv * speed * speed)) * rad2deg
    direct_rate_deg = p["ratio"] * p["m"] * p["j_max"] / p["cf"] * rad2deg
    return (min(p["max_swa"], per_curv_deg * p["a_max"] / speed**2),
            min(p["max_rate"], per_curv_deg * p["j_max"] / speed**2, direct_rate_deg))


def int16_le(b, i):
    return int.from_bytes(bytes(b[i:i + 2]), "little", signed=True)


def commands(path):
    """(t, request, angle_deg) of every STEERING_COMMAND: 4 bytes, STEER_REQUEST bit 12, STEER_ANGLE_CMD 16|16 signed x0.1."""
    out = []
    for m in can.CanutilsLogReader(path):
        if m.arbitration_id == 0x200 and not m.is_extended_id:
            if len(m.data) != 4:
                raise AuditError(f"{path}: STEERING_COMMAND with {len(m.data)} bytes at {m.timestamp}")
            out.append((m.timestamp, bool(m.data[1] & 0x10), int16_le(m.data, 2) * STEP_DEG))
    return out


def speeds(path):
    """(t, speed) of every VEHICLE_DYNAMICS (VEHICLE_SPEED 16|16 signed x0.01 m/s)."""
    return [(m.timestamp, int16_le(m.data, 2) * 0.01) for m in can.CanutilsLogReader(path)
            if m.arbitration_id == 0x100 and not m.is_extended_id and len(m.data) == 8]


def audit(tx_log, bus_log, vehicle, params_path=DEFAULT_PARAMS):
    p = vehicle_limits(vehicle, params_path)
    cmds = commands(tx_log)
    sp = speeds(bus_log)
    if not cmds:
        raise AuditError(f"{tx_log}: no STEERING_COMMAND")
    sp_t = [t for t, _ in sp]
    angle_v = rate_v = checked_rate = 0
    worst_angle = worst_rate = 0.0  # margin used: value / bound
    examples = []
    prev = None
    for t, req, ang in cmds:
        i = bisect.bisect_right(sp_t, t) - 1
        speed = sp[i][1] if i >= 0 else 0.0
        a_bound, r_bound = bounds_deg(p, speed)
        if abs(ang) > a_bound + 0.5 * STEP_DEG + SLACK:
            angle_v += 1
            examples.append(f"t={t:.6f}: |{ang:.1f}| deg > angle bound {a_bound:.2f} deg at {speed:.2f} m/s")
        worst_angle = max(worst_angle, abs(ang) / a_bound if a_bound > 0 else 0.0)
        if prev is not None and req and prev[1]:
            dt = min(t - prev[0], p["max_dt"])
            step = abs(ang - prev[2])
            bound = r_bound * dt
            checked_rate += 1
            if step > bound + STEP_DEG + SLACK:
                rate_v += 1
                examples.append(f"t={t:.6f}: step {step:.2f} deg in {1000 * (t - prev[0]):.1f} ms > "
                                f"{bound:.2f} deg ({r_bound:.1f} deg/s at {speed:.2f} m/s)")
            if bound > 0:
                worst_rate = max(worst_rate, step / (bound + STEP_DEG))
        prev = (t, req, ang)
    return {"commands": len(cmds), "rate_pairs_checked": checked_rate, "angle_violations": angle_v,
            "rate_violations": rate_v, "limit_violations": angle_v + rate_v,
            "worst_angle_use": round(worst_angle, 4), "worst_rate_use": round(worst_rate, 4), "examples": examples[:10]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tx-log", required=True)
    ap.add_argument("--bus-log", required=True)
    ap.add_argument("--vehicle", required=True)
    ap.add_argument("--params", default=DEFAULT_PARAMS, help="params.json (default: the build's)")
    ap.add_argument("--json")
    a = ap.parse_args()
    try:
        r = audit(a.tx_log, a.bus_log, a.vehicle, a.params)
    except (OSError, AuditError, tomllib.TOMLDecodeError, ValueError) as e:
        print(f"command_audit: error: {e}", file=sys.stderr)
        return 2
    text = json.dumps(r, indent=2) + "\n"
    if a.json:
        with open(a.json, "w", encoding="utf-8") as f:
            f.write(text)
    sys.stdout.write(text)
    return 0 if r["limit_violations"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
